"""Beyond the thesis: the fault catalogue (``hydrohex experiment FI``).

Every fault of :mod:`hydrohex.simulation.faults` injected at 2 s into the heave sine
(profile 1, 0.3 m at 0.1 Hz, no lead-in) on the SRS, under the thesis's INDI and the SRS's
CdP force loops, each without and with the ``safety`` supervisor: what each controller
does (its tracking error, the run's health: end-stop impacts, cavitation, saturation,
oscillation) and whether the supervisor trips and settles the platform. Its findings are
this project's claims, not the thesis's (``FAULT_EXPERIMENTS``, kept out of
``hydrohex reproduce``).
"""

from __future__ import annotations

import math

from hydrohex.experiments.definitions import Experiment, Finding

AT_S = 2.0
#: the catalogue: one of each kind, at a size that matters on the SRS (P_s = 160 bar)
CATALOGUE = {
    "supply loss": {"kind": "supply_loss"},
    "supply at 50 %": {"kind": "supply_drop", "value": 0.5},
    "P sensor stuck": {"kind": "sensor_stuck", "signal": "pressure", "leg": 2},
    "P sensor dropout": {"kind": "sensor_dropout", "signal": "pressure", "leg": 3},
    "P sensor drift 20 bar/s": {"kind": "sensor_drift", "signal": "pressure", "leg": 1,
                                "value": 2e6},
    "P sensor noise 1 bar": {"kind": "sensor_noise", "signal": "pressure", "leg": 1,
                             "value": 1e5},
    "length sensor dropout": {"kind": "sensor_dropout", "signal": "length", "leg": 4},
    "valve stuck": {"kind": "valve_stuck", "leg": 6},
    "valve offset 20 %": {"kind": "valve_offset", "leg": 5, "value": 0.2},
    "torque motor failure": {"kind": "torque_motor_failure", "leg": 5},
    # 2e-11 m³/(s Pa): 19 l/min at 160 bar, a tenth of the valve's rated flow
    "line burst": {"kind": "line_burst", "leg": 1, "chamber": 1, "value": 2e-11},
}
CONTROLLERS = ("indi", "cdp")
SUPERVISORS = ("none", "safety")


def level(fault: str, controller: str, supervisor: str) -> str:
    return f"{fault} | {controller} | {supervisor}"


def _levels() -> dict[str, dict]:
    return {level(name, c, s): {"faults": [{**fault, "at_s": AT_S}], "inner_controller": c,
                                "supervisor": s}
            for name, fault in CATALOGUE.items() for c in CONTROLLERS for s in SUPERVISORS}


def _v(t, lv: str, column: str) -> float:
    value = t.loc[lv, column] if column in t.columns else math.nan
    return float(value) if value == value else math.nan


def _impact(t, lv: str) -> str:
    v = abs(_v(t, lv, "end_stop_impact_m_s"))
    return "no buffer contact" if v != v else f"{v:.3f} m/s"


def _tripped(t, name: str) -> bool:
    return all(_v(t, level(name, c, "safety"), "supervisor_trip_s") >= AT_S
               for c in CONTROLLERS)


WATCHED = ("supply loss", "P sensor stuck", "P sensor dropout", "length sensor dropout",
           "valve stuck", "torque motor failure")

FI = Experiment(
    "FI", "fault catalogue: each fault under INDI and CdP, without and with the supervisor",
    "beyond the thesis",
    {"actuator": "hydraulic", "profile": "profile1", "profile_kwargs": {"lead_in": False},
     "duration_s": 10.0},
    _levels(),
    (Finding("(this project) the supervisor trips on every fault it watches for: "
             + ", ".join(WATCHED),
             "a trip after the fault, for both force loops",
             lambda t: ", ".join(
                 f"{n} {_v(t, level(n, 'indi', 'safety'), 'supervisor_trip_s') - AT_S:.3f} s"
                 for n in WATCHED),
             lambda t: all(_tripped(t, n) for n in WATCHED)),
     Finding("(this project) a supply loss unsupervised drops the jacks into the buffers; "
             "supervised they settle onto them at under 0.05 m/s",
             "impact > 0.5 m/s without, < 0.05 m/s with the supervisor",
             lambda t: " / ".join(
                 f"{c}: {_impact(t, level('supply loss', c, 'none'))} → "
                 f"{_impact(t, level('supply loss', c, 'safety'))}" for c in CONTROLLERS),
             lambda t: all(abs(_v(t, level("supply loss", c, "none"), "end_stop_impact_m_s"))
                           > 0.5 and not abs(_v(t, level("supply loss", c, "safety"),
                                                "end_stop_impact_m_s")) >= 0.05
                           for c in CONTROLLERS)),
     ),
    quick={"duration_s": 8.0},
    figure=None,
    health=True,
    columns=("leg_error_max_m", "health_warnings", "end_stop_impact_m_s", "cavitation_count",
             "valve_saturation_share_max", "limit_cycle_amplitude", "supervisor_trip_s",
             "supervisor_reason", "status"),
)

FAULT_EXPERIMENTS = {FI.key: FI}
