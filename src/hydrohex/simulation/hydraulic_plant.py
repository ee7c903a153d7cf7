"""The hydraulic leg as one continuous block of the engine: valve → lines → chambers.

Per leg, the plant state holds (leg-major, after the rigid body's 12 states)::

    [line 1 (2 n_modes) | line 2 (2 n_modes) | P_1 | P_2]      (Pa, m³/s, Pa abs)

Line 1 joins valve port 1 to chamber 1, line 2 valve port 2 to chamber 2 (eq. 3.7–3.10);
with ``line = none`` the valve ports are the chambers. The servo-valves are a separate
block with their own state array (``valve_x``, 6 × n_valve): their output, the main-spool
position x_m, depends only on the command and the supply pressure (the main spool is
quasi-static in the pilot flows, eq. 3.20–3.21, and the load acts on it only through the
neglected flow forces), so the engine integrates them first over each plant step, with
their own sub-steps, and hands the plant's Runge-Kutta stages x_m at the stage times
(``xm_nodes``). That keeps the order of RK4 and lets the stiff three-stage valve take
small steps without making the whole plant take them.

Sign conventions: jack displacement q from mid-stroke (+ extends); chamber 1 grows with q;
the leg force on the mechanics is A_p (P_1 − P_2) plus the end-stop force (+ extends).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hydrohex.hydraulics import actuator as ha
from hydrohex.hydraulics import lines as hl
from hydrohex.hydraulics import orifices as ho
from hydrohex.hydraulics import valves as hv

VALVE_IDEAL = 0
VALVE_SECOND_ORDER = 1
VALVE_THREE_STAGE = 2

LINE_NONE = 0
LINE_MODAL = 1

#: Points of the supply-pressure table (a profile with fewer is padded with its last point).
SUPPLY_POINTS = 16

SENSOR_AT_VALVE = 0
SENSOR_AT_CHAMBER = 1


class HydraulicParams(NamedTuple):
    """Packed hydraulic legs (all six identical).

    valve, line : block codes.  n_valve : valve states.  xm_index : x_m in the valve state.
    n_line : states per line (2 n_modes; 0 without lines).  n_leg : plant states per leg.
    neutral_length : jack length at mid-stroke (m).  p_t : return pressure (Pa abs).
    supply_times, supply_values : the supply pressure P_s(t) (s, Pa abs), piecewise linear,
        as tuples of :data:`SUPPLY_POINTS` floats (padded with the last point; tuples rather
        than arrays so that the hot loop does no reference counting),
        constant outside; a repeated time is a step.
    """

    valve: int
    n_valve: int
    xm_index: int
    line: int
    n_line: int
    n_leg: int
    second_order: hv.SecondOrderParams
    three_stage: hv.ThreeStageParams
    x_max: float
    spool: ho.SpoolParams
    act: ha.ActuatorParams
    oil: ha.OilParams
    lp: hl.LineParams
    neutral_length: float
    p_t: float
    supply_times: tuple
    supply_values: tuple


@njit(cache=True, inline="always", error_model="numpy")
def supply_pressure(t, times, values):
    """P_s(t) (Pa) from the piecewise-linear table; at a repeated time the later value holds."""
    n = len(times)
    if t < times[0]:
        return values[0]
    if t >= times[n - 1]:
        return values[n - 1]
    k = 0
    while k + 1 < n and times[k + 1] <= t:
        k += 1
    span = times[k + 1] - times[k]
    return values[k] + (values[k + 1] - values[k]) * (t - times[k]) / span


@njit(cache=True, inline="always", error_model="numpy")
def valve_derivatives(xv, u, p_s, p_t, code, second_order, three_stage, dxv):
    """Continuous valve block of one leg: ``derivatives(x, u, p, dx)`` (u normalised).

    Takes the valves' own (array-free) parameter tuples rather than the whole
    :class:`HydraulicParams`.
    """
    if code == VALVE_SECOND_ORDER:
        hv.second_order_derivatives(xv, u, second_order, dxv)
    elif code == VALVE_THREE_STAGE:
        hv.three_stage_derivatives(xv, u, p_s, p_t, three_stage, dxv)


@njit(cache=True, inline="always", error_model="numpy")
def _advance_second_order(valve_x, command, n_nodes, per_node, h, so, xm_nodes):
    """The RK4 of :func:`advance_valves` for the second-order valve, on scalars (the same
    arithmetic, without binding a stage row per evaluation)."""
    for i in range(6):
        xm, v, u = valve_x[i, 0], valve_x[i, 1], command[i]
        xm_nodes[0, i] = xm
        for k in range(n_nodes):
            for _ in range(per_node):
                k1x, k1v = hv.second_order_rates(xm, v, u, so)
                k2x, k2v = hv.second_order_rates(xm + 0.5 * h * k1x, v + 0.5 * h * k1v, u, so)
                k3x, k3v = hv.second_order_rates(xm + 0.5 * h * k2x, v + 0.5 * h * k2v, u, so)
                k4x, k4v = hv.second_order_rates(xm + 1.0 * h * k3x, v + 1.0 * h * k3v, u, so)
                xm += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x)
                v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v)
            xm_nodes[k + 1, i] = xm
        valve_x[i, 0], valve_x[i, 1] = xm, v
        if not (np.isfinite(xm) and np.isfinite(v)):
            return False
    return True


@njit(cache=True, inline="always", error_model="numpy")
def advance_valves(valve_x, command, t0, dt, n_nodes, per_node, hp, stages, xs, xm_nodes,
                   ps_nodes):
    """Integrate the six valves over one plant step ``[t0, t0 + dt]`` in place.

    The step is cut into ``n_nodes`` equal intervals (twice the plant's sub-steps, so that
    every Runge-Kutta stage time of the plant is a node) and each interval into
    ``per_node`` RK4 steps of the valve. Writes x_m (m) at the nodes into ``xm_nodes``
    (n_nodes + 1, 6) and P_s there into ``ps_nodes``. Returns False if a valve state
    became non-finite.
    """
    h_node = dt / n_nodes
    for k in range(n_nodes + 1):
        ps_nodes[k] = supply_pressure(t0 + k * h_node, hp.supply_times, hp.supply_values)
    if hp.valve == VALVE_IDEAL:
        for i in range(6):
            x_m = min(1.0, max(-1.0, command[i])) * hp.x_max
            for k in range(n_nodes + 1):
                xm_nodes[k, i] = x_m
        return True
    h = h_node / per_node
    if hp.valve == VALVE_SECOND_ORDER:
        return _advance_second_order(valve_x, command, n_nodes, per_node, h, hp.second_order,
                                     xm_nodes)
    n = hp.n_valve
    code, so, ts, p_t = hp.valve, hp.second_order, hp.three_stage, hp.p_t
    times, values = hp.supply_times, hp.supply_values
    p_s = values[0]
    constant_supply = True
    for k in range(len(values)):
        if values[k] != p_s:
            constant_supply = False
    for i in range(6):
        xv = valve_x[i]
        u = command[i]
        xm_nodes[0, i] = xv[hp.xm_index]
        for k in range(n_nodes):
            for j in range(per_node):
                t = t0 + k * h_node + j * h
                for st in range(4):
                    c = 0.0 if st == 0 else (0.5 if st < 3 else 1.0)
                    if st == 0:
                        for m in range(n):
                            xs[m] = xv[m]
                    else:
                        for m in range(n):
                            xs[m] = xv[m] + c * h * stages[st - 1, m]
                    if not constant_supply:
                        p_s = supply_pressure(t + c * h, times, values)
                    valve_derivatives(xs, u, p_s, p_t, code, so, ts, stages[st])
                for m in range(n):
                    xv[m] += h / 6.0 * (stages[0, m] + 2.0 * stages[1, m]
                                        + 2.0 * stages[2, m] + stages[3, m])
            xm_nodes[k + 1, i] = xv[hp.xm_index]
        for m in range(n):
            if not np.isfinite(xv[m]):
                return False
    return True


@njit(cache=True, inline="always", error_model="numpy")
def port_pressures(x, o, hp):
    """Pressures at the two valve ports (Pa abs) of the leg whose states start at ``x[o]``:
    the lines' valve ends, or the chambers."""
    n = hp.n_line
    p1 = x[o + 2 * n]
    p2 = x[o + 2 * n + 1]
    if hp.line == LINE_MODAL:
        return (hl.modal_line_inlet_pressure(x, o, p1, hp.lp),
                hl.modal_line_inlet_pressure(x, o + n, p2, hp.lp))
    return p1, p2


