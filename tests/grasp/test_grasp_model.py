"""The seed 001 arm: numpy DH forward kinematics against Pinocchio on the generated URDF (same arm)."""

import numpy as np
import pinocchio as pin
import pytest

from aeroqp.errors import ModelError, NonFiniteError, ShapeError, UnknownNameError
from aeroqp.models import grasp_arm, grasp_octocopter

FRAMES = ("base", "link1", "link2", "link3", "ee")


@pytest.fixture(scope="module")
def pin_arm():
    model = pin.buildModelFromXML(grasp_octocopter.urdf())
    return model, model.createData()


def _random_q(n, seed=0):
    rng = np.random.default_rng(seed)
    return rng.uniform(grasp_octocopter.JOINT_LOWER, grasp_octocopter.JOINT_UPPER, (n, 4))


def test_urdf_joints_and_limits_match_the_table(pin_arm):
    model, _ = pin_arm
    assert model.nq == 4
    assert [model.names[i] for i in range(1, model.njoints)] == list(grasp_octocopter.JOINT_NAMES)
    np.testing.assert_allclose(model.lowerPositionLimit, grasp_octocopter.JOINT_LOWER)
    np.testing.assert_allclose(model.upperPositionLimit, grasp_octocopter.JOINT_UPPER)
    np.testing.assert_allclose(model.velocityLimit, grasp_octocopter.VELOCITY_LIMIT)


def test_dh_fk_equals_pinocchio_on_the_urdf(pin_arm):
    model, data = pin_arm
    qs = _random_q(200)
    T_vehicle_frames = grasp_octocopter.T_VEHICLE_BASE @ grasp_arm.fk_frames(qs)  # (200, 5, 4, 4)
    for q, T_expected in zip(qs, T_vehicle_frames, strict=True):
        pin.framesForwardKinematics(model, data, q)
        for k, name in enumerate(FRAMES):
            T_pin = data.oMf[model.getFrameId(name)].homogeneous
            np.testing.assert_allclose(T_pin, T_expected[k], atol=1e-12)


def test_body_positions_and_planar_closed_form_match_the_chain():
    qs = _random_q(300, seed=1)
    T_base_frames = grasp_arm.fk_frames(qs)
    np.testing.assert_allclose(
        grasp_arm.frame_positions_vehicle(qs), (grasp_octocopter.T_VEHICLE_BASE @ T_base_frames)[..., :3, 3]
    )
    np.testing.assert_allclose(grasp_arm.planar_points(qs[:, :3]), T_base_frames[..., :2, 3], atol=1e-15)
    np.testing.assert_allclose(T_base_frames[..., 2, 3], 0.0, atol=1e-15)  # eq 5: p_z = 0


def test_fk_of_table1_at_zero_is_the_stretched_arm():
    T = grasp_arm.ee_pose(np.zeros(4))
    # a1 + a2 + a3 along x0, d4 along z3 = -y0, gripper axis along -y0
    np.testing.assert_allclose(T[:3, 3], [0.179 + 0.110 + 0.013, -0.130, 0.0], atol=1e-15)
    np.testing.assert_allclose(T[:3, 2], [0.0, -1.0, 0.0], atol=1e-15)


def test_generated_urdf_follows_other_tables():
    dh = np.array([[0.2, 0.3, 0.05, 0.1], [0.1, -0.7, 0.02, -0.4], [0.05, 1.1, 0.0, 0.2], [0.0, 0.0, 0.1, 0.3]])
    model = pin.buildModelFromXML(grasp_octocopter.urdf(dh=dh))
    data = model.createData()
    for q in _random_q(50, seed=2):
        pin.framesForwardKinematics(model, data, q)
        T_pin = data.oMf[model.getFrameId("ee")].homogeneous
        expected = grasp_octocopter.T_VEHICLE_BASE @ grasp_arm.ee_pose(q, dh)
        np.testing.assert_allclose(T_pin, expected, atol=1e-12)


def test_bad_inputs_raise():
    with pytest.raises(ShapeError, match="q"):
        grasp_arm.fk_frames(np.zeros(3))
    with pytest.raises(NonFiniteError, match="q"):
        grasp_arm.ee_pose(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(UnknownNameError, match="wheelbase"):
        grasp_octocopter.build(wheelbase=1.0)
    with pytest.raises(ModelError, match="standard"):
        grasp_octocopter.build_from_urdf(convention="modified")


def _random_zeta(n, seed):
    rng = np.random.default_rng(seed)
    vehicle = np.column_stack(
        [rng.uniform(-2.0, 2.0, (n, 3)), rng.uniform(-np.pi, np.pi, n), rng.uniform(-0.5, 0.5, (n, 2))]
    )
    return np.column_stack([vehicle, _random_q(n, seed)])


def test_dh_and_urdf_forms_agree_on_every_shared_frame():
    dh_form, urdf_form = grasp_octocopter.build(), grasp_octocopter.build_from_urdf()
    shared = [f for f in dh_form.frame_names if f in urdf_form.frame_names]
    assert shared == ["vehicle", "base", "link1", "link2", "link3", "ee"]
    assert dh_form.dof_names == urdf_form.dof_names
    assert dh_form.n_dof == 10 and dh_form.n_actuated == 8
    np.testing.assert_array_equal(dh_form.actuated_indices, urdf_form.actuated_indices)
    for attr in ("lower", "upper", "velocity_limit"):
        np.testing.assert_allclose(getattr(dh_form, attr), getattr(urdf_form, attr))
    for zeta in _random_zeta(120, seed=3):
        np.testing.assert_allclose(dh_form.ee_pose(zeta), urdf_form.ee_pose(zeta), atol=1e-12)
        for frame in shared:
            np.testing.assert_allclose(
                dh_form.frame_pose(zeta, frame), urdf_form.frame_pose(zeta, frame), atol=1e-12
            )
            np.testing.assert_allclose(
                dh_form.jacobian(zeta, frame), urdf_form.jacobian(zeta, frame), atol=1e-12
            )


def test_vehicle_manipulator_arm_part_equals_the_numpy_chain():
    robot = grasp_octocopter.build()
    for zeta in _random_zeta(100, seed=4):
        T_world_vehicle = robot.frame_pose(zeta, "vehicle")
        T_vehicle_ee = grasp_octocopter.T_VEHICLE_BASE @ grasp_arm.ee_pose(zeta[6:])
        np.testing.assert_allclose(robot.ee_pose(zeta), T_world_vehicle @ T_vehicle_ee, atol=1e-12)
