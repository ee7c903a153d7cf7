"""The plant stepped from your own loop (co-simulation, hardware-in-the-loop): the SRS's
hydraulic legs under a feedforward + PD outer loop and a proportional pressure loop that
run here, in Python, at their own rates — and the same result as hydrohex's compiled
closed loop, to the last bit.

    uv run python examples/steppable_plant.py [--duration 1] [--output steppable.png]

:class:`hydrohex.simulation.Plant` samples the sensors when asked and advances the plant
one 0.2 ms step at a time with the command held; the controllers here are the built-in
blocks' compiled ``step`` functions called from Python (any Python function would do:
that is the point of a steppable plant), so the comparison with ``simulate`` is exact.
"""

from __future__ import annotations

import argparse
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrohex import trajectories
from hydrohex.mechanics import kernels as mk
from hydrohex.simulation import Plant, Scenario, pose_values, simulate


def external_loop(scn: Scenario) -> tuple[np.ndarray, np.ndarray]:
    """Run ``scn``'s controllers in a Python loop around the steppable plant; returns the
    record times and the true poses there (as ``simulate`` records them)."""
    plant = Plant(scn)
    start = plant.reset()
    inner, outer = scn.block("inner_controller"), scn.block("outer_controller")
    ip, op = inner.pack(scn, scn.settings_of(inner)), outer.pack(scn, scn.settings_of(outer))
    istate, ostate = inner.make_state(ip), outer.make_state(op)
    ref = plant.reference
    outer.init(ostate, start["outer"], ref[0], op)
    inner.init(istate, start["inner"], start["outer"][12:18].copy(), ip)
    work = mk.make_work()
    force_ref, command, diag = np.zeros(6), np.zeros(6), np.zeros(6)
    record_every = scn.steps_per("record_period_s")
    poses = []
    for n in range(plant.n_steps):
        if n % plant.inner_every == 0:
            inner_meas = plant.measure_inner()
        if n % plant.outer_every == 0:
            k = n // plant.outer_every
            outer.step(ostate, plant.measure_outer(), ref[k], op, work, force_ref)
            qd_ref = ref[k, 24:30].copy()
        if n % plant.inner_every == 0:
            inner.step(istate, inner_meas, force_ref, qd_ref, ip, command, diag)
        if n % record_every == 0:
            poses.append(plant.pose)
        plant.step(command)
    times = np.arange(len(poses)) * record_every * scn.plant_period_s
    return times, np.array(poses)


def main(argv: list[str] | None = None) -> float:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=1.0, help="simulated time (s)")
    parser.add_argument("--output", default="steppable_plant.png", help="figure file")
    args = parser.parse_args(argv)
    scn = Scenario(trajectory=trajectories.profile1(lead_in=False), actuator="hydraulic",
                   inner_controller="pressure_p", outer_controller="feedforward_pd",
                   duration_s=args.duration)
    t0 = time.perf_counter()
    times, poses = external_loop(scn)
    wall = time.perf_counter() - t0
    ds = simulate(scn)
    diff = float(np.abs(poses - pose_values(ds)).max())
    print(f"external Python loop: {args.duration} s simulated in {wall:.2f} s wall "
          f"({args.duration / wall:.2f}x real time); max pose difference to simulate(): "
          f"{diff:.3g}")
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    ax.plot(ds.time, 1e3 * ds.position.sel(axis="z"), lw=2.5, alpha=0.5, label="simulate()")
    ax.plot(times, 1e3 * poses[:, 2], "--", lw=1, label="Plant stepped from Python")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("heave z (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(f"the same run two ways: max pose difference {diff:.1g}")
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")
    return diff


if __name__ == "__main__":
    main()