@njit(cache=True, inline="always", error_model="numpy")
def leg_force(x, o, q, qd, hp):
    """Force of the hydraulic jack on the mechanics (N, + extends): A_p (P_1 − P_2) + stops."""
    n = hp.n_line
    return hp.act.area * (x[o + 2 * n] - x[o + 2 * n + 1]) + ha.end_stop_force(q, qd, hp.act)


@njit(cache=True, inline="always", error_model="numpy")
def leg_derivatives(x, o, q, qd, x_m, p_s, hp, dx):
    """Continuous block of one hydraulic leg; returns its force on the mechanics (N).

    Parameters
    ----------
    x, dx : plant state and its derivative; this leg's n_leg states start at offset ``o``:
        [line 1 | line 2 | P_1, P_2] (offsets, not slices: no array views in the hot loop).
    q, qd : jack displacement from mid-stroke (m) and velocity (m/s).
    x_m : main-spool position (m).  p_s : supply pressure (Pa abs).

    Implements eq. 3.3–3.6 (valve flows), 3.8 (lines), 3.1–3.2 (chambers).
    """
    n = hp.n_line
    p1 = x[o + 2 * n]
    p2 = x[o + 2 * n + 1]
    pv1, pv2 = port_pressures(x, o, hp)
    phi1, phi2 = ho.spool_flows(x_m, p_s, hp.p_t, pv1, pv2, hp.spool)
    if hp.line == LINE_MODAL:
        # line 2 carries the flow from the valve towards chamber 2: -Φ_p2
        hl.modal_line_derivatives(x, o, p1, phi1, hp.lp, dx)
        hl.modal_line_derivatives(x, o + n, p2, -phi2, hp.lp, dx)
        into_1 = hl.modal_line_outlet_flow(x, o, phi1, hp.lp)
        out_of_2 = -hl.modal_line_outlet_flow(x, o + n, -phi2, hp.lp)
    else:
        into_1 = phi1
        out_of_2 = phi2
    dp1, dp2 = ha.chamber_derivatives(q, qd, p1, p2, into_1, out_of_2, p_s, hp.p_t, hp.act,
                                      hp.oil)
    dx[o + 2 * n] = dp1
    dx[o + 2 * n + 1] = dp2
    return leg_force(x, o, q, qd, hp)


@njit(cache=True, inline="always", error_model="numpy")
def floor_leg_pressures(x, o, hp):
    """Project the chamber pressures onto p ≥ p_v after a step; returns the number floored."""
    k = o + 2 * hp.n_line
    hits = 0
    for j in (k, k + 1):
        p, hit = ha.floor_pressure(x[j], hp.oil.vapour_pressure)
        x[j] = p
        hits += hit
    return hits
