"""References for the kinematics tests: Pinocchio free-flyer models, parametrisation changes, finite
differences. Imported by name (conftest.py puts this directory on sys.path)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from aeroqp import _core

N_CONFIGS = 100


def random_zeta(robot, rng: np.random.Generator) -> np.ndarray:
    """A random configuration: position in a 10 m box, any yaw, |pitch|, |roll| < 1.2 rad (away from the
    ZYX gimbal lock), arm joints inside their limits (clipped to +-pi where unbounded)."""
    lo = np.maximum(robot.lower, -np.pi)
    hi = np.minimum(robot.upper, np.pi)
    return np.concatenate(
        [
            rng.uniform(-5.0, 5.0, 3),
            [rng.uniform(-np.pi, np.pi)],
            rng.uniform(-1.2, 1.2, 2),
            rng.uniform(lo, hi),
        ]
    )


def zeta_to_pinocchio(zeta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(q_pin head [p, quaternion xyzw], R_world_vehicle) for a free-flyer model, from zeta's vehicle part."""
    yaw, pitch, roll = zeta[3:6]
    R = pin.rpy.rpyToMatrix(roll, pitch, yaw)
    quat = pin.Quaternion(R).coeffs()
    return np.concatenate([zeta[:3], quat]), R


def pinocchio_q(pm: pin.Model, zeta: np.ndarray) -> np.ndarray:
    """Pinocchio configuration of a free-flyer model (joint 1) at zeta; continuous joints as (cos, sin)."""
    head, _ = zeta_to_pinocchio(zeta)
    parts, k = [head], 6
    for j in range(2, pm.njoints):
        nq = pm.joints[j].nq
        parts.append([np.cos(zeta[k]), np.sin(zeta[k])] if nq == 2 else [zeta[k]])
        k += 1
    return np.concatenate(parts)


def zeta_dot_from_body_twist_matrix(zeta: np.ndarray, n_arm: int) -> np.ndarray:
    """M with v_pin = M zeta_dot: v_pin = [R^T p_dot, R^T omega, q_dot] and omega = J_rpy(world) rpy_dot.

    The Euler-rate map comes from Pinocchio (computeRpyJacobian), with its (roll, pitch, yaw) columns
    reordered to zeta's (yaw, pitch, roll).
    """
    yaw, pitch, roll = zeta[3:6]
    _, R = zeta_to_pinocchio(zeta)
    T_rpy = pin.rpy.computeRpyJacobian(np.array([roll, pitch, yaw]), pin.WORLD)
    T_ypr = T_rpy[:, ::-1]
    M = np.eye(6 + n_arm)
    M[:3, :3] = R.T
    M[3:6, 3:6] = R.T @ T_ypr
    return M


def pinocchio_from_core(core: _core.KinematicsModel) -> pin.Model:
    """A free-flyer Pinocchio model built from the kernel's own joint and frame specs (tests the kernel's
    FK and Jacobian algorithms for any model, however it was built)."""
    pm = pin.Model()
    root = pm.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
    pm.addFrame(pin.Frame(core.frame_names[0], root, 0, pin.SE3.Identity(), pin.FrameType.OP_FRAME))
    # Fixed joints carry no DOF: fold their placement into what follows.
    joint_map = {-1: (root, np.eye(4))}
    parent, T_offset = root, np.eye(4)
    for i in range(core.n_joints):
        spec = core.joint(i)
        T = T_offset @ spec.T_parent_joint
        if spec.type == _core.JointType.Fixed:
            T_offset = T
            joint_map[i] = (parent, T)
            continue
        axis = np.asarray(spec.axis, dtype=float)
        jm = (
            pin.JointModelRevoluteUnaligned(axis)
            if spec.type == _core.JointType.Revolute
            else pin.JointModelPrismaticUnaligned(axis)
        )
        parent = pm.addJoint(parent, jm, pin.SE3(T), spec.name)
        T_offset = np.eye(4)
        joint_map[i] = (parent, np.eye(4))
    for f in range(1, core.n_frames):
        pj, T_off = joint_map[core.frame_joint(f)]
        placement = pin.SE3(T_off @ core.frame_placement(f))
        pm.addFrame(pin.Frame(core.frame_names[f], pj, 0, placement, pin.FrameType.OP_FRAME))
    return pm


def pinocchio_reference(pm: pin.Model, zeta: np.ndarray, frame: str) -> tuple[np.ndarray, np.ndarray]:
    """(T_world_frame, J_world_frame w.r.t. the body twist [nu; q_dot]) from Pinocchio."""
    pd = pm.createData()
    q = pinocchio_q(pm, zeta)
    pin.computeJointJacobians(pm, pd, q)
    pin.updateFramePlacements(pm, pd)
    fid = pm.getFrameId(frame)
    J = pin.getFrameJacobian(pm, pd, fid, pin.LOCAL_WORLD_ALIGNED)
    return pd.oMf[fid].homogeneous, J


def fd_jacobian(robot, zeta: np.ndarray, frame: str, h: float = 1e-5) -> np.ndarray:
    """Central finite differences of the frame pose w.r.t. zeta: [dp; omega] columns (world)."""
    J = np.zeros((6, robot.n_dof))
    for k in range(robot.n_dof):
        dz = np.zeros(robot.n_dof)
        dz[k] = h
        Tp = robot.frame_pose(zeta + dz, frame)
        Tm = robot.frame_pose(zeta - dz, frame)
        J[:3, k] = (Tp[:3, 3] - Tm[:3, 3]) / (2 * h)
        J[3:, k] = pin.log3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)
    return J
