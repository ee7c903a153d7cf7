"""The safety supervisor: watches every inner tick and, on a fault, settles the platform.

Every motion base has one: a layer under the controllers that trips on a loss of supply, a
failed sensor, a jack running at its end stop or a loop gone unstable, takes the valves
over and brings the platform down to its settled position at bounded acceleration. Here it
is a block of kind ``supervisor`` (:mod:`hydrohex.blocks.supervisors`), called by the
engine at every inner tick after the inner controller, with the inner loop's measurement
(:data:`hydrohex.control.force.MEASUREMENT_SIZE`: P_L, x_m, q̇, q from mid-stroke), the
supply pressure and the six valve commands, which it may overwrite.

**Detection** (each on the sampled readings only, as on the machine):

====================  ===============================================================
reason                condition (per leg; the thresholds are :class:`SafetySettings`)
====================  ===============================================================
1 supply              P_s below ``supply_trip_fraction`` × nominal for ``supply_debounce_s``
2 sensor range        |P_L| > 1.5 P_s, |x_m| > 1.5 x_max, or a jack length outside the
                      physical stroke (limits plus buffers): no healthy sensor reads that
3 sensor rate         |ΔP_L| / T faster than ``rate_margin`` × the fastest physical rate
                      2 β Φ_n / V_min (both chambers at their smallest volume, the valve
                      fully open), or |Δq| / T above ``rate_margin`` × the jack velocity
                      limit: a dropout or a spike
4 sensor stuck        P_L bit-identical for ``stuck_s`` while the measured spool moved by
                      ``stuck_spool_fraction`` of its stroke (an open valve changes the
                      chamber pressures), or q bit-identical for ``stuck_s`` while the jack
                      velocity exceeds ``stuck_velocity_m_s``
5 end-stop approach   moving towards a stroke limit faster than braking at
                      ``settle_acceleration_m_s2`` can stop before it, less ``margin_m``
6 instability         the valve command at saturation for more than half of an
                      exponential window of ``saturation_window_s`` (a valve-saturated limit
                      cycle or a runaway)
7 valve fault         the measured spool off the previous tick's (saturated) command by more
                      than ``valve_mismatch_fraction`` of its stroke, the command steady
                      (changed by less than a quarter of that) and not saturated (a
                      saturated valve lags at its slew rate: detector 6's), for more than
                      half of a
                      window of ``valve_window_s`` (a healthy valve follows within a few ms:
                      a jammed valve or a failed torque motor)
====================  ===============================================================

**Settling** after the trip: per leg a target moves from the measured length and velocity
to ``settled_length_m`` with the time-optimal profile under the acceleration bound
``settle_acceleration_m_s2`` and a speed limit scaled so that all legs arrive together
(``settle_velocity_m_s`` for the leg with the longest way); the valve command is velocity
feedforward ``A_p / Φ_n`` × ṡ plus ``position_gain`` × (target − length), saturated. A leg
whose length sensor tripped the supervisor is dead-reckoned from its last good reading and
its measured velocity. With the supply lost, the legs come down under the platform's
weight through the valve's return edges, at the speed the same law allows, and the
command is never positive (that would open the loaded chamber 1 to the dead supply line
and drop the leg): once there, the legs hold by their closed valves and creep down only
with the bearings' leakage.

The state (a flat array, :data:`STATE_SIZE`) records the trip: time, reason, leg, signal
and the value that tripped it (:func:`trip_of` reads it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hydrohex.core.jit import kernel, leaf

REASONS = {1: "supply loss", 2: "sensor out of range", 3: "implausible sensor rate",
           4: "stuck sensor", 5: "end-stop approach", 6: "instability (valve saturated)",
           7: "valve not following its command"}
SIGNALS = {0: "load pressure", 1: "spool position", 2: "jack length", -1: ""}

# state layout
S_TRIPPED, S_TRIP_T, S_REASON, S_LEG, S_SIGNAL, S_VALUE, S_SUPPLY_LOW, S_STARTED = range(8)
S_DEAD_LEG = 8  # the leg whose length sensor failed (-1: none)
S_BAD_PRESSURE_LEG = 9  # the leg whose pressure sensor failed (-1: none)
_PER_LEG = ("prev_pl", "pl_same", "xm_min", "xm_max", "prev_q", "q_same", "saturation",
            "target", "target_v", "v_max", "q_est", "pl_slow", "prev_u", "mismatch")
(PREV_PL, PL_SAME, XM_MIN, XM_MAX, PREV_Q, Q_SAME, SAT, TARGET, TARGET_V, V_MAX,
 Q_EST, PL_SLOW, PREV_U, MISMATCH) = (10 + 6 * k for k in range(len(_PER_LEG)))
STATE_SIZE = 10 + 6 * len(_PER_LEG)


@dataclass(frozen=True)
class SafetySettings:
    """Thresholds and the settling law of the ``safety`` supervisor (SI units).

    Defaults: trip at 50 % supply for 2 ms; 20 ms stuck windows; a 50 ms saturation
    window; settle to 20 mm above the lower stroke limit (the SRS limiter's margin,
    ``srs_facts.md``) at 0.1 m/s and 1 m/s² (a tenth of the limiter's jack velocity and
    acceleration limits: a gentle, slow settling); position gain 5 1/m (with the SRS's
    1 m/s per unit command a 5 rad/s position loop: 10 and 20 1/m set the lightly damped
    oil spring of the legs into a 10–12 Hz oscillation of ±40 kN without pressure
    feedback) and dynamic pressure feedback 0.5 (command per P_s of P_L above its 50 ms
    low-pass), which damps the oil spring. Measured (a length sensor dropped out on the
    heave sine, leg-force std 1.7–2.7 s after the trip): 40 N at 5 1/m with the feedback,
    250 N at 10 1/m, 30–40 kN at 10 or 20 1/m without it;
    ``tests/simulation/test_supervisor.py`` requires < 2 kN once settled for every fault.
    """

    supply_trip_fraction: float = 0.5
    supply_debounce_s: float = 2e-3
    rate_margin: float = 2.0
    stuck_s: float = 0.02
    stuck_spool_fraction: float = 0.1
    stuck_velocity_m_s: float = 0.01
    margin_m: float = 0.02
    saturation_level: float = 0.98
    saturation_window_s: float = 0.05
    settle_margin_m: float = 0.02
    settle_velocity_m_s: float = 0.1
    settle_acceleration_m_s2: float = 1.0
    position_gain_per_m: float = 5.0
    pressure_damping: float = 0.5
    pressure_washout_s: float = 0.05
    valve_mismatch_fraction: float = 0.2
    valve_window_s: float = 0.02

    def __post_init__(self) -> None:
        for name, value in self.__dict__.items():
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"block_settings.safety.{name} = {value!r}: must be a "
                                 "positive number")
        for name in ("supply_trip_fraction", "stuck_spool_fraction", "saturation_level"):
            if getattr(self, name) >= 1:
                raise ValueError(f"block_settings.safety.{name} = {getattr(self, name)!r}: "
                                 "must be below 1")


class SafetyParams(NamedTuple):
    period: float
    neutral: float
    supply_trip_pa: float
    supply_ticks: float
    p_range_pa: float
    xm_range_m: float
    q_min_m: float  # physical stroke (limits plus buffers): beyond it a reading is absurd
    q_max_m: float
    stroke_min_m: float  # the stroke limits (the buffers begin there)
    stroke_max_m: float
    rate_pa_s: float
    rate_m_s: float
    stuck_ticks: float
    stuck_spool_m: float
    stuck_velocity_m_s: float
    margin_m: float
    saturation_level: float
    saturation_ticks: float
    settled_length_m: float
    settle_velocity_m_s: float
    settle_acceleration_m_s2: float
    position_gain_per_m: float
    velocity_gain_s_per_m: float
    pressure_damping_per_pa: float
    washout_ticks: float
    spool_stroke_m: float
    valve_mismatch: float
    valve_ticks: float


def pack_safety(scn, settings: SafetySettings) -> SafetyParams:
    """The supervisor's parameters from the controllers' belief (never the plant)."""
    stroke = scn.belief.stroke
    h = scn.hydraulic_belief
    p_s, flow, x_max = h.supply_pressure_pa, h.flow_nominal_m3_s, h.spool_stroke_m
    # the fastest physical Ṗ_L: the full valve flow into and out of both chambers at their
    # smallest volumes (the dead volumes, at the ends of the stroke)
    rate = settings.rate_margin * 2.0 * h.bulk_modulus_pa * flow / min(h.dead_volume_1_m3,
                                                                      h.dead_volume_2_m3)
    return SafetyParams(
        period=scn.inner_period_s, neutral=stroke.neutral_length_m,
        supply_trip_pa=settings.supply_trip_fraction * p_s,
        supply_ticks=round(settings.supply_debounce_s / scn.inner_period_s),
        p_range_pa=1.5 * p_s, xm_range_m=1.5 * x_max,
        q_min_m=stroke.jack_length_min_m - stroke.buffer_length_m,
        q_max_m=stroke.jack_length_max_m + stroke.buffer_length_m,
        stroke_min_m=stroke.jack_length_min_m, stroke_max_m=stroke.jack_length_max_m,
        rate_pa_s=rate, rate_m_s=settings.rate_margin * stroke.jack_velocity_max_m_s,
        stuck_ticks=round(settings.stuck_s / scn.inner_period_s),
        stuck_spool_m=settings.stuck_spool_fraction * x_max,
        stuck_velocity_m_s=settings.stuck_velocity_m_s, margin_m=settings.margin_m,
        saturation_level=settings.saturation_level,
        saturation_ticks=settings.saturation_window_s / scn.inner_period_s,
        settled_length_m=stroke.jack_length_min_m + settings.settle_margin_m,
        settle_velocity_m_s=settings.settle_velocity_m_s,
        settle_acceleration_m_s2=settings.settle_acceleration_m_s2,
        position_gain_per_m=settings.position_gain_per_m,
        velocity_gain_s_per_m=h.piston_area_m2 / flow,
        pressure_damping_per_pa=settings.pressure_damping / p_s,
        washout_ticks=settings.pressure_washout_s / scn.inner_period_s,
        spool_stroke_m=x_max, valve_mismatch=settings.valve_mismatch_fraction,
        valve_ticks=settings.valve_window_s / scn.inner_period_s)


def make_state(params) -> np.ndarray:
    s = np.zeros(STATE_SIZE)
    s[S_DEAD_LEG] = -1.0
    s[S_BAD_PRESSURE_LEG] = -1.0
    s[S_LEG] = -1.0
    s[S_SIGNAL] = -1.0
    return s


def trip_of(state: np.ndarray) -> dict | None:
    """The supervisor's trip (time, reason, leg 1..6 or None, signal, value) or None."""
    if state[S_TRIPPED] == 0.0:
        return None
    leg = int(state[S_LEG])
    return {"time_s": float(state[S_TRIP_T]), "reason": REASONS[int(state[S_REASON])],
            "leg": leg + 1 if leg >= 0 else None, "signal": SIGNALS[int(state[S_SIGNAL])],
            "value": float(state[S_VALUE])}


