"""The compiled multirate engine: fixed-step RK4 plant, sampled controllers, zero-order hold.

State layout of the plant (float64 vector ``x``):

``x[0:12]``            rigid body ``[c, Φ, ċ, ω]`` (m, rad, m/s, rad/s)
``x[12:12 + 6 n_a]``   actuator states, ``n_a`` per leg, leg-major (none for force sources;
                       :mod:`hydrohex.simulation.hydraulic_plant` for hydraulic legs)

The servo-valves have their own state array ``w.valve_x`` (6 × n_valve) and sub-steps; the
plant itself takes ``n_sub`` RK4 sub-steps per plant step (1 unless a block is stiffer than
the plant step; chosen by :mod:`hydrohex.simulation.run`).

Blocks are chosen by integer codes that :mod:`hydrohex.simulation.blocks` maps from names.
Every period is an integer multiple of the plant step: the outer (motion) controller runs
every ``outer_every`` plant steps and the inner (force) controller every ``inner_every``
steps; each holds its output until its next tick (zero-order hold). Sensors are sampled at
their consumer's tick.

The run stops early, with a status code, when the state stops being finite or a jack leaves
its physical stroke (limits plus buffers): :data:`STATUS_MESSAGES` says what diverged.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from hydrohex.control import force, motion
from hydrohex.mechanics import kernels as mk
from hydrohex.simulation import hydraulic_plant as hp

ACTUATOR_FORCE_SOURCE = 0
ACTUATOR_HYDRAULIC = 1

OUTER_FEEDFORWARD_PD = 0
OUTER_INDI = 1
OUTER_COMPUTED_TORQUE = 2

INNER_PASSTHROUGH = 0
INNER_PRESSURE_P = 1
INNER_INDI = 2
INNER_CDP = 3
INNER_PID = 4

STATUS_OK = 0
STATUS_NONFINITE = 1
STATUS_STROKE = 2
STATUS_VALVE = 3
STATUS_PRESSURE = 4
STATUS_MESSAGES = {
    STATUS_PRESSURE: "the pressures of {block} left the physical range (above ten times the "
                     "highest supply pressure)",
    STATUS_NONFINITE: "the state of {block} became non-finite",
    STATUS_STROKE: "{block} left its physical stroke (limits plus buffers)",
    STATUS_VALVE: "the servo-valve of {block} became non-finite",
}

# recorded signals, per time sample
REC_POSE = 0  # 6 true pose z
REC_VELOCITY = 6  # 6 true platform velocity s
REC_Q = 12  # 6 jack lengths
REC_QD = 18  # 6 jack velocities
REC_FORCE_REF = 24  # 6 outer-loop force reference
REC_FORCE = 30  # 6 leg forces acting on the mechanics
REC_P1 = 36  # 6 chamber 1 pressures (Pa abs)
REC_P2 = 42  # 6 chamber 2 pressures
REC_XM = 48  # 6 main-spool positions (m)
REC_COMMAND = 54  # 6 inner-loop command (normalised valve command or force)
REC_PL_MEASURED = 60  # 6 measured load pressure (Pa)
REC_SUPPLY = 66  # 1 supply pressure (Pa abs)
REC_PSEUDO_CONTROL = 67  # 6 pseudo-control v of INDI / NDI (Pa/s)
REC_XM_MEASURED = 73  # 6 measured main-spool positions (m)
REC_SIZE = 79

# counters, per leg
CNT_CAVITATION = 0  # pressures floored at the vapour pressure (per chamber and step)
CNT_END_STOP_TICKS = 1  # outer-loop ticks at which the jack was in an end-stop buffer
CNT_END_STOP_DEPTH = 2  # deepest penetration into a buffer (m)
CNT_SIZE = 3

INNER_MEASUREMENT_SIZE = force.MEASUREMENT_SIZE  # P_L (6, Pa), x_m (6, m), q̇ (6, m/s), q (6, m)


class SensorParams(NamedTuple):
    """Packed sensors: noise std, bias and quantisation step (0: none) of each signal."""

    p_std: float
    p_bias: tuple  # (6,) per leg
    p_step: float
    p_at_chamber: bool
    q_std: float
    q_bias: float
    q_step: float
    xm_std: float
    xm_bias: tuple  # (6,) per leg
    xm_step: float


class PlantParams(NamedTuple):
    """Packed plant: mechanics truth, its variant, the actuator block and its sub-steps."""

    mech: mk.MechParams
    with_legs: bool
    actuator: int
    n_actuator_states: int
    jack_length_min_m: float  # physical stroke, buffers included
    jack_length_max_m: float
    hyd: hp.HydraulicParams
    n_sub: int  # plant RK4 sub-steps per plant step
    valve_per_node: int  # valve RK4 steps per half plant sub-step
    pressure_limit: float  # a pressure above this means the run diverged (Pa)
    sensors: SensorParams


class EngineWork(NamedTuple):
    """Scratch and block memory of the engine (allocated once per run)."""

    mech: np.record  # mk.MECH_WORK scratch of the plant's mechanics
    ctrl: np.record  # and of the outer controller's model
    stages: np.ndarray  # (4, n) Runge-Kutta stages
    xs: np.ndarray
    measurement: np.ndarray  # outer loop: q, q̇, measured forces (18)
    inner_measurement: np.ndarray  # inner loop (INNER_MEASUREMENT_SIZE)
    force_ref: np.ndarray
    command: np.ndarray
    force: np.ndarray
    valve_x: np.ndarray  # (6, n_valve) servo-valve states
    vstages: np.ndarray  # (4, n_valve)
    vxs: np.ndarray
    xm_nodes: np.ndarray  # (2 n_sub + 1, 6) main-spool positions at the stage times
    ps_nodes: np.ndarray  # (2 n_sub + 1,) supply pressure at the stage times
    qd: np.ndarray  # (6,) jack velocities
    counters: np.ndarray  # (6, CNT_SIZE)
    qd_ref: np.ndarray  # (6,) reference jack velocities at the last outer tick


def make_engine_work(n_state: int, n_valve: int = 0, n_sub: int = 1) -> EngineWork:
    """Allocate the engine's scratch for a plant of ``n_state`` states."""
    return EngineWork(
        mk.make_work(), mk.make_work(),
        np.zeros((4, n_state)), np.zeros(n_state), np.zeros(motion.MEASUREMENT_SIZE),
        np.zeros(INNER_MEASUREMENT_SIZE), np.zeros(6), np.zeros(6), np.zeros(6),
        np.zeros((6, n_valve)), np.zeros((4, n_valve)), np.zeros(n_valve),
        np.zeros((2 * n_sub + 1, 6)), np.zeros(2 * n_sub + 1), np.zeros(6),
        np.zeros((6, CNT_SIZE)), np.zeros(6),
    )


