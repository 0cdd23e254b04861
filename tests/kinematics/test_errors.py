"""Bad inputs raise the typed errors of aeroqp.errors, naming the argument."""

from __future__ import annotations

import numpy as np
import pytest

from aeroqp import VehicleManipulator, models
from aeroqp.errors import BoundsError, ModelError, NonFiniteError, ShapeError, UnknownNameError

DH = np.array([[0.1, 0.0, 0.0, 0.0], [0.2, 0.0, 0.0, 0.0]])


@pytest.fixture
def robot():
    return models.load("girona500")


@pytest.mark.parametrize(
    "bad, error, match",
    [
        (np.zeros(9), ShapeError, "zeta"),
        (np.zeros((10, 1)), ShapeError, "zeta"),
        (np.full(10, np.nan), NonFiniteError, "zeta"),
        (np.r_[np.zeros(9), np.inf], NonFiniteError, "zeta"),
        (np.zeros(10, dtype=complex), ShapeError, "zeta"),
        (np.array(["a"] * 10), ShapeError, "zeta"),
        (np.zeros(10, dtype=bool), ShapeError, "zeta"),
        ([None] * 10, ShapeError, "zeta"),
    ],
)
def test_bad_zeta(robot, bad, error, match):
    for call in (
        robot.ee_pose,
        robot.jacobian,
        robot.jacobian_split,
        robot.jacobian_body_twist,
        robot.update,
    ):
        with pytest.raises(error, match=match):
            call(bad)


def test_integer_zeta_is_accepted(robot):
    np.testing.assert_allclose(robot.ee_pose(np.zeros(10, dtype=int)), robot.ee_pose(np.zeros(10)))


def test_unknown_frames(robot):
    z = np.zeros(10)
    with pytest.raises(UnknownNameError, match="nope.*known frames.*vehicle"):
        robot.frame_pose(z, "nope")
    with pytest.raises(UnknownNameError, match="nope"):
        robot.jacobian(z, "nope")
    with pytest.raises(UnknownNameError, match="ee_frame"):
        models.load("girona500", ee_frame="nope")
    with pytest.raises(UnknownNameError, match="actuated"):
        models.load("girona500", actuated=("x", "surge"))
    with pytest.raises(ShapeError, match="actuated"):
        models.load("girona500", actuated="xyz")


def test_core_checks_sizes_and_frames(robot):
    from aeroqp import _core

    m, d = robot.core_model, robot.core_data
    with pytest.raises(ShapeError, match="zeta"):
        _core.forward_kinematics(m, d, np.zeros(3))
    with pytest.raises(ShapeError, match="J"):
        _core.frame_jacobian(m, d, 0, np.zeros((6, 9), order="F"))
    with pytest.raises(UnknownNameError, match="frame"):
        _core.frame_jacobian(m, d, 99, np.zeros((6, 10), order="F"))
    with pytest.raises(ShapeError, match="J: expected a float64 Fortran-ordered"):  # no silent copy
        _core.frame_jacobian(m, d, 0, np.zeros((6, 10)))
    with pytest.raises(ShapeError, match="J: expected a writable"):
        _core.frame_jacobian(m, d, 0, np.zeros(60, order="F"))
    with pytest.raises(ShapeError, match="zeta: expected a float64"):
        _core.forward_kinematics(m, d, "abc")
    with pytest.raises(ShapeError, match="zeta: expected a 1-D"):
        _core.forward_kinematics(m, d, np.zeros((10, 1)))
    _core.forward_kinematics(m, d, list(range(10)))  # converted once, like any input array
    np.testing.assert_array_equal(d.zeta, np.arange(10.0))
    other = models.load("arcas")
    with pytest.raises(ShapeError, match="data"):
        _core.forward_kinematics(m, other.core_data, np.zeros(10))
    with pytest.raises(ShapeError, match="J_c"):
        _core.split_columns(m, np.zeros((6, 10)), np.zeros((6, 7), order="F"), np.zeros((6, 2), order="F"))


def test_bad_dh():
    with pytest.raises(ShapeError, match="dh"):
        VehicleManipulator.from_dh(np.zeros((2, 3)))
    with pytest.raises(NonFiniteError, match="dh"):
        VehicleManipulator.from_dh(np.full((2, 4), np.nan))
    with pytest.raises(ModelError, match="dh"):
        VehicleManipulator.from_dh(np.zeros((0, 4)))
    with pytest.raises(UnknownNameError, match="convention"):
        VehicleManipulator.from_dh(DH, convention="craig")
    with pytest.raises(UnknownNameError, match="joint_types"):
        VehicleManipulator.from_dh(DH, joint_types=["R", "X"])
    with pytest.raises(ShapeError, match="joint_types"):
        VehicleManipulator.from_dh(DH, joint_types=["R"])
    with pytest.raises(ShapeError, match="lower"):
        VehicleManipulator.from_dh(DH, lower=[0.0])
    with pytest.raises(NonFiniteError, match="upper"):
        VehicleManipulator.from_dh(DH, upper=[np.nan, 1.0])
    with pytest.raises(BoundsError, match="joint1"):
        VehicleManipulator.from_dh(DH, lower=[1.0, 0.0], upper=[0.0, 1.0])
    with pytest.raises(BoundsError, match="velocity_limit"):
        VehicleManipulator.from_dh(DH, velocity_limit=[0.0, 1.0])
    with pytest.raises(ModelError, match="T_vehicle_base"):
        VehicleManipulator.from_dh(DH, T_vehicle_base=np.diag([2.0, 1.0, 1.0, 1.0]))
    with pytest.raises(ShapeError, match="T_flange_ee"):
        VehicleManipulator.from_dh(DH, T_flange_ee=np.eye(3))
    with pytest.raises(ModelError, match="duplicate"):
        VehicleManipulator.from_dh(DH, joint_names=["a", "a"])
    with pytest.raises(ModelError, match="duplicate"):
        VehicleManipulator.from_dh(DH, ee_frame="link2")
    with pytest.raises(UnknownNameError, match="parent frame"):
        VehicleManipulator.from_dh(DH, extra_frames={"cam": ("nope", np.eye(4))})


def test_bad_urdf(tmp_path):
    with pytest.raises(ModelError, match="xml"):
        VehicleManipulator.from_urdf_string("<robot")
    with pytest.raises(ModelError, match="xml"):
        VehicleManipulator.from_urdf_string(b"<robot/>")
    with pytest.raises(ModelError, match="path"):
        VehicleManipulator.from_urdf(tmp_path / "missing.urdf")
    branching = """<robot name="b"><link name="v"/><link name="a"/><link name="b"/>
      <joint name="ja" type="revolute"><parent link="v"/><child link="a"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
      <joint name="jb" type="revolute"><parent link="v"/><child link="b"/><axis xyz="0 0 1"/>
        <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>"""
    with pytest.raises(ModelError, match="serial"):
        VehicleManipulator.from_urdf_string(branching, ee_frame="b")
    planar = """<robot name="p"><link name="v"/><link name="a"/>
      <joint name="jp" type="planar"><parent link="v"/><child link="a"/><axis xyz="0 0 1"/></joint></robot>"""
    with pytest.raises(ModelError, match="unsupported"):
        VehicleManipulator.from_urdf_string(planar, ee_frame="a")
