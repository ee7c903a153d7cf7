"""The ``hydrohex`` command line.

``hydrohex run`` runs a closed-loop scenario (by default the SRS on motion profile 2 with
its lead-in), shows progress, prints the tracking errors and writes the dataset (NetCDF)
and a figure of the errors to an output folder.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from hydrohex import trajectories


def _build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="hydrohex",
        description="Simulation and control of hydraulic hexapods (default: the SRS).")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("run", help="run a closed-loop scenario and report its tracking",
                         description="Run a closed-loop scenario and report its tracking.")
    run.add_argument("--profile", default="profile2", choices=sorted(trajectories.PROFILES),
                     help="reference trajectory (default: profile2, with the lead-in)")
    run.add_argument("--duration", type=float, default=None, metavar="S",
                     help="simulated time in s (default: the profile's own duration)")
    run.add_argument("--params", default="srs", metavar="TOML",
                     help="parameter set: 'srs' or a path to a TOML file (default: srs)")
    run.add_argument("--actuator", default="force_source",
                     help="actuator block: force_source | hydraulic (default: force_source)")
    run.add_argument("--valve", default="second_order",
                     help="servo-valve of hydraulic legs: ideal | second_order | three_stage")
    run.add_argument("--line", default="modal", help="transmission lines: none | modal")
    run.add_argument("--line-modes", type=int, default=1, metavar="N",
                     help="modes of each modal line (default 1, as the thesis)")
    run.add_argument("--inner", default=None, metavar="CONTROLLER",
                     help="inner force controller of hydraulic legs: indi | cdp | pid | "
                          "pressure_p (default: pressure_p)")
    run.add_argument("--outer", default="feedforward_pd", metavar="CONTROLLER",
                     help="outer motion controller: feedforward_pd | indi | computed_torque "
                          "(default: feedforward_pd)")
    run.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    run.add_argument("--mechanics", default="full", help="plant mechanics: full | legless")
    run.add_argument("--plant-step", type=float, default=2e-4, metavar="S",
                     help="plant integration step in s (default 2e-4)")
    run.add_argument("--output", type=Path, default=None, metavar="DIR",
                     help="output folder (default: hydrohex-output/<profile>)")
    run.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    return parser


def _run(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.table import Table

    from hydrohex.parameters import load_parameters, pack_mechanics
    from hydrohex.report.figures import tracking_error_figure
    from hydrohex.simulation import Scenario, simulate, tracking_metrics

    console = Console()
    machine = load_parameters(args.params)
    scn = Scenario(machine=machine, trajectory=trajectories.make_trajectory(args.profile),
                   duration_s=args.duration, plant_period_s=args.plant_step,
                   actuator=args.actuator, mechanics=args.mechanics, valve=args.valve,
                   line=args.line, line_modes=args.line_modes, seed=args.seed,
                   inner_controller=args.inner, outer_controller=args.outer)
    out = args.output if args.output is not None else Path("hydrohex-output") / args.profile
    out.mkdir(parents=True, exist_ok=True)
    legs = (f"hydraulic legs ({scn.valve} valves, lines {scn.line}), {scn.inner_controller} "
            f"inner loop at {1 / scn.inner_period_s:.0f} Hz" if scn.actuator == "hydraulic"
            else "force-source legs")
    console.print(f"[bold]hydrohex run[/]: {machine.name} on {args.profile}, "
                  f"{scn.end_s:.1f} s simulated, plant step {scn.plant_period_s * 1e3:.2f} ms, "
                  f"{legs}, {scn.outer_controller} at {1 / scn.outer_period_s:.0f} Hz")
    wall = time.perf_counter()
    ds = simulate(scn, progress=not args.no_progress)
    wall = time.perf_counter() - wall
    mech = pack_mechanics(machine)
    metrics = tracking_metrics(ds, mech)

    table = Table(title="tracking errors (whole run; Cartesian pose from forward kinematics)")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_row("max leg position error", f"{metrics.leg_error_max_m * 1e3:.4f} mm")
    table.add_row("RMS leg position error", f"{metrics.leg_error_rms_m * 1e3:.4f} mm")
    table.add_row("max Cartesian position error", f"{metrics.position_error_max_m * 1e3:.4f} mm")
    table.add_row("max attitude error", f"{metrics.attitude_error_max_rad * 1e3:.4f} mrad")
    if scn.actuator == "hydraulic":
        table.add_row("max |load pressure|", f"{float(abs(ds.load_pressure).max()) / 1e5:.1f} bar")
        table.add_row("cavitation (floored pressures)", f"{int(ds.cavitation_count.sum())}")
        table.add_row("time in end-stop buffers", f"{float(ds.end_stop_time.sum()):.3f} s")
        table.add_row("sub-steps per plant step", f"plant {ds.attrs['plant_substeps']}, "
                      f"valve {ds.attrs['valve_substeps']}")
    console.print(table)
    console.print(f"wall time {wall:.2f} s ({scn.end_s / wall:.1f}x faster than real time, "
                  "compilation included)")

    nc = out / "run.nc"
    ds.to_netcdf(nc)
    png = tracking_error_figure(ds, mech, out / "tracking_errors.png")
    metrics.to_csv(out / "metrics.csv", header=["value"])
    console.print(f"wrote {nc}, {png} and {out / 'metrics.csv'} (output folder: {out})")
    return 0


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``hydrohex`` command."""
    from hydrohex.mechanics import ForwardKinematicsError, TrajectoryError
    from hydrohex.parameters import ParameterError
    from hydrohex.simulation import BlockError, SimulationError

    args = _build_parser().parse_args(argv)
    try:
        if args.command == "run":
            return _run(args)
    except (ParameterError, BlockError, TrajectoryError, ForwardKinematicsError,
            SimulationError, ValueError, OSError) as err:
        print(f"hydrohex: error: {err}", file=sys.stderr)
        return 2
    return 1


if __name__ == "__main__":
    sys.exit(main())
