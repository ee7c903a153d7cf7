"""INDI against CdP on the SRS, with a flow-gain mismatch in the controllers (thesis F2/F6).

Runs motion profile 2 on the hydraulic SRS (second-order valves, one-mode lines, sensor
noise) under the feedforward + PD outer loop, with each inner force controller believing
Φ_n = 1.0, 1.3 and 1.5 × the true value, prints the RMS force errors (normalised by A_p P_s)
and plots them.

    uv run python examples/indi_vs_cdp.py [--duration 25] [--output indi_vs_cdp.png]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from hydrohex.analysis import metrics
from hydrohex.control.inner import HydraulicBelief
from hydrohex.parameters import load_parameters
from hydrohex.simulation import Scenario, simulate


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=25.0, help="simulated time (s)")
    parser.add_argument("--output", default="indi_vs_cdp.png", help="figure file")
    args = parser.parse_args(argv)
    srs = load_parameters("srs")
    belief = HydraulicBelief.from_machine(srs)
    start = min(15.0, 0.5 * args.duration)
    factors = (1.0, 1.3, 1.5)
    errors = {}
    for ctrl in ("indi", "cdp"):
        for k in factors:
            ds = simulate(Scenario(machine=srs, actuator="hydraulic", inner_controller=ctrl,
                                   duration_s=args.duration,
                                   hydraulic_belief=belief.scaled(flow_nominal_m3_s=k)))
            # (F − F_ref)/(A_p P_s): RMS per leg, averaged over the legs (§4.5.1)
            errors[ctrl, k] = metrics.force_errors(ds, start_s=start)["force_error_rms"]
            print(f"{ctrl:4s} Φ_n × {k:.1f}: RMS force error {errors[ctrl, k]:.4f} of A_p P_s")
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for ctrl in ("indi", "cdp"):
        ax.plot(factors, [errors[ctrl, k] for k in factors], "o-", label=ctrl.upper())
    ax.set_xlabel("Φ_n believed by the controller / true Φ_n")
    ax.set_ylabel("average RMS force error / (A_p P_s)")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title("SRS, profile 2: inner-loop force tracking under mismatch")
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")
    return errors


if __name__ == "__main__":
    main()
