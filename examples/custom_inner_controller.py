"""Your own inner (force) controller on the hydraulic SRS, without editing hydrohex.

A PI load-pressure controller with velocity feedforward, written in this file to the inner
controller protocol (:class:`hydrohex.blocks.InnerController`): two ``numba.njit``
functions, its parameters packed from the controllers' hydraulic belief, its memory in a
state array. It runs on motion profile 2 beside the thesis's CdP and INDI, from Python
(``simulate``) and from a scenario file (``hydrohex run --scenario``, the block named
``"examples/custom_inner_controller.py:PI_PRESSURE"``)::

    uv run python examples/custom_inner_controller.py [--duration 20] [--output pi.png]

The law: with the load-pressure error e = (F_ref/A_p − P_L)/P_s,

    u = A_p q̇ / Φ_n + K_p e + K_i ∫ e dt,

the feedforward cancelling the jack's displacement flow (as CdP's K_v q̇, thesis eq. 3.35)
and the integral whatever leaks; the integral stops while the command saturates
(anti-windup).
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

from hydrohex.blocks import InnerController


@dataclass(frozen=True)
class PiSettings:
    """Gains of the PI pressure loop (scenario: ``[block_settings.pi_pressure]``)."""

    kp: float = 0.5  # per unit of e (CdP's K_c, thesis §3.5)
    ki_per_s: float = 10.0

    def __post_init__(self) -> None:
        if not (self.kp > 0 and self.ki_per_s >= 0):
            raise ValueError(f"pi_pressure: kp = {self.kp!r} must be positive and "
                             f"ki_per_s = {self.ki_per_s!r} non-negative")


class PiParams(NamedTuple):
    area: float  # A_p (m²), believed
    supply_pressure: float  # P_s − P_t (Pa)
    flow_nominal: float  # Φ_n (m³/s)
    kp: float
    ki: float
    period: float  # inner period (s)


@njit(cache=True)
def pi_init(state, measurement, force_ref, p):
    for i in range(6):
        state[i] = 0.0  # the integral


@njit(cache=True)
def pi_step(state, measurement, force_ref, qd_ref, p, out, diag):
    for i in range(6):
        e = (force_ref[i] / p.area - measurement[i]) / p.supply_pressure
        u = p.area * measurement[12 + i] / p.flow_nominal + p.kp * e + p.ki * state[i]
        saturated = (u > 1.0 and e > 0.0) or (u < -1.0 and e < 0.0)
        if not saturated:
            state[i] += p.period * e
        out[i] = min(1.0, max(-1.0, u))
        diag[i] = e


def pi_pack(scenario, settings: PiSettings) -> PiParams:
    b = scenario.hydraulic_belief  # the controllers' belief, never the plant
    return PiParams(b.piston_area_m2, b.supply_pressure_pa, b.flow_nominal_m3_s,
                    settings.kp, settings.ki_per_s, scenario.inner_period_s)


PI_PRESSURE = InnerController(
    name="pi_pressure", description="PI load-pressure loop with velocity feedforward",
    init=pi_init, step=pi_step, pack=pi_pack, make_state=lambda params: np.zeros(6),
    settings=PiSettings)


def main(argv: list[str] | None = None) -> dict:
    from hydrohex.analysis import metrics
    from hydrohex.parameters import load_parameters
    from hydrohex.simulation import Scenario, simulate

    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0, help="simulated time (s)")
    parser.add_argument("--output", default="custom_inner_controller.png", help="figure file")
    args = parser.parse_args(argv)
    srs = load_parameters("srs")
    start = 15.0 if args.duration > 16.0 else 0.5 * args.duration  # profile 2 circles from 15 s
    errors, traces = {}, {}
    for name, ctrl in (("PI (this file)", PI_PRESSURE), ("CdP", "cdp"), ("INDI", "indi")):
        ds = simulate(Scenario(machine=srs, actuator="hydraulic", inner_controller=ctrl,
                               duration_s=args.duration))
        e = ((ds.force - ds.force_ref) / metrics.force_scale_n(ds)).sel(time=slice(start, None))
        errors[name] = float(np.sqrt((e ** 2).mean("time")).mean())
        traces[name] = e.isel(leg=0)
        print(f"{name:15s} RMS force error {errors[name]:.4f} of A_p P_s")
    fig, ax = plt.subplots(figsize=(7, 3.5), constrained_layout=True)
    for name, tr in traces.items():
        ax.plot(tr.time, tr, lw=0.8, label=f"{name} (RMS of the six legs {errors[name]:.4f})")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"leg 1: $(F - F_\mathrm{ref}) / (A_p P_s)$")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("SRS, profile 2: a user's inner controller beside CdP and INDI")
    fig.savefig(args.output, dpi=120)
    print(f"wrote {args.output}")
    return errors


if __name__ == "__main__":
    main()
