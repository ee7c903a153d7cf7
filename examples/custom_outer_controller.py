"""Your own outer (motion) controller, without editing hydrohex: joint-space PD with
constant gravity compensation, against the thesis's feedforward + PD.

Written in this file to the outer controller protocol
(:class:`hydrohex.blocks.OuterController`): F_ref = F_g + K_P (q_d − q) + K_D (q̇_d − q̇),
F_g the leg forces that hold the believed platform at neutral (inverse dynamics at rest,
computed once when the block is packed). Without the reference's inertia forces it lags
where feedforward + PD does not: the figure shows by how much on the heave profile.

    uv run python examples/custom_outer_controller.py [--duration 10] [--output pd.png]
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from typing import NamedTuple

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from numba import njit

from hydrohex.blocks import OuterController


@dataclass(frozen=True)
class GravityPdSettings:
    kp_n_m: float = 8e5  # the thesis's K_P (§4.5)
    kd_n_s_m: float = 1e5


class GravityPdParams(NamedTuple):
    kp: float
    kd: float
    f_static: tuple  # (6,) N


@njit(cache=True)
def gravity_pd_init(state, measurement, reference, p):
    state[0] = 0.0


@njit(cache=True)
def gravity_pd_step(state, measurement, reference, p, work, out):
    for i in range(6):
        out[i] = p.f_static[i] + p.kp * (reference[18 + i] - measurement[i]) \
            + p.kd * (reference[24 + i] - measurement[6 + i])


def gravity_pd_pack(scenario, settings: GravityPdSettings) -> GravityPdParams:
    from hydrohex.mechanics import inverse_dynamics
    from hydrohex.parameters import pack_mechanics

    mech = pack_mechanics(scenario.belief)  # the controller's belief, never the plant
    f = inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(6), mech)
    return GravityPdParams(float(settings.kp_n_m), float(settings.kd_n_s_m),
                           tuple(float(v) for v in f))


GRAVITY_PD = OuterController(
    name="gravity_pd", description="joint-space PD with constant gravity compensation",
    init=gravity_pd_init, step=gravity_pd_step, pack=gravity_pd_pack,
    make_state=lambda params: np.zeros(1), settings=GravityPdSettings)


def main(argv: list[str] | None = None) -> dict:
    from hydrohex import trajectories
    from hydrohex.parameters import load_parameters
    from hydrohex.simulation import Scenario, simulate

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time (s)")
    parser.add_argument("--output", default="custom_outer_controller.png", help="figure file")
    args = parser.parse_args(argv)
    srs = load_parameters("srs")
    errors, traces = {}, {}
    for name, ctrl in (("gravity PD (this file)", GRAVITY_PD),
                       ("feedforward + PD", "feedforward_pd")):
        ds = simulate(Scenario(machine=srs, trajectory=trajectories.profile1(lead_in=False),
                               outer_controller=ctrl, duration_s=args.duration))
        e = (ds.jack_length - ds.jack_length_ref).isel(leg=0)
        errors[name] = float(np.abs(ds.jack_length - ds.jack_length_ref).max())
        traces[name] = e
        print(f"{name:24s} max leg error {1e3 * errors[name]:.3f} mm")
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    for name, tr in traces.items():
        ax.plot(tr.time, 1e3 * tr, lw=0.9, label=f"{name} (max {1e3 * errors[name]:.2f} mm)")
    ax.set_xlabel("time (s)")
    ax.set_ylabel("leg 1 length error (mm)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("SRS heave (profile 1), force-source legs: a user's outer controller")
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")
    return errors


if __name__ == "__main__":
    main()
