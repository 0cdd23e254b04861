"""The camera sub-system of seed 001: a pinhole camera on a 1-DOF pitch servo, and its observation model.

Frames: ``vehicle`` (body, x forward, y left, z up), ``servo`` (the pitch servo joint frame r, rotating
about its y axis), ``camera`` (optical frame c: z along the optical axis, x right, y down in the image),
``target`` (the tag frame a).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aeroqp.force._checks import as_array


def invert_pose(T: np.ndarray) -> np.ndarray:
    """Inverse of rigid transforms T (..., 4, 4): [R^T, -R^T t; 0, 1]."""
    T = as_array("T", T, (4, 4))
    out = np.zeros_like(T)
    Rt = np.swapaxes(T[..., :3, :3], -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -(Rt @ T[..., :3, 3, None])[..., 0]
    out[..., 3, 3] = 1.0
    return out


def rot_y(angle: float) -> np.ndarray:
    """Rotation about y by ``angle`` (rad), 3 x 3."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


@dataclass(frozen=True)
class PinholeCamera:
    """Pinhole intrinsics (pixels). seed 001 Sec. 7: a 640 x 480 CMOS camera at 60 Hz; its focal length is
    not given, 520 px (a 63 deg horizontal field of view, usual for such a camera) is chosen."""

    fx: float = 520.0
    fy: float = 520.0
    cx: float = 320.0
    cy: float = 240.0
    width: int = 640
    height: int = 480

    def project(self, p_camera: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pixel coordinates (..., 2) = (u, v) of points p_camera (..., 3) and whether each is in the image.

        The projection model is left out of seed 001 ("we omit the description of the camera's projection
        model"); this is the standard pinhole u = fx x / z + cx, v = fy y / z + cy.
        """
        p = as_array("p_camera", p_camera, (3,))
        z = p[..., 2]
        safe_z = np.where(z > 1e-6, z, 1.0)
        uv = np.stack([self.fx * p[..., 0] / safe_z + self.cx, self.fy * p[..., 1] / safe_z + self.cy], axis=-1)
        visible = (z > 1e-6) & (uv[..., 0] >= 0) & (uv[..., 0] < self.width) & (uv[..., 1] >= 0)
        visible &= uv[..., 1] < self.height
        return uv, visible


# The optical frame in the servo frame: z_c = x_r (forward), x_c = -y_r (right), y_c = -z_r (down).
R_SERVO_OPTICAL = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])


@dataclass(frozen=True)
class PitchCameraRig:
    """The camera on its pitch servo (seed 001 Sec. 4, eq 9).

    T_vehicle_servo0: the servo joint frame at zero tilt in the vehicle frame (seed 001: "directly obtained
    from the CAD model"; not given, chosen: 14 cm ahead of the body centre on its x axis, 3 cm below).
    T_servo_camera: the optical frame in the servo frame (seed 001: calibrated with motion capture; chosen:
    1 cm ahead of the servo axis, optical axis along the servo x axis).
    tilt (rad) > 0 turns the optical axis up: the servo joint frame is T_vehicle_servo0 Ry(-tilt).
    """

    T_vehicle_servo0: np.ndarray = field(
        default_factory=lambda: np.array(
            [[1.0, 0.0, 0.0, 0.14], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, -0.03], [0.0, 0.0, 0.0, 1.0]]
        )
    )
    T_servo_camera: np.ndarray = field(
        default_factory=lambda: np.block(
            [[R_SERVO_OPTICAL, np.array([[0.01], [0.0], [0.0]])], [np.zeros((1, 3)), np.ones((1, 1))]]
        )
    )
    intrinsics: PinholeCamera = field(default_factory=PinholeCamera)

    def T_vehicle_servo(self, tilt: float) -> np.ndarray:
        """T_r^b: the servo joint frame at ``tilt`` (rad) in the vehicle frame."""
        T = np.eye(4)
        T[:3, :3] = rot_y(-float(tilt))
        return self.T_vehicle_servo0 @ T

    def T_vehicle_camera(self, tilt: float) -> np.ndarray:
        """T_c^b = T_r^b T_c^r, the optical frame in the vehicle frame."""
        return self.T_vehicle_servo(tilt) @ self.T_servo_camera

    def T_vehicle_target(self, tilt: float, T_camera_target: np.ndarray) -> np.ndarray:
        """Observation model, seed 001 eq 9: T_a^b = T_r^b T_c^r T_a^c (target in the vehicle frame)."""
        return self.T_vehicle_servo(tilt) @ self.T_servo_camera @ as_array("T_camera_target", T_camera_target, (4, 4))
