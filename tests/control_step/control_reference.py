"""The control step's hierarchy rebuilt by hand in NumPy: task rows from the Python kinematics API and an
independent quaternion error (scipy), limit bounds from their formula, solved with ``aq.HQP``."""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

import aeroqp as aq

START: dict[str, tuple[float, ...]] = {
    # Arm postures away from singularities and inside every joint range (chosen for these tests).
    "girona500": (0.1, 0.5, -0.9, 0.2),
    "arcas": (0.1, 0.6, -0.9, 0.1, 0.4, -0.1),
    "grasp_octocopter": (0.2, 0.7, -0.6, 0.1),
}


def start_zeta(robot: aq.VehicleManipulator, name: str, pitch: float = 0.0, roll: float = 0.0) -> np.ndarray:
    zeta = np.zeros(robot.n_dof)
    zeta[4], zeta[5] = pitch, roll
    zeta[6:] = START[name]
    return zeta


def pose_error(T_world_ee: np.ndarray, T_world_desired: np.ndarray) -> np.ndarray:
    """[p_d - p_E; vector part of the unit quaternion of R_d R_E^T with w >= 0] (seed 000 eq 15), (6,)."""
    x, y, z, w = Rotation.from_matrix(T_world_desired[:3, :3] @ T_world_ee[:3, :3].T).as_quat()
    eps = np.array([x, y, z]) * (1.0 if w >= 0.0 else -1.0)
    return np.concatenate([T_world_desired[:3, 3] - T_world_ee[:3, 3], eps])


def limit_bounds(q, q_min, q_max, v_max, gain):
    """clamp(gain (q_min - q), -v_max, v_max) <= v <= max(lower, min(v_max, gain (q_max - q)))."""
    with np.errstate(invalid="ignore"):
        lo = np.where(np.isinf(q_min), -np.inf, gain * (q_min - q))
        hi = np.where(np.isinf(q_max), np.inf, gain * (q_max - q))
    lo = np.clip(lo, -v_max, v_max)
    return lo, np.maximum(lo, np.minimum(v_max, hi))


def hand_built_hqp(
    robot: aq.VehicleManipulator,
    zeta: np.ndarray,
    T_world_desired: np.ndarray,
    gains: tuple[float, float, float],
    yaw_ref: float,
    posture_ref: np.ndarray,
    limits: tuple[np.ndarray, np.ndarray, np.ndarray, float],
    placement: str,
    rotation_scale: float = 1.0,
    twist: np.ndarray | None = None,
) -> aq.HQP:
    """limits (level 0 or variable bounds) > EE pose > vehicle yaw > arm posture, as aq.HQP over the actuated
    velocities with full-model rows (the HQP moves J_u zeta_u_dot to the right-hand side)."""
    g_ee, g_yaw, g_post = gains
    J = robot.jacobian(zeta)
    e = pose_error(robot.ee_pose(zeta), T_world_desired)
    scale = np.array([1.0, 1.0, 1.0, rotation_scale, rotation_scale, rotation_scale])
    b_ee = (np.zeros(6) if twist is None else twist) + g_ee * scale * e
    S_yaw = np.zeros((1, robot.n_dof))
    S_yaw[0, 3] = 1.0
    b_yaw = g_yaw * np.array([np.remainder(yaw_ref - zeta[3] + np.pi, 2 * np.pi) - np.pi])
    S_post = np.zeros((robot.n_arm, robot.n_dof))
    S_post[:, 6:] = np.eye(robot.n_arm)
    b_post = g_post * (posture_ref - zeta[6:])
    q_min, q_max, v_max, gain = limits
    lo, hi = limit_bounds(zeta[robot.actuated_indices], q_min, q_max, v_max, gain)
    n = robot.n_actuated
    h = aq.HQP(n, n_full=robot.n_dof, actuated=robot.actuated_indices)
    if placement == "bounds":
        h.set_bounds(lo, hi)
    else:
        h.add_level([aq.Inequality(np.eye(n), lo, hi)])
    h.add_level([aq.Equality(J, b_ee)])
    h.add_level([aq.Equality(S_yaw, b_yaw)])
    h.add_level([aq.Equality(S_post, b_post)])
    return h
