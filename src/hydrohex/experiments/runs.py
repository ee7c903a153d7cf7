"""One run of an experiment, from its declarative settings to its metrics.

A run is described by a flat mapping of plain values (``settings``), so that experiment
definitions are data and a run can be shipped to any executor. :func:`execute` builds the
scenario (or the single-actuator rig, or an analysis), runs it and returns its metrics.

Settings of an engine run (``kind = "engine"``; every key optional):

``params`` (a parameter set: ``"srs"`` or a file), ``params_set`` (a table of single keys
set over it, ``{"oil.bulk_modulus_pa" = 1.2e9}``: the command line's ``--set``; every kind
of run takes both), ``profile`` (name in :data:`hydrohex.trajectories.PROFILES`),
``profile_kwargs`` (dict), ``duration_s``, ``actuator``, ``valve``, ``line``, ``inner``,
``outer``, ``inner_period_s``, ``record_period_s``, ``kp_n_m``, ``kd_n_s_m``,
``indi_kp_per_s`` (inner INDI gain), ``indi_filter`` / ``indi_synchronise`` (H_t on /
synchronised), ``cdp_reference_velocity`` (the SRS variant), ``flow_belief_scale`` (believed
Φ_n ×), ``mass_belief_scale``, ``cog_belief_offset_x_m``, ``noise_variance_scale`` (× the
nominal pressure noise), ``quiet`` (no pressure noise nor quantisation),
``pressure_bias_fraction`` (of P_s, every leg), ``pressure_offsets_random_fraction`` (random
per leg, of the static load pressure), ``spool_bias_m``, ``calibrate_valves``,
``supply_drop_at_s`` / ``supply_drop_factor``, ``seed``, ``metrics_start_s``,
``oscillation`` (also measure the dominant frequency), ``perturbation`` (the δ/v of F3),
``plant_mass_add_kg`` (payload on the plant, not in the belief),
``outer_smallest_eigenvalue`` (Ĝ of the INDI motion loop scaled so that the smallest
eigenvalue of Ĝ G⁻¹ at neutral is this), ``outer_filter_hz`` (its H_r; None: off).

``hydraulic_belief``: ``"nominal"`` (default: the plant's own values, an exact model) or
``"identified"`` (Φ_n as an off-line identification on the machine gives it,
:mod:`hydrohex.analysis.identification`); ``flow_belief_scale`` scales either.

``preset`` names a chapter's controller settings (:mod:`hydrohex.control.presets`:
``chapter2``, ``chapter4``, ``chapter5``, each value cited); a setting given beside it wins.

Rig runs (``kind = "rig"``, thesis §2.4.3): ``controller``, ``flow_belief_scale``,
``period_s``, ``valve``, ``duration_s``, ``design_laps`` (the Chapter 2 valve),
``theoretical`` (the Chapter 2 INDI), ``alpha`` (Ĝ = α G).
Eigenvalue runs (``kind = "mimo"``): ``mass_belief_scale``, ``cog_belief_offset_x_m``; their
metrics are the eigenvalues of Ĝ G⁻¹ at neutral with Ĝ and G of one model (legs in both:
the thesis's figure, §5.5.4; ``unit_eigenvalues`` counts those within 1e-6 of 1) and, as
``legless_eigenvalue_*``, with the legless Ĝ the INDI motion controller uses (its view).

Instead of ``profile`` an engine run may take ``trajectory``, a table
``{file = "motion.csv", ...}``: the sampled trajectory that
:func:`hydrohex.trajectory_files.load_trajectory` loads from the file, the table's other
keys (``columns``, ``time_column``, ``use_derivatives``) passed on as its options. A
relative path is taken from the current folder; the CLI takes it from the scenario file's
folder (:func:`anchor_paths`). A ``.json`` file is a MovementSeries programme (the SRS's
test format, :mod:`hydrohex.movement_series`), as is ``{series = "large_sines"}`` (a
built-in one); ``move = k`` runs its move k alone, held at its start pose for 1 s before
and at its end pose for 1 s after. ``acceptance = "sine"`` or ``"bump"`` adds that
motion-system test's characteristics of the measured motion to the metrics
(:func:`hydrohex.analysis.acceptance.test_metrics`).

Or a ``cueing`` table, ``{motion = "takeoff_rotation", ...}``: the motion-cueing chain
(:func:`hydrohex.cueing.cueing_trajectory`) on a vehicle motion file or a shipped motion,
with ``parameters`` (a cueing TOML file), ``set`` (single keys over it,
``{"washout.tilt_rate_max_deg_s" = 2.0}``), ``limiter`` (false: washout only) and the
file options ``columns`` and ``time_column``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from hydrohex import blocks, trajectories
from hydrohex.analysis import metrics
from hydrohex.control import presets
from hydrohex.control.inner import CdpSettings, HydraulicBelief, IndiSettings
from hydrohex.control.outer import IndiMotionSettings, believed_mechanics
from hydrohex.hints import choices
from hydrohex.parameters import MachineParameters, load_parameters, pack_mechanics
from hydrohex.parameters.plausibility import check_setting

KINDS = ("engine", "rig", "mimo")

_STR, _BOOL, _DICT, _INT = "a text", "true or false", "a table", "an integer"
_POS, _NONNEG, _REAL = "a positive number", "a non-negative number", "a number"
SETTINGS: dict[str, str] = {
    "kind": _STR, "params": _STR, "profile": _STR, "profile_kwargs": _DICT, "duration_s": _POS,
    "actuator": _STR, "valve": _STR, "line": _STR, "inner_controller": _STR,
    "outer_controller": _STR, "block_settings": _DICT, "compare_with": _STR,
    "inner_period_s": _POS, "outer_period_s": _POS, "record_period_s": _POS, "kp_n_m": _NONNEG,
    "kd_n_s_m": _NONNEG, "indi_kp_per_s": _POS, "indi_filter": _BOOL, "indi_synchronise": _BOOL,
    "cdp_reference_velocity": _BOOL, "flow_belief_scale": _POS, "mass_belief_scale": _POS,
    "cog_belief_offset_x_m": _REAL, "noise_variance_scale": _NONNEG, "quiet": _BOOL,
    "pressure_bias_fraction": _REAL, "pressure_offsets_random_fraction": _NONNEG,
    "spool_bias_m": _REAL, "calibrate_valves": _BOOL, "supply_drop_at_s": _NONNEG,
    "supply_drop_factor": _POS, "seed": _INT, "metrics_start_s": _NONNEG, "oscillation": _BOOL,
    "perturbation": _BOOL, "plant_mass_add_kg": _NONNEG, "outer_smallest_eigenvalue": _POS,
    "outer_filter_hz": _POS, "period_s": _POS, "design_laps": _BOOL, "theoretical": _BOOL,
    "alpha": _POS, "max_substeps": _INT, "max_memory_gib": _POS, "supervisor": _STR,
    "faults": "a list of tables ([[faults]]: kind, at_s, …)",
    "params_set": "a table of parameter keys and values, {\"oil.bulk_modulus_pa\" = 1.2e9}",
    "preset": _STR, "acceptance": _STR, "hydraulic_belief": _STR,
}
#: what the inner controllers believe of the hydraulics before any studied scale:
#: "nominal" (the plant's own values, an exact model) or "identified" (Φ_n as the off-line
#: identification on the machine finds it, :mod:`hydrohex.analysis.identification`)
HYDRAULIC_BELIEFS = ("nominal", "identified")

# a sampled trajectory from a file instead of a profile: the table of the ``trajectory``
# key holds the file and load_trajectory's options
SETTINGS["trajectory"] = _DICT
TRAJECTORY_KEYS: dict[str, str] = {"file": _STR, "columns": _DICT, "time_column": _STR,
                                   "use_derivatives": _BOOL, "series": _STR, "move": _INT}
#: the keys of a MovementSeries programme (a .json file or a built-in ``series``)
SERIES_KEYS = ("file", "series", "move")
# the motion-cueing chain as the reference (hydrohex.cueing): a vehicle motion (a file or
# a shipped motion's name) through the classical washout and the motion limiter
SETTINGS["cueing"] = _DICT
CUEING_KEYS: dict[str, str] = {"motion": _STR, "parameters": _STR, "limiter": _BOOL,
                               "set": _DICT, "columns": _DICT, "time_column": _STR,
                               "channel": _STR, "omega_rad_s": _POS}


def _type_ok(kind: str, value) -> bool:
    number = isinstance(value, int | float) and not isinstance(value, bool) \
        and math.isfinite(value)
    return {_STR: isinstance(value, str), _BOOL: isinstance(value, bool),
            _DICT: isinstance(value, dict),
            _INT: isinstance(value, int) and not isinstance(value, bool),
            _POS: number and value > 0, _NONNEG: number and value >= 0,
            _REAL: number}[kind]


#: Keys of earlier versions, now the names ``Scenario`` uses.
RENAMED = {"inner": "inner_controller", "outer": "outer_controller",
           "controller": "inner_controller"}


def check_settings(settings: dict, where: str = "scenario") -> dict:
    """Refuse unknown keys (a key missing its unit is named with the one it lacks) and
    values of the wrong kind, each in one line that names the key."""
    for key, value in settings.items():
        if key in RENAMED:
            raise ValueError(f"{where}: key {key!r} is now {RENAMED[key]!r} (the name of the "
                             "Scenario field)")
        if key not in SETTINGS:
            with_unit = [k for k in SETTINGS if k.startswith(f"{key}_")]
            hint = (f"give its unit: {' or '.join(with_unit)}" if with_unit else
                    f"valid keys: {', '.join(sorted(SETTINGS))}")
            raise ValueError(f"{where}: unknown key {key!r}; {hint}")
        if key == "outer_filter_hz" and value is None:
            continue
        if key == "preset" and isinstance(value, str):
            presets.preset(value)  # an unknown name, with the valid ones
            continue
        if key == "hydraulic_belief" and value not in HYDRAULIC_BELIEFS:
            raise ValueError(f"{where}: hydraulic_belief = {value!r}: must be one of "
                             f"{choices(HYDRAULIC_BELIEFS)}")
        if key == "faults":
            ok = isinstance(value, list | tuple) and all(isinstance(f, dict) for f in value)
        elif key == "params_set":
            ok = isinstance(value, dict)
        elif key == "spool_bias_m" and isinstance(value, list | tuple):
            ok = len(value) == 6 and all(_type_ok(_REAL, v) for v in value)
        else:
            ok = _type_ok(SETTINGS[key], value)
        if not ok:
            kind = ("a number or six (one per leg)" if key == "spool_bias_m" else
                    SETTINGS[key])
            raise ValueError(f"{where}: {key} = {value!r}: must be {kind}")
        check_setting(f"{where}: {key}", key, value)  # plausible scales and offsets
    if "trajectory" in settings:
        _check_trajectory_table(settings, where)
    if "cueing" in settings:
        _check_cueing_table(settings, where)
    if "params_set" in settings:
        from hydrohex.parameters.loader import check_overrides

        check_overrides(parameter_overrides(settings), f"{where}: params_set")
    pair = [k for k in ("supply_drop_at_s", "supply_drop_factor") if k in settings]
    if len(pair) == 1:
        other = ({"supply_drop_at_s", "supply_drop_factor"} - set(pair)).pop()
        raise ValueError(f"{where}: {pair[0]} needs {other} beside it (the supply drops at "
                         "supply_drop_at_s to supply_drop_factor × its pressure)")
    if "seed" in settings and not 0 <= settings["seed"] < 2**32:
        raise ValueError(f"{where}: seed = {settings['seed']!r}: must be 0 … 2³² − 1")
    start, end = settings.get("metrics_start_s"), settings.get("duration_s")
    if start is not None and end is not None and start >= end:
        raise ValueError(f"{where}: metrics_start_s = {start!r}: must be before the end of "
                         f"the run, duration_s = {end!r} (no samples to measure)")
    return settings


def parameter_overrides(settings: dict) -> dict:
    """The ``params_set`` of the settings as ``{"section.key": value}`` (a nested table,
    ``{oil = {bulk_modulus_pa = 1.2e9}}``, as TOML's dotted keys give it, flattened)."""
    def flat(prefix: str, table: dict) -> dict:
        out = {}
        for key, value in table.items():
            path = f"{prefix}.{key}" if prefix else str(key)
            out.update(flat(path, value) if isinstance(value, dict) else {path: value})
        return out

    return flat("", settings.get("params_set") or {})


def machine_of(settings: dict) -> MachineParameters:
    """The parameter set of the settings: ``params`` (default the SRS) with ``params_set``
    over it."""
    return load_parameters(settings.get("params", "srs"),
                           overrides=parameter_overrides(settings) or None)


def _check_trajectory_table(settings: dict, where: str) -> None:
    """The ``trajectory`` table: a file, the loader's options, and no profile beside it."""
    table = settings["trajectory"]
    both = [k for k in ("profile", "profile_kwargs") if k in settings]
    if both:
        raise ValueError(f"{where}: trajectory (a file) and {' and '.join(both)} are both "
                         "given; give one of them")
    for key, value in table.items():
        if key not in TRAJECTORY_KEYS:
            raise ValueError(f"{where}: trajectory: unknown key {key!r}; valid keys: "
                             f"{', '.join(sorted(TRAJECTORY_KEYS))}")
        ok = _type_ok(TRAJECTORY_KEYS[key], value)
        if key == "columns":
            ok = ok and all(isinstance(v, str) for v in value.values())
        if not ok:
            kind = "a table of texts" if key == "columns" else TRAJECTORY_KEYS[key]
            raise ValueError(f"{where}: trajectory.{key} = {value!r}: must be {kind}")
    if ("file" in table) == ("series" in table):
        raise ValueError(f"{where}: trajectory = {table!r}: needs file = \"<path>\" (relative "
                         "to the scenario file's folder) or series = \"<built-in programme>\", "
                         "one of the two")
    programme = "series" in table or str(table["file"]).lower().endswith(".json")
    wrong = [k for k in table if (k not in SERIES_KEYS if programme else k in ("series", "move"))]
    if wrong:
        raise ValueError(f"{where}: trajectory.{wrong[0]}: " + (
            "a MovementSeries programme takes file or series and move" if programme else
            "move is for MovementSeries programmes (.json files or series)"))


def _check_cueing_table(settings: dict, where: str) -> None:
    """The ``cueing`` table: a motion, the chain's options, and no other reference."""
    table = settings["cueing"]
    both = [k for k in ("profile", "profile_kwargs", "trajectory") if k in settings]
    if both:
        raise ValueError(f"{where}: cueing (the motion-cueing reference) and "
                         f"{' and '.join(both)} are both given; give one of them")
    for key, value in table.items():
        if key not in CUEING_KEYS:
            raise ValueError(f"{where}: cueing: unknown key {key!r}; valid keys: "
                             f"{', '.join(sorted(CUEING_KEYS))}")
        if not _type_ok(CUEING_KEYS[key], value):
            raise ValueError(f"{where}: cueing.{key} = {value!r}: must be "
                             f"{CUEING_KEYS[key]}")
    if "motion" not in table:
        raise ValueError(f"{where}: cueing = {table!r}: needs motion = \"<file>\" (relative "
                         "to the scenario file's folder) or the name of a shipped motion "
                         "(takeoff_rotation, banked_turn, runway_bumps)")


def cueing_reference(table: dict, machine: MachineParameters, period_s: float):
    """The :class:`hydrohex.cueing.CueingTrajectory` of a scenario's ``cueing`` table."""
    from hydrohex import cueing

    motion = table["motion"]
    params = cueing.load_cueing_parameters(table.get("parameters"),
                                           overrides=table.get("set"))
    if motion == "omct":  # an OMCT input: a sine of one channel at the pilot point
        from hydrohex.cueing import omct

        missing = [k for k in ("channel", "omega_rad_s") if k not in table]
        if missing:
            raise ValueError(f"cueing: motion = \"omct\" needs {' and '.join(missing)} "
                             f"(channel: {', '.join(omct.CHANNELS)})")
        vehicle = omct.omct_motion(table["channel"], float(table["omega_rad_s"]),
                                   params.washout.pilot_reference_point_m, params.washout)
    elif motion in cueing.SYNTHETIC:
        vehicle = cueing.shipped_motion(motion)
    else:
        options = {k: table[k] for k in ("columns", "time_column") if k in table}
        vehicle = cueing.load_vehicle_motion(motion, **options)
    return cueing.cueing_trajectory(vehicle, params, machine=machine, period_s=period_s,
                                    limiter=table.get("limiter", True))


#: Settings that name a block (a registered name, "module:attr" or "file.py:attr").
BLOCK_KEYS = ("actuator", "valve", "line", "inner_controller", "outer_controller",
              "compare_with", "supervisor")


def anchor_paths(settings: dict, folder) -> dict:
    """A copy of ``settings`` whose relative paths are taken from ``folder`` (the folder of
    the scenario file that named them): ``trajectory.file`` and the files of users' blocks
    (``inner_controller = "my_controller.py:MINE"``)."""
    from pathlib import Path

    def anchored(name: str) -> str:
        path = Path(name).expanduser()
        return name if path.is_absolute() else str(Path(folder) / path)

    out = dict(settings)
    table = settings.get("trajectory")
    if isinstance(table, dict) and isinstance(table.get("file"), str):
        out["trajectory"] = {**table, "file": anchored(table["file"])}
    table = settings.get("cueing")
    if isinstance(table, dict):
        from hydrohex.cueing import SYNTHETIC

        anchored_table = dict(table)
        if isinstance(table.get("motion"), str) and table["motion"] not in SYNTHETIC:
            anchored_table["motion"] = anchored(table["motion"])
        if isinstance(table.get("parameters"), str) and table["parameters"] != "srs":
            anchored_table["parameters"] = anchored(table["parameters"])
        out["cueing"] = anchored_table
    for key in BLOCK_KEYS:
        value = settings.get(key)
        if isinstance(value, str) and ".py:" in value:
            file, _, attr = value.rpartition(":")
            out[key] = f"{anchored(file)}:{attr}"
    return out


def _sensors(machine: MachineParameters, s: dict) -> MachineParameters:
    sensors = machine.sensors
    changes = {}
    if s.get("quiet"):
        changes.update(load_pressure_noise_variance=0.0, load_pressure_quantisation_pa=0.0)
    if "noise_variance_scale" in s:
        changes["load_pressure_noise_variance"] = (sensors.load_pressure_noise_variance
                                                   * float(s["noise_variance_scale"]))
    needs = [k for k in ("pressure_bias_fraction", "pressure_offsets_random_fraction")
             if k in s]
    if needs and (machine.supply is None or machine.actuator is None):
        raise ValueError(f"{needs[0]}: the machine has no [supply] and [actuator] sections "
                         "(pressure sensors to bias)")
    bias = np.zeros(6)
    if "pressure_bias_fraction" in s:
        p_s = machine.supply.supply_pressure_pa - machine.supply.return_pressure_pa
        bias = np.full(6, float(s["pressure_bias_fraction"]) * p_s)
    if "pressure_offsets_random_fraction" in s:
        from hydrohex.mechanics import inverse_dynamics

        static = inverse_dynamics(np.zeros(6), np.zeros(6), np.zeros(6),
                                  pack_mechanics(machine)) / machine.actuator.piston_area_m2
        rng = np.random.default_rng(int(s.get("seed", 0)) + 1)
        fraction = float(s["pressure_offsets_random_fraction"])
        bias = bias + rng.uniform(-fraction, fraction, 6) * static
    if np.any(bias != 0.0):
        changes["load_pressure_bias_pa"] = tuple(bias)
    if "spool_bias_m" in s:
        changes["spool_position_bias_m"] = s["spool_bias_m"]
    if not changes:
        return machine
    return dataclasses.replace(machine, sensors=dataclasses.replace(sensors, **changes))


def build_scenario(settings: dict, machine: MachineParameters | None = None):
    """The :class:`~hydrohex.simulation.Scenario` of an engine run's settings."""
    from hydrohex.simulation import Scenario
    from hydrohex.simulation.plant import SupplyProfile

    s = presets.with_preset(check_settings(settings))
    truth = machine or machine_of(s)
    plant = _sensors(truth, s)
    if "plant_mass_add_kg" in s:  # payload on the real platform (O2), not in the belief
        added = 1.0 + float(s["plant_mass_add_kg"]) / truth.platform.mass_kg
        plant = believed_mechanics(plant, mass_scale=added)
    belief = believed_mechanics(truth, mass_scale=float(s.get("mass_belief_scale", 1.0)),
                                cog_offset_m=(float(s.get("cog_belief_offset_x_m", 0.0)),
                                              0.0, 0.0))
    hydraulic_belief = None  # a machine without hydraulics drives force sources only
    if truth.oil is not None or "flow_belief_scale" in s:
        # nominal = the plant's legs (their lines' oil included), then the studied scale
        actuator = s.get("actuator", _scenario_default("actuator"))
        line = s.get("line", _scenario_default("line"))
        legs_line = line if blocks.resolve("actuator", actuator).hydraulic else "none"
        if s.get("hydraulic_belief", "nominal") == "identified":
            from hydrohex.analysis.identification import identified_belief

            hydraulic_belief = identified_belief(truth, line=legs_line)
        else:
            hydraulic_belief = HydraulicBelief.from_machine(
                truth, line=legs_line,
                line_modes=1 if truth.line is None else truth.line.n_modes)
        hydraulic_belief = hydraulic_belief.scaled(
            flow_nominal_m3_s=float(s.get("flow_belief_scale", 1.0)))
    indi = IndiSettings(**_renamed(s, indi_kp_per_s="kp_per_s", indi_filter="filter_pressure",
                                   indi_synchronise="synchronise"))
    supply = (SupplyProfile.step(float(s["supply_drop_at_s"]), float(s["supply_drop_factor"]))
              if "supply_drop_at_s" in s else SupplyProfile())
    kwargs = {k: s[k] for k in SCENARIO_KEYS if k in s}
    if "outer_smallest_eigenvalue" in s or "outer_filter_hz" in s:
        scale = 1.0
        if "outer_smallest_eigenvalue" in s:  # Ĝ scaled so that min λ(Ĝ G⁻¹) is this
            from hydrohex.analysis import mimo

            lam = mimo.mismatch_eigenvalues(plant, belief, np.zeros(6)).values.real.min()
            scale = float(s["outer_smallest_eigenvalue"]) / lam
        kwargs["indi_motion"] = IndiMotionSettings(
            gain_scale=scale, **_renamed(s, outer_filter_hz="filter_hz"))
    if "trajectory" in s:
        trajectory = _trajectory_of(s["trajectory"])
    elif "cueing" in s:
        period = s.get("outer_period_s", Scenario.__dataclass_fields__["outer_period_s"].default)
        trajectory = cueing_reference(s["cueing"], truth, float(period))
    else:
        trajectory = trajectories.make_trajectory(s.get("profile", "profile2"),
                                                  **s.get("profile_kwargs", {}))
    return Scenario(machine=plant, belief=belief, trajectory=trajectory,
                    hydraulic_belief=hydraulic_belief, indi=indi,
                    cdp=CdpSettings(**_renamed(s, cdp_reference_velocity="reference_velocity")),
                    supply=supply, **kwargs)


def _trajectory_of(table: dict):
    """The trajectory of a ``trajectory`` table: a MovementSeries programme (one ``move``
    of it, held before and after, or all of it) or a sampled trajectory from a file."""
    from hydrohex import movement_series

    if "series" in table or str(table["file"]).lower().endswith(".json"):
        programme = (movement_series.builtin_series(table["series"]) if "series" in table
                     else movement_series.read_movement_series(table["file"]))
        return programme.only(table["move"]) if "move" in table else programme
    options = {k: v for k, v in table.items() if k != "file"}
    return trajectories.load_trajectory(table["file"], **options)


def _scenario_default(name: str):
    """``Scenario``'s default of field ``name`` (one schema, one set of defaults)."""
    from hydrohex.simulation import Scenario

    return {f.name: f.default for f in dataclasses.fields(Scenario)}[name]


#: Settings that are ``Scenario`` fields under the same name (their defaults are the
#: Scenario's: one schema, one set of defaults).
SCENARIO_KEYS = ("duration_s", "actuator", "valve", "line", "inner_controller",
                 "outer_controller", "kp_n_m", "kd_n_s_m", "inner_period_s", "outer_period_s",
                 "record_period_s", "seed", "block_settings", "max_substeps",
                 "max_memory_gib", "supervisor", "faults")


def _renamed(s: dict, **names: str) -> dict:
    """The given settings ``names`` under their settings dataclass's field names."""
    return {field: s[key] for key, field in names.items() if key in s}


def _engine(settings: dict, machine: MachineParameters | None):
    from hydrohex.simulation import calibrate_valve_offsets, simulate

    scn = build_scenario(settings, machine)
    if settings.get("calibrate_valves"):
        scn = dataclasses.replace(scn, valve_offsets=calibrate_valve_offsets(scn).offsets)
    ds = simulate(scn)
    start = float(settings.get("metrics_start_s", 0.0))
    truth = scn.machine
    scale = truth.actuator.piston_area_m2 * (truth.supply.supply_pressure_pa
                                             - truth.supply.return_pressure_pa)
    out = {}
    if scn.block("actuator").hydraulic:
        out.update(metrics.force_errors(ds, scale, start))
    out.update(metrics.leg_errors(ds, start))
    out.update(metrics.cartesian_errors(ds, pack_mechanics(truth), start))
    rho = metrics.rho(ds, start)
    if not math.isnan(rho):  # NaN: a manoeuvre without motion (a hold), ρ undefined
        out["rho_s"] = rho
    if settings.get("perturbation"):
        out.update(metrics.perturbation_ratio(ds, scn.hydraulic_belief,
                                              truth.stroke.neutral_length_m, start))
    if settings.get("oscillation"):
        out.update(metrics.dominant_frequency(ds, start_s=start))
        # and as the inner loop's sensors saw it (at the valve port when they sit there)
        sensed = metrics.dominant_frequency(ds, "load_pressure_measured", start_s=start)
        out.update({k.replace("oscillation", "oscillation_sensed"): v
                    for k, v in sensed.items()})
    if "acceptance" in settings:  # a motion-system test (AR-144) on the measured motion
        from hydrohex.analysis import acceptance

        test, mech, sensors = settings["acceptance"], pack_mechanics(truth), scn.machine.sensors
        omct = ((settings["cueing"]["channel"], float(settings["cueing"]["omega_rad_s"]))
                if test == "omct" else None)
        out.update(acceptance.test_metrics(ds, scn.trajectory, mech, sensors,
                                           "sine" if test == "repeat" else test, seed=scn.seed,
                                           omct=omct))
        if test == "repeat":  # Part 60 3.d: the same input again, other sensor noise
            again = simulate(dataclasses.replace(scn, seed=scn.seed + 1))
            out["repeatability_g"] = acceptance.repeatability_of(
                ds, again, mech, sensors, seeds=(scn.seed, scn.seed + 1))
    return out, ds


def _rig(settings: dict, machine: MachineParameters | None):
    from hydrohex.simulation.rig import normalised_force_error_rms, simulate_rig, with_design_laps

    s = presets.with_preset(settings)
    truth = machine or machine_of(s)
    if s.get("design_laps", True):
        truth = with_design_laps(truth)
    nominal = HydraulicBelief.from_machine(truth, line="none")  # the rig's legs: no lines
    belief = nominal.scaled(flow_nominal_m3_s=float(s.get("flow_belief_scale", 1.0)))
    indi = IndiSettings(**_renamed(s, indi_kp_per_s="kp_per_s", alpha="gain_scale"))
    if s.get("theoretical", True):  # the Chapter 2 INDI: no spool measurement, no H_t
        indi = dataclasses.replace(indi, use_spool_measurement=False, filter_pressure=False)
    given = _renamed(s, inner_controller="controller", valve="valve", duration_s="duration_s",
                     period_s="period_s")
    ds = simulate_rig(truth, belief=belief, indi=indi, **given)
    settle = 5 * nominal.cdp_time_constant_s()  # the nominal CdP loop: the slower of the two
    return {"force_error_rms": normalised_force_error_rms(ds),
            "force_error_between_steps": normalised_force_error_rms(ds, settle_s=settle)}, ds


def _mimo(settings: dict, machine: MachineParameters | None):
    from hydrohex.analysis import mimo

    truth = machine or machine_of(settings)
    belief = believed_mechanics(
        truth, mass_scale=float(settings.get("mass_belief_scale", 1.0)),
        cog_offset_m=(float(settings.get("cog_belief_offset_x_m", 0.0)), 0.0, 0.0))
    neutral = np.zeros(6)
    # the thesis's figure (§5.5.4): Ĝ and G of one model, both with the legs
    lam = mimo.mismatch_eigenvalues(truth, belief, neutral, belief_legs=True).values.real
    # the INDI motion controller's own view: its legless Ĝ against the legged plant
    legless = mimo.mismatch_eigenvalues(truth, belief, neutral).values.real
    return {"eigenvalue_min": float(lam.min()), "eigenvalue_max": float(lam.max()),
            "unit_eigenvalues": float(np.sum(np.abs(lam - 1.0) < mimo.UNIT_TOLERANCE)),
            "legless_eigenvalue_min": float(legless.min()),
            "legless_eigenvalue_max": float(legless.max()),
            "legless_heave_eigenvalue": mimo.heave_eigenvalue(truth, belief)}, None


def execute(settings: dict, machine: MachineParameters | None = None):
    """Run one experiment run; returns ``(metrics, dataset or None)``."""
    kind = settings.get("kind", "engine")
    if kind not in KINDS:
        raise ValueError(f"kind = {kind!r}: unknown; valid: {', '.join(KINDS)}")
    check_settings(settings, "settings")  # the rig's and the eigenvalues' too
    values, ds = {"engine": _engine, "rig": _rig, "mimo": _mimo}[kind](settings, machine)
    bad = [k for k, v in values.items() if not math.isfinite(v)]
    if bad:
        raise RuntimeError(f"metrics {', '.join(bad)} are not finite")
    if ds is not None:  # the run's health beside its metrics (NaN: did not happen)
        from hydrohex.analysis import health
        from hydrohex.simulation.provenance import settings_toml

        ds.attrs["settings_toml"] = settings_toml(settings)  # what built the run

        columns, warnings = health.of(ds)
        clash = sorted(set(columns) & set(values))
        if clash:  # a metric of the same name would be overwritten
            raise RuntimeError(f"health columns {clash} clash with the run's metrics")
        values.update(columns, health_warning_text="\n".join(warnings))
    return values, ds
