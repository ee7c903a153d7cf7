"""Reference trajectories from files (CSV, Parquet, NetCDF) and back.

A trajectory file is a table of samples, one row per time, one column per signal, each
column named after what it holds **and its unit**:

==================  ==============================================  =======================
column              holds                                           units
==================  ==============================================  =======================
``t_s``             time (strictly increasing, >= 0)                ``s``, ``ms``
``x_m`` ...         pose: ``x, y, z`` (z down), ``roll, pitch,      ``m``, ``mm``;
``yaw_rad``         yaw`` (ZYX Euler angles, within ±90°)           ``rad``, ``deg``
``x_dot_m_s`` ...   pose rate (optional): d/dt of each coordinate,  ``m_s``, ``mm_s``;
                    i.e. Euler-angle rates, not the angular         ``rad_s``, ``deg_s``
                    velocity
``x_ddot_m_s2`` ... pose acceleration (optional, with the rates)    ``m_s2``, ``mm_s2``;
                                                                    ``rad_s2``, ``deg_s2``
==================  ==============================================  =======================

e.g. ``t_s, x_m, y_m, z_m, roll_deg, pitch_deg, yaw_deg``. The six pose columns are
required; the six rates are optional (all or none), as are the six accelerations; other
columns whose names do not start with a coordinate (``x_`` ... ``yaw_``) are ignored.
Values are converted to SI (m, rad) on loading. Without rates the pose is interpolated by
a cubic spline whose derivatives give the rate and the acceleration; see
:mod:`hydrohex.sampled_trajectories` for the interpolation, its accuracy and the hold
before the first and after the last sample.

In a NetCDF file the columns are one-dimensional variables (or coordinates) along the
dimension of the time variable; a ``units`` attribute, where present, must agree with the
name (``z_m`` with ``units = "m"``, ``roll_dot_deg_s`` with ``"deg/s"`` or
``"degree s-1"``, ...). A file whose columns are named otherwise is read with
``columns={"file name": "scheme name", ...}``.

Everything wrong with a file -- a missing or unknown column, an unknown unit, a time that
does not increase, a NaN or a word where a number should be, an angle beyond ±90° --
raises :class:`~hydrohex.sampled_trajectories.TrajectoryDataError` in one line naming the
file, the column and the row (counted from 0, the first data row being row 0).
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from pathlib import Path

import numpy as np

from hydrohex.sampled_trajectories import (
    DOFS,
    SampledTrajectory,
    TrajectoryDataError,
    _checked,
    sampled_trajectory,
)
from hydrohex.trajectories import Trajectory

__all__ = ["FORMATS", "load_trajectory", "save_trajectory"]

FORMATS = {".csv": "CSV", ".parquet": "Parquet", ".pq": "Parquet", ".nc": "NetCDF",
           ".nc4": "NetCDF"}
_LENGTH = {"m": 1.0, "mm": 1e-3}
_ANGLE = {"rad": 1.0, "deg": math.pi / 180.0}
_PER = ("", "_s", "_s2")
_DERIVATIVE = {None: 0, "dot": 1, "ddot": 2}
_ORDER_NAME = ("", "_dot", "_ddot")
_TIME_UNITS = {"s": 1.0, "ms": 1e-3}
_COLUMN = re.compile(r"^(x|y|z|roll|pitch|yaw)(?:_(dot|ddot))?_(.+)$")


def _units(j: int, order: int) -> dict[str, float]:
    """Accepted unit suffixes (and their SI scales) of coordinate ``j`` at ``order``."""
    base = _LENGTH if j < 3 else _ANGLE
    return {f"{u}{_PER[order]}": scale for u, scale in base.items()}


def _valid_names(j: int) -> str:
    return ", ".join(f"{DOFS[j]}{_ORDER_NAME[o]}_{u}" for o in range(3) for u in _units(j, o))


def _parse(where: str, column: str):
    """``(order, dof index, scale)`` of a scheme column, None for a column to ignore."""
    m = _COLUMN.match(column)
    if m is None:
        return None
    dof, derivative, unit = m.groups()
    j, order = DOFS.index(dof), _DERIVATIVE[derivative]
    if unit in ("dot", "ddot"):
        raise TrajectoryDataError(f"{where}: column {column!r} has no unit; valid names for "
                                  f"{dof}: {_valid_names(j)}")
    units = _units(j, order)
    if unit not in units:
        raise TrajectoryDataError(f"{where}: column {column!r}: unknown unit {unit!r}; "
                                  f"valid names for {dof}: {_valid_names(j)}")
    return order, j, units[unit]


# ---------------------------------------------------------------------------- reading

def _first_line(exc: Exception) -> str:
    text = str(exc).strip().splitlines()
    return text[0] if text else type(exc).__name__


def _read_table(path: Path, where: str, time_name: str):
    """The file as a DataFrame, and the ``units`` attributes of its columns (NetCDF)."""
    import pandas as pd

    kind = FORMATS.get(path.suffix.lower())
    if kind is None:
        raise TrajectoryDataError(f"{where}: unknown file type {path.suffix!r}; valid: "
                                  f"{', '.join(FORMATS)}")
    if path.is_dir():
        raise TrajectoryDataError(f"{where}: is a folder, not a trajectory file")
    if not path.is_file():
        raise TrajectoryDataError(f"{where}: no such file")
    try:
        if kind == "CSV":  # pandas >= 3 parses floats round-trip by default
            exact = {} if int(pd.__version__.split(".")[0]) >= 3 else {
                "float_precision": "round_trip"}
            return pd.read_csv(path, skipinitialspace=True, comment="#", **exact), {}
        if kind == "Parquet":
            return pd.read_parquet(path), {}
        return _read_netcdf(path, time_name)
    except UnicodeDecodeError as exc:
        raise TrajectoryDataError(f"{where}: not UTF-8 text (byte 0x{exc.object[exc.start]:02x}"
                                  "); save the file as UTF-8") from None
    except (ValueError, OSError, ImportError, pd.errors.ParserError,
            pd.errors.EmptyDataError) as exc:
        raise TrajectoryDataError(f"{where}: cannot read as {kind}: {_first_line(exc)}"
                                  ) from None


def _read_netcdf(path: Path, time_name: str):
    import pandas as pd
    import xarray as xr

    with xr.open_dataset(path, decode_times=False) as ds:
        variables = {**ds.coords, **ds.data_vars}
        one_d = {n: v for n, v in variables.items() if v.ndim == 1}
        if time_name in one_d:
            dim = one_d[time_name].dims[0]
        else:  # no time variable: the longest dimension (the error names what is there)
            dim = max(ds.sizes, key=ds.sizes.get) if ds.sizes else None
        chosen = {str(n): v for n, v in one_d.items() if v.dims[0] == dim}
        frame = pd.DataFrame({n: v.values for n, v in chosen.items()})
        units = {n: str(v.attrs["units"]) for n, v in chosen.items() if "units" in v.attrs}
    return frame, units


def _attribute_unit(text: str) -> str | None:
    """The scheme's unit suffix of a NetCDF ``units`` attribute ("m s-1" -> "m_s")."""
    s = text.strip().lower().split(" since ")[0]
    for old, new in (("²", "2"), ("^", ""), ("**", ""), ("·", " "), ("*", " ")):
        s = s.replace(old, new)
    words = {"meters": "m", "metres": "m", "meter": "m", "metre": "m", "millimeters": "mm",
             "millimetres": "mm", "radians": "rad", "radian": "rad", "degrees": "deg",
             "degree": "deg", "seconds": "s", "second": "s", "sec": "s"}
    s = re.sub(r"[a-z]+", lambda w: words.get(w.group(), w.group()), s)
    s = re.sub(r"\s*/\s*", "/", s.strip())
    m = re.fullmatch(r"([a-z]+)(?:/s(2?)|\s+s-([12]))?", s)
    if m is None:
        return None
    unit, over, power = m.groups()
    if over is None and power is None:
        return unit
    return f"{unit}_s2" if (over == "2" or power == "2") else f"{unit}_s"


