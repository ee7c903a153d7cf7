"""Reference motion profiles of the SIMONA Research Simulator (SRS) experiments.

Every trajectory returns the pose ``z = [x, y, z, roll, pitch, yaw]`` of the platform
frame origin in the base frame (x forward, y right, z down; ZYX Euler angles,
``T = Rz(yaw) Ry(pitch) Rx(roll)``), its time derivative (Euler-angle *rates*, not the
angular velocity) and its second time derivative. All three are analytic; the neutral
pose is all zeros and heave up is negative z.

Profiles (thesis = Huang, TU Delft 2019):

* :func:`profile1` -- heave ``0.2 sin(0.4 pi t)`` m about neutral (§4.6.2, §5.5.3).
* :func:`profile2` -- 0.5 m radius horizontal circle, period 5 s (§3.4.2, §4.5),
  optionally with superimposed roll and pitch (§4.6.3).
* :func:`straight_line` -- Dasgupta's straight line with parabolic blends (§3.4.1).

The periodic profiles share the lead-in of §4.5: rest at neutral, a C2 (quintic
minimum-jerk) move to the manoeuvre's initial pose, a hold, and then the manoeuvre with a
C2 ramp of its phase rate, so that the pose acceleration has no jumps anywhere.

Sampled trajectories (a recorded or generated motion, interpolated C2) and their files
live in :mod:`hydrohex.sampled_trajectories` and :mod:`hydrohex.trajectory_files`; their
names are also importable from here: :class:`SampledTrajectory`,
:func:`sampled_trajectory`, :func:`load_trajectory`, :func:`save_trajectory`,
:class:`TrajectoryDataError`.
"""

from __future__ import annotations

import inspect
import math
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # imported on first use by __getattr__ below
    from hydrohex.sampled_trajectories import (
        SampledTrajectory,
        TrajectoryDataError,
        sampled_trajectory,
    )
    from hydrohex.trajectory_files import load_trajectory, save_trajectory

__all__ = [
    "PROFILES",
    "HoldTrajectory",
    "LSPBTrajectory",
    "SampledTrajectory",
    "SinusoidalTrajectory",
    "Trajectory",
    "TrajectoryDataError",
    "evaluate_checked",
    "hold",
    "load_trajectory",
    "make_trajectory",
    "profile1",
    "profile2",
    "profile2_roll_pitch",
    "sampled_trajectory",
    "save_trajectory",
    "straight_line",
]

_SAMPLED = {"SampledTrajectory": "sampled_trajectories", "TrajectoryDataError":
            "sampled_trajectories", "sampled_trajectory": "sampled_trajectories",
            "load_trajectory": "trajectory_files", "save_trajectory": "trajectory_files"}


def __getattr__(name: str):
    """The sampled-trajectory names, imported on first use (they need scipy and pandas)."""
    if name in _SAMPLED:
        import importlib

        return getattr(importlib.import_module(f"hydrohex.{_SAMPLED[name]}"), name)
    raise AttributeError(f"module 'hydrohex.trajectories' has no attribute {name!r}")

Vec6 = tuple[float, float, float, float, float, float]
Triple = tuple[np.ndarray, np.ndarray, np.ndarray]
_ZERO6: Vec6 = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0)


# ---------- argument checks
def _finite(name: str, value: float) -> float:
    """Return ``value`` as a float, or raise a ValueError naming it if it is not finite."""
    try:
        out = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a real number, got {value!r}") from None
    if not math.isfinite(out):
        raise ValueError(f"{name} must be finite, got {value!r}")
    return out


def _positive(name: str, value: float) -> float:
    """Return ``value`` if it is finite and > 0, else raise a ValueError naming it."""
    out = _finite(name, value)
    if out <= 0.0:
        raise ValueError(f"{name} must be > 0, got {value!r}")
    return out


