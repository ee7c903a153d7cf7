"""Dual INDI against feedforward + PD under a wrong platform mass (thesis O3, §5.5.4).

Runs the heave of motion profile 1 (z = 0.2 sin(0.4 π t) m, no lead-in) on the hydraulic
SRS (second-order valves, one-mode lines, sensor noise) with the INDI inner force loop,
under the INDI outer loop (dual INDI) and under feedforward + PD, each with the
controllers believing a platform mass of 0.7, 1.0 and 1.5 × the true one
(:func:`hydrohex.control.outer.believed_mechanics`). Prints the RMS z error
(position − position_ref, after the first seconds) and plots it against the believed mass.

    uv run python examples/dual_indi_mass_mismatch.py [--duration 20] [--output fig.png]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrohex import trajectories
from hydrohex.control.outer import believed_mechanics
from hydrohex.parameters import load_parameters
from hydrohex.simulation import Scenario, simulate

OUTER = {"indi": "dual INDI", "feedforward_pd": "feedforward + PD"}
MASS_FACTORS = (0.7, 1.0, 1.5)


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time (s)")
    parser.add_argument("--output", default="dual_indi_mass_mismatch.png", help="figure file")
    args = parser.parse_args(argv)
    srs = load_parameters("srs")
    heave = trajectories.profile1(lead_in=False)
    start = min(5.0, 0.5 * args.duration)  # leave out the start of the run
    errors = {}
    for outer, label in OUTER.items():
        for k in MASS_FACTORS:
            ds = simulate(Scenario(machine=srs, belief=believed_mechanics(srs, mass_scale=k),
                                   trajectory=heave, duration_s=args.duration,
                                   actuator="hydraulic", inner_controller="indi",
                                   outer_controller=outer))
            e = (ds.position - ds.position_ref).sel(axis="z", time=slice(start, None)).values
            errors[outer, k] = float(np.sqrt(np.mean(e ** 2)))
            print(f"{label:16s} believed mass × {k:.1f}: RMS z error "
                  f"{1e3 * errors[outer, k]:.3f} mm")
    fig, ax = plt.subplots(figsize=(6, 4), constrained_layout=True)
    for outer, label in OUTER.items():
        ax.plot(MASS_FACTORS, [1e3 * errors[outer, k] for k in MASS_FACTORS], "o-",
                label=label)
    ax.set_xlabel("platform mass believed by the controllers / true mass")
    ax.set_ylabel(f"RMS z error after {start:g} s (mm)")
    ax.set_yscale("log")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    ax.set_title("SRS heave, INDI inner loop: wrong platform mass in the controllers",
                 fontsize=10)
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")
    return errors


if __name__ == "__main__":
    main()
