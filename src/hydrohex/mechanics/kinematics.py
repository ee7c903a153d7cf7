"""Hexapod kinematics (Python layer): inverse and forward kinematics, Jacobian, limits.

Conventions as in :mod:`hydrohex.mechanics.kernels`: x forward, y right, z down; pose
``[x, y, z, roll, pitch, yaw]``; ``s = [ċ, ω]`` with ω in the base frame.
"""

from __future__ import annotations

import math
import reprlib
from typing import NamedTuple

import numpy as np
from numba import njit

from hydrohex.mechanics import kernels as k
from hydrohex.mechanics.kernels import MechParams


class ForwardKinematicsError(RuntimeError):
    """The Newton-Raphson forward kinematics did not converge."""


class TrajectoryError(ValueError):
    """A trajectory leaves the stroke, velocity or singularity limits (names leg and time)."""


class LegGeometry(NamedTuple):
    """Inverse kinematics at one pose (base frame)."""

    gimbal_offsets_m: np.ndarray  # (6, 3) q_i = T_ba p_i
    unit_vectors: np.ndarray  # (6, 3) l_i
    lengths_m: np.ndarray  # (6,) L_i


def _floats(name: str, value, expected: str) -> np.ndarray:
    """``value`` as a contiguous float array; anything numpy cannot read as one (a ragged
    list, a word) is named with the shape it must have."""
    try:
        return np.ascontiguousarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be {expected}, got {reprlib.repr(value)}") from None


def _pose(pose, name: str = "pose") -> np.ndarray:
    arr = _floats(name, pose, "6 finite numbers [x, y, z, roll, pitch, yaw]")
    if arr.shape != (6,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be 6 finite numbers [x, y, z, roll, pitch, yaw], got "
                         f"{reprlib.repr(pose)}")
    return arr


def _mech(mech) -> MechParams:
    if not isinstance(mech, MechParams):
        raise TypeError(f"mech must be the kernels' MechParams (from "
                        f"hydrohex.parameters.pack_mechanics), got {type(mech).__name__}")
    return mech


def _rows(name: str, value, n: int | None, what: str) -> np.ndarray:
    """An (N, 6) array of finite numbers (N = ``n`` when given), checked in Python so the
    compiled loop never reads past a row or types a 1-D array."""
    rows = "N" if n is None else str(n)
    expected = f"an array of shape ({rows}, 6): {what}, one row per sample"
    arr = _floats(name, value, expected)
    if arr.ndim != 2 or arr.shape[1] != 6 or (n is not None and arr.shape[0] != n):
        raise ValueError(f"{name} must be {expected}, got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr).all(axis=1))
    if bad.size:
        raise ValueError(f"{name} must be finite: row {bad[0]} is {arr[bad[0]].tolist()}")
    return arr


def inverse_kinematics(pose, mech: MechParams) -> LegGeometry:
    """Gimbal offsets, unit leg vectors and leg lengths at ``pose`` (eq. 3.23)."""
    rot, q, l, length = np.empty((3, 3)), np.empty((6, 3)), np.empty((6, 3)), np.empty(6)
    k.leg_geometry(_pose(pose), _mech(mech), rot, q, l, length)
    return LegGeometry(q, l, length)


def jacobian(pose, mech: MechParams) -> np.ndarray:
    """J_q,s of thesis eq. 5.2 (6×6): q̇ = J s with s = [ċ, ω]."""
    g = inverse_kinematics(pose, mech)
    jac = np.empty((6, 6))
    k.jacobian_from_geometry(g.gimbal_offsets_m, g.unit_vectors, jac)
    return jac


def euler_rate_matrix(pose) -> np.ndarray:
    """E(Φ) with ω = E Φ̇."""
    pose = _pose(pose)
    out = np.empty((3, 3))
    k.euler_rate_matrix(pose[4], pose[5], out)
    return out


@njit(cache=True)
def _joint_trajectory(poses, rates, accs, mech, s_out, sdot_out, q, qd, qdd):
    rot, qi, l = np.empty((3, 3)), np.empty((6, 3)), np.empty((6, 3))
    for n in range(poses.shape[0]):
        k.euler_rates_to_omega(poses[n], rates[n], accs[n], s_out[n], sdot_out[n])
        k.joint_motion(poses[n], s_out[n], sdot_out[n], mech, rot, qi, l, q[n], qd[n], qdd[n])


class JointTrajectory(NamedTuple):
    """A Cartesian trajectory and its joint-space image, sampled on ``time_s``."""

    time_s: np.ndarray  # (N,)
    pose: np.ndarray  # (N, 6) z
    velocity: np.ndarray  # (N, 6) s = [ċ, ω]
    acceleration: np.ndarray  # (N, 6) ṡ
    q: np.ndarray  # (N, 6) jack lengths (m)
    qd: np.ndarray  # (N, 6) jack velocities (m/s)
    qdd: np.ndarray  # (N, 6) jack accelerations (m/s²)


def joint_trajectory(time_s, poses, pose_rates, pose_accs, mech: MechParams) -> JointTrajectory:
    """Map pose, Euler-angle rates and their derivatives to s, ṡ, q, q̇, q̈ at every sample.

    ``time_s`` is (N,); ``poses``, ``pose_rates`` and ``pose_accs`` are (N, 6), finite.

    Raises
    ------
    ValueError
        An argument of another shape or with a non-finite value (naming it).
    """
    poses = _rows("poses", poses, None, "poses [x, y, z, roll, pitch, yaw] (m, rad)")
    n = poses.shape[0]
    rates = _rows("pose_rates", pose_rates, n, "pose rates (m/s, rad/s)")
    accs = _rows("pose_accs", pose_accs, n, "pose accelerations (m/s², rad/s²)")
    times = _floats("time_s", time_s, f"{n} times (s), one per pose")
    if times.shape != (n,) or not np.all(np.isfinite(times)):
        raise ValueError(f"time_s must be {n} finite times (s), one per pose, got shape "
                         f"{times.shape}" + ("" if times.shape != (n,) else " with a non-finite"
                                             " time"))
    _mech(mech)
    s, sdot = np.empty((n, 6)), np.empty((n, 6))
    q, qd, qdd = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 6))
    _joint_trajectory(poses, rates, accs, mech, s, sdot, q, qd, qdd)
    return JointTrajectory(times, poses, s, sdot, q, qd, qdd)