def _nonnegative(name: str, value: float) -> float:
    """Return ``value`` if it is finite and >= 0, else raise a ValueError naming it."""
    out = _finite(name, value)
    if out < 0.0:
        raise ValueError(f"{name} must be >= 0, got {value!r}")
    return out


def _vec6(name: str, values) -> Vec6:
    """Return six finite floats as a tuple, or raise a ValueError naming the argument."""
    arr = np.asarray(values, dtype=float)
    if arr.shape != (6,):
        raise ValueError(f"{name} must have 6 components, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {arr.tolist()!r}")
    return tuple(float(v) for v in arr)  # type: ignore[return-value]


def _time_array(t) -> np.ndarray:
    """Return ``t`` as a finite 1-D float array."""
    arr = np.atleast_1d(np.asarray(t, dtype=float))
    if arr.ndim != 1:
        raise ValueError(f"t must be a scalar or 1-D array, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("t must be finite (found NaN or inf)")
    return arr


# ---------- smooth building blocks
def _quintic_blend(u: np.ndarray) -> Triple:
    """Minimum-jerk blend ``b(u) = 10u^3 - 15u^4 + 6u^5`` and its u-derivatives.

    ``u`` is clipped to [0, 1]; b' and b'' vanish at both ends, so the blend is C2.
    """
    u = np.clip(u, 0.0, 1.0)
    b = u**3 * (10.0 - 15.0 * u + 6.0 * u**2)
    db = 30.0 * u**2 * (1.0 - u) ** 2
    ddb = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u)
    return b, db, ddb


def _ramped_phase(tau: np.ndarray, rate: float, ramp_s: float) -> Triple:
    """Phase theta(tau) whose rate ramps C2-smoothly from 0 to ``rate`` over ``ramp_s``.

    theta_dot = rate * b(tau / ramp_s) with the quintic blend b, hence theta = 0 for
    tau <= 0, theta = rate * ramp_s * (2.5u^4 - 3u^5 + u^6) during the ramp and
    theta = rate * (tau - ramp_s / 2) afterwards. ``ramp_s = 0`` gives an abrupt start.
    """
    if ramp_s == 0.0:
        on = (tau >= 0.0).astype(float)
        return rate * np.maximum(tau, 0.0), rate * on, np.zeros_like(tau)
    u = np.clip(tau / ramp_s, 0.0, 1.0)
    in_ramp = rate * ramp_s * u**4 * (2.5 - 3.0 * u + u**2)
    theta = np.where(tau < ramp_s, in_ramp, rate * (tau - 0.5 * ramp_s))
    b, db, _ = _quintic_blend(u)
    return theta, rate * b, rate * db / ramp_s


# ---------- trajectory classes
_EVALUATE = ("evaluate(self, t) -> (pose, pose_rate, pose_acc), each of shape (len(t), 6): "
             "m and rad, their rates (Euler-angle rates), their second derivatives")


def _snake(name: str) -> str:
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "_", name).lower()


