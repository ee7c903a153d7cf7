"""Your own servo-valve model, without editing hydrohex: a first-order valve.

Written in this file to the valve protocol (:class:`hydrohex.blocks.Valve`): per leg one
state, the main-spool position, with τ ẋ_m = u x_max − x_m (u clipped to ±1). τ is set for
the same −3 dB frequency as the SRS's three-stage valve, 177 Hz (README, validation:
"three-stage valve … −3 dB at 177 Hz"): τ = 1/(2π 177 Hz) = 0.90 ms. The SRS, its lines and
dual INDI run it beside the built-in second-order valve (150 Hz at −90°) on profile 2 with
roll and pitch.

    uv run python examples/custom_valve.py [--duration 6] [--output valve.png]
"""

from __future__ import annotations

import argparse
import math
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from numba import njit

from hydrohex.blocks import Valve

BANDWIDTH_HZ = 177.0


class FirstOrderParams(NamedTuple):
    x_max: float  # main-spool stroke (m)
    tau: float  # time constant (s)


@njit(cache=True)
def first_order_derivatives(x, o, u, p_s, p_t, p, dx):
    dx[o] = (min(1.0, max(-1.0, u)) * p.x_max - x[o]) / p.tau


@njit(cache=True)
def first_order_spool_position(x, o, u, p):
    return x[o]


FIRST_ORDER = Valve(
    name="first_order", description="first-order servo-valve, τ = 1/(2π 177 Hz)",
    derivatives=first_order_derivatives, spool_position=first_order_spool_position,
    n_states=1,
    pack=lambda machine: FirstOrderParams(float(machine.main_spool.stroke_max_m),
                                          1.0 / (2.0 * math.pi * BANDWIDTH_HZ)),
    null_state=lambda params, p_s, p_t: np.zeros(1), sections=("main_spool",))


def main(argv: list[str] | None = None) -> dict:
    from hydrohex import trajectories
    from hydrohex.analysis import metrics
    from hydrohex.parameters import load_parameters
    from hydrohex.simulation import Scenario, simulate

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=6.0, help="simulated time (s)")
    parser.add_argument("--output", default="custom_valve.png", help="figure file")
    args = parser.parse_args(argv)
    srs = load_parameters("srs")
    errors, traces = {}, {}
    for name, valve in (("first order (this file)", FIRST_ORDER),
                        ("second order (built in)", "second_order")):
        ds = simulate(Scenario(machine=srs, actuator="hydraulic", valve=valve,
                               inner_controller="indi", outer_controller="indi",
                               trajectory=trajectories.profile2_roll_pitch(),
                               duration_s=args.duration))
        e = ((ds.force - ds.force_ref) / metrics.force_scale_n(ds)).sel(  # / (A_p P_s)
            time=slice(0.5 * args.duration, None))
        errors[name] = float(np.sqrt((e ** 2).mean("time")).mean())
        traces[name] = ds.spool_position.isel(leg=0)
        print(f"{name:26s} RMS force error {errors[name]:.4f} of A_p P_s "
              f"(valve sub-steps {ds.attrs['valve_substeps']})")
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    for name, tr in traces.items():
        ax.plot(tr.time, 1e3 * tr, lw=0.8, label=f"{name}: force error {errors[name]:.4f}")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("leg 1 main-spool position (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("SRS, dual INDI, profile 2 with roll and pitch: a user's valve")
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")
    return errors


if __name__ == "__main__":
    main()
