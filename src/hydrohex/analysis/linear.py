"""Linearisation of the assembled plant and its frequency responses.

The plant (rigid body + six hydraulic legs, valves excluded) is linearised numerically
about an equilibrium (by default the neutral pose held by the static leg forces), with the
six main-spool positions as inputs. The frequency response from a leg's spool position to
its load pressure shows the hydraulic resonances: the oil columns against the platform's
inertia (a few to ~15 Hz) and, with the lines modelled, the first line mode near 200 Hz
(thesis Fig. 4.6).
"""

from __future__ import annotations

import dataclasses
from typing import NamedTuple

import numpy as np

from hydrohex import trajectories
from hydrohex.core.integrate import numerical_jacobian
from hydrohex.mechanics import check_trajectory, joint_trajectory
from hydrohex.simulation import Scenario
from hydrohex.simulation import hydraulic_plant as hp
from hydrohex.simulation.plant import layout_of
from hydrohex.simulation.run import engine_of, initial_plant


class LinearPlant(NamedTuple):
    """ẋ = A x + B u, y = C x about ``x0``: u the six spool positions (m), y = (P_L at the
    valve ports (6), P_L in the chambers (6)) (Pa)."""

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    x0: np.ndarray


def linearise(scn: Scenario, pose=None) -> LinearPlant:
    """Linearise the hydraulic plant of ``scn`` about equilibrium at ``pose`` (neutral)."""
    if not scn.block("actuator").hydraulic:
        raise ValueError(f"linearise: actuator = {scn.actuator!r}; needs hydraulic legs")
    if pose is None:
        pose = np.zeros(6)
    else:
        pose = np.asarray(pose, dtype=float)
        if pose.shape != (6,):
            raise ValueError(f"linearise: pose must be 6 numbers [x, y, z, roll, pitch, yaw], "
                             f"got shape {pose.shape}")
    traj = trajectories.profile1(lead_in=False, amplitude_m=0.0)
    scn = dataclasses.replace(scn, trajectory=traj, valve="ideal")
    t = np.zeros(1)
    from hydrohex.parameters import pack_mechanics

    mech = pack_mechanics(scn.machine, legless=scn.mechanics == "legless")
    jt = joint_trajectory(t, pose[None, :], np.zeros((1, 6)), np.zeros((1, 6)), mech)
    check_trajectory(jt, scn.machine.stroke, mech)  # a pose outside the stroke, as such
    pl, x0, w, _ = initial_plant(scn, jt)
    engine = engine_of(scn)
    h = pl.hyd
    p_s = float(h.supply_values[0])
    w.ps_nodes[:] = p_s
    dx = np.zeros(x0.size)
    zero = np.zeros(6)

    def f(x, u):
        w.xm_nodes[:] = u[None, :]
        engine.plant_derivatives(x, zero, pl, w, 0, dx)
        return dx.copy()

    def f_rows(xs):  # every perturbed state in one call into the compiled code
        w.xm_nodes[:] = 0.0
        out = np.zeros_like(xs)
        engine.plant_derivatives_batch(xs, zero, pl, w, 0, out)
        return out

    u0 = np.zeros(6)
    n = x0.size
    a = numerical_jacobian(f_rows, x0, batch=True)
    b = np.empty((n, 6))
    du = 1e-3 * h.x_max
    for j in range(6):
        up, um = u0.copy(), u0.copy()
        up[j] += du
        um[j] -= du
        b[:, j] = (f(x0, up) - f(x0, um)) / (2 * du)
    c = np.zeros((12, n))
    layout = layout_of(h)
    ports = hp.hydraulic_kernels(scn.block("valve"), scn.block("line")).port_pressures
    for i in range(6):
        leg = layout.leg(i)
        o = leg.start
        xl = x0[leg]
        for j in range(h.n_leg):
            step = 1.0 if j >= 2 * h.n_line or j % 2 == 0 else 1e-6
            xp, xm = xl.copy(), xl.copy()
            xp[j] += step
            xm[j] -= step
            (p1p, p2p), (p1m, p2m) = ports(xp, 0, h), ports(xm, 0, h)
            c[i, o + j] = ((p1p - p2p) - (p1m - p2m)) / (2 * step)
        c[6 + i, layout.chambers(i)] = (1.0, -1.0)
    return LinearPlant(a, b, c, x0)


def frequency_response(lin: LinearPlant, freqs_hz, inputs, outputs) -> np.ndarray:
    """H(j2πf) = C (j2πf I − A)⁻¹ B for the selected input and output indices."""
    freqs = np.atleast_1d(np.asarray(freqs_hz, dtype=float))
    b = lin.b[:, inputs]
    c = lin.c[outputs, :]
    eye = np.eye(lin.a.shape[0])
    out = np.empty((freqs.size, *np.shape(c @ b)), dtype=complex)
    for k, f in enumerate(freqs):
        out[k] = c @ np.linalg.solve(2j * np.pi * f * eye - lin.a, b)
    return out


def resonance_peak(freqs_hz, response, above_hz: float = 0.0,
                   prominence_db: float = 3.0) -> float | None:
    """The frequency (Hz) of the highest resonance of ``|response|`` above ``above_hz``,
    or None when there is none.

    A resonance is a local maximum of the magnitude inside the band — not at either edge,
    where a monotonic magnitude has its largest value without any resonance — standing at
    least ``prominence_db`` above the deeper of the minima on either side (a real peak,
    not numerical ripple).
    """
    from scipy.signal import find_peaks

    freqs = np.asarray(freqs_hz, dtype=float)
    mag = np.abs(np.asarray(response)).reshape(freqs.size, -1)[:, 0]
    keep = freqs > above_hz
    if keep.sum() < 3:
        return None
    db = 20.0 * np.log10(np.maximum(mag[keep], np.finfo(float).tiny))
    peaks, _ = find_peaks(db, prominence=prominence_db)
    if peaks.size == 0:
        return None
    return float(freqs[keep][peaks[np.argmax(db[peaks])]])