@dataclass(frozen=True, kw_only=True)
class Trajectory:
    """Base class of a platform reference trajectory.

    Attributes
    ----------
    name : str
        Registry name of the profile (default: the class name in snake case, e.g.
        ``"vertical_bounce"`` for ``VerticalBounce``).
    duration_s : float
        Sensible default end time of the manoeuvre (s).

    Your own trajectory is a subclass that is a frozen, keyword-only dataclass (as this
    class is) and defines :meth:`evaluate`::

        @dataclass(frozen=True, kw_only=True)
        class Bounce(Trajectory):
            height_m: float = 0.05
            duration_s: float = 4.0

            def evaluate(self, t):
                t = np.atleast_1d(np.asarray(t, dtype=float))
                ...
                return pose, pose_rate, pose_acc

    ``Bounce(height_m=0.1)`` then runs like any profile (``Scenario(trajectory=...)``). A
    subclass without ``evaluate``, without the decorator or given positional arguments is
    refused at once with what to do; :func:`evaluate_checked` refuses an ``evaluate`` that
    returns the wrong shapes or non-finite values before the run.
    """

    name: str = ""
    duration_s: float

    def __new__(cls, *args, **kwargs):
        if cls is Trajectory:
            raise TypeError("Trajectory is the base class of the trajectories: subclass it "
                            f"with {_EVALUATE} (docs/user_guide.md, 'Your own trajectory')")
        if cls.evaluate is Trajectory.evaluate:
            raise TypeError(f"{cls.__name__}: a Trajectory needs the method {_EVALUATE}")
        own = inspect.get_annotations(cls)
        if own and "__dataclass_fields__" not in vars(cls):
            raise TypeError(f"{cls.__name__}: decorate it with @dataclass(frozen=True, "
                            "kw_only=True), as Trajectory is, for its fields "
                            f"({', '.join(own)}) to be arguments")
        if args:
            raise TypeError(f"{cls.__name__}: give its settings by name, e.g. "
                            f"{cls.__name__}(duration_s=5.0) (a Trajectory is a keyword-only "
                            "dataclass)")
        return super().__new__(cls)

    def __post_init__(self) -> None:
        if not self.name:
            object.__setattr__(self, "name", _snake(type(self).__name__))
        object.__setattr__(self, "duration_s",
                           _positive(f"{self.name}: duration_s", self.duration_s))

    def evaluate(self, t) -> Triple:
        """Return pose, pose rate and pose acceleration at the times ``t``.

        Parameters
        ----------
        t : array_like
            Times (s), scalar or 1-D.

        Returns
        -------
        pose, pose_rate, pose_acc : ndarray
            Each of shape ``(len(t), 6)``; angles in rad, rates in rad/s (Euler-angle
            rates), accelerations in m/s^2 and rad/s^2.
        """
        raise NotImplementedError


def evaluate_checked(traj: Trajectory, t) -> Triple:
    """``traj.evaluate(t)``, refused in one line naming the trajectory unless it is three
    finite float arrays of shape ``(len(t), 6)`` (a user's trajectory, before the run)."""
    if not isinstance(traj, Trajectory):
        raise TypeError(f"trajectory = {traj!r}: must be a hydrohex.trajectories.Trajectory")
    t = _time_array(t)
    where = f"trajectory {traj.name!r} ({type(traj).__name__}.evaluate)"
    out = traj.evaluate(t)
    if not (isinstance(out, tuple | list) and len(out) == 3):
        raise ValueError(f"{where}: must return (pose, pose_rate, pose_acc), got "
                         f"{type(out).__name__}")
    arrays = []
    for what, value in zip(("pose", "pose_rate", "pose_acc"), out, strict=True):
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{where}: {what} is not an array of numbers") from None
        if arr.shape != (t.size, 6):
            raise ValueError(f"{where}: {what} has shape {arr.shape}, must be "
                             f"({t.size}, 6) for {t.size} times")
        bad = np.argwhere(~np.isfinite(arr))
        if bad.size:
            k, j = bad[0]
            raise ValueError(f"{where}: {what} is {arr[k, j]} at t = {t[k]:g} s "
                             f"({('x', 'y', 'z', 'roll', 'pitch', 'yaw')[j]})")
        arrays.append(arr)
    return tuple(arrays)


