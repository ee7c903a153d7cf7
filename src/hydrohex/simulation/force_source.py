"""The force-source leg set of the engine: ideal legs that apply the commanded forces.

No leg states, no valves; the inner controller is ``passthrough`` (the command *is* the
force), the outer loop's force reading is the applied force. The functions mirror the
hydraulic leg set's (:mod:`hydrohex.simulation.hydraulic_plant`).
"""

from __future__ import annotations

from hydrohex.core.jit import internal


@internal
def legs_derivatives(x, node, plant, mw, qd, force, xm_nodes, ps_nodes, command, dx):
    for i in range(6):
        force[i] = command[i]


@internal
def legs_advance(w, t, dt, plant):
    return True


@internal
def legs_after_substep(x, plant, counters):
    pass


@internal
def legs_measure_inner(x, plant, w):
    pass  # the passthrough inner loop reads nothing


@internal
def legs_measured_force(i, plant, inner_measurement, command):
    return command[i]


@internal
def legs_true_forces(x, plant, w):
    for i in range(6):
        w.force[i] = w.command[i]


@internal
def legs_record(x, plant, w, row, t, rec_p1, rec_p2, rec_xm, rec_supply):
    pass


@internal
def legs_pressure_fault(x, plant):
    return -1


@internal
def legs_end_stop_depth(i, length, plant):
    return -1.0
