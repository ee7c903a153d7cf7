"""The built-in leg sets: ``force_source`` (ideal forces) and ``hydraulic`` (valve → lines →
chambers)."""

from __future__ import annotations

from hydrohex.blocks.registry import Actuator, register
from hydrohex.core import stable_identity
from hydrohex.simulation import force_source as fs
from hydrohex.simulation import hydraulic_plant as hp
from hydrohex.simulation.kernels import LegSet


def _leg_set(module) -> LegSet:
    return LegSet(*(getattr(module, f"legs_{f}") for f in LegSet._fields))


FORCE_SOURCE = register(Actuator(
    name="force_source", description="ideal legs applying the commanded forces",
    legs=_leg_set(fs), hydraulic=False))

HYDRAULIC = register(Actuator(
    name="hydraulic", description="servo-valve, transmission lines, double-concentric jack",
    legs=_leg_set(hp), hydraulic=True))

for _fn in FORCE_SOURCE.legs + HYDRAULIC.legs:
    stable_identity(_fn)

# the integrator's block functions travel in the plant's parameters too
from hydrohex.simulation import kernels as _sk  # noqa: E402
from hydrohex.simulation import rig_kernels as _rk  # noqa: E402

for _fn in (_sk.plant_rates, hp.valve_rates, _rk.rig_rates):
    stable_identity(_fn)
