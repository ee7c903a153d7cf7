"""Kernels shared by the leg sets and the engine: jack motion of the rigid body, sensors."""

from __future__ import annotations

import numpy as np
from numba import njit

from hydrohex.core.jit import leaf
from hydrohex.mechanics import kernels as mk


@njit(cache=True, error_model="numpy")
def jack_motion(x, mech, mw, qd):
    """Jack lengths (into ``mw.length``) and velocities (into ``qd``) of the rigid body."""
    mk.leg_geometry(x[0:6], mech, mw.rot, mw.q, mw.l, mw.length)
    mk.jacobian_from_geometry(mw.q, mw.l, mw.lu)
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += mw.lu[i, j] * x[6 + j]
        qd[i] = acc


@leaf
def sense(value, std, bias, step):
    """A sampled sensor reading: value + bias + Gaussian noise, then quantised."""
    v = value + bias
    if std > 0.0:
        v += std * np.random.standard_normal()  # noqa: NPY002 (numba: legacy API only)
    if step > 0.0:
        v = step * np.floor(v / step + 0.5)
    return v