@dataclass(frozen=True, kw_only=True)
class SinusoidalTrajectory(Trajectory):
    """Per-coordinate sinusoids of one ramped phase, with the §4.5 lead-in.

    The manoeuvre is ``f_k(theta) = center_k + amplitude_k sin(harmonic_k theta + phase_k)``
    with the phase theta(t) of :func:`_ramped_phase` (nominal rate ``phase_rate_rad_s``,
    ramp ``ramp_s``, starting at ``start_s``); in the steady part
    ``theta = phase_rate_rad_s * (t - start_s - ramp_s / 2)``. With ``lead_in`` the pose is
    neutral until ``rest_until_s``, moves by a quintic blend to ``f(0)`` until
    ``move_until_s`` and holds there until ``start_s``. Derivatives follow by the chain
    rule: ``f' theta_dot`` and ``f'' theta_dot^2 + f' theta_ddot``.
    """

    amplitude: Vec6
    harmonic: Vec6
    phase_rad: Vec6
    center: Vec6 = _ZERO6
    phase_rate_rad_s: float
    start_s: float
    ramp_s: float
    lead_in: bool = True
    rest_until_s: float = 5.0
    move_until_s: float = 10.0

    @property
    def phase_offset_s(self) -> float:
        """Time at which the steady-state phase theta = rate * (t - offset) is zero (s)."""
        return self.start_s + 0.5 * self.ramp_s

    def initial_pose(self) -> np.ndarray:
        """Return the manoeuvre's initial pose ``f(theta = 0)``, shape (6,)."""
        return np.asarray(self.center) + np.asarray(self.amplitude) * np.sin(self.phase_rad)

    def evaluate(self, t) -> Triple:
        t = _time_array(t)
        theta, dtheta, ddtheta = _ramped_phase(t - self.start_s, self.phase_rate_rad_s,
                                               self.ramp_s)
        amp, n = np.asarray(self.amplitude), np.asarray(self.harmonic)
        arg = theta[:, None] * n + np.asarray(self.phase_rad)
        f = np.asarray(self.center) + amp * np.sin(arg)
        df = amp * n * np.cos(arg)
        ddf = -amp * n**2 * np.sin(arg)
        pose = f
        rate = df * dtheta[:, None]
        acc = ddf * dtheta[:, None] ** 2 + df * ddtheta[:, None]
        if self.lead_in:
            self._add_lead_in(t, pose, rate, acc)
        return pose, rate, acc

    def _add_lead_in(self, t, pose, rate, acc) -> None:
        """Add the neutral-to-initial blend ``(b(u) - 1) f(0)`` and its derivatives."""
        move_s = self.move_until_s - self.rest_until_s
        b, db, ddb = _quintic_blend((t - self.rest_until_s) / move_s)
        p0 = self.initial_pose()
        pose += (b - 1.0)[:, None] * p0
        rate += (db / move_s)[:, None] * p0
        acc += (ddb / move_s**2)[:, None] * p0


@dataclass(frozen=True, kw_only=True)
class LSPBTrajectory(Trajectory):
    """Linear segments with parabolic blends, each coordinate on its own (Dasgupta).

    Coordinate k accelerates at ``cruise_k / blend_k`` for ``blend_k`` seconds, cruises at
    ``cruise_k`` and decelerates symmetrically, reaching ``end_pose_k`` at
    ``start_s + total_s``; ``blend_k = total_s - |D_k| / cruise_k``. Before the start the
    pose holds ``start_pose``, after the end ``end_pose``. The acceleration jumps at the
    blend boundaries by construction.
    """

    start_pose: Vec6
    end_pose: Vec6
    cruise: Vec6
    blend_s: Vec6
    start_s: float
    total_s: float

    def evaluate(self, t) -> Triple:
        tau = _time_array(t)[:, None] - self.start_s
        q0, qf = np.asarray(self.start_pose), np.asarray(self.end_pose)
        sgn, v = np.sign(qf - q0), np.asarray(self.cruise)
        tb, T = np.asarray(self.blend_s), self.total_s
        a = np.divide(v, tb, out=np.zeros(6), where=tb > 0)
        tau = np.clip(tau, 0.0, T)
        rem = T - tau
        first, last = tau < tb, tau > T - tb
        dist = np.where(first, 0.5 * a * tau**2, v * (tau - 0.5 * tb))
        dist = np.where(last, np.abs(qf - q0) - 0.5 * a * rem**2, dist)
        speed = np.where(first, a * tau, np.where(last, a * rem, v))
        accel = np.where(first, a, np.where(last, -a, 0.0))
        inside = (tau > 0.0) & (tau < T)
        return q0 + sgn * dist, sgn * speed * inside, sgn * accel * inside