@njit(cache=True, inline="always", error_model="numpy")
def _jack_motion(x, plant, mw, qd):
    """Jack lengths (into ``mw.length``) and velocities (into ``qd``) of the rigid body."""
    mk.leg_geometry(x[0:6], plant.mech, mw.rot, mw.q, mw.l, mw.length)
    mk.jacobian_from_geometry(mw.q, mw.l, mw.lu)
    for i in range(6):
        acc = 0.0
        for j in range(6):
            acc += mw.lu[i, j] * x[6 + j]
        qd[i] = acc


@njit(cache=True, inline="always", error_model="numpy")
def _force_source_derivatives(x, command, plant, mw, dx):
    mk.rigid_body_derivatives(x[0:12], command, plant.mech, mw, plant.with_legs, dx[0:12])


@njit(cache=True, inline="always", error_model="numpy")
def _hydraulic_derivatives(x, plant, mw, qd, force, xm_nodes, ps_nodes, node, dx):
    h = plant.hyd
    _jack_motion(x, plant, mw, qd)
    n = h.n_leg
    for i in range(6):
        force[i] = hp.leg_derivatives(
            x, 12 + i * n, mw.length[i] - h.neutral_length, qd[i], xm_nodes[node, i],
            ps_nodes[node], h, dx)
    mk.rigid_body_derivatives(x[0:12], force, plant.mech, mw, plant.with_legs, dx[0:12])


