"""Newton-Euler dynamics of the hexapod with leg inertia (Python layer over the kernels).

See :mod:`hydrohex.mechanics.kernels` for the equations (thesis eq. 3.23-3.33) and the
derivation of the leg terms Q_i and V_i. ``legs=False`` gives the reduced model that
neglects the legs, as the thesis's controllers use (§5.3.3).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hydrohex.mechanics import kernels as k
from hydrohex.mechanics.kernels import MechParams


def _mech(mech) -> None:
    if not isinstance(mech, MechParams):
        raise TypeError(f"mech must be the kernels' MechParams (from "
                        f"hydrohex.parameters.pack_mechanics), got {type(mech).__name__}")


class DynamicsTerms(NamedTuple):
    """M(z) ṡ + η(z, s) = H(z) F at one state."""

    mass_matrix: np.ndarray  # (6, 6)
    eta: np.ndarray  # (6,)
    force_map: np.ndarray  # (6, 6) H = J_q,sᵀ


def _vec6(name: str, value) -> np.ndarray:
    try:
        arr = np.ascontiguousarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be 6 finite numbers, got {value!r}") from None
    if arr.shape != (6,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 6 finite numbers, got {value!r}")
    return arr


def dynamics_terms(pose, velocity, mech: MechParams, legs: bool = True) -> DynamicsTerms:
    """M, η and H at the pose z and platform velocity s = [ċ, ω]."""
    _mech(mech)
    w = k.make_work()
    k.dynamics_terms(_vec6("pose", pose), _vec6("velocity", velocity), mech, w, legs)
    return DynamicsTerms(w.mass_matrix.copy(), w.eta.copy(), w.h.copy())


def forward_dynamics(pose, velocity, force, mech: MechParams, legs: bool = True) -> np.ndarray:
    """Platform acceleration ṡ = [c̈, ω̇] produced by the leg forces F (N)."""
    _mech(mech)
    w = k.make_work()
    out = np.empty(6)
    k.forward_dynamics(_vec6("pose", pose), _vec6("velocity", velocity),
                       _vec6("force", force), mech, w, legs, out)
    return out


def inverse_dynamics(pose, velocity, acceleration, mech: MechParams,
                     legs: bool = True) -> np.ndarray:
    """Leg forces F (N) that produce the platform acceleration ṡ at (z, s)."""
    _mech(mech)
    w = k.make_work()
    out = np.empty(6)
    pivot = k.inverse_dynamics(_vec6("pose", pose), _vec6("velocity", velocity),
                               _vec6("acceleration", acceleration), mech, w, legs, out)
    if pivot < 1e-9:
        raise ValueError(f"inverse dynamics: singular force map H at pose {pose!r}")
    return out
