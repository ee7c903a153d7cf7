"""The units a report shows: every metric and setting in readable units (mm, bar, % of
A_p P_s, ms, …) instead of SI, for the terminal table (:mod:`hydrohex.report.console`), the
report's HTML and Markdown tables and the figures.

:func:`label` gives a column's short name, its display unit and the factor from its SI
value: from :data:`UNITS` for the metrics, else from the unit its name ends in
(``_m`` → mm, ``_period_s`` → ms, ``_pa`` → bar, …: :data:`SUFFIXES`). :func:`readable` converts
a level table by those, names each column with its unit and leaves out the columns
without a value.
"""

from __future__ import annotations

import json
import math

import pandas as pd

_FORCE = "% A_p P_s"
#: metric → (short name, unit, factor from the metric's SI value)
UNITS: dict[str, tuple[str, str, float]] = {
    "force_error_rms": ("F err RMS", _FORCE, 100.0),
    "force_error_between_steps": ("F err steps", _FORCE, 100.0),
    "force_error_max": ("F err max", _FORCE, 100.0),
    "force_error_rms_leg1": ("F err leg 1", _FORCE, 100.0),
    "force_error_mean_leg1": ("F mean leg 1", _FORCE, 100.0),
    "leg_error_rms_m": ("leg err RMS", "mm", 1e3),
    "leg_error_max_m": ("leg err max", "mm", 1e3),
    "z_error_rms_m": ("z err RMS", "mm", 1e3),
    "z_error_max_m": ("z err max", "mm", 1e3),
    "position_error_max_m": ("pos err max", "mm", 1e3),
    "horizontal_error_max_m": ("xy err max", "mm", 1e3),
    "pitch_error_max_rad": ("pitch max", "mrad", 1e3),
    "attitude_error_max_rad": ("att. err max", "mrad", 1e3),
    "rho_s": ("ρ", "ms", 1e3),
    "delta_rms_pa_s": ("δ RMS", "bar/s", 1e-5),
    "pseudo_control_rms_pa_s": ("v RMS", "bar/s", 1e-5),
    "oscillation_hz": ("oscillation", "Hz", 1.0),
    "oscillation_amplitude": ("osc. ampl.", "bar", 1e-5),
    "oscillation_sensed_hz": ("osc. sensed", "Hz", 1.0),
    "oscillation_sensed_amplitude": ("osc. sensed ampl.", "bar", 1e-5),
    "eigenvalue_min": ("λ min", "", 1.0),
    "eigenvalue_max": ("λ max", "", 1.0),
    "unit_eigenvalues": ("count of λ = 1", "", 1.0),
    "legless_eigenvalue_min": ("legless λ min", "", 1.0),
    "legless_eigenvalue_max": ("legless λ max", "", 1.0),
    "legless_heave_eigenvalue": ("legless λ heave", "", 1.0),
    "health_warnings": ("warnings", "", 1.0),
    "end_stop_impact_m_s": ("impact", "m/s", 1.0),
    "end_stop_depth_max_m": ("buffer depth", "mm", 1e3),
    "cavitation_count": ("cavitation", "", 1.0),
    "valve_saturation_share_max": ("valve sat.", "% time", 100.0),
    "limit_cycle_amplitude": ("limit cycle", _FORCE, 100.0),
    "supervisor_trip_s": ("trip", "s", 1.0),
    "supervisor_reason": ("trip reason", "", 1.0),
    # settings of the levels, where the suffix's unit would not read well
    "cog_belief_offset_x_m": ("believed cog offset x", "m", 1.0),
    "spool_bias_m": ("spool bias", "µm", 1e6),
}
#: a column's unit by the end of its name: (ending, the unit's part of it, display unit,
#: factor from SI), the longest ending first
SUFFIXES: tuple[tuple[str, str, str, float], ...] = (
    ("_period_s", "_s", "ms", 1e3), ("_pa_s", "_pa_s", "bar/s", 1e-5),
    ("_fraction", "_fraction", "%", 100.0), ("_m_s", "_m_s", "m/s", 1.0),
    ("_rad", "_rad", "mrad", 1e3), ("_pa", "_pa", "bar", 1e-5), ("_hz", "_hz", "Hz", 1.0),
    ("_kg", "_kg", "kg", 1.0), ("_m", "_m", "mm", 1e3), ("_s", "_s", "s", 1.0),
)


def label(column: str) -> tuple[str, str, float]:
    """(short name, display unit, factor from the SI value) of a table's column."""
    if column in UNITS:
        return UNITS[column]
    for ending, unit_part, unit, factor in SUFFIXES:
        if column.endswith(ending):
            return column[: -len(unit_part)].replace("_", " "), unit, factor
    return column.replace("_", " "), "", 1.0


def heading(column: str) -> str:
    """A column's name with its display unit: ``leg err max (mm)``."""
    name, unit, _ = label(column)
    return f"{name} ({unit})" if unit else name


def _settings_text(x: str) -> str:
    """A table's setting written as JSON (``{"line.friction_model": "…", …}``) as
    ``key = value`` pairs; anything else as it is."""
    try:
        value = json.loads(x)
    except (TypeError, ValueError):
        return x
    if not isinstance(value, dict):
        return x
    return ", ".join(f"{k} = {json.dumps(v) if isinstance(v, dict | list) else v}"
                     for k, v in value.items())


def _value(x, factor: float):
    if isinstance(x, str):
        return _settings_text(x)
    if isinstance(x, bool) or not isinstance(x, int | float):
        return "–" if x is None else x
    if math.isnan(x):
        return "–"
    return f"{x * factor:.4g}"


def readable(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` (one row per level) in display units: every number in its column's unit
    to four significant digits, each column named with its unit (:func:`heading`), a
    missing value as "–", the columns without any value left out."""
    table = table.dropna(axis=1, how="all")
    out = pd.DataFrame(index=table.index)
    for column in table.columns:
        factor = label(column)[2]
        out[heading(column)] = [_value(x, factor) for x in table[column]]
    return out
