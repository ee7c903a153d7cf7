"""A run's platform and legs at chosen times: what the 3-D view draws.

:func:`read_result` opens a result file with one-line errors; :func:`platform_pose` is the
one place that reads a pose from a dataset (``pose``, or the split ``position`` +
``attitude``); :func:`build_scene` turns the pose at the frames' times into gimbal
points, leg axes and jack strokes by the inverse kinematics of the machine's geometry.

Frames as in ``reference/srs_facts.md``: base frame x forward, y right, z down; pose
``[x, y, z, roll, pitch, yaw]`` of the platform frame, whose origin is the centroid of
the upper gimbals. Everything here is in that frame and in SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from hydrohex.mechanics import kernels as k

DOFS = ("x", "y", "z", "roll", "pitch", "yaw")
_LENGTH_UNITS = {"m": 1.0, "meter": 1.0, "metre": 1.0, "meters": 1.0, "metres": 1.0,
                 "mm": 1e-3}
_ANGLE_UNITS = {"rad": 1.0, "radian": 1.0, "radians": 1.0, "degree": math.pi / 180,
                "degrees": math.pi / 180, "deg": math.pi / 180}
BARREL_STUB_M = 0.15
"""Rod visible at the shortest jack length: the drawn barrel is ``jack_length_min_m``
minus this (a drawing choice: the parameter sets give no barrel length)."""


def read_result(path: str | Path) -> tuple[xr.Dataset, Path]:
    """Open a run's result (a NetCDF file, or a folder holding ``run.nc``) into memory.

    Raises ``ValueError`` naming the file when it is missing, not NetCDF, or holds no
    platform pose."""
    path = Path(path)
    if path.is_dir():
        if not (path / "run.nc").is_file():
            raise ValueError(f"{path}: a folder without run.nc; give a run's result file")
        path = path / "run.nc"
    if not path.exists():
        raise ValueError(f"{path}: no such file")
    try:
        with xr.open_dataset(path) as ds:
            ds = ds.load()
    except Exception as exc:  # netCDF4, h5netcdf and scipy each raise their own
        raise ValueError(f"{path}: not a result file hydrohex can read ({type(exc).__name__}: "
                         f"{exc})") from None
    if platform_pose(ds) is None:
        raise ValueError(f"{path}: no platform pose in it (variable 'pose', or 'position' "
                         "and 'attitude'); give a hexapod run's result (hydrohex run writes "
                         "run.nc)")
    if "time" not in ds.coords or ds.sizes["time"] < 1:
        raise ValueError(f"{path}: no time coordinate")
    return ds, path


def platform_pose(ds: xr.Dataset, reference: bool = False) -> np.ndarray | None:
    """The platform pose (time × 6: x, y, z in m, roll, pitch, yaw in rad) of a result, or
    None when it has none.

    Reads ``pose`` (``pose_ref`` with ``reference``), time × dof; or the split form
    ``position`` (time × 3) with ``attitude`` (time × 3) (``position_ref``,
    ``attitude_ref``), converted from their ``units`` (m or mm; rad or degree). A second
    dimension labelled with the coordinates' names (x y z, roll pitch yaw) is read by its
    labels, otherwise in that order.
    """
    end = "_ref" if reference else ""
    if f"pose{end}" in ds:
        return _columns(ds[f"pose{end}"], DOFS, None)
    pos, att = ds.get(f"position{end}"), ds.get(f"attitude{end}")
    if pos is None or att is None:
        return None
    return np.column_stack([_columns(pos, DOFS[:3], _LENGTH_UNITS),
                            _columns(att, DOFS[3:], _ANGLE_UNITS)])


def _columns(var: xr.DataArray, names: tuple, units: dict | None) -> np.ndarray:
    """``var`` as a (time, len(names)) float array in SI units."""
    if var.ndim != 2 or "time" not in var.dims:
        raise ValueError(f"variable {var.name!r}: expected time × {len(names)}, got dims "
                         f"{var.dims}")
    other = next(d for d in var.dims if d != "time")
    var = var.transpose("time", other)
    if other in var.coords and {str(v) for v in var[other].values} >= set(names):
        var = var.sel({other: list(names)})
    if var.shape[1] != len(names):
        raise ValueError(f"variable {var.name!r}: {var.shape[1]} columns, expected "
                         f"{len(names)} ({', '.join(names)})")
    scale = 1.0
    if units is not None:
        unit = str(var.attrs.get("units", "")).strip()
        if unit not in units:
            raise ValueError(f"variable {var.name!r}: units {unit!r} not understood (one "
                             f"of {', '.join(units)})")
        scale = units[unit]
    return np.asarray(var.values, dtype=float) * scale


@dataclass(frozen=True)
class Scene:
    """The machine at each frame's time, in the base frame (m).

    ``upper`` (frames, 6, 3) are the upper gimbals, ``lower`` (6, 3) the lower ones,
    ``upper_local`` (6, 3) the upper ones in the platform frame,
    ``lengths`` (frames, 6) the jack lengths, ``rotation`` (frames, 3, 3) the platform's
    attitude (platform-frame vectors to the base frame: its columns are the platform's axes);
    the ``*_ref`` arrays the same for the reference pose (None when the result has
    none). ``pose`` and ``pose_ref`` are the poses themselves.
    """

    times_s: np.ndarray
    pose: np.ndarray
    upper: np.ndarray
    lower: np.ndarray
    upper_local: np.ndarray
    lengths: np.ndarray
    rotation: np.ndarray
    pose_ref: np.ndarray | None
    upper_ref: np.ndarray | None
    lengths_ref: np.ndarray | None
    jack_length_min_m: float
    jack_length_max_m: float
    buffer_length_m: float

    @property
    def barrel_length_m(self) -> float:
        return self.jack_length_min_m - BARREL_STUB_M

    @property
    def frames(self) -> int:
        return self.times_s.size

    def stroke_use(self, lengths: np.ndarray) -> np.ndarray:
        """Jack position from mid-stroke as a fraction of the half stroke: 0 mid-stroke,
        ±1 at the limits, beyond in the buffers."""
        mid = 0.5 * (self.jack_length_min_m + self.jack_length_max_m)
        return (lengths - mid) / (0.5 * (self.jack_length_max_m - self.jack_length_min_m))


def _interp(t: np.ndarray, times: np.ndarray, values: np.ndarray) -> np.ndarray:
    return np.column_stack([np.interp(t, times, values[:, j]) for j in range(values.shape[1])])


def _legs(poses: np.ndarray, mech) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Upper gimbals ``c + T_ba p_i`` (eq. 3.23), jack lengths and attitudes at ``poses``
    (the kernels' rotation; the rest in numpy, for thousands of poses at once)."""
    rotation = np.empty((len(poses), 3, 3))
    for n, pose in enumerate(poses):
        k.rotation_matrix(pose[3], pose[4], pose[5], rotation[n])
    upper = poses[:, None, :3] + np.einsum("nij,kj->nki", rotation, np.asarray(mech.upper))
    lengths = np.linalg.norm(upper - np.asarray(mech.lower), axis=-1)
    return upper, lengths, rotation


def build_scene(ds: xr.Dataset, machine, times_s: np.ndarray) -> Scene:
    """The machine (a :class:`~hydrohex.parameters.MachineParameters`) at ``times_s``,
    its pose interpolated linearly in the record."""
    from hydrohex.parameters import pack_mechanics

    mech = pack_mechanics(machine)
    t = np.asarray(ds.time.values, dtype=float)
    pose = _interp(times_s, t, platform_pose(ds))
    upper, lengths, rotation = _legs(pose, mech)
    ref = platform_pose(ds, reference=True)
    pose_ref = upper_ref = lengths_ref = None
    if ref is not None:
        pose_ref = _interp(times_s, t, ref)
        upper_ref, lengths_ref, _ = _legs(pose_ref, mech)
    s = machine.stroke
    return Scene(times_s, pose, upper, np.asarray(mech.lower, dtype=float),
                 np.asarray(mech.upper, dtype=float), lengths, rotation,
                 pose_ref, upper_ref, lengths_ref, s.jack_length_min_m, s.jack_length_max_m,
                 s.buffer_length_m)


def geometry_mismatch_m(ds: xr.Dataset, machine) -> float:
    """Largest difference between the result's jack lengths and those the machine's
    geometry gives at the result's poses (m; 0 when the result has no jack lengths): a
    check that the animation draws the machine that was run."""
    if "jack_length" not in ds:
        return 0.0
    from hydrohex.parameters import pack_mechanics

    t = ds.time.values
    rows = np.unique(np.linspace(0, t.size - 1, min(t.size, 50)).astype(int))
    _, lengths, _ = _legs(platform_pose(ds)[rows], pack_mechanics(machine))
    stored = ds.jack_length.transpose("time", ...).values[rows]
    return float(np.max(np.abs(lengths - stored)))


def record_times(ds: xr.Dataset, start_s: float | None, end_s: float | None,
                 most: int = 4000) -> np.ndarray:
    """The record's times from ``start_s`` to ``end_s`` (default: all), thinned evenly to
    at most ``most``."""
    t = np.asarray(ds.time.values, dtype=float)
    frame_times(ds, 1.0, 1.0, start_s, end_s)  # the same checks of the window
    lo = t[0] if start_s is None else start_s
    hi = t[-1] if end_s is None else end_s
    t = t[(t >= lo) & (t <= hi)]
    return t[np.unique(np.linspace(0, t.size - 1, min(t.size, most)).round().astype(int))]


def check_time(ds: xr.Dataset, name: str, value: float | None,
               default: float | None = None) -> float:
    """``value`` (s; None: ``default``), refused outside the record (one line); within one
    record step of its ends (``--end 22`` of a 22 s run recorded to 21.999 s) it is
    taken as the end."""
    t = ds.time.values
    value = default if value is None else float(value)
    step = float(t[1] - t[0]) if t.size > 1 else 0.0
    if not (math.isfinite(value) and t[0] - step <= value <= t[-1] + step):
        raise ValueError(f"{name} {value:g}: outside the record ({t[0]:g} … {t[-1]:g} s)")
    return min(max(value, float(t[0])), float(t[-1]))


def frame_times(ds: xr.Dataset, fps: float, speed: float, start_s: float | None,
                end_s: float | None) -> np.ndarray:
    """The simulated times of the frames: every ``speed / fps`` seconds of the run from
    ``start_s`` to ``end_s`` (default: the whole record)."""
    for name, value in (("--fps", fps), ("--speed", speed)):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{name} {value:g}: must be a positive number")
    start = check_time(ds, "--start", start_s, float(ds.time.values[0]))
    end = check_time(ds, "--end", end_s, float(ds.time.values[-1]))
    if end <= start:
        raise ValueError(f"--end {end:g} must be after --start {start:g}")
    step = speed / fps
    return start + step * np.arange(math.floor((end - start) / step + 1e-9) + 1)
