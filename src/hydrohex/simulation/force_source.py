"""The force-source leg set of the engine: ideal legs that apply the commanded forces.

No leg states, no valves; the inner controller is ``passthrough`` (the command *is* the
force), the outer loop's force reading is the applied force. The functions mirror the
hydraulic leg set's (:mod:`hydrohex.simulation.hydraulic_plant`).
"""

from __future__ import annotations

from numba import njit


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_derivatives(x, node, plant, mw, qd, force, xm_nodes, ps_nodes, command, dx):
    for i in range(6):
        force[i] = command[i]


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_advance(w, t, dt, plant):
    return True


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_after_substep(x, plant, counters):
    pass


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_measure_inner(x, plant, w):
    pass  # the passthrough inner loop reads nothing


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_measured_force(i, plant, inner_measurement, command):
    return command[i]


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_true_forces(x, plant, w):
    for i in range(6):
        w.force[i] = w.command[i]


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_record(x, plant, w, row, t, rec_p1, rec_p2, rec_xm, rec_supply):
    pass


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_pressure_fault(x, plant):
    return -1


@njit(cache=True, error_model="numpy", _nrt=False)
def legs_end_stop_depth(i, length, plant):
    return -1.0