@kernel
def none_init(state, measurement, params):
    pass


@kernel
def none_step(state, t, measurement, supply, command, params):
    pass


@kernel
def safety_init(state, measurement, params):
    state[S_STARTED] = 0.0


@leaf
def _trip(s, t, reason, leg, signal, value):
    s[S_TRIPPED] = 1.0
    s[S_TRIP_T] = t
    s[S_REASON] = reason
    s[S_LEG] = leg
    s[S_SIGNAL] = signal
    s[S_VALUE] = value


@leaf
def _detect(s, t, m, supply, command, p):
    """Check every condition of the table above; trips the state on the first one."""
    if supply < p.supply_trip_pa:
        s[S_SUPPLY_LOW] += 1.0
        if s[S_SUPPLY_LOW] >= p.supply_ticks:
            _trip(s, t, 1, -1, -1, supply)
            return
    else:
        s[S_SUPPLY_LOW] = 0.0
    started = s[S_STARTED] != 0.0
    for i in range(6):
        pl, xm, qd, q = m[i], m[6 + i], m[12 + i], m[18 + i] + p.neutral
        if abs(pl) > p.p_range_pa or not np.isfinite(pl):
            _trip(s, t, 2, i, 0, pl)
        elif abs(xm) > p.xm_range_m or not np.isfinite(xm):
            _trip(s, t, 2, i, 1, xm)
        elif q < p.q_min_m or q > p.q_max_m or not np.isfinite(q):
            _trip(s, t, 2, i, 2, q)
        elif started and abs(pl - s[PREV_PL + i]) > p.rate_pa_s * p.period:
            _trip(s, t, 3, i, 0, (pl - s[PREV_PL + i]) / p.period)
        elif started and abs(q - s[PREV_Q + i]) > p.rate_m_s * p.period:
            _trip(s, t, 3, i, 2, (q - s[PREV_Q + i]) / p.period)
        if s[S_TRIPPED] != 0.0:
            if s[S_SIGNAL] == 2.0:
                s[S_DEAD_LEG] = i
            elif s[S_SIGNAL] == 0.0:
                s[S_BAD_PRESSURE_LEG] = i
            return
        # stuck pressure: unchanged while the spool moves
        if started and pl == s[PREV_PL + i]:
            s[PL_SAME + i] += 1.0
            s[XM_MIN + i] = min(s[XM_MIN + i], xm)
            s[XM_MAX + i] = max(s[XM_MAX + i], xm)
            if s[PL_SAME + i] >= p.stuck_ticks and \
                    s[XM_MAX + i] - s[XM_MIN + i] > p.stuck_spool_m:
                s[S_BAD_PRESSURE_LEG] = i
                _trip(s, t, 4, i, 0, pl)
                return
        else:
            s[PL_SAME + i] = 0.0
            s[XM_MIN + i] = xm
            s[XM_MAX + i] = xm
        # stuck length: unchanged while the jack moves
        if started and q == s[PREV_Q + i] and abs(qd) > p.stuck_velocity_m_s:
            s[Q_SAME + i] += 1.0
            if s[Q_SAME + i] >= p.stuck_ticks:
                s[S_DEAD_LEG] = i
                _trip(s, t, 4, i, 2, q)
                return
        else:
            s[Q_SAME + i] = 0.0
        s[PREV_PL + i] = pl
        s[PREV_Q + i] = q
        s[Q_EST + i] = q
        s[PL_SLOW + i] = pl if not started else \
            s[PL_SLOW + i] + (pl - s[PL_SLOW + i]) / p.washout_ticks
        # end-stop approach: braking at the settling acceleration must stop before the stop
        braking = qd * qd / (2.0 * p.settle_acceleration_m_s2)
        if (qd < -p.stuck_velocity_m_s and braking > q - p.stroke_min_m - p.margin_m) or \
                (qd > p.stuck_velocity_m_s and braking > p.stroke_max_m - q - p.margin_m):
            _trip(s, t, 5, i, 2, q)
            return
        saturated = 1.0 if abs(command[i]) >= p.saturation_level else 0.0
        s[SAT + i] += (saturated - s[SAT + i]) / p.saturation_ticks
        if s[SAT + i] > 0.5:
            _trip(s, t, 6, i, -1, command[i])
            return
        # a valve off a steady command (a chattering command is the loop's problem)
        off = abs(xm / p.spool_stroke_m - min(max(s[PREV_U + i], -1.0), 1.0))
        steady = abs(command[i] - s[PREV_U + i]) < 0.25 * p.valve_mismatch and \
            abs(s[PREV_U + i]) < p.saturation_level
        s[MISMATCH + i] += ((1.0 if started and steady and off > p.valve_mismatch else 0.0)
                            - s[MISMATCH + i]) / p.valve_ticks
        if s[MISMATCH + i] > 0.5:
            _trip(s, t, 7, i, 1, off)
            return
    s[S_STARTED] = 1.0