@njit(cache=True, error_model="numpy")
def plant_derivatives(x, command, plant, w, node, dx):
    """Continuous plant ``derivatives(x, u, p, dx)``: actuators, then the rigid body.

    ``command`` are the leg forces of force-source legs; hydraulic legs take the valve
    outputs at this stage's time, ``w.xm_nodes[node]``. (The engine's RK4 loop calls the two
    variants directly, so that each loop body is straight-line code.)
    """
    if plant.actuator == ACTUATOR_FORCE_SOURCE:
        _force_source_derivatives(x, command, plant, w.mech, dx)
    else:
        _hydraulic_derivatives(x, plant, w.mech, w.qd, w.force, w.xm_nodes, w.ps_nodes, node, dx)


_RK4_NODE = (0.0, 0.5, 0.5, 1.0)
_RK4_WEIGHT = (1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0)
_RK4_HALF = (0, 1, 1, 2)  # stage time in half sub-steps


@njit(cache=True, inline="always", error_model="numpy")
def rk4_step(x, command, plant, w, dt):
    """``plant.n_sub`` classical Runge-Kutta sub-steps of the whole plant over ``dt``.

    The valves must have been advanced over the same step (``w.xm_nodes``). Chamber
    pressures are floored at the vapour pressure after each sub-step (counted).

    The work arrays are taken out of ``w`` once, at the top, and the derivative blocks get
    only the ones they use: ``w`` is then dead after the first line, so numba can prune
    its reference counts, which it cannot do when an inlined kernel last uses a
    NamedTuple of arrays inside a branch (here: the actuator branches).
    """
    mw, qd, force, xm_nodes, ps_nodes = w.mech, w.qd, w.force, w.xm_nodes, w.ps_nodes
    stages, xs, counters = w.stages, w.xs, w.counters
    n = x.shape[0]
    h = dt / plant.n_sub
    hydraulic = plant.actuator == ACTUATOR_HYDRAULIC
    for sub in range(plant.n_sub):
        for st in range(4):
            if st == 0:
                for j in range(n):
                    xs[j] = x[j]
            else:
                c = h * _RK4_NODE[st]
                for j in range(n):
                    xs[j] = x[j] + c * stages[st - 1, j]
            if hydraulic:
                _hydraulic_derivatives(xs, plant, mw, qd, force, xm_nodes, ps_nodes,
                                       2 * sub + _RK4_HALF[st], stages[st])
            else:
                _force_source_derivatives(xs, command, plant, mw, stages[st])
        for j in range(n):
            acc = 0.0
            for st in range(4):
                acc += _RK4_WEIGHT[st] * stages[st, j]
            x[j] += h * acc
        if hydraulic:
            nl = plant.hyd.n_leg
            for i in range(6):
                counters[i, CNT_CAVITATION] += hp.floor_leg_pressures(x, 12 + i * nl, plant.hyd)


@njit(cache=True, inline="always", error_model="numpy")
def _sense(value, std, bias, step):
    """A sampled sensor reading: value + bias + Gaussian noise, then quantised."""
    v = value + bias
    if std > 0.0:
        v += std * np.random.standard_normal()  # noqa: NPY002 (numba: legacy API only)
    if step > 0.0:
        v = step * np.floor(v / step + 0.5)
    return v


@njit(cache=True)
def seed_sensors(seed):
    """Seed the compiled generator that draws the sensor noise (reproducible runs)."""
    np.random.seed(seed)  # noqa: NPY002 (numba's generator is seeded this way)


@njit(cache=True, inline="always", error_model="numpy")
def measure(x, plant, w):
    """Outer-loop sensors into ``w.measurement``: jack lengths (position sensor), jack
    velocities and leg forces. The force of a hydraulic leg is A_p times the latest sampled
    load pressure (the inner loop's reading: one transducer, two consumers); a force source
    reports the force it applies."""
    mw = w.mech
    _jack_motion(x, plant, mw, w.qd)
    sp = plant.sensors
    for i in range(6):
        w.measurement[i] = _sense(mw.length[i], sp.q_std, sp.q_bias, sp.q_step)
        w.measurement[6 + i] = w.qd[i]
        if plant.actuator == ACTUATOR_HYDRAULIC:
            w.measurement[12 + i] = plant.hyd.act.area * w.inner_measurement[i]
        else:
            w.measurement[12 + i] = w.command[i]


