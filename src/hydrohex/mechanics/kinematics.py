"""Hexapod kinematics (Python layer): inverse and forward kinematics, Jacobian, limits.

Conventions as in :mod:`hydrohex.mechanics.kernels`: x forward, y right, z down; pose
``[x, y, z, roll, pitch, yaw]``; ``s = [ċ, ω]`` with ω in the base frame.
"""

from __future__ import annotations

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


def _pose(pose) -> np.ndarray:
    arr = np.ascontiguousarray(pose, dtype=float)
    if arr.shape != (6,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"pose must be 6 finite numbers [x, y, z, roll, pitch, yaw], got {pose!r}")
    return arr


def inverse_kinematics(pose, mech: MechParams) -> LegGeometry:
    """Gimbal offsets, unit leg vectors and leg lengths at ``pose`` (eq. 3.23)."""
    rot, q, l, length = np.empty((3, 3)), np.empty((6, 3)), np.empty((6, 3)), np.empty(6)
    k.leg_geometry(_pose(pose), mech, rot, q, l, length)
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
    """Map pose, Euler-angle rates and their derivatives to s, ṡ, q, q̇, q̈ at every sample."""
    poses = np.ascontiguousarray(poses, dtype=float)
    rates = np.ascontiguousarray(pose_rates, dtype=float)
    accs = np.ascontiguousarray(pose_accs, dtype=float)
    n = poses.shape[0]
    s, sdot = np.empty((n, 6)), np.empty((n, 6))
    q, qd, qdd = np.empty((n, 6)), np.empty((n, 6)), np.empty((n, 6))
    _joint_trajectory(poses, rates, accs, mech, s, sdot, q, qd, qdd)
    return JointTrajectory(np.asarray(time_s, dtype=float), poses, s, sdot, q, qd, qdd)


def forward_kinematics(lengths, mech: MechParams, guess=None, tol: float = 1e-11,
                       max_iter: int = 30) -> tuple[np.ndarray, int]:
    """Pose whose leg lengths are ``lengths`` (Newton-Raphson from ``guess``, default neutral).

    Returns the pose and the iterations used. Raises :class:`ForwardKinematicsError` when
    it does not converge to ``tol`` (m and rad) within ``max_iter`` iterations.
    """
    lengths = np.ascontiguousarray(lengths, dtype=float)
    if lengths.shape != (6,) or not np.all(np.isfinite(lengths)) or np.any(lengths <= 0):
        raise ValueError(f"lengths must be 6 positive finite numbers, got {lengths!r}")
    guess = np.zeros(6) if guess is None else _pose(guess)
    pose = np.empty(6)
    its = k.forward_kinematics(lengths, guess, mech, max_iter, tol, pose)
    if its < 0:
        raise ForwardKinematicsError(
            f"forward kinematics did not converge to {tol:g} within {max_iter} iterations for "
            f"leg lengths {np.round(lengths, 6).tolist()} m from guess "
            f"{np.round(guess, 6).tolist()}: no pose has these lengths near the guess, or "
            "the pose is near a singularity")
    return pose, its


@njit(cache=True)
def _forward_kinematics_series(lengths, mech, tol, poses):
    guess = np.zeros(6)
    for n in range(lengths.shape[0]):
        if k.forward_kinematics(lengths[n], guess, mech, 30, tol, poses[n]) < 0:
            return n
        guess[:] = poses[n]
    return -1


def forward_kinematics_series(lengths, mech: MechParams, tol: float = 1e-10) -> np.ndarray:
    """Poses for a time series of leg lengths, each solve warm-started from the previous."""
    lengths = np.ascontiguousarray(lengths, dtype=float)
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
    box = scale * np.array([0.45, 0.45, 0.4, 0.25, 0.25, 0.35])
    out = []
    while len(out) < n:
        pose = rng.uniform(-box, box)
        lengths = inverse_kinematics(pose, mech).lengths_m
        if lengths.min() > stroke.jack_length_min_m and lengths.max() < stroke.jack_length_max_m:
            out.append(pose)
    return np.array(out)