@leaf
def _start_settling(s, m, p):
    longest = 0.0
    for i in range(6):
        q = s[Q_EST + i] if i == s[S_DEAD_LEG] else m[18 + i] + p.neutral
        s[TARGET + i] = q
        s[TARGET_V + i] = m[12 + i]
        longest = max(longest, abs(p.settled_length_m - q))
    for i in range(6):
        share = abs(p.settled_length_m - s[TARGET + i]) / longest if longest > 0 else 1.0
        s[V_MAX + i] = p.settle_velocity_m_s * max(share, 0.05)


@kernel
def safety_step(state, t, measurement, supply, command, params):
    """Watch (until tripped), then settle: overwrites ``command`` once tripped."""
    s, m, p = state, measurement, params
    if s[S_TRIPPED] == 0.0:
        _detect(s, t, m, supply, command, p)
        if s[S_TRIPPED] == 0.0:
            for i in range(6):
                s[PREV_U + i] = command[i]
            return
        _start_settling(s, m, p)
    a, dt = p.settle_acceleration_m_s2, p.period
    for i in range(6):
        if i == s[S_DEAD_LEG]:
            s[Q_EST + i] += m[12 + i] * dt
            q = s[Q_EST + i]
        else:
            q = m[18 + i] + p.neutral
        e = p.settled_length_m - s[TARGET + i]
        v_want = math.copysign(min(s[V_MAX + i], math.sqrt(2.0 * a * abs(e))), e)
        dv = min(max(v_want - s[TARGET_V + i], -a * dt), a * dt)
        s[TARGET_V + i] += dv
        s[TARGET + i] += s[TARGET_V + i] * dt
        u = p.velocity_gain_s_per_m * s[TARGET_V + i] + \
            p.position_gain_per_m * (s[TARGET + i] - q)
        if i != s[S_BAD_PRESSURE_LEG]:  # dynamic pressure feedback: damps the oil spring
            pl = m[i]
            s[PL_SLOW + i] += (pl - s[PL_SLOW + i]) / p.washout_ticks
            u -= p.pressure_damping_per_pa * (pl - s[PL_SLOW + i])
        if supply < p.supply_trip_pa:
            u = min(u, 0.0)  # opening chamber 1 to a dead supply would drain it: hold
        command[i] = min(max(u, -1.0), 1.0)