def _check_units_attributes(where: str, units: dict, named: dict) -> None:
    """Each ``units`` attribute must agree with the unit in its column's name."""
    for column, unit in named.items():
        text = units.get(column)
        if text is not None and _attribute_unit(text) != unit:
            raise TrajectoryDataError(f"{where}: column {column!r} has units = {text!r}, "
                                      f"which is not {unit!r} as its name says")


def _numbers(where: str, frame, name: str) -> np.ndarray:
    """A column as floats; a word where a number should be names the row."""
    import pandas as pd

    column = frame[name]
    if not pd.api.types.is_numeric_dtype(column) or pd.api.types.is_bool_dtype(column):
        numbers = pd.to_numeric(column, errors="coerce")
        bad = (numbers.isna() & column.notna()).to_numpy()
        if bad.any():
            k = int(np.argmax(bad))
            raise TrajectoryDataError(f"{where}: column {name!r}: not a number at row {k}: "
                                      f"{column.iloc[k]!r}")
        column = numbers
    return column.to_numpy(dtype=float, na_value=np.nan)


def _rename(where: str, frame, columns: Mapping[str, str] | None):
    if not columns:
        return frame
    missing = [c for c in columns if c not in frame.columns]
    if missing:
        raise TrajectoryDataError(f"{where}: columns maps {', '.join(map(repr, missing))}, "
                                  f"not in the file; found: {', '.join(map(str, frame.columns))}")
    return frame.rename(columns=dict(columns))