@njit(cache=True, inline="always", error_model="numpy")
def measure_inner(x, plant, w):
    """Inner-loop sensors: load pressure, spool position and jack velocity."""
    sp = plant.sensors
    _jack_motion(x, plant, w.mech, w.qd)
    h = plant.hyd
    for i in range(6):
        w.inner_measurement[12 + i] = w.qd[i]
        w.inner_measurement[18 + i] = _sense(w.mech.length[i], sp.q_std, sp.q_bias, sp.q_step) \
            - h.neutral_length
        if plant.actuator != ACTUATOR_HYDRAULIC:
            continue
        o = 12 + i * h.n_leg
        if sp.p_at_chamber:
            p_l = x[o + 2 * h.n_line] - x[o + 2 * h.n_line + 1]
        else:
            pv1, pv2 = hp.port_pressures(x, o, h)
            p_l = pv1 - pv2
        w.inner_measurement[i] = _sense(p_l, sp.p_std, sp.p_bias[i], sp.p_step)
        w.inner_measurement[6 + i] = _sense(w.xm_nodes[0, i], sp.xm_std, sp.xm_bias[i],
                                            sp.xm_step)


@njit(cache=True, error_model="numpy")
def start_inner(x, plant, w, state, p):
    """Measure the initial plant and start the inner controllers' memory in steady state."""
    measure_inner(x, plant, w)
    for i in range(6):
        w.force_ref[i] = p.area * w.inner_measurement[i]
    force.init_state(state, w.inner_measurement, w.force_ref, p)


@njit(cache=True, error_model="numpy")
def start_outer(x, plant, w, state, p, reference):
    """Measure the initial plant and start the outer controller's filters at rest on it."""
    measure(x, plant, w)
    motion.init_state(state, w.measurement, reference, p)


@njit(cache=True, inline="always", error_model="numpy")
def outer_step(code, state, measurement, reference, p, work, out):
    """Dispatch to the outer (motion) controller ``code``; writes the force references."""
    if code == OUTER_INDI:
        motion.indi_step(state, measurement, reference, p, work, out)
    elif code == OUTER_COMPUTED_TORQUE:
        motion.computed_torque_step(state, measurement, reference, p, work, out)
    else:
        motion.feedforward_pd_step(state, measurement, reference, p, work, out)


@njit(cache=True, inline="always", error_model="numpy")
def inner_step(code, state, measurement, force_ref, qd_ref, p, out):
    """Dispatch to the inner (force) controller ``code``; writes the valve commands."""
    if code == INNER_INDI:
        force.indi_step(state, measurement, force_ref, qd_ref, p, out)
    elif code == INNER_CDP:
        force.cdp_step(state, measurement, force_ref, qd_ref, p, out)
    elif code == INNER_PID:
        force.pid_step(state, measurement, force_ref, qd_ref, p, out)
    else:
        force.pressure_p_step(state, measurement, force_ref, qd_ref, p, out)
    for i in range(6):
        out[i] += p.command_offset[i]


@njit(cache=True, inline="always", error_model="numpy")
def _true_forces(x, plant, w):
    """Leg forces on the mechanics at state ``x`` into ``w.force``."""
    if plant.actuator == ACTUATOR_FORCE_SOURCE:
        for i in range(6):
            w.force[i] = w.command[i]
        return
    h = plant.hyd
    for i in range(6):
        w.force[i] = hp.leg_force(x, 12 + i * h.n_leg, w.mech.length[i] - h.neutral_length,
                                  w.qd[i], h)


@njit(cache=True, inline="always", error_model="numpy")
def _record(x, plant, w, row, t, inner_state):
    _jack_motion(x, plant, w.mech, w.qd)
    _true_forces(x, plant, w)
    for j in range(12):
        row[REC_POSE + j] = x[j]
    h = plant.hyd
    for i in range(6):
        row[REC_Q + i] = w.mech.length[i]
        row[REC_QD + i] = w.qd[i]
        row[REC_FORCE_REF + i] = w.force_ref[i]
        row[REC_FORCE + i] = w.force[i]
        row[REC_COMMAND + i] = w.command[i]
        row[REC_PL_MEASURED + i] = w.inner_measurement[i]
        row[REC_PSEUDO_CONTROL + i] = inner_state.pseudo_control[i]
        row[REC_XM_MEASURED + i] = w.inner_measurement[6 + i]
        if plant.actuator == ACTUATOR_HYDRAULIC:
            o = 12 + i * h.n_leg + 2 * h.n_line
            row[REC_P1 + i] = x[o]
            row[REC_P2 + i] = x[o + 1]
            row[REC_XM + i] = w.xm_nodes[0, i]
    row[REC_SUPPLY] = hp.supply_pressure(t, h.supply_times, h.supply_values)