def forward_kinematics(lengths, mech: MechParams, guess=None, tol: float = 1e-11,
                       max_iter: int = 30) -> tuple[np.ndarray, int]:
    """Pose whose leg lengths are ``lengths`` (Newton-Raphson from ``guess``, default neutral).

    Returns the pose and the iterations used. Raises :class:`ForwardKinematicsError` when
    it does not converge to ``tol`` (m and rad) within ``max_iter`` iterations.
    """
    lengths = _floats("lengths", lengths, "6 positive finite leg lengths (m)")
    if lengths.shape != (6,) or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ValueError(f"lengths must be 6 positive finite numbers, got {lengths!r}")
    guess = np.zeros(6) if guess is None else _pose(guess, "guess")
    _tolerance(tol)
    if isinstance(max_iter, bool) or not isinstance(max_iter, int | np.integer) or max_iter < 1:
        raise ValueError(f"max_iter must be a positive integer, got {max_iter!r}")
    _mech(mech)
    pose = np.empty(6)
    its = k.forward_kinematics(lengths, guess, mech, max_iter, tol, pose)
    if its < 0:
        raise ForwardKinematicsError(
            f"forward kinematics did not converge to {tol:g} within {max_iter} iterations for "
            f"leg lengths {np.round(lengths, 6).tolist()} m from guess "
            f"{np.round(guess, 6).tolist()}: no pose has these lengths near the guess, or "
            "the pose is near a singularity")
    return pose, its


def _tolerance(tol) -> None:
    if isinstance(tol, bool) or not isinstance(tol, int | float) or not (
            math.isfinite(tol) and tol > 0):
        raise ValueError(f"tol must be a positive number (m and rad), got {tol!r}")


@njit(cache=True)
def _forward_kinematics_series(lengths, mech, tol, poses):
    guess = np.zeros(6)
    for n in range(lengths.shape[0]):
        if k.forward_kinematics(lengths[n], guess, mech, 30, tol, poses[n]) < 0:
            return n
        guess[:] = poses[n]
    return -1


