"""The result of a run as an ``xarray.Dataset``, and its tracking metrics.

Every variable has one CF unit (``units``) and a ``long_name``: the platform's pose is two
variables, ``position`` (m, over ``axis`` x, y, z) and ``attitude`` (rad, over ``angle``
roll, pitch, yaw), its velocity ``velocity`` (m/s) and ``angular_velocity`` (rad/s, both
over ``axis``). :func:`pose_values` joins them again into the kernels' six-vector. The
attributes carry the run's provenance (:mod:`hydrohex.simulation.provenance`).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import xarray as xr

from hydrohex.mechanics import joint_trajectory
from hydrohex.simulation import kernels as sk

AXES = ["x", "y", "z"]
ANGLES = ["roll", "pitch", "yaw"]
LEGS = np.arange(1, 7)
COORDS = {"leg": ("leg", LEGS, {"long_name": "leg number"}),
          "axis": ("axis", AXES, {"long_name": "base-frame axis (x forward, y right, z down)"}),
          "angle": ("angle", ANGLES, {"long_name": "Euler angle (roll, pitch, yaw)"})}


def pose_values(ds: xr.Dataset, reference: bool = False) -> np.ndarray:
    """The platform pose [x, y, z, roll, pitch, yaw] over time, (n, 6) in m and rad, from
    ``position`` and ``attitude`` (``reference``: from ``position_ref`` and
    ``attitude_ref``)."""
    end = "_ref" if reference else ""
    return np.hstack([ds[f"position{end}"].values, ds[f"attitude{end}"].values])


def _var(dims, data, units, long_name):
    return (dims, np.asarray(data), {"units": units, "long_name": long_name})


def _hydraulic_vars(r: np.ndarray, counters: np.ndarray, outer_period_s: float) -> dict:
    leg = ("time", "leg")
    return {
        "chamber_1_pressure": _var(leg, r[:, sk.REC_P1:sk.REC_P1 + 6], "Pa",
                                   "absolute pressure in chamber 1 (grows with extension)"),
        "chamber_2_pressure": _var(leg, r[:, sk.REC_P2:sk.REC_P2 + 6], "Pa",
                                   "absolute pressure in chamber 2"),
        "load_pressure": _var(leg, r[:, sk.REC_P1:sk.REC_P1 + 6] - r[:, sk.REC_P2:sk.REC_P2 + 6],
                              "Pa", "load pressure P_L = P_1 - P_2 in the chambers"),
        "load_pressure_measured": _var(leg, r[:, sk.REC_PL_MEASURED:sk.REC_PL_MEASURED + 6],
                                       "Pa", "load pressure as the inner loop measured it"),
        "spool_position": _var(leg, r[:, sk.REC_XM:sk.REC_XM + 6], "m",
                               "main-spool position x_m"),
        "spool_position_measured": _var(leg, r[:, sk.REC_XM_MEASURED:sk.REC_XM_MEASURED + 6],
                                        "m", "main-spool position as the inner loop measured it"),
        "valve_command": _var(leg, r[:, sk.REC_COMMAND:sk.REC_COMMAND + 6], "1",
                              "normalised valve command at the valve input (held), offsets "
                              "Δ_v included"),
        "pseudo_control": _var(leg, r[:, sk.REC_PSEUDO_CONTROL:sk.REC_PSEUDO_CONTROL + 6], "Pa/s",
                               "pseudo-control v of the INDI / NDI inner loop"),
        "supply_pressure": _var(("time",), r[:, sk.REC_SUPPLY], "Pa",
                                "absolute supply pressure P_s"),
        "cavitation_count": _var(("leg",), counters[:, sk.CNT_CAVITATION], "1",
                                 "chamber pressures floored at the vapour pressure (per step)"),
        "end_stop_time": _var(("leg",), counters[:, sk.CNT_END_STOP_TICKS] * outer_period_s,
                              "s", "time spent in an end-stop buffer (sampled at the outer "
                              "loop's rate)"),
        "end_stop_depth": _var(("leg",), counters[:, sk.CNT_END_STOP_DEPTH], "m",
                               "deepest penetration into an end-stop buffer"),
        "cavitation_first": _var(("leg",), counters[:, sk.CNT_FIRST_CAVITATION_S], "s",
                                 "time of the first cavitation (outer-loop tick; -1: none)"),
        "end_stop_first_contact": _var(("leg",), counters[:, sk.CNT_FIRST_END_STOP_S], "s",
                                       "time of the first end-stop buffer contact (outer-loop "
                                       "tick; -1: none)"),
        "end_stop_impact_velocity": _var(("leg",), counters[:, sk.CNT_IMPACT_VELOCITY],
                                         "m/s", "jack velocity at the first buffer contact"),
    }


def build_dataset(scn, times: np.ndarray, record: np.ndarray, ref_mech,
                  counters: np.ndarray | None = None, substeps: dict | None = None,
                  trip: dict | None = None) -> xr.Dataset:
    """Label the engine's record rows (and the reference at the same times).

    ``counters`` (6, CNT_SIZE) are the run's cavitation and end-stop counts; ``substeps``
    the sub-step choice, stored in the attributes; ``trip`` the supervisor's event. The
    run's health (:mod:`hydrohex.analysis.health`) is assessed and stored in the
    attributes.
    """
    pose, rate, acc = scn.trajectory.evaluate(times)
    ref = joint_trajectory(times, pose, rate, acc, ref_mech)
    r = record
    pose, velocity = sk.REC_POSE, sk.REC_VELOCITY
    data = {
        "position": _var(("time", "axis"), r[:, pose:pose + 3], "m",
                         "true platform position (base frame)"),
        "attitude": _var(("time", "angle"), r[:, pose + 3:pose + 6], "rad",
                         "true platform attitude (Euler angles roll, pitch, yaw)"),
        "velocity": _var(("time", "axis"), r[:, velocity:velocity + 3], "m/s",
                         "true platform velocity (base frame)"),
        "angular_velocity": _var(("time", "axis"), r[:, velocity + 3:velocity + 6], "rad/s",
                                 "true platform angular velocity ω (base frame)"),
        "position_ref": _var(("time", "axis"), ref.pose[:, :3], "m",
                             "reference platform position"),
        "attitude_ref": _var(("time", "angle"), ref.pose[:, 3:], "rad",
                             "reference platform attitude"),
        "jack_length": _var(("time", "leg"), r[:, sk.REC_Q:sk.REC_Q + 6], "m",
                            "jack (gimbal to gimbal) length"),
        "jack_velocity": _var(("time", "leg"), r[:, sk.REC_QD:sk.REC_QD + 6], "m/s",
                              "jack velocity"),
        "jack_length_ref": _var(("time", "leg"), ref.q, "m", "reference jack length"),
        "jack_velocity_ref": _var(("time", "leg"), ref.qd, "m/s", "reference jack velocity"),
        "force_ref": _var(("time", "leg"), r[:, sk.REC_FORCE_REF:sk.REC_FORCE_REF + 6], "N",
                          "outer-loop leg force reference"),
        "force": _var(("time", "leg"), r[:, sk.REC_FORCE:sk.REC_FORCE + 6], "N",
                      "leg force acting on the mechanics"),
    }
    if scn.block("actuator").hydraulic:
        if counters is None:
            counters = np.zeros((6, sk.CNT_SIZE))
            counters[:, [sk.CNT_FIRST_CAVITATION_S, sk.CNT_FIRST_END_STOP_S]] = -1.0
        data.update(_hydraulic_vars(r, counters, scn.outer_period_s))
    coords = {"time": ("time", times, {"units": "s", "long_name": "time"}), **COORDS}
    attrs = {
        "title": "hydrohex closed-loop run",
        "machine": scn.machine.name,
        "trajectory": scn.trajectory.name,
    }
    for f in dataclasses.fields(scn):
        value = getattr(scn, f.name)
        if isinstance(value, str | int | float):
            attrs[f.name] = value
    from hydrohex.simulation import provenance

    attrs.update(provenance.attributes(scn))  # "machine": "SRS (modified)" if it is
    from hydrohex import blocks

    for kind in blocks.kinds():  # a user's block by its name, not its spec object
        attrs[kind] = blocks.block_name(kind, getattr(scn, kind))
    attrs["end_s"] = scn.end_s
    attrs.update(substeps or {})
    attrs["belief_differs_from_plant"] = int(scn.belief != scn.machine)
    attrs["faults"] = "; ".join(f.describe() for f in scn.faults)
    ds = xr.Dataset(data, coords=coords, attrs=attrs)
    from hydrohex.analysis import health

    scale, p_t = 0.0, None
    if scn.block("actuator").hydraulic:
        sup = scn.machine.supply
        scale = scn.machine.actuator.piston_area_m2 * (sup.supply_pressure_pa
                                                       - sup.return_pressure_pa)
        p_t = sup.return_pressure_pa
        ds.attrs["force_scale_n"] = scale  # A_p (P_s − P_r), the metrics' force scale
    health.store(ds, *health.assess(ds, scale, trip, p_t))
    return ds


def tracking_metrics(ds: xr.Dataset, mech=None, start_s: float = 0.0) -> pd.Series:
    """Leg and Cartesian tracking errors of a run, from ``start_s`` on.

    The Cartesian pose is reconstructed from the jack lengths with forward kinematics, as
    the thesis does (§5.5.3), and compared with the reference pose. ``mech``: the packed
    mechanics, the machine or the scenario; None takes the recorded pose (equal to the
    forward kinematics of the recorded jack lengths, see
    :func:`hydrohex.analysis.metrics.cartesian_errors`).
    """
    from hydrohex.analysis import metrics

    cart = metrics.cartesian_errors(ds, mech, start_s)
    return pd.Series({**metrics.leg_errors(ds, start_s),
                      **{k: cart[k] for k in ("position_error_max_m", "attitude_error_max_rad",
                                              "z_error_rms_m")}})
