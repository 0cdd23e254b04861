"""Models from DH tables (standard, modified, prismatic rows) and from URDF files: against an independent
NumPy product of the DH matrices, Pinocchio and finite differences."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from kin_reference import (
    fd_jacobian,
    pinocchio_from_core,
    pinocchio_reference,
    random_zeta,
    zeta_dot_from_body_twist_matrix,
)

from aeroqp import VehicleManipulator

DH = np.array(
    [
        [0.05, np.pi / 2, 0.10, 0.0],
        [0.25, 0.0, 0.0, np.pi / 2],
        [0.20, -np.pi / 2, 0.02, 0.0],
        [0.0, np.pi / 2, 0.15, -0.3],
        [0.07, 0.0, 0.05, 0.0],
    ]
)
T_VEHICLE_BASE = pin.SE3(pin.rpy.rpyToMatrix(np.pi, 0.1, 0.2), np.array([0.1, -0.05, -0.2])).homogeneous
T_FLANGE_EE = pin.SE3(pin.rpy.rpyToMatrix(0.0, np.pi / 2, 0.0), np.array([0.0, 0.0, 0.09])).homogeneous


def _rx(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rz(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])


def _t(x, y, z):
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _dh_chain(dh, types, q, convention):
    """T_base_link_i for every row, straight from the DH definitions."""
    T, out = np.eye(4), []
    for (a, alpha, d, theta), kind, qi in zip(dh, types, q, strict=True):
        th, dd = (theta + qi, d) if kind == "R" else (theta, d + qi)
        if convention == "standard":
            T = T @ _rz(th) @ _t(0, 0, dd) @ _t(a, 0, 0) @ _rx(alpha)
        else:
            T = T @ _rx(alpha) @ _t(a, 0, 0) @ _rz(th) @ _t(0, 0, dd)
        out.append(T)
    return out


def _vehicle(zeta):
    T = np.eye(4)
    T[:3, :3] = pin.rpy.rpyToMatrix(zeta[5], zeta[4], zeta[3])
    T[:3, 3] = zeta[:3]
    return T


@pytest.mark.parametrize("convention", ["standard", "modified"])
@pytest.mark.parametrize("types", ["RRRRR", "RPRRP"])
def test_dh_model(convention, types):
    lower = np.array([-2.0, -0.1, -2.0, -2.0, -0.1])
    upper = -lower
    robot = VehicleManipulator.from_dh(
        DH,
        convention=convention,
        joint_types=list(types),
        T_vehicle_base=T_VEHICLE_BASE,
        T_flange_ee=T_FLANGE_EE,
        lower=lower,
        upper=upper,
        velocity_limit=np.full(5, 1.5),
        actuated=("x", "y", "z", "yaw", "roll"),
    )
    assert robot.frame_names == ["vehicle", "base", "link1", "link2", "link3", "link4", "link5", "ee"]
    assert robot.joint_names == [f"joint{i}" for i in range(1, 6)]
    np.testing.assert_array_equal(robot.unactuated_indices, [4])
    pm = pinocchio_from_core(robot.core_model)
    rng = np.random.default_rng(5)
    for _ in range(100):
        zeta = random_zeta(robot, rng)
        T_world_base = _vehicle(zeta) @ T_VEHICLE_BASE
        links = _dh_chain(DH, types, zeta[6:], convention)
        np.testing.assert_allclose(robot.frame_pose(zeta, "base"), T_world_base, atol=1e-12)
        for i, T_base_link in enumerate(links):
            np.testing.assert_allclose(robot.frame_pose(zeta, f"link{i + 1}"), T_world_base @ T_base_link, atol=1e-12)
        np.testing.assert_allclose(robot.ee_pose(zeta), T_world_base @ links[-1] @ T_FLANGE_EE, atol=1e-12)
        _, J_bt_ref = pinocchio_reference(pm, zeta, "ee")
        np.testing.assert_allclose(robot.jacobian_body_twist(zeta), J_bt_ref, atol=1e-10)
        M = zeta_dot_from_body_twist_matrix(zeta, robot.n_arm)
        np.testing.assert_allclose(robot.jacobian(zeta), J_bt_ref @ M, atol=1e-10)
    for _ in range(20):
        zeta = random_zeta(robot, rng)
        np.testing.assert_allclose(robot.jacobian(zeta), fd_jacobian(robot, zeta, "ee"), atol=1e-8)


def test_dh_names_limits_and_extra_frames():
    robot = VehicleManipulator.from_dh(
        DH[:2],
        joint_names=["a", "b"],
        lower=[-1, -2],
        upper=[1, np.inf],
        ee_frame="tool",
        extra_frames={"camera": ("tool", _t(0.0, 0.0, 0.1)), "marker": ("camera", _rz(0.5))},
    )
    assert robot.joint_names == ["a", "b"]
    np.testing.assert_array_equal(robot.upper, [1, np.inf])
    assert np.all(np.isinf(robot.velocity_limit))
    zeta = np.linspace(0.1, 0.8, 8)
    T_tool = robot.ee_pose(zeta)
    np.testing.assert_allclose(robot.frame_pose(zeta, "camera"), T_tool @ _t(0, 0, 0.1), atol=1e-12)
    np.testing.assert_allclose(robot.frame_pose(zeta, "marker"), T_tool @ _t(0, 0, 0.1) @ _rz(0.5), atol=1e-12)
    np.testing.assert_allclose(robot.jacobian(zeta, "marker"), fd_jacobian(robot, zeta, "marker"), atol=1e-8)


URDF_UNALIGNED = """<?xml version="1.0"?>
<robot name="test_arm">
  <link name="body"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="tip"/>
  <joint name="j1" type="revolute"><parent link="body"/><child link="l1"/>
    <origin xyz="0.1 0.2 -0.3" rpy="0.3 -0.2 1.0"/><axis xyz="0 1 1"/>
    <limit lower="-1" upper="1" velocity="2" effort="1"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="0.3 0 0" rpy="0 0.5 0"/><axis xyz="1 0 0"/></joint>
  <joint name="j3" type="prismatic"><parent link="l2"/><child link="l3"/>
    <origin xyz="0.0 0.1 0" rpy="0 0 0"/><axis xyz="0.6 0 0.8"/>
    <limit lower="0" upper="0.2" velocity="0.5" effort="1"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="l3"/><child link="tip"/>
    <origin xyz="0.05 0 0.02" rpy="0.1 0.2 0.3"/></joint>
