"""The one state layout of the plant, for the kernels and for the Python layer.

The plant state is one float64 vector::

    x[0:12]                 body: rigid body [c, Φ, ċ, ω] (m, rad, m/s, rad/s), or the
                            single-actuator rig's six masses [q (6), q̇ (6)]
    x[12 + i n_leg : …]     leg i's states (n_leg each, leg-major); a hydraulic leg holds
                            [line 1 (n_line) | line 2 (n_line) | P_1 | P_2]

and the servo-valves, integrated on their own sub-steps, have their own vector ``valve_x``
of 6 n_valve states (leg i's from i n_valve). Kernels use :func:`leg_offset` and
:func:`chamber_offset`; the Python layer uses :class:`StateLayout`. Nothing else computes
an offset.
"""

from __future__ import annotations

from dataclasses import dataclass

from hydrohex.core.jit import leaf

BODY_STATES = 12
N_LEGS = 6


@leaf
def leg_offset(i, n_leg):
    """Index of leg ``i``'s first state in the plant state."""
    return BODY_STATES + i * n_leg


@leaf
def chamber_offset(o, n_line):
    """Index of P_1 of the hydraulic leg whose states start at ``o`` (P_2 follows)."""
    return o + 2 * n_line


@dataclass(frozen=True)
class StateLayout:
    """Where every block's states sit in ``x`` and ``valve_x``.

    ``n_line`` states per line (two lines per leg), ``hydraulic`` whether the legs have
    states at all (force sources have none), ``n_valve`` states per valve.
    """

    hydraulic: bool
    n_line: int = 0
    n_valve: int = 0

    @property
    def n_leg(self) -> int:
        return 2 * self.n_line + 2 if self.hydraulic else 0

    @property
    def size(self) -> int:
        return BODY_STATES + N_LEGS * self.n_leg

    def leg(self, i: int) -> slice:
        o = BODY_STATES + i * self.n_leg
        return slice(o, o + self.n_leg)

    def line(self, i: int, side: int) -> slice:
        """Line ``side`` (1 or 2) of leg ``i``."""
        o = BODY_STATES + i * self.n_leg + (side - 1) * self.n_line
        return slice(o, o + self.n_line)

    def chambers(self, i: int) -> slice:
        """[P_1, P_2] of leg ``i``."""
        o = BODY_STATES + i * self.n_leg + 2 * self.n_line
        return slice(o, o + 2)

    def valve(self, i: int) -> slice:
        return slice(i * self.n_valve, (i + 1) * self.n_valve)

    def state_names(self) -> list[str]:
        """A name for every entry of ``x`` (for linearisation and results)."""
        names = [f"c_{a}" for a in "xyz"] + ["roll", "pitch", "yaw"]
        names += [f"cdot_{a}" for a in "xyz"] + [f"omega_{a}" for a in "xyz"]
        for i in range(N_LEGS if self.hydraulic else 0):
            for side in (1, 2):
                names += [f"leg{i + 1}_line{side}_{k}" for k in range(self.n_line)]
            names += [f"leg{i + 1}_p1", f"leg{i + 1}_p2"]
        return names