def _time_scale(where: str, time_column: str) -> float:
    unit = time_column.rsplit("_", 1)[1] if "_" in time_column else ""
    if unit not in _TIME_UNITS:
        raise TrajectoryDataError(
            f"{where}: time column {time_column!r} does not end in a unit "
            f"({', '.join('_' + u for u in _TIME_UNITS)}); name it e.g. 't_s' or rename it "
            "with columns={...}")
    return _TIME_UNITS[unit]


def load_trajectory(path, *, columns: Mapping[str, str] | None = None,
                    time_column: str = "t_s", use_derivatives: bool = True,
                    name: str | None = None,
                    duration_s: float | None = None) -> SampledTrajectory:
    """Load a sampled reference trajectory from a CSV, Parquet or NetCDF file.

    Parameters
    ----------
    path : str or path-like
        The file; its suffix (``.csv``, ``.parquet``/``.pq``, ``.nc``/``.nc4``) selects the
        reader. Column names and units: see :mod:`hydrohex.trajectory_files`.
    columns : mapping, optional
        Renames file columns to scheme names before anything else, e.g.
        ``{"time": "t_s", "heave": "z_m"}``.
    time_column : str
        Name of the time column (after renaming); must end in ``_s`` or ``_ms``.
    use_derivatives : bool
        Use the file's rate and acceleration columns if it has them; False ignores them
        and differentiates the cubic spline of the poses.
    name : str, optional
        Name of the trajectory; the file name without its suffix by default.
    duration_s : float, optional
        Default run length (s); the last sample time by default.

    Returns
    -------
    SampledTrajectory

    Raises
    ------
    TrajectoryDataError
        One line naming the file, the column and, where it applies, the row and what is
        wrong with it.
    """
    path = Path(path)
    where = str(path)
    frame, units = _read_table(path, where, next(
        (k for k, v in (columns or {}).items() if v == time_column), time_column))
    frame = _rename(where, frame, columns)
    frame.columns = [str(c) for c in frame.columns]
    scale_t = _time_scale(where, time_column)
    if time_column not in frame.columns:
        raise TrajectoryDataError(f"{where}: missing time column {time_column!r}; found: "
                                  f"{', '.join(frame.columns) or 'no columns'}")
    duplicated = sorted({c for c in frame.columns if list(frame.columns).count(c) > 1})
    if duplicated:
        raise TrajectoryDataError(f"{where}: column {duplicated[0]!r} appears twice")
    found: dict[tuple[int, int], tuple[str, float]] = {}
    named = {time_column: time_column.rsplit("_", 1)[1]}
    for column in frame.columns:
        parsed = None if column == time_column else _parse(where, column)
        if parsed is None:
            continue
        order, j, scale = parsed
        named[column] = _COLUMN.match(column).group(3)
        if (order, j) in found:
            raise TrajectoryDataError(f"{where}: {DOFS[j]}{_ORDER_NAME[order]} is given twice "
                                      f"({found[order, j][0]!r} and {column!r}); keep one")
        found[order, j] = (column, scale)
    _check_units_attributes(where, units, named)
    samples = _samples(where, frame, found, use_derivatives)
    labels = {"time": (time_column, scale_t), **found}
    t = _numbers(where, frame, time_column) * scale_t
    arrays = _checked(where, t, *samples, labels)
    return sampled_trajectory(*arrays, name=path.stem if name is None else name,
                              duration_s=duration_s, source=where)