# ---------- factories
@dataclass(frozen=True, kw_only=True)
class HoldTrajectory(Trajectory):
    """The platform held still at ``pose`` (the calibration of thesis §5.5.2 holds neutral)."""

    pose: Vec6 = (0.0,) * 6

    def evaluate(self, t) -> Triple:
        t = _time_array(t)
        pose = np.tile(np.asarray(self.pose, dtype=float), (t.size, 1))
        return pose, np.zeros_like(pose), np.zeros_like(pose)


def hold(pose=(0.0,) * 6, duration_s: float = 5.0) -> HoldTrajectory:
    """Hold the platform still at ``pose`` (default neutral) for ``duration_s``."""
    return HoldTrajectory(name="hold", duration_s=_positive("duration_s", duration_s),
                          pose=_vec6("pose", pose))


def _lead_in_times(lead_in: bool, rest_until_s, move_until_s, start_s) -> tuple:
    """Validate the lead-in times; return (rest_until_s, move_until_s, start_s)."""
    rest = _nonnegative("rest_until_s", rest_until_s)
    move = _nonnegative("move_until_s", move_until_s)
    if not lead_in:
        start = 0.0 if start_s is None else _nonnegative("start_s", start_s)
        return 0.0, 0.0, start
    start = _nonnegative("start_s", 15.0 if start_s is None else start_s)
    if not move > rest:
        raise ValueError(f"move_until_s={move_until_s!r} must be > rest_until_s={rest_until_s!r}")
    if start < move:
        raise ValueError(f"start_s={start_s!r} must be >= move_until_s={move_until_s!r}")
    return rest, move, start


def _sinusoidal(name, amplitude, harmonic, phase_rad, period_s, n_cycles, ramp_s, lead_in,
                rest_until_s, move_until_s, start_s) -> SinusoidalTrajectory:
    """Validate the common arguments and build a :class:`SinusoidalTrajectory`."""
    period = _positive("period_s", period_s)
    cycles = _positive("n_cycles", n_cycles)
    ramp = _nonnegative("ramp_s", ramp_s)
    rest, move, start = _lead_in_times(bool(lead_in), rest_until_s, move_until_s, start_s)
    return SinusoidalTrajectory(
        name=name, duration_s=start + 0.5 * ramp + cycles * period,
        amplitude=_vec6("amplitude", amplitude), harmonic=_vec6("harmonic", harmonic),
        phase_rad=_vec6("phase_rad", phase_rad), phase_rate_rad_s=2.0 * math.pi / period,
        start_s=start, ramp_s=ramp, lead_in=bool(lead_in), rest_until_s=rest,
        move_until_s=move)


def profile1(amplitude_m: float = 0.2, period_s: float = 5.0, *, n_cycles: float = 4,
             ramp_s: float = 2.0, lead_in: bool = True, rest_until_s: float = 5.0,
             move_until_s: float = 10.0, start_s: float | None = None
             ) -> SinusoidalTrajectory:
    """Motion profile 1: heave ``z = A sin(2 pi t / P)`` about neutral (thesis §4.6.2).

    The thesis's ``z_d = 0.2 sin(0.4 pi t)`` m is the default (A = 0.2 m, P = 5 s). Its
    initial pose is neutral, so the lead-in move is trivial (but present). The phase is
    ``theta(t) = 2 pi / P * (t - t_off)`` after the ramp with
    ``t_off = start_s + ramp_s / 2`` (16 s by default), i.e. in the steady part
    ``z = A sin(2 pi (t - t_off) / P)``; see :attr:`SinusoidalTrajectory.phase_offset_s`.

    Parameters
    ----------
    amplitude_m : float
        Heave amplitude A (m), positive = first half-cycle downwards.
    period_s : float
        Period P (s).
    n_cycles : float
        Number of steady cycles included in ``duration_s``.
    ramp_s : float
        Duration of the C2 ramp of the phase rate (s); 0 = abrupt start.
    lead_in : bool
        Rest/move/hold before the manoeuvre; False starts it at ``start_s`` (default 0).
    rest_until_s, move_until_s : float
        End of the rest at neutral and end of the move to the initial pose (s).
    start_s : float or None
        Manoeuvre start (s); default 15 with lead-in, 0 without.

    Returns
    -------
    SinusoidalTrajectory
    """
    amp = _finite("amplitude_m", amplitude_m)
    return _sinusoidal("profile1", (0, 0, amp, 0, 0, 0), (0, 0, 1, 0, 0, 0), _ZERO6, period_s,
                       n_cycles, ramp_s, lead_in, rest_until_s, move_until_s, start_s)