</robot>
"""


def test_urdf_file_with_unaligned_continuous_and_prismatic_joints(tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(URDF_UNALIGNED)
    robot = VehicleManipulator.from_urdf(path, ee_frame="tip", actuated=("x", "y", "z"))
    assert robot.vehicle_frame == "body"
    assert robot.frame_names == ["body", "l1", "l2", "l3", "tip"]
    assert robot.joint_names == ["j1", "j2", "j3"]
    np.testing.assert_array_equal(robot.lower, [-1, -np.inf, 0])
    np.testing.assert_array_equal(robot.velocity_limit, [2, np.inf, 0.5])
    np.testing.assert_array_equal(robot.unactuated_indices, [3, 4, 5])
    pm = pin.buildModelFromUrdf(str(path), pin.JointModelFreeFlyer())
    rng = np.random.default_rng(6)
    for _ in range(100):
        zeta = random_zeta(robot, rng)
        for frame in robot.frame_names:
            T_ref, J_bt_ref = pinocchio_reference(pm, zeta, frame)
            np.testing.assert_allclose(robot.frame_pose(zeta, frame), T_ref, atol=1e-12)
            np.testing.assert_allclose(robot.jacobian_body_twist(zeta, frame), J_bt_ref, atol=1e-12)
    zeta = random_zeta(robot, rng)
    np.testing.assert_allclose(robot.jacobian(zeta), fd_jacobian(robot, zeta, "tip"), atol=1e-8)
