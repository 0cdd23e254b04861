"""Camera observation model (seed 001 eq 9), visual tracking PD (eq 18-19), trajectory compensation
(eq 20-22) and the time-differential filter (eq 23)."""

import numpy as np
import pytest

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError
from aeroqp.models import grasp_arm, grasp_octocopter
from aeroqp.vision.camera import PinholeCamera, PitchCameraRig, invert_pose, rot_y
from aeroqp.vision.compensation import TrajectoryCompensator, compensated_ee_pose
from aeroqp.vision.following import TimeDifferentialFilter
from aeroqp.vision.tracking import VisualTrackingPD

T_VB = grasp_octocopter.T_VEHICLE_BASE


def _random_pose(rng, scale=0.3):
    from scipy.spatial.transform import Rotation

    T = np.eye(4)
    T[:3, :3] = Rotation.from_rotvec(rng.normal(size=3)).as_matrix()
    T[:3, 3] = rng.normal(size=3) * scale
    return T


def test_observation_model_composes_the_three_transforms():
    rng = np.random.default_rng(0)
    rig = PitchCameraRig()
    for _ in range(20):
        tilt, T_c_a = rng.uniform(-1, 1), _random_pose(rng)
        R = np.eye(4)
        R[:3, :3] = rot_y(-tilt)
        expected = rig.T_vehicle_servo0 @ R @ rig.T_servo_camera @ T_c_a
        np.testing.assert_allclose(rig.T_vehicle_target(tilt, T_c_a), expected, atol=1e-15)
    # optical axis: forward at zero tilt, up for a positive tilt
    np.testing.assert_allclose(rig.T_vehicle_camera(0.0)[:3, 2], [1.0, 0.0, 0.0], atol=1e-15)
    assert rig.T_vehicle_camera(0.3)[2, 2] > 0.0
    np.testing.assert_allclose(invert_pose(rig.T_vehicle_camera(0.4)) @ rig.T_vehicle_camera(0.4), np.eye(4),
                               atol=1e-15)


def test_pinhole_projection():
    cam = PinholeCamera()
    uv, vis = cam.project(np.array([[0.0, 0.0, 1.0], [0.1, -0.05, 0.5], [0.0, 0.0, -1.0], [2.0, 0.0, 1.0]]))
    np.testing.assert_allclose(uv[0], [320.0, 240.0])
    np.testing.assert_allclose(uv[1], [320.0 + 520.0 * 0.2, 240.0 - 520.0 * 0.1])
    np.testing.assert_array_equal(vis, [True, True, False, False])


def test_tracking_pd_is_eq_18_19():
    pd = VisualTrackingPD(kp1=0.01, kd1=0.002, kp2=0.02, kd2=0.003)
    theta, psi = pd.update(300.0, 260.0)  # e_u = 20, e_v = -20, no previous error
    assert np.isclose(theta, 0.01 * -20) and np.isclose(psi, 0.02 * 20)
    theta, psi = pd.update(310.0, 250.0)  # e_u = 10 (De_u = -10), e_v = -10 (De_v = 10)
    assert np.isclose(theta, 0.01 * -10 + 0.002 * 10) and np.isclose(psi, 0.02 * 10 + 0.003 * -10)
    with pytest.raises(NonFiniteError):
        pd.update(np.nan, 1.0)


