"""The valve-offset calibration of the dual-INDI system (thesis §5.4.2, §5.5.2).

With INDI in both loops, constant pressure-measurement errors cancel (eq. 5.31) but a
valve displacement error δ_v does not: it leaves Ṗ_L = K_pi (F_ref/A_p − P_L) + G_A δ_v
(eq. 5.34), a stationary force error and, through eq. 5.33, a stationary position error.
The SRS removes it by adding offsets Δ_v to the valve inputs, tuned with the platform held
at neutral until the commanded and the measured spool positions coincide. That is what
:func:`calibrate_valve_offsets` does, by the fixed-point iteration
Δ_v ← Δ_v − mean(x_m,measured / x_m,max − u_commanded) over the settled part of a hold.
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from hydrohex import trajectories
from hydrohex.simulation.run import Scenario, simulate


class Calibration(NamedTuple):
    """Result: the offsets Δ_v (normalised command, per leg), the iterations used, and the
    largest remaining mismatch |x_m / x_m,max − u| of each iteration."""

    offsets: tuple[float, ...]
    iterations: int
    mismatch: tuple[float, ...]


def calibrate_valve_offsets(scenario: Scenario, *, hold_s: float = 3.0,
                            settle_s: float = 2.0, tolerance: float = 1e-5,
                            max_iterations: int = 10) -> Calibration:
    """Tune the valve-input offsets of ``scenario`` with the platform held at neutral.

    Returns the offsets to put into ``Scenario(valve_offsets=...)``. Raises
    :class:`RuntimeError` when the mismatch is still above ``tolerance`` (normalised spool
    position) after ``max_iterations`` holds.
    """
    if scenario.actuator != "hydraulic":
        raise ValueError("valve calibration needs actuator = 'hydraulic'")
    if not 0.0 < settle_s < hold_s:
        raise ValueError(f"settle_s = {settle_s!r}: must lie between 0 and hold_s = {hold_s!r}")
    stroke = scenario.hydraulic_belief.spool_stroke_m
    scn = dataclasses.replace(scenario, trajectory=trajectories.hold(duration_s=hold_s),
                              duration_s=hold_s)
    offsets = np.array(scn.valve_offsets)
    mismatch = []
    for iteration in range(1, max_iterations + 1):
        ds = simulate(dataclasses.replace(scn, valve_offsets=tuple(offsets)))
        window = ds.sel(time=slice(hold_s - settle_s, None))
        commanded = window.valve_command.values - offsets
        measured = window.spool_position_measured.values / stroke
        d = (measured - commanded).mean(axis=0)
        mismatch.append(float(np.abs(d).max()))
        if mismatch[-1] < tolerance:
            return Calibration(tuple(float(v) for v in offsets), iteration, tuple(mismatch))
        offsets = offsets - d
    raise RuntimeError(f"valve calibration did not converge: mismatch {mismatch[-1]:.3g} after "
                       f"{max_iterations} holds (tolerance {tolerance:g})")
