"""Reference trajectories given by samples (a recorded or generated motion).

A :class:`SampledTrajectory` interpolates samples of the pose ``[x, y, z, roll, pitch,
yaw]`` (m, rad; x forward, y right, z down; ZYX Euler angles, as in
:mod:`hydrohex.trajectories`) taken at strictly increasing times, and returns what every
trajectory returns: the pose, its time derivative (Euler-angle *rates*, not the angular
velocity ω) and its second time derivative. The three come from one interpolant, so the
rate is exactly the derivative of the pose and the acceleration that of the rate:

* **pose only** -- a cubic spline through the poses (scipy ``CubicSpline``, not-a-knot
  ends): C², the acceleration continuous and piecewise linear. For a motion with four
  bounded derivatives, sampled every ``h`` seconds, the error is, away from the first and
  last few samples (the spline's slopes are superconvergent at the samples on an even
  grid, so the error is that of cubic Hermite interpolation to leading order)::

      pose - f     = -h^4 f''''/24 u^2 (1 - u)^2                 (<= h^4 |f''''| / 384)
      rate - f'    = -h^3 f''''/24 2u (1 - u)(1 - 2u)            (<= h^3 |f''''| / 125)
      acc  - f''   = -h^2 f''''/24 (2 - 12u + 12u^2)             (<= h^2 |f''''| / 12)

  with ``u`` the fraction of the sample interval; e.g. the 5 s, 0.2 m heave of profile 1
  sampled at 100 Hz: 1.3e-11 m, 4e-9 m/s and 4e-6 m/s² (checked in
  ``tests/test_trajectories_sampled.py``). The estimate needs a bounded fourth derivative;
  over the whole of profile 1, the jerk jumps of its C² ramp included, the acceleration
  error is 1.6e-5 m/s² at most at 100 Hz and 1.6e-7 m/s² at 1 kHz (at the ramp).
  Interpolation does not filter: white noise of standard deviation σ on the samples
  becomes about 1.6 σ/h on the rate and 4-6 σ/h² on the acceleration (0.1 mm at 100 Hz:
  ~6 m/s²), so smooth a noisy recording (zero-phase) before, or give its rates and
  accelerations.
* **pose and rates** -- a quintic Hermite interpolant through the poses and the rates, its
  accelerations at the samples taken from a cubic spline through the rates: C², the given
  poses and rates matched exactly.
* **pose, rates and accelerations** -- the quintic Hermite interpolant of all three: C²,
  all matched exactly; error ``h^(6-k) |f^(6)| |d^k/du^k u^3 (u - 1)^3| / 720`` in the k-th
  derivative.

Outside the sampled times the trajectory **holds** the first or last pose with zero rate
and acceleration. If the samples do not start and end at rest, the reference velocity
steps to zero there: let a motion file start and end at rest, or run no longer than its
``duration_s`` (the last sample time, the default duration of a run). The simulation
starts at t = 0, so the first sample time must not be negative.

Given rates are checked for gross consistency with the poses (and accelerations with the
rates): their running integral must follow the change of the poses within half the larger
of the two (or 1e-3 m or rad), which catches a wrong unit (deg/s for rad/s, mm/s for m/s)
or sign, not a small mismatch such as the angular velocity given for the Euler-angle rates
at small angles.

Malformed samples raise :class:`TrajectoryDataError` (a
:class:`hydrohex.mechanics.TrajectoryError`), one line naming the source, the column (in
the file naming scheme of :mod:`hydrohex.trajectory_files`: ``z_m``, ``roll_dot_rad_s``,
...), the row (counted from 0) and what is wrong.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import CubicSpline, PPoly

from hydrohex.mechanics import TrajectoryError
from hydrohex.trajectories import Trajectory, Triple, _time_array

__all__ = ["SampledTrajectory", "TrajectoryDataError", "sampled_trajectory"]

DOFS = ("x", "y", "z", "roll", "pitch", "yaw")
ANGLE_LIMIT_RAD = 0.5 * math.pi  # ±90°: pitch = ±90° is the ZYX singularity
MIN_SAMPLES = 4
# gross consistency of given rates with the poses (and accelerations with the rates):
# refused if the integral differs from the change by more than this fraction of the larger
# and by more than the floor (m or rad; m/s or rad/s) -- catches unit and sign errors
CONSISTENCY_FRACTION = 0.5
CONSISTENCY_FLOOR = 1e-3


class TrajectoryDataError(TrajectoryError):
    """Malformed trajectory samples or file: names the source, the column and the row."""


def default_labels() -> dict:
    """Column labels of the file scheme in SI units: ``{(order, dof): name}`` and "time"."""
    units = (("m", "m_s", "m_s2"),) * 3 + (("rad", "rad_s", "rad_s2"),) * 3
    labels = {"time": ("t_s", 1.0)}
    for j, dof in enumerate(DOFS):
        for order, suffix in enumerate(("", "_dot", "_ddot")):
            labels[order, j] = (f"{dof}{suffix}_{units[j][order]}", 1.0)
    return labels


@dataclass(frozen=True, kw_only=True, eq=False)
class SampledTrajectory(Trajectory):
    """A trajectory interpolating pose samples (and optionally their derivatives).

    Build it with :func:`sampled_trajectory` or
    :func:`hydrohex.trajectory_files.load_trajectory`; the interpolation and its accuracy
    are described in :mod:`hydrohex.sampled_trajectories`.

    Attributes
    ----------
    time_s : ndarray, shape (N,)
        Sample times (s), strictly increasing, the first >= 0.
    pose : ndarray, shape (N, 6)
        Poses ``[x, y, z, roll, pitch, yaw]`` (m, rad).
    pose_rate, pose_acc : ndarray, shape (N, 6), or None
        Given pose rates (m/s, Euler-angle rates in rad/s) and accelerations (m/s², rad/s²);
        None where they are interpolated from the poses.
    source : str
        Where the samples came from (a file), for messages.
    """

    time_s: np.ndarray = field(repr=False)
    pose: np.ndarray = field(repr=False)
    pose_rate: np.ndarray | None = field(default=None, repr=False)
    pose_acc: np.ndarray | None = field(default=None, repr=False)
    source: str = ""
    _interpolant: PPoly = field(init=False, repr=False)

    def __post_init__(self) -> None:
        where = self.source or f"sampled trajectory {self.name!r}"
        t, pose, rate, acc = _checked(where, self.time_s, self.pose, self.pose_rate,
                                      self.pose_acc, default_labels())
        for name, value in (("time_s", t), ("pose", pose), ("pose_rate", rate),
                            ("pose_acc", acc)):
            object.__setattr__(self, name, value)
        duration = self.duration_s
        if not (isinstance(duration, int | float) and math.isfinite(duration) and duration > 0):
            raise TrajectoryDataError(f"{where}: duration_s = {duration!r}: must be a positive "
                                      "number of seconds (the last sample time by default)")
        object.__setattr__(self, "duration_s", float(duration))
        object.__setattr__(self, "_interpolant", _interpolant(t, pose, rate, acc))

    @property
    def method(self) -> str:
        """The interpolation used (see the module docstring)."""
        if self.pose_rate is None:
            return "cubic spline of the poses"
        if self.pose_acc is None:
            return "quintic Hermite of the poses and rates"
        return "quintic Hermite of the poses, rates and accelerations"

    def evaluate(self, t) -> Triple:
        """Return pose, pose rate and pose acceleration at the times ``t``.

        Parameters
        ----------
        t : array_like
            Times (s), scalar or 1-D; outside the sampled times the first or last pose is
            held with zero rate and acceleration.

        Returns
        -------
        pose, pose_rate, pose_acc : ndarray
            Each of shape ``(len(t), 6)``; angles in rad, rates in rad/s (Euler-angle
            rates), accelerations in m/s^2 and rad/s^2.
        """
        t = _time_array(t)
        first, last = self.time_s[0], self.time_s[-1]
        inside = ((t >= first) & (t <= last))[:, None]
        clipped = np.clip(t, first, last)
        pp = self._interpolant
        pose = pp(clipped)
        return pose, np.where(inside, pp(clipped, 1), 0.0), np.where(inside, pp(clipped, 2),
                                                                      0.0)


def sampled_trajectory(time_s, pose, pose_rate=None, pose_acc=None, *,
                       name: str = "sampled", duration_s: float | None = None,
                       source: str = "") -> SampledTrajectory:
    """Build a :class:`SampledTrajectory` from arrays of samples.

    Parameters
    ----------
    time_s : array_like, shape (N,)
        Sample times (s): finite, strictly increasing, the first >= 0, N >= 4.
    pose : array_like, shape (N, 6)
        Poses ``[x, y, z, roll, pitch, yaw]`` (m, rad), angles within ±90°.
    pose_rate : array_like, shape (N, 6), optional
        Pose rates (m/s; Euler-angle rates in rad/s, not the angular velocity). Without
        them the rates and accelerations are those of a cubic spline through the poses.
    pose_acc : array_like, shape (N, 6), optional
        Pose accelerations (m/s², rad/s²); needs ``pose_rate``.
    name : str
        Name of the trajectory (a run's output folder is named after it).
    duration_s : float, optional
        Default run length (s); the last sample time if not given.
    source : str
        Where the samples came from, named in error messages.

    Returns
    -------
    SampledTrajectory

    Raises
    ------
    TrajectoryDataError
        If a sample is not finite, the times are not strictly increasing, an angle is
        beyond ±90°, a shape is wrong or given rates are grossly inconsistent with the
        poses (wrong unit or sign); the message names the column and the row.
    """
    if duration_s is None:  # the last sample time; malformed times are refused below
        t = np.asarray(time_s, dtype=float)
        duration_s = float(t[-1]) if t.ndim == 1 and t.size else math.nan
    return SampledTrajectory(name=name, duration_s=duration_s, time_s=time_s, pose=pose,
                             pose_rate=pose_rate, pose_acc=pose_acc, source=source)


# ---------------------------------------------------------------------------- checks

def _checked(where: str, time_s, pose, rate, acc, labels: dict):
    """Validated read-only float copies of the samples (see :func:`sampled_trajectory`).

    ``labels`` maps "time" and ``(order, dof)`` to ``(column name, scale)``, the scale
    being SI units per file unit (for messages in the file's own units).
    """
    t = _as_array(where, "time_s", time_s, 1)
    name = labels["time"][0]
    if t.size < MIN_SAMPLES:
        raise TrajectoryDataError(f"{where}: {name}: {t.size} samples; at least "
                                  f"{MIN_SAMPLES} are needed")
    _finite_column(where, name, t, t)
    steps = np.diff(t)
    if np.any(steps <= 0):
        k = int(np.argmax(steps <= 0)) + 1
        raise TrajectoryDataError(
            f"{where}: {name} is not strictly increasing at row {k} ({float(t[k])!r} s after "
            f"{float(t[k - 1])!r} s)")
    if t[0] < 0:
        raise TrajectoryDataError(f"{where}: {name} starts at {float(t[0])!r} s; the simulation "
                                  "starts at t = 0: shift the times to start at 0 or later")
    arrays = [t]
    for order, values in enumerate((pose, rate, acc)):
        if values is None:
            arrays.append(None)
            continue
        if order == 2 and rate is None:
            raise TrajectoryDataError(f"{where}: accelerations given without rates; give "
                                      "both or the rates only")
        arr = _as_array(where, ("pose", "pose_rate", "pose_acc")[order], values, 2,
                        (t.size, 6))
        for j in range(6):
            _finite_column(where, labels[order, j][0], arr[:, j], t)
        arrays.append(arr)
    _check_angles(where, arrays[1], t, labels)
    for order in (1, 2):
        if arrays[order + 1] is not None:
            _check_consistent(where, t, arrays[order], arrays[order + 1], order, labels)
    for arr in arrays:
        if arr is not None:
            arr.flags.writeable = False
    return tuple(arrays)


def _as_array(where: str, name: str, values, ndim: int, shape=None) -> np.ndarray:
    try:
        arr = np.array(values, dtype=float)
    except (TypeError, ValueError):
        raise TrajectoryDataError(f"{where}: {name} must be numbers") from None
    if arr.ndim != ndim or (shape is not None and arr.shape != shape):
        want = f"shape {shape}" if shape is not None else f"{ndim}-D"
        raise TrajectoryDataError(f"{where}: {name} has shape {arr.shape}; expected {want}")
    return arr


def _finite_column(where: str, name: str, values: np.ndarray, t: np.ndarray) -> None:
    bad = ~np.isfinite(values)
    if bad.any():
        k = int(np.argmax(bad))
        at = f" (t = {t[k]:.6g} s)" if math.isfinite(t[k]) and values is not t else ""
        what = "NaN" if math.isnan(values[k]) else "infinite"
        raise TrajectoryDataError(f"{where}: {name}: {what} at row {k}{at}")


def _check_angles(where: str, pose: np.ndarray, t: np.ndarray, labels: dict) -> None:
    for j in (3, 4, 5):
        beyond = np.abs(pose[:, j]) > ANGLE_LIMIT_RAD
        if beyond.any():
            k = int(np.argmax(beyond))
            name, scale = labels[0, j]
            value = pose[k, j] / scale
            hint = (f"; is it in degrees? then name the column {name[:-4]}_deg"
                    if name.endswith("_rad") else "")
            raise TrajectoryDataError(
                f"{where}: {name} = {value:.6g} at row {k} (t = {t[k]:.6g} s) is beyond "
                f"±90° ({math.degrees(pose[k, j]):.4g}°){hint}")


def _check_consistent(where: str, t, values, derivative, order: int, labels: dict) -> None:
    """Refuse a derivative whose integral grossly disagrees with the change of ``values``."""
    steps = 0.5 * np.diff(t)[:, None] * (derivative[1:] + derivative[:-1])
    integral = np.vstack([np.zeros((1, 6)), np.cumsum(steps, axis=0)])
    change = values - values[0]
    for j in range(6):
        mismatch = np.abs(integral[:, j] - change[:, j]).max()
        larger = max(np.abs(integral[:, j]).max(), np.abs(change[:, j]).max())
        if mismatch > CONSISTENCY_FRACTION * larger and mismatch > CONSISTENCY_FLOOR:
            k = int(np.argmax(np.abs(integral[:, j] - change[:, j])))
            name, given = labels[order, j][0], labels[order - 1, j][0]
            raise TrajectoryDataError(
                f"{where}: {name} is inconsistent with {given}: its integral reaches "
                f"{integral[k, j]:.4g} at row {k} (t = {t[k]:.6g} s) where {given} changed "
                f"by {change[k, j]:.4g} (SI units); wrong unit, sign or convention (Euler-angle "
                "rates, not the angular velocity)?")


# ---------------------------------------------------------------------------- interpolants

def _interpolant(t, pose, rate, acc) -> PPoly:
    """The C² piecewise polynomial of the samples (see the module docstring)."""
    if rate is None:
        return CubicSpline(t, pose, axis=0, bc_type="not-a-knot")
    if acc is None:
        acc = CubicSpline(t, rate, axis=0, bc_type="not-a-knot")(t, 1)
    return quintic_hermite(t, pose, rate, acc)


def quintic_hermite(t, p, v, a) -> PPoly:
    """Piecewise quintic matching values ``p``, slopes ``v`` and curvatures ``a`` at ``t``.

    On each interval ``[t_i, t_i + h]`` the polynomial is ``sum_k c_k (t - t_i)^k`` with
    ``c_0 = p_i``, ``c_1 = v_i``, ``c_2 = a_i / 2`` and c_3..c_5 from the conditions at the
    right end (the standard quintic Hermite coefficients). ``p, v, a`` have shape (N, ...).
    """
    h = np.diff(t).reshape((-1,) + (1,) * (p.ndim - 1))
    p0, p1, v0, v1, a0, a1 = p[:-1], p[1:], v[:-1], v[1:], a[:-1], a[1:]
    dp = p1 - p0
    c3 = (20 * dp - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h**2) / (2 * h**3)
    c4 = (-30 * dp + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h**2) / (2 * h**4)
    c5 = (12 * dp - 6 * (v1 + v0) * h - (a0 - a1) * h**2) / (2 * h**5)
    return PPoly(np.stack([c5, c4, c3, 0.5 * a0, v0, p0]), t)
