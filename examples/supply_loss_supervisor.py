"""A supply loss in the middle of a heave manoeuvre, without and with the safety supervisor.

The hydraulic SRS under INDI and feedforward + PD follows the heave sine (profile 1); at
2 s the pump stops and the supply falls to the return pressure within 50 ms. Without a
supervisor the jacks fall into their lower buffers; the ``safety`` supervisor trips on the
supply, takes the valves over and lets the platform down at 0.1 m/s. Prints each run's
health warnings and plots the jack lengths and the platform's vertical acceleration.

    uv run python examples/supply_loss_supervisor.py [--duration 12] [--output supply_loss.png]
"""

from __future__ import annotations

import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from hydrohex import trajectories
from hydrohex.analysis import health
from hydrohex.simulation import Scenario, simulate
from hydrohex.simulation.faults import Fault


def main(argv: list[str] | None = None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=12.0, help="simulated time (s)")
    parser.add_argument("--output", default="supply_loss.png", help="figure file")
    args = parser.parse_args(argv)
    runs = {}
    for supervisor in ("none", "safety"):
        ds = simulate(Scenario(actuator="hydraulic", inner_controller="indi",
                               trajectory=trajectories.profile1(lead_in=False),
                               duration_s=args.duration, supervisor=supervisor,
                               faults=(Fault("supply_loss", at_s=2.0),)))
        runs[supervisor] = ds
        print(f"supervisor {supervisor}:")
        for warning in health.of(ds)[1]:
            print(f"  {warning}")
    fig, (ax_q, ax_a) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True)
    colours = {"none": "tab:red", "safety": "tab:blue"}
    for name, ds in runs.items():
        t = ds.time.values
        ax_q.plot(t, ds.jack_length.sel(leg=1), color=colours[name],
                  label=f"leg 1, supervisor {name}")
        az = np.diff(ds.velocity.sel(axis="z").values) / np.diff(t)
        ax_a.plot(t[1:], az, color=colours[name], lw=0.8, label=f"supervisor {name}")
    stroke_min, buffer = 2.131, 0.05  # srs.toml [stroke]
    ax_q.axhspan(stroke_min - buffer, stroke_min, color="0.85", label="end-stop buffer")
    ax_q.plot(t, runs["none"].jack_length_ref.sel(leg=1), "k--", lw=0.8, label="reference")
    for ax in (ax_q, ax_a):
        ax.axvline(2.0, color="0.4", lw=0.8, ls=":")
        ax.grid(alpha=0.3)
    ax_q.set_ylabel("jack length (m)")
    ax_q.set_title("Supply lost at 2 s (dotted): SRS, INDI + feedforward PD, heave sine")
    ax_q.legend(fontsize=8, loc="lower left", bbox_to_anchor=(0.01, 0.13))
    ax_a.set_ylabel("platform acceleration $\\ddot z$ (m/s²)")
    ax_a.set_xlabel("time (s)")
    ax_a.set_ylim(-30, 30)
    ax_a.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    plt.close(fig)
    print(f"wrote {args.output}")
    return runs


if __name__ == "__main__":
    main()
