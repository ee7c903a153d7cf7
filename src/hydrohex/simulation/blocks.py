"""Registries of the swappable blocks: names to the kernels' codes.

Every block of the plant and every controller is chosen by name; an unknown name raises a
:class:`BlockError` that lists the valid ones.
"""

from __future__ import annotations

from hydrohex.simulation import hydraulic_plant as hp
from hydrohex.simulation import kernels as sk


class BlockError(ValueError):
    """An unknown block name (the message lists the valid names)."""


ACTUATORS = {"force_source": sk.ACTUATOR_FORCE_SOURCE, "hydraulic": sk.ACTUATOR_HYDRAULIC}
VALVES = {"ideal": hp.VALVE_IDEAL, "second_order": hp.VALVE_SECOND_ORDER,
          "three_stage": hp.VALVE_THREE_STAGE}
LINES = {"none": hp.LINE_NONE, "modal": hp.LINE_MODAL}
MECHANICS = {"full": True, "legless": False}
OUTER_CONTROLLERS = {"feedforward_pd": sk.OUTER_FEEDFORWARD_PD, "indi": sk.OUTER_INDI,
                     "computed_torque": sk.OUTER_COMPUTED_TORQUE}
INNER_CONTROLLERS = {"passthrough": sk.INNER_PASSTHROUGH, "pressure_p": sk.INNER_PRESSURE_P,
                     "indi": sk.INNER_INDI, "cdp": sk.INNER_CDP, "pid": sk.INNER_PID}

REGISTRIES = {
    "actuator": ACTUATORS,
    "valve": VALVES,
    "line": LINES,
    "mechanics": MECHANICS,
    "outer_controller": OUTER_CONTROLLERS,
    "inner_controller": INNER_CONTROLLERS,
}


def choose(kind: str, name: str):
    """The registry entry of block ``kind`` called ``name``."""
    registry = REGISTRIES[kind]
    if name not in registry:
        raise BlockError(f"{kind} = {name!r}: unknown; valid: {', '.join(sorted(registry))}")
    return registry[name]
