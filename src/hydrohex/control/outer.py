"""Settings of the outer (motion) controllers, and their packing for the kernels.

Every motion controller works from the controllers' belief of the machine (a
:class:`~hydrohex.parameters.MachineParameters` of its own), never the plant's truth:
platform mass, centre of gravity, inertia and the legs are each a one-line change of that
object (:func:`believed_mechanics`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from hydrohex.control import motion
from hydrohex.parameters import MachineParameters, pack_mechanics
from hydrohex.parameters.machine import _positive

EFFECTIVENESS = {"reference": motion.G_AT_REFERENCE, "measured": motion.G_AT_MEASURED,
                 "neutral": motion.G_CONSTANT}


@dataclass(frozen=True)
class IndiMotionSettings:
    """Joint-space INDI (thesis eq. 5.9, 5.26): K_p = 200 1/s², K_d = 30 1/s and H_r = two
    second-order 10 Hz low-passes (§5.5.2; Butterworth damping, which the thesis does not
    give). ``effectiveness`` says where Ĝ⁻¹ = J⁻ᵀ M̂ J⁻¹ is evaluated: at the reference pose
    (the thesis's choice), at the measured pose (forward kinematics every step) or constant
    at neutral (§5.3.3). ``filter_hz = None`` drops H_r (the theoretical INDI of eq. 5.7,
    whose sampled loop Proposition 1 is about); ``gain_scale`` multiplies Ĝ, and with it
    every eigenvalue of Ĝ G⁻¹, for the stability study."""

    kp_per_s2: float = 200.0
    kd_per_s: float = 30.0
    filter_hz: float | None = 10.0
    filter_damping: float = 1.0 / math.sqrt(2.0)
    effectiveness: str = "reference"
    gain_scale: float = 1.0

    def __post_init__(self) -> None:
        for name in ("kp_per_s2", "kd_per_s", "filter_damping", "gain_scale"):
            _positive("indi_motion", name, getattr(self, name))
        if self.filter_hz is not None:
            _positive("indi_motion", "filter_hz", self.filter_hz)
        if self.effectiveness not in EFFECTIVENESS:
            raise ValueError(f"indi_motion effectiveness = {self.effectiveness!r}: unknown; "
                             f"valid: {', '.join(EFFECTIVENESS)}")


@dataclass(frozen=True)
class ComputedTorqueSettings:
    """Cartesian computed torque (thesis eq. 2.12–2.13): the same error dynamics as the
    INDI outer loop, K_p = 200 1/s², K_d = 30 1/s, on the pose from forward kinematics."""

    kp_per_s2: float = 200.0
    kd_per_s: float = 30.0
    fk_tolerance: float = 1e-10

    def __post_init__(self) -> None:
        for name in ("kp_per_s2", "kd_per_s", "fk_tolerance"):
            _positive("computed_torque", name, getattr(self, name))


def believed_mechanics(machine: MachineParameters, *, mass_scale: float = 1.0,
                       cog_offset_m: tuple[float, float, float] = (0.0, 0.0, 0.0),
                       inertia_scale: float = 1.0) -> MachineParameters:
    """A controller's belief of the platform: mass ×``mass_scale``, centre of gravity moved
    by ``cog_offset_m`` (platform frame), inertia ×``inertia_scale``."""
    _positive("belief", "mass_scale", mass_scale)
    _positive("belief", "inertia_scale", inertia_scale)
    pf = machine.platform
    inertia = {f.name: getattr(pf, f.name) * inertia_scale
               for f in dataclasses.fields(pf) if f.name.startswith("inertia_")}
    cog = tuple(float(c + d) for c, d in zip(pf.cog_m, cog_offset_m, strict=True))
    return dataclasses.replace(machine, platform=dataclasses.replace(
        pf, mass_kg=pf.mass_kg * mass_scale, cog_m=cog, **inertia))


def inverse_effectiveness(belief: MachineParameters, pose, legs: bool = False) -> np.ndarray:
    """Ĝ⁻¹ = J⁻ᵀ M̂ J⁻¹ of a belief at ``pose`` (6×6, kg), for the constant-Ĝ option."""
    from hydrohex.analysis.mimo import effectiveness

    return np.ascontiguousarray(np.linalg.inv(effectiveness(belief, pose, legs)))


def pack_outer(belief: MachineParameters, with_legs: bool, period_s: float, kp_n_m: float,
               kd_n_s_m: float, indi: IndiMotionSettings,
               computed_torque: ComputedTorqueSettings) -> motion.OuterParams:
    """The kernels' :class:`~hydrohex.control.motion.OuterParams` from the belief."""
    hr, acc = motion.hr_filters(indi.filter_hz, indi.filter_damping, period_s)
    g_mode = EFFECTIVENESS[indi.effectiveness]
    g_constant = (inverse_effectiveness(belief, np.zeros(6), with_legs)
                  if g_mode == motion.G_CONSTANT else np.zeros((6, 6)))
    return motion.OuterParams(
        mech=pack_mechanics(belief, legless=not with_legs), with_legs=with_legs,
        kp=np.full(6, float(kp_n_m)), kd=np.full(6, float(kd_n_s_m)),
        indi_kp=float(indi.kp_per_s2), indi_kd=float(indi.kd_per_s),
        inverse_scale=1.0 / float(indi.gain_scale), hr=hr, acc=acc,
        g_mode=g_mode, g_constant=g_constant,
        ct_kp=float(computed_torque.kp_per_s2), ct_kd=float(computed_torque.kd_per_s),
        fk_tol=float(computed_torque.fk_tolerance))
