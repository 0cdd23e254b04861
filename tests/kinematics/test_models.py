"""Every registered model against Pinocchio (free-flyer from the same URDF, and from the kernel's own chain)
and central finite differences, at many random configurations."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from kin_reference import (
    N_CONFIGS,
    fd_jacobian,
    pinocchio_from_core,
    pinocchio_reference,
    random_zeta,
    zeta_dot_from_body_twist_matrix,
)

from aeroqp import models

TOL = 1e-9
FD_TOL = 1e-8


def _references(name: str, robot) -> list[tuple[pin.Model, list[str]]]:
    """(Pinocchio free-flyer model, frames to compare): from the kernel's chain (every frame) and, when the
    model module ships a URDF, from that URDF (the frames both name; the end effector at least)."""
    refs = [(pinocchio_from_core(robot.core_model), robot.frame_names)]
    mod = models.module(name)
    if hasattr(mod, "urdf"):
        pm = pin.buildModelFromXML(mod.urdf(), pin.JointModelFreeFlyer())
        common = [f for f in robot.frame_names if pm.existFrame(f)]
        assert robot.ee_frame in common
        refs.append((pm, common))
    return refs


def test_fk_and_jacobians_match_pinocchio(model_name):
    robot = models.load(model_name)
    refs = _references(model_name, robot)
    rng = np.random.default_rng(1)
    for _ in range(N_CONFIGS):
        zeta = random_zeta(robot, rng)
        M = zeta_dot_from_body_twist_matrix(zeta, robot.n_arm)
        for pm, frames in refs:
            for frame in frames:
                T = robot.frame_pose(zeta, frame)
                J = robot.jacobian(zeta, frame)
                J_bt = robot.jacobian_body_twist(zeta, frame)
                T_ref, J_bt_ref = pinocchio_reference(pm, zeta, frame)
                np.testing.assert_allclose(T, T_ref, atol=TOL, err_msg=frame)
                np.testing.assert_allclose(J_bt, J_bt_ref, atol=TOL, err_msg=frame)
                np.testing.assert_allclose(J, J_bt_ref @ M, atol=TOL, err_msg=frame)


def test_jacobian_matches_finite_differences(model_name):
    robot = models.load(model_name)
    rng = np.random.default_rng(2)
    for i in range(N_CONFIGS):
        zeta = random_zeta(robot, rng)
        frame = robot.frame_names[i % len(robot.frame_names)]
        np.testing.assert_allclose(
            robot.jacobian(zeta, frame), fd_jacobian(robot, zeta, frame), atol=FD_TOL, err_msg=frame
        )


def test_split_columns(model_name):
    robot = models.load(model_name)
    rng = np.random.default_rng(3)
    c, u = robot.actuated_indices, robot.unactuated_indices
    assert sorted([*c, *u]) == list(range(robot.n_dof))
    assert robot.n_actuated == len(c)
    for _ in range(10):
        zeta = random_zeta(robot, rng)
        J = robot.jacobian(zeta)
        J_c, J_u = robot.jacobian_split(zeta)
        np.testing.assert_array_equal(J_c, J[:, c])
        np.testing.assert_array_equal(J_u, J[:, u])
        # seed 000 eq 6: J zeta_dot = J_c zeta_c_dot + J_u zeta_u_dot
        zd = rng.normal(size=robot.n_dof)
        np.testing.assert_allclose(J @ zd, J_c @ zd[c] + J_u @ zd[u], atol=1e-12)


def test_body_twist_moves_the_frame_like_zeta_dot(model_name):
    """Integrating a body twist over a short step moves the frame as J_bt predicts (FD in time)."""
    robot = models.load(model_name)
    rng = np.random.default_rng(4)
    for _ in range(10):
        zeta = random_zeta(robot, rng)
        twist = rng.normal(size=robot.n_dof)
        M = zeta_dot_from_body_twist_matrix(zeta, robot.n_arm)
        zeta_dot = np.linalg.solve(M, twist)  # zeta_dot giving v_pin = twist
        h = 1e-6
        Tp, Tm = robot.ee_pose(zeta + h * zeta_dot), robot.ee_pose(zeta - h * zeta_dot)
        v = np.concatenate([(Tp[:3, 3] - Tm[:3, 3]) / (2 * h), pin.log3(Tp[:3, :3] @ Tm[:3, :3].T) / (2 * h)])
        np.testing.assert_allclose(robot.jacobian_body_twist(zeta) @ twist, v, atol=1e-7)


def test_model_description(model_name):
    robot = models.load(model_name)
    assert robot.n_dof == 6 + robot.n_arm
    assert robot.ee_frame in robot.frame_names
    assert robot.frame_names[0] == robot.vehicle_frame
    assert len(robot.joint_names) == robot.n_arm
    assert robot.lower.shape == robot.upper.shape == robot.velocity_limit.shape == (robot.n_arm,)
    assert np.all(robot.lower <= robot.upper) and np.all(robot.velocity_limit > 0)
    np.testing.assert_array_equal(robot.actuated_indices[:4], [0, 1, 2, 3])


def test_paper_dof_counts():
    g = models.load("girona500")
    assert (g.n_arm, g.n_actuated) == (4, 8)  # seed 002 Sec. V-A: 8 DOF (surge, sway, heave, yaw + 4 joints)
    np.testing.assert_array_equal(g.unactuated_indices, [4, 5])
    a = models.load("arcas")
    assert a.n_arm == 6  # seed 000 Sec. VII-A: 6-DOF arm
    assert "camera" in a.frame_names
    assert models.module("girona500").WORLD_FRAME == "NED" and models.module("girona500").GRAVITY[2] > 0
    assert models.module("arcas").GRAVITY[2] < 0


def test_registry_errors():
    from aeroqp.errors import UnknownNameError

    with pytest.raises(UnknownNameError, match="known"):
        models.load("no-such-robot")
    with pytest.raises(UnknownNameError, match="colour"):
        models.load("girona500", colour="red")
    assert models.load("girona500", actuated=("x", "y", "z", "yaw", "pitch", "roll")).n_actuated == 10