def profile2(roll_pitch: bool = False, radius_m: float = 0.5, period_s: float = 5.0, *,
             tilt_rate_amplitude_deg_s: float = 10.0, tilt_period_s: float = 2.5,
             pitch_phase_rad: float = 0.0, n_cycles: float = 4, ramp_s: float = 2.0,
             lead_in: bool = True, rest_until_s: float = 5.0, move_until_s: float = 10.0,
             start_s: float | None = None) -> SinusoidalTrajectory:
    """Motion profile 2: horizontal circle, optionally with roll and pitch (§4.5, §4.6.3).

    With the phase theta(t) (steady part ``theta = 2 pi (t - t_off) / P``,
    ``t_off = start_s + ramp_s / 2``) the origin moves on ``x = R cos theta``,
    ``y = R sin theta`` (x forward, y right: clockwise seen from above), centred on
    neutral, so the initial pose is ``x = R`` and the lead-in moves the platform 0.5 m
    forward between 5 s and 10 s. With ``roll_pitch`` the tilt of period
    ``P_t = tilt_period_s`` is locked to the same phase (``P / P_t = 2`` by default):
    ``roll = a sin(k theta)``, ``pitch = a sin(k theta + pitch_phase_rad)``, k = P / P_t.

    "An amplitude of 10 deg/s" is read as the amplitude of the angle *rate*, so the angle
    amplitude is ``a = 10 deg/s / (2 pi / 2.5 s) = 3.979 deg``. Jack checks with the SRS
    geometry (neutral 2.7061 m, limits 2.131-3.281 m) for one steady circle (without
    tilt: max |L - L0| 0.267 m, per-jack range 0.463 m, speed 0.291 m/s):

    ============================  ===========  =================  ==========
    reading, roll/pitch phase     max |L-L0|   max per-jack range max speed
    ============================  ===========  =================  ==========
    rate 10 deg/s, in phase       0.353 m      0.627 m            0.621 m/s
    rate 10 deg/s, quadrature     0.285 m      0.565 m            0.532 m/s
    angle 10 deg, in phase        0.548 m      0.991 m            1.138 m/s
    angle 10 deg, quadrature      0.444 m      0.840 m            0.910 m/s
    ============================  ===========  =================  ==========

    The thesis's "0.7 m, about 60 % of the total safe stroke" (0.6 x 1.15 m = 0.69 m) is a
    jack *range*, not a distance from neutral (0.7 m from neutral is beyond the half
    stroke). The 10-degree angle reading needs 0.9-1.14 m/s, at or above the 1 m/s
    maximum jack velocity, against "0.7 m/s, 70 % of the maximum velocity", and uses
    73-86 % of the safe stroke; the rate reading gives 0.53-0.62 m/s and 49-55 %, the
    closer match, and is what the unit literally says. The in-phase default
    (``pitch_phase_rad = 0``, roll and pitch both ``a sin 2 theta``, i.e. a tilt about the
    horizontal forward-right diagonal) is the phase closest to the thesis's figures; pass
    ``pi / 2`` for the quadrature variant (pitch a cosine).

    Parameters
    ----------
    roll_pitch : bool
        Superimpose the periodic roll and pitch of §4.6.3.
    radius_m : float
        Circle radius R (m).
    period_s : float
        Circle period P (s).
    tilt_rate_amplitude_deg_s : float
        Amplitude of the roll and pitch *rates* (deg/s).
    tilt_period_s : float
        Period of roll and pitch (s).
    pitch_phase_rad : float
        Phase lead of pitch over roll (rad).
    n_cycles, ramp_s, lead_in, rest_until_s, move_until_s, start_s
        As in :func:`profile1`.

    Returns
    -------
    SinusoidalTrajectory
    """
    radius = _finite("radius_m", radius_m)
    period = _positive("period_s", period_s)
    tilt_period = _positive("tilt_period_s", tilt_period_s)
    rate_amp = math.radians(_finite("tilt_rate_amplitude_deg_s", tilt_rate_amplitude_deg_s))
    tilt = rate_amp * tilt_period / (2.0 * math.pi) if roll_pitch else 0.0
    k = period / tilt_period
    pitch_phase = _finite("pitch_phase_rad", pitch_phase_rad)
    return _sinusoidal(
        "profile2_roll_pitch" if roll_pitch else "profile2",
        (radius, radius, 0, tilt, tilt, 0), (1, 1, 0, k, k, 0),
        (math.pi / 2, 0, 0, 0, pitch_phase, 0), period, n_cycles, ramp_s, lead_in,
        rest_until_s, move_until_s, start_s)


