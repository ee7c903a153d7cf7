"""Hexapod mechanics: kinematics (inverse, Jacobian, forward) and Newton-Euler dynamics."""

from hydrohex.mechanics.dynamics import (
    DynamicsTerms,
    dynamics_terms,
    forward_dynamics,
    inverse_dynamics,
)
from hydrohex.mechanics.kernels import MechParams
from hydrohex.mechanics.kinematics import (
    ForwardKinematicsError,
    JointTrajectory,
    LegGeometry,
    TrajectoryError,
    check_trajectory,
    euler_rate_matrix,
    forward_kinematics,
    forward_kinematics_series,
    inverse_kinematics,
    jacobian,
    joint_trajectory,
    random_workspace_poses,
)

__all__ = [
    "DynamicsTerms",
    "ForwardKinematicsError",
    "JointTrajectory",
    "LegGeometry",
    "MechParams",
    "TrajectoryError",
    "check_trajectory",
    "dynamics_terms",
    "euler_rate_matrix",
    "forward_dynamics",
    "forward_kinematics",
    "forward_kinematics_series",
    "inverse_dynamics",
    "inverse_kinematics",
    "jacobian",
    "joint_trajectory",
    "random_workspace_poses",
]