def _samples(where: str, frame, found: dict, use_derivatives: bool) -> list:
    """The pose, rate and acceleration arrays (SI) of the found columns (None if absent)."""
    missing = [j for j in range(6) if (0, j) not in found]
    if missing:
        names = ", ".join(f"{DOFS[j]}_{'m' if j < 3 else 'rad (or _deg)'}" for j in missing)
        raise TrajectoryDataError(f"{where}: missing pose column(s) {names}; found: "
                                  f"{', '.join(frame.columns)}")
    out = []
    for order, what in enumerate(("pose", "rate", "acceleration")):
        given = [j for j in range(6) if (order, j) in found]
        if order and (not given or not use_derivatives):
            out.append(None)
            continue
        if len(given) < 6:
            lacking = ", ".join(DOFS[j] for j in range(6) if j not in given)
            raise TrajectoryDataError(
                f"{where}: {what} columns given for {', '.join(DOFS[j] for j in given)} but "
                f"not for {lacking}: give all six or none")
        out.append(np.column_stack([_numbers(where, frame, found[order, j][0])
                                    * found[order, j][1] for j in range(6)]))
    return out


# ---------------------------------------------------------------------------- writing

def save_trajectory(traj: Trajectory, path, times, *, derivatives: bool = True) -> Path:
    """Write any trajectory, sampled at ``times``, to a file :func:`load_trajectory` reads.

    Parameters
    ----------
    traj : Trajectory
        Any trajectory (an analytic profile, a :class:`SampledTrajectory`, ...).
    path : str or path-like
        The file; the suffix selects the format (``.csv``, ``.parquet``, ``.nc``). The
        columns are ``t_s``, the pose in m and rad and, with ``derivatives``, the rates
        (``*_dot_m_s``, ``*_dot_rad_s``) and accelerations (``*_ddot_*_s2``), in SI.
    times : array_like
        Sample times (s), strictly increasing, the first >= 0.
    derivatives : bool
        Also write the rates and accelerations (then loading reproduces them exactly at
        the samples; without them they are interpolated from the poses).

    Returns
    -------
    Path
        The file written.
    """
    import pandas as pd

    path = Path(path)
    kind = FORMATS.get(path.suffix.lower())
    if kind is None:
        raise ValueError(f"{path}: unknown file type {path.suffix!r}; valid: "
                         f"{', '.join(FORMATS)}")
    t = np.asarray(times, dtype=float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0) \
            or t[0] < 0:
        raise ValueError("times must be a 1-D array of at least 2 finite, strictly "
                         "increasing times >= 0 (s)")
    values = traj.evaluate(t)[:3 if derivatives else 1]
    data, attributes = {"t_s": t}, {}
    for order, block in enumerate(values):
        for j, dof in enumerate(DOFS):
            base = "m" if j < 3 else "rad"
            column = f"{dof}{_ORDER_NAME[order]}_{base}{_PER[order]}"
            data[column] = block[:, j]
            attributes[column] = base + ("", " s-1", " s-2")[order]
    frame = pd.DataFrame(data)
    if kind == "CSV":
        frame.to_csv(path, index=False)
    elif kind == "Parquet":
        frame.to_parquet(path, index=False)
    else:
        _write_netcdf(frame, attributes, path, traj.name)
    return path


def _write_netcdf(frame, attributes: dict, path: Path, name: str) -> None:
    import xarray as xr

    data = {c: ("t_s", frame[c].to_numpy(), {"units": u}) for c, u in attributes.items()}
    ds = xr.Dataset(data, coords={"t_s": ("t_s", frame["t_s"].to_numpy(), {"units": "s"})},
                    attrs={"trajectory": name, "convention": "pose [x, y, z, roll, pitch, "
                           "yaw] of the platform, x forward, y right, z down, ZYX Euler "
                           "angles; *_dot_* are time derivatives (Euler-angle rates)"})
    from hydrohex.exports import write_netcdf

    write_netcdf(ds, path)
