"""Pack the dataclasses into the NamedTuples that the compiled kernels take."""

from __future__ import annotations

import numpy as np

from hydrohex.mechanics.kernels import MechParams
from hydrohex.parameters.machine import MachineParameters


def _floats(values) -> tuple:
    """A vector as a float tuple, a matrix as a tuple of float-tuple rows."""
    arr = np.asarray(values, dtype=float)
    return tuple(float(v) for v in arr) if arr.ndim == 1 else tuple(_floats(r) for r in arr)


def pack_mechanics(params: MachineParameters, legless: bool = False) -> MechParams:
    """The kernels' :class:`MechParams`; ``legless`` zeroes the leg inertia (thesis §5.3.3)."""
    legs = params.legs
    scale = 0.0 if legless else 1.0
    return MechParams(
        upper=_floats(params.geometry.upper_gimbals()),
        lower=_floats(params.geometry.lower_gimbals()),
        mass=float(params.platform.mass_kg),
        cog=_floats(params.platform.cog_m),
        inertia=_floats(params.platform.inertia_tensor()),
        m1=scale * legs.cylinder_mass_kg,
        m2=scale * legs.piston_mass_kg,
        i1=scale * legs.cylinder_inertia_kg_m2,
        i2=scale * legs.piston_inertia_kg_m2,
        r1=float(legs.cylinder_cog_from_lower_gimbal_m),
        r2=float(legs.piston_cog_from_upper_gimbal_m),
        gravity=(0.0, 0.0, float(params.environment.gravity_m_s2)),
    )