def profile2_roll_pitch(**kwargs) -> SinusoidalTrajectory:
    """Motion profile 2 with roll and pitch (§4.6.3): ``profile2(roll_pitch=True, ...)``."""
    return profile2(roll_pitch=True, **kwargs)


profile2_roll_pitch.__signature__ = inspect.signature(profile2).replace(parameters=[
    p for name, p in inspect.signature(profile2).parameters.items() if name != "roll_pitch"])


def _blend_time(name: str, distance: float, cruise: float, total_s: float) -> float:
    """LSPB blend time ``t_b = T - D / V``; ValueError unless ``T / 2 <= D / V <= T``."""
    if distance == 0.0:
        return 0.0
    cruise_time = distance / cruise
    if cruise_time > total_s or cruise_time < 0.5 * total_s:
        raise ValueError(
            f"{name}: distance {distance:.6g} at cruise speed {cruise:.6g} needs "
            f"D/V = {cruise_time:.6g} s, infeasible for total_s = {total_s:.6g} s "
            f"(need total_s/2 <= D/V <= total_s)")
    return total_s - cruise_time


def straight_line(start_pose=(0, 0, 0.25, -0.2, 0, 0), end_pose=(0, 0, -0.25, 0.2, 0, 0),
                  total_s: float = 6.0, max_linear_speed: float = 0.14,
                  max_angular_speed: float = 0.08, *, start_s: float = 0.0,
                  hold_s: float = 1.0) -> LSPBTrajectory:
    """Dasgupta's straight line with parabolic blends (thesis §3.4.1), SRS workspace.

    Dasgupta & Mruthyunjaya's values in their z-up geometry are c0 = [0, 0, 3.0],
    Phi0 = [-0.2, 0, 0], cf = [0, 0, 3.5], Phif = [0.2, 0, 0], 6 s, V = 0.14 m/s,
    omega = 0.08 rad/s. Adapted to the SRS (z down, origin at neutral): the 0.5 m upward
    translation becomes heave from +0.25 m (down) to -0.25 m (up), centred on neutral,
    and roll goes from -0.2 to +0.2 rad; the 6 s, V and omega are kept. Each coordinate
    has its own blend ``t_b = T - D / V``: heave 6 - 0.5/0.14 = 2.4286 s, roll
    6 - 0.4/0.08 = 1 s. Every pose along it is inside the SRS jack limits
    (2.131-3.281 m; the lengths span 2.2496-3.1894 m), so nothing was shrunk. The
    platform starts *at* ``start_pose`` (no lead-in), as in the thesis.

    Parameters
    ----------
    start_pose, end_pose : array_like, shape (6,)
        Poses at ``start_s`` and ``start_s + total_s``.
    total_s : float
        Duration of the move T (s).
    max_linear_speed, max_angular_speed : float
        Cruise speeds of the translations (m/s) and of the Euler angles (rad/s).
    start_s : float
        Start time of the move (s).
    hold_s : float
        Time held at ``end_pose`` included in ``duration_s`` (s).

    Returns
    -------
    LSPBTrajectory

    Raises
    ------
    ValueError
        If a coordinate cannot reach its end in ``total_s`` at its cruise speed
        (``D / V > T``) or would never cruise (``D / V < T / 2``).
    """
    q0, qf = _vec6("start_pose", start_pose), _vec6("end_pose", end_pose)
    total = _positive("total_s", total_s)
    speeds = (_positive("max_linear_speed", max_linear_speed),) * 3 + (
        _positive("max_angular_speed", max_angular_speed),) * 3
    labels = ("x", "y", "z", "roll", "pitch", "yaw")
    blend = tuple(_blend_time(lab, abs(b - a), v, total)
                  for lab, a, b, v in zip(labels, q0, qf, speeds, strict=True))
    start = _nonnegative("start_s", start_s)
    return LSPBTrajectory(
        name="straight_line", duration_s=start + total + _nonnegative("hold_s", hold_s),
        start_pose=q0, end_pose=qf, cruise=speeds, blend_s=blend, start_s=start,
        total_s=total)


