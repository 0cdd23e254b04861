"""The seed 001 grasping plant: a hovering octocopter shaken by wind, servo-driven arm joints, a camera on a
pitch servo detecting the target's tag at ~23 Hz with latency and noise, and a target that may drift.

The vehicle and its joints are :class:`aeroqp.plants.multirotor.MultirotorPlant` (position-hold inner loop,
wind through drag, attitude from thrust): the vehicle holds its hover point and turns to the yaw reference
of the visual tracking (seed 001 eq 18 gives psi_out "directly to the flight autopilot"); roll and pitch follow
from the wind. The joints are position servos: a proportional loop on the joint velocity command, limited to
the servo speed. Frames: ``world`` (z up), ``vehicle`` (body), ``camera`` (optical), ``target`` (tag).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from aeroqp.force._checks import as_array, as_scalar, as_vector
from aeroqp.models import grasp_octocopter
from aeroqp.plants.multirotor import MultirotorParams, MultirotorPlant, WindGust
from aeroqp.vision.camera import PitchCameraRig, invert_pose


@dataclass(frozen=True)
class GraspPlantParams:
    """Plant parameters; none of them is given by seed 001 unless stated, the values are plausible choices.

    camera_rate_hz: tag detection rate, 23 Hz on the onboard computer (seed 001 Sec. 7).
    camera_latency_s: capture-to-result delay of the tag detector (chosen: 45 ms, one detection period).
    position_noise_m: tag position noise (1 sigma, per axis) at 0.3 m, growing with the squared range.
    rotation_noise_rad: tag orientation noise (1 sigma, per axis).
    pixel_noise_px: noise of the tag centre in the image (1 sigma).
    servo_gain_per_s: proportional gain of the joint position servos (1 / time constant).
    servo_speed_rad_s: servo speed limit (a high-torque hobby servo, ~0.2 s per 60 deg).
    tilt_speed_rad_s, tilt_range_rad: the camera pitch servo.
    vehicle: the inner loop; mass 5.45 kg (seed 001 Sec. 7); position hold on motion capture (seed 001
    Sec. 7.3) with gains chosen here (kp 6 /s^2, kd 5 /s, ki 1 /s^3: ~2.4 rad/s, well damped), pinned so that
    the wind shake stays calibrated; the hover reference does not move (no velocity feed-forward).
    control_period_s: the 100 Hz period of the joint follower (seed 001 Sec. 6.3).
    """

    camera_rate_hz: float = 23.0
    camera_latency_s: float = 0.045
    position_noise_m: float = 0.0015
    rotation_noise_rad: float = 0.01
    pixel_noise_px: float = 1.0
    servo_gain_per_s: float = 25.0
    servo_speed_rad_s: float = 5.0
    tilt_speed_rad_s: float = 3.0
    tilt_range_rad: float = 1.3
    vehicle: MultirotorParams = field(
        default_factory=lambda: MultirotorParams(
            mass_kg=grasp_octocopter.MASS_TOTAL_KG, pos_kp=6.0, pos_kd=5.0, pos_ki=1.0, vel_feedforward=0.0
        )
    )
    control_period_s: float = 0.01


@dataclass(frozen=True)
class Detection:
    """One tag detection: captured at t_capture, available at t_available (s); the measured T_camera_target
    (4, 4), the tag centre (u, v) in the image (px), and the camera tilt (rad) read at capture."""

    t_capture: float
    t_available: float
    T_camera_target: np.ndarray
    uv: np.ndarray
    tilt: float


class GraspPlant:
    """Closed-loop plant of the grasping scenario, stepped at the 100 Hz control period.

    zeta0: initial vehicle-manipulator state (10,) [x, y, z, yaw, pitch, roll, q1..q4] (m, rad).
    T_world_target: the true target (tag) pose as a function of time t (s) -> (4, 4).
    wind: the gust model (None: still air); rng: noise of the camera; tilt0: initial camera tilt (rad).
    """

    def __init__(
        self,
        zeta0: np.ndarray,
        T_world_target: Callable[[float], np.ndarray],
        rng: np.random.Generator,
        wind: WindGust | None = None,
        params: GraspPlantParams | None = None,
        rig: PitchCameraRig | None = None,
        tilt0: float = 0.0,
    ) -> None:
        self.params = GraspPlantParams() if params is None else params
        self.rig = PitchCameraRig() if rig is None else rig
        zeta0 = as_vector("zeta0", zeta0, 10)
        p = self.params
        self.vehicle = MultirotorPlant(
            zeta0,
            grasp_octocopter.JOINT_LOWER,
            grasp_octocopter.JOINT_UPPER,
            np.full(4, p.servo_speed_rad_s),
            params=p.vehicle,
            wind=wind,
        )
        self.robot = grasp_octocopter.build()
        self.T_world_target = T_world_target
        self.rng = rng
        self.tilt = as_scalar("tilt0", tilt0, low=-p.tilt_range_rad, high=p.tilt_range_rad)  # the servo range
        self._next_capture = 0.0
        self._pending: list[Detection] = []

    @property
    def t(self) -> float:
        """Simulated time (s)."""
        return self.vehicle.t

    @property
    def zeta(self) -> np.ndarray:
        """True state (10,): vehicle pose (x, y, z, yaw, pitch, roll) and joint angles."""
        return self.vehicle.zeta

    @property
    def q(self) -> np.ndarray:
        """Joint angles read by the servos (4,) (rad)."""
        return self.vehicle.q.copy()

    def T_world_vehicle(self) -> np.ndarray:
        """Vehicle body pose T_world_vehicle (4 x 4, m) at the current state."""
        return self.robot.frame_pose(self.zeta, "vehicle")

    def T_world_ee(self) -> np.ndarray:
        """End-effector pose T_world_ee (4 x 4, m) at the current state."""
        return self.robot.ee_pose(self.zeta)

    def link_points_world(self) -> np.ndarray:
        """Origins of frames base, link1, link2, link3, ee in the world (5, 3): the links as segments."""
        zeta = self.zeta
        return np.array([self.robot.frame_pose(zeta, f)[:3, 3] for f in ("base", "link1", "link2", "link3", "ee")])

    def step(self, q_command: np.ndarray, tilt_command: float, yaw_reference: float) -> None:
        """Advance one control period with joint position commands (4,), a camera tilt command (rad) and the
        yaw reference of the autopilot (rad); captures a detection when one is due."""
        p, veh = self.params, self.vehicle
        dt = p.control_period_s
        q_dot = np.clip(p.servo_gain_per_s * (np.asarray(q_command, dtype=float) - veh.q), -p.servo_speed_rad_s,
                        p.servo_speed_rad_s)
        yaw_rate = float(np.angle(np.exp(1j * (yaw_reference - veh.yaw_ref)))) / dt
        veh.command(np.concatenate([np.zeros(3), [yaw_rate], q_dot]))
        veh.advance(dt)
        tilt_target = float(np.clip(tilt_command, -p.tilt_range_rad, p.tilt_range_rad))
        self.tilt += float(np.clip(tilt_target - self.tilt, -p.tilt_speed_rad_s * dt, p.tilt_speed_rad_s * dt))
        if self.t + 1e-12 >= self._next_capture:
            self._capture()
            self._next_capture += 1.0 / p.camera_rate_hz

    def true_T_camera_target(self) -> np.ndarray:
        """The exact tag pose in the optical frame now (4, 4)."""
        T_world_camera = self.T_world_vehicle() @ self.rig.T_vehicle_camera(self.tilt)
        return invert_pose(T_world_camera) @ as_array("T_world_target", self.T_world_target(self.t), (4, 4))

    def _capture(self) -> None:
        p = self.params
        T = self.true_T_camera_target()
        uv, visible = self.rig.intrinsics.project(T[:3, 3])
        if not visible:
            return
        rng = self.rng
        rng_scale = (np.linalg.norm(T[:3, 3]) / 0.3) ** 2
        noisy = T.copy()
        noisy[:3, 3] += p.position_noise_m * rng_scale * rng.standard_normal(3)
        noisy[:3, :3] = Rotation.from_rotvec(p.rotation_noise_rad * rng.standard_normal(3)).as_matrix() @ T[:3, :3]
        uv_noisy = uv + p.pixel_noise_px * rng.standard_normal(2)
        self._pending.append(Detection(self.t, self.t + p.camera_latency_s, noisy, uv_noisy, self.tilt))

    def poll(self) -> list[Detection]:
        """Detections whose results became available since the last poll, oldest first."""
        ready = [d for d in self._pending if d.t_available <= self.t + 1e-12]
        self._pending = [d for d in self._pending if d.t_available > self.t + 1e-12]
        return ready