@njit(cache=True, inline="always", error_model="numpy")
def _check(x, plant, w, full):
    """Return (status, leg) of the plant after a step.

    Every step: the state is finite. With ``full`` (every outer-loop tick): pressures in the
    physical range, jacks inside their physical stroke, and the end-stop contacts counted.
    """
    total = 0.0
    for j in range(x.shape[0]):
        total += x[j]
    if not np.isfinite(total):  # NaN and inf propagate into the sum: search only then
        for j in range(x.shape[0]):
            if not np.isfinite(x[j]):
                leg = (j - 12) // plant.n_actuator_states if j >= 12 else -1
                return STATUS_NONFINITE, leg
    if not full:
        return STATUS_OK, -1
    if plant.actuator == ACTUATOR_HYDRAULIC:
        h = plant.hyd
        limit = plant.pressure_limit
        for i in range(6):
            o = 12 + i * h.n_leg
            pv1, pv2 = hp.port_pressures(x, o, h)
            o += 2 * h.n_line
            if max(abs(pv1), abs(pv2), x[o], x[o + 1]) > limit:
                return STATUS_PRESSURE, i
    mw = w.mech
    mk.leg_geometry(x[0:6], plant.mech, mw.rot, mw.q, mw.l, mw.length)
    for i in range(6):
        if mw.length[i] < plant.jack_length_min_m or mw.length[i] > plant.jack_length_max_m:
            return STATUS_STROKE, i
        if plant.actuator == ACTUATOR_HYDRAULIC:
            depth = abs(mw.length[i] - plant.hyd.neutral_length) - plant.hyd.act.half_stroke
            if depth > 0.0:
                w.counters[i, CNT_END_STOP_TICKS] += 1
                w.counters[i, CNT_END_STOP_DEPTH] = max(w.counters[i, CNT_END_STOP_DEPTH], depth)
    return STATUS_OK, -1


@njit(cache=True, error_model="numpy")
def run_chunk(x, step_begin, step_end, dt, outer_every, inner_every, reference,
              outer_code, outer_state, outer_params, inner_code, inner_state, inner_params,
              plant, w, record_every, record):
    """Advance the closed loop from plant step ``step_begin`` to ``step_end``.

    ``reference[k]`` is the outer controller's reference at its k-th tick. A record row is
    written before the step whose index is a multiple of ``record_every``. Returns
    ``(status, step, leg)``: the step where it stopped and the leg involved (-1 for none).
    """
    n_nodes = 2 * plant.n_sub
    for n in range(step_begin, step_end):
        t = n * dt
        inner_tick = n % inner_every == 0
        if inner_tick and inner_code != INNER_PASSTHROUGH:
            measure_inner(x, plant, w)  # first: the outer loop reads the same pressures
        if n % outer_every == 0:
            measure(x, plant, w)
            outer_step(outer_code, outer_state, w.measurement, reference[n // outer_every],
                       outer_params, w.ctrl, w.force_ref)
            for i in range(6):
                w.qd_ref[i] = reference[n // outer_every, 24 + i]
        if inner_tick:
            if inner_code == INNER_PASSTHROUGH:
                for i in range(6):
                    w.command[i] = w.force_ref[i]
            else:
                inner_step(inner_code, inner_state, w.inner_measurement, w.force_ref, w.qd_ref,
                           inner_params, w.command)
        if n % record_every == 0:
            _record(x, plant, w, record[n // record_every], t, inner_state)
        if plant.actuator == ACTUATOR_HYDRAULIC:
            if not hp.advance_valves(w.valve_x, w.command, t, dt, n_nodes, plant.valve_per_node,
                                     plant.hyd, w.vstages, w.vxs, w.xm_nodes, w.ps_nodes):
                for i in range(6):
                    for m in range(w.valve_x.shape[1]):
                        if not np.isfinite(w.valve_x[i, m]):
                            return STATUS_VALVE, n + 1, i
        rk4_step(x, w.command, plant, w, dt)
        status, leg = _check(x, plant, w, (n + 1) % outer_every == 0)
        if status != STATUS_OK:
            return status, n + 1, leg
    return STATUS_OK, step_end, -1