def test_tracking_pd_centres_a_static_target():
    rig, pd = PitchCameraRig(), VisualTrackingPD()
    p_vehicle_target = np.array([0.6, 0.15, -0.35, 1.0])
    tilt, yaw = -0.4, 0.0  # target in view, off centre
    for _ in range(40):
        T_vehicle_yawed = np.eye(4)
        T_vehicle_yawed[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
        p_cam = invert_pose(T_vehicle_yawed @ rig.T_vehicle_camera(tilt)) @ p_vehicle_target
        uv, visible = rig.intrinsics.project(p_cam[:3])
        assert visible
        d_tilt, d_yaw = pd.update(*uv)
        tilt, yaw = tilt + d_tilt, yaw + d_yaw
    np.testing.assert_allclose(uv, [320.0, 240.0], atol=0.5)


def test_compensation_eq_22_keeps_the_world_trajectory_for_a_world_fixed_target():
    rng = np.random.default_rng(1)
    for _ in range(20):
        T_w_b0, D = _random_pose(rng, 1.0), _random_pose(rng, 0.05)  # vehicle pose, then its displacement
        T_w_a = _random_pose(rng, 1.0)
        T_b_e = _random_pose(rng)
        T_b_a0 = invert_pose(T_w_b0) @ T_w_a
        T_w_b = T_w_b0 @ D
        T_b_a = invert_pose(T_w_b) @ T_w_a
        T_b_er = compensated_ee_pose(T_b_a, T_b_a0, T_b_e)
        np.testing.assert_allclose(T_w_b @ T_b_er, T_w_b0 @ T_b_e, atol=1e-12)  # same gripper pose in the world
        # T_a^e stays as planned (eq 20)
        np.testing.assert_allclose(invert_pose(T_b_er) @ T_b_a, invert_pose(T_b_e) @ T_b_a0, atol=1e-12)
    np.testing.assert_allclose(compensated_ee_pose(T_b_a0, T_b_a0, T_b_e), T_b_e, atol=1e-12)


def test_compensator_moves_the_joints_by_the_in_plane_shift_and_keeps_the_branch():
    q_plan = np.array([-1.4, 1.43, 1.54, 0.1])
    T_b_a0 = T_VB @ grasp_arm.ee_pose(q_plan)  # a target at the planned gripper pose
    comp = TrajectoryCompensator(T_b_a0)
    q, ok = comp.joint_targets(T_b_a0, q_plan)
    assert ok
    np.testing.assert_allclose(q, q_plan, atol=1e-12)
    shift = np.eye(4)
    shift[:3, 3] = T_VB[:3, :3] @ np.array([0.02, -0.015, 0.01])  # base x0, y0 and 1 cm out of the plane
    q, ok = comp.joint_targets(shift @ T_b_a0, q_plan)
    assert ok and np.sign(q[1]) == np.sign(q_plan[1])
    moved = T_VB @ grasp_arm.ee_pose(q)
    np.testing.assert_allclose(moved[:3, 3] - T_b_a0[:3, 3], T_VB[:3, :3] @ [0.02, -0.015, 0.0], atol=1e-12)
    far = np.eye(4)
    far[:3, 3] = [0.5, 0.0, 0.0]
    q, ok = comp.joint_targets(far @ T_b_a0, q_plan)
    assert not ok
    np.testing.assert_array_equal(q, q_plan)


def test_compensator_never_turns_a_joint_around_its_limit():
    q_plan = np.array([-2.58, 1.21, 3.0, 0.0])  # joint 3 near its +3.04 limit
    T_b_a0 = T_VB @ grasp_arm.ee_pose(q_plan)
    comp = TrajectoryCompensator(T_b_a0)
    # a correction that needs joint 3 at 3.3 rad: IK returns 3.3 - 2 pi, inside the limits but the other way round
    T_now = T_VB @ grasp_arm.ee_pose(np.array([-2.58, 1.21, 3.3, 0.0]))
    assert grasp_arm.ik(grasp_arm.ee_pose(np.array([-2.58, 1.21, 3.3, 0.0]))).valid.any()
    q, ok = comp.joint_targets(T_now, q_plan)
    assert not ok
    np.testing.assert_array_equal(q, q_plan)


def test_time_differential_filter_is_eq_23():
    f = TimeDifferentialFilter(2, T1=0.2)
    f.command(1.0, theta_et=np.array([1.0, -1.0]), theta_st=np.array([0.0, 0.0]))
    np.testing.assert_allclose(f.output(1.0), [0.0, 0.0])
    np.testing.assert_allclose(f.output(1.05), [0.25, -0.25])
    np.testing.assert_allclose(f.output(1.2), [1.0, -1.0])
    np.testing.assert_allclose(f.output(3.0), [1.0, -1.0])
    # a new target every T2 = 0.1 s from the measured angles restarts the ramp: a first-order-like lag
    f = TimeDifferentialFilter(1, T1=0.2)
    theta = np.zeros(1)
    for k in range(30):
        f.command(0.1 * k, np.ones(1), theta)
        theta = f.output(0.1 * (k + 1))
        if k == 0:
            np.testing.assert_allclose(theta, 0.5)
    np.testing.assert_allclose(theta, 1.0, atol=1e-6)
    with pytest.raises(BoundsError):
        TimeDifferentialFilter(2).output(0.0)
    with pytest.raises(ShapeError, match="theta_et"):
        TimeDifferentialFilter(2).command(0.0, np.zeros(3), np.zeros(2))
    with pytest.raises(BoundsError, match="T1"):
        TimeDifferentialFilter(2, T1=0.0)