PROFILES: dict[str, Callable[..., Trajectory]] = {
    "hold": hold,
    "profile1": profile1,
    "profile2": profile2,
    "profile2_roll_pitch": profile2_roll_pitch,
    "straight_line": straight_line,
}


def make_trajectory(name: str, **kwargs) -> Trajectory:
    """Build the registered trajectory ``name`` with the factory's keyword arguments.

    Parameters
    ----------
    name : str
        One of the keys of :data:`PROFILES`.
    **kwargs
        Passed to the factory.

    Returns
    -------
    Trajectory

    Raises
    ------
    ValueError
        If ``name`` is not registered (the message lists the valid names).
    """
    try:
        factory = PROFILES[name]
    except (KeyError, TypeError):
        valid = ", ".join(sorted(PROFILES))
        raise ValueError(f"unknown trajectory name {name!r}; valid names: {valid}") from None
    _check_options(name, factory, kwargs)
    return factory(**kwargs)


def _check_options(name: str, factory, kwargs: dict) -> None:
    """Each option a parameter of the factory, of its default's kind (a bool for a switch,
    a finite number for a number): a text ``"false"`` is not a switch turned off."""
    params = inspect.signature(factory).parameters
    for key, value in kwargs.items():
        p = params.get(key)
        if p is None or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            valid = ", ".join(k for k, q in params.items()
                              if q.kind not in (q.VAR_POSITIONAL, q.VAR_KEYWORD))
            raise ValueError(f"{name}: unknown option {key!r}; valid: {valid}")
        default = p.default
        if isinstance(default, bool):
            ok, kind = isinstance(value, bool), "true or false"
        elif isinstance(default, int | float) or default is None:
            ok = (isinstance(value, int | float) and not isinstance(value, bool)
                  and math.isfinite(value)) or (default is None and value is None)
            kind = "a finite number"
        else:
            continue  # an option of another kind: the factory checks it
        if not ok:
            raise ValueError(f"{name}: {key} = {value!r}: must be {kind}")
