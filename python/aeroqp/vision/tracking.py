"""Visual target tracking of seed 001 (Sec. 6.1, eq 18-19): a PD on the image error drives the camera
pitch servo and the vehicle yaw so that the target stays in the field of view."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aeroqp.errors import NonFiniteError


@dataclass
class VisualTrackingPD:
    """theta_out = k_p1 e_v + k_d1 De_v, psi_out = k_p2 e_u + k_d2 De_u (seed 001 eq 18), with
    e = (u*, v*) - (u, v) and De(t) = e(t) - e(t - 1) between two detections (eq 19).

    The outputs are increments (rad) applied once per detection: the camera tilt command (positive looks up)
    and the yaw reference given to the autopilot (positive turns left) move by theta_out and psi_out. With
    image v growing downwards and u to the right, positive gains centre the target. seed 001 gives no gains;
    the defaults (rad per pixel, at the 520 px focal length of :class:`aeroqp.vision.camera.PinholeCamera`)
    remove about 40 % of the angular error per detection, a time constant of ~0.1 s at 23 Hz.
    u_star, v_star: the desired image position (px), the image centre by default.
    """

    kp1: float = 0.4 / 520.0
    kd1: float = 0.1 / 520.0
    kp2: float = 0.4 / 520.0
    kd2: float = 0.1 / 520.0
    u_star: float = 320.0
    v_star: float = 240.0
    _previous: np.ndarray | None = field(default=None, repr=False)

    def reset(self) -> None:
        """Forget the previous error (the next detection has De = 0)."""
        self._previous = None

    def update(self, u: float, v: float) -> tuple[float, float]:
        """One detection at image position (u, v) (px) -> (theta_out, psi_out) increments (rad)."""
        if not (np.isfinite(u) and np.isfinite(v)):
            raise NonFiniteError(f"u, v must be finite pixel coordinates, got ({u}, {v})")
        e = np.array([self.u_star - u, self.v_star - v])  # eq 19: (e_u, e_v)
        de = np.zeros(2) if self._previous is None else e - self._previous
        self._previous = e
        theta_out = self.kp1 * e[1] + self.kd1 * de[1]  # eq 18
        psi_out = self.kp2 * e[0] + self.kd2 * de[0]
        return float(theta_out), float(psi_out)
