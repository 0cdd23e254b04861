"""The grasping plant: camera rate, latency and noise, servo speed, wind shake."""

from dataclasses import replace

import numpy as np
import pytest

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.models import grasp_arm, grasp_octocopter
from aeroqp.plants.grasp import GraspPlant, GraspPlantParams
from aeroqp.plants.multirotor import WindGust
from aeroqp.vision.camera import PitchCameraRig

Q0 = np.array([-2.58, 1.21, 2.94, 0.0])
ZETA0 = np.concatenate([[0.0, 0.0, 1.5, 0.0, 0.0, 0.0], Q0])


def _target_ahead(t):
    T = np.eye(4)
    T[:3, :3] = [[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]]  # tag facing the camera
    T[:3, 3] = [0.4, 0.0, 1.25]
    return T


def _plant(params=None, wind=None, tilt0=-0.8):
    return GraspPlant(ZETA0, _target_ahead, np.random.default_rng(0), wind=wind, params=params, tilt0=tilt0)


def test_detections_arrive_at_23_hz_after_the_latency():
    plant = _plant()
    detections = []
    for _ in range(300):  # 3 s
        plant.step(Q0, plant.tilt, 0.0)
        detections += plant.poll()
    assert 67 <= len(detections) <= 70
    latency = [d.t_available - d.t_capture for d in detections]
    np.testing.assert_allclose(latency, GraspPlantParams().camera_latency_s)
    np.testing.assert_allclose(np.diff([d.t_capture for d in detections]).mean(), 1 / 23.0, rtol=0.02)


def test_detection_noise_statistics_and_eq_9_without_noise():
    rig = PitchCameraRig()
    quiet = replace(GraspPlantParams(), position_noise_m=0.0, rotation_noise_rad=0.0, pixel_noise_px=0.0)
    plant = _plant(quiet)
    plant.step(Q0, plant.tilt, 0.0)
    plant.step(Q0, plant.tilt, 0.0)
    for _ in range(10):
        plant.step(Q0, plant.tilt, 0.0)
        for d in plant.poll():
            T_vehicle_target = rig.T_vehicle_target(d.tilt, d.T_camera_target)  # eq 9 on an exact detection
            np.testing.assert_allclose(plant.T_world_vehicle() @ T_vehicle_target, _target_ahead(0.0), atol=1e-9)
    noisy = _plant()
    errors = []
    for _ in range(2000):
        noisy.step(Q0, noisy.tilt, 0.0)
        for d in noisy.poll():
            errors.append(d.T_camera_target[:3, 3] - noisy.true_T_camera_target()[:3, 3])
    errors = np.array(errors)
    r = np.linalg.norm(noisy.true_T_camera_target()[:3, 3])
    sigma = GraspPlantParams().position_noise_m * (r / 0.3) ** 2
    np.testing.assert_allclose(errors.std(axis=0), sigma, rtol=0.2)
    assert np.all(np.abs(errors.mean(axis=0)) < 4 * sigma / np.sqrt(len(errors)))


def test_servos_are_speed_limited_and_reach_their_command():
    plant = _plant()
    target = Q0 + np.array([0.5, -0.5, -0.3, 0.2])
    q_prev = plant.q
    for _ in range(100):
        plant.step(target, plant.tilt, 0.0)
        speed = np.abs(plant.q - q_prev) / plant.params.control_period_s
        assert np.all(speed <= plant.params.servo_speed_rad_s * (1 + 1e-9))
        q_prev = plant.q
    np.testing.assert_allclose(plant.q, target, atol=1e-3)


def test_still_air_hovers_and_wind_shakes():
    plant = _plant()
    for _ in range(200):
        plant.step(Q0, plant.tilt, 0.0)
    np.testing.assert_allclose(plant.zeta[:3], ZETA0[:3], atol=1e-9)
    windy = _plant(wind=WindGust(np.zeros(3), 0.8, 1.5, np.random.default_rng(1)))
    shake = []
    for _ in range(500):
        windy.step(Q0, windy.tilt, 0.0)
        shake.append(np.linalg.norm(windy.zeta[:3] - ZETA0[:3]))
    assert 0.005 < max(shake) < 0.15


def test_links_and_ee_come_from_the_kinematics_model():
    plant = _plant()
    links = plant.link_points_world()
    T_world_base = plant.T_world_vehicle() @ grasp_octocopter.T_VEHICLE_BASE
    expected = (T_world_base @ grasp_arm.fk_frames(Q0))[:, :3, 3]
    np.testing.assert_allclose(links, expected, atol=1e-12)
    np.testing.assert_allclose(plant.T_world_ee(), T_world_base @ grasp_arm.ee_pose(Q0), atol=1e-12)


def test_bad_arguments_raise():
    with pytest.raises(ShapeError, match="zeta0"):
        GraspPlant(np.zeros(6), _target_ahead, np.random.default_rng(0))
    with pytest.raises(BoundsError, match="tilt0"):
        _plant(tilt0=3.0)
