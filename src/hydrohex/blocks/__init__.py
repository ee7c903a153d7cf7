"""Blocks: one protocol per kind, one registry per kind, user blocks.

Kinds: ``valve``, ``line``, ``actuator``, ``inner_controller``, ``outer_controller``,
``supervisor`` (and
the two variants of the rigid body, ``mechanics``: ``full`` with the legs' inertia or
``legless``). A scenario names each block; :func:`resolve` finds its spec. A user block is
a spec built in the user's own module (e.g. :class:`InnerController` with two
``numba.njit`` functions) and named as ``"module:attribute"``, or added with
:func:`register`. ``docs/contributing.md`` works through adding one of each.
"""

from hydrohex.blocks.registry import (
    REGISTRIES,
    SIGNATURES,
    Actuator,
    BlockError,
    InnerController,
    Line,
    OuterController,
    Supervisor,
    Valve,
    block_name,
    is_builtin,
    names,
    register,
    resolve,
)

MECHANICS = {"full": True, "legless": False}


def resolve_mechanics(name: str) -> bool:
    """Whether the rigid-body variant ``name`` includes the legs' inertia."""
    if name not in MECHANICS:
        raise BlockError(f"mechanics = {name!r}: unknown; valid: {', '.join(MECHANICS)}")
    return MECHANICS[name]


def kinds() -> list[str]:
    """Every kind of block, in data-flow order."""
    return ["valve", "line", "actuator", "inner_controller", "outer_controller", "supervisor"]


from hydrohex.blocks import (  # noqa: E402, F401 (register)
    actuators,
    controllers,
    lines,
    supervisors,
    valves,
)

__all__ = ["MECHANICS", "REGISTRIES", "SIGNATURES", "Actuator", "BlockError",
           "InnerController", "Line", "OuterController", "Supervisor", "Valve", "block_name",
           "is_builtin", "kinds", "names", "register", "resolve", "resolve_mechanics"]