def forward_kinematics_series(lengths, mech: MechParams, tol: float = 1e-10) -> np.ndarray:
    """Poses for a time series of leg lengths (N, 6), each solve warm-started from the
    previous."""
    lengths = _rows("lengths", lengths, None, "leg lengths (m)")
    if np.any(lengths <= 0):
        raise ValueError(f"lengths must be positive: row {int(np.argwhere(lengths <= 0)[0, 0])}"
                         " has a leg of zero or negative length")
    _tolerance(tol)
    _mech(mech)
    poses = np.empty((lengths.shape[0], 6))
    bad = _forward_kinematics_series(lengths, mech, tol, poses)
    if bad >= 0:
        raise ForwardKinematicsError(
            f"forward kinematics did not converge at sample {bad} "
            f"(leg lengths {np.round(lengths[bad], 6).tolist()} m)")
    return poses


def check_trajectory(traj: JointTrajectory, stroke, mech: MechParams,
                     max_condition: float = 1e3) -> None:
    """Refuse a trajectory outside the stroke, velocity or acceleration limits or near a
    singularity, naming the leg, the time and the limit.

    ``stroke`` is a :class:`hydrohex.parameters.Stroke`.
    """
    checks = (
        (traj.q < stroke.jack_length_min_m, traj.q, "below the minimum jack length",
         stroke.jack_length_min_m, "m"),
        (traj.q > stroke.jack_length_max_m, traj.q, "above the maximum jack length",
         stroke.jack_length_max_m, "m"),
        (np.abs(traj.qd) > stroke.jack_velocity_max_m_s, traj.qd, "faster than the limit",
         stroke.jack_velocity_max_m_s, "m/s"),
        (np.abs(traj.qdd) > stroke.jack_acceleration_max_m_s2, traj.qdd,
         "accelerates beyond the limit", stroke.jack_acceleration_max_m_s2, "m/s²"),
    )
    for mask, values, what, limit, unit in checks:
        if mask.any():
            n, leg = np.argwhere(mask)[0]
            raise TrajectoryError(
                f"trajectory refused: leg {leg + 1} at t = {traj.time_s[n]:.3f} s is {what} "
                f"({values[n, leg]:.4f} {unit}, limit {limit} {unit})")
    if not np.all(np.isfinite(traj.q)):
        n = int(np.argwhere(~np.isfinite(traj.q))[0, 0])
        raise TrajectoryError(f"trajectory refused: non-finite pose at t = {traj.time_s[n]:.3f} s")
    # singularity: condition number of J at a subsample of the poses
    step = max(1, len(traj.time_s) // 200)
    for n in range(0, len(traj.time_s), step):
        cond = np.linalg.cond(jacobian(traj.pose[n], mech))
        if cond > max_condition:
            raise TrajectoryError(
                f"trajectory refused: near-singular pose at t = {traj.time_s[n]:.3f} s "
                f"(Jacobian condition number {cond:.3g}, limit {max_condition:g})")


def random_workspace_poses(mech: MechParams, stroke, n: int, rng: np.random.Generator,
                           scale: float = 1.0) -> np.ndarray:
    """``n`` random poses whose leg lengths lie inside ``stroke`` (rejection sampling over a
    box around neutral: ±0.45 m in x and y, ±0.4 m in z, ±0.25 rad in roll and pitch,
    ±0.35 rad in yaw, times ``scale``)."""
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 0:
        raise ValueError(f"n must be a non-negative integer, got {n!r}")
    if not (isinstance(scale, int | float) and math.isfinite(scale) and scale > 0):
        raise ValueError(f"scale must be a positive number, got {scale!r}")
    box = scale * np.array([0.45, 0.45, 0.4, 0.25, 0.25, 0.35])
    out, tries = [], 0
    while len(out) < n:
        tries += 1
        if tries > 10_000 + 1_000 * n:  # the box far outside the workspace: say so
            raise ValueError(f"random_workspace_poses: {len(out)} of {n} poses inside the "
                             f"stroke after {tries - 1} draws (scale = {scale!r}); a smaller "
                             "scale samples the workspace")
        pose = rng.uniform(-box, box)
        lengths = inverse_kinematics(pose, mech).lengths_m
        if lengths.min() > stroke.jack_length_min_m and lengths.max() < stroke.jack_length_max_m:
            out.append(pose)
    return np.array(out)
