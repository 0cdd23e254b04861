"""A multirotor aerial manipulator flown by an inner position/yaw controller (the third layer of seed 000).

The kinematic layer commands only the controlled variables zeta_c = [p_V, yaw, q] (seed 000 eq 5) as
reference velocities. The plant integrates them into position and yaw references held by a PID position
loop; the commanded horizontal acceleration sets the thrust direction, so roll and pitch (zeta_u) follow
from it through the attitude loop: they are never commanded, only measured, together with their rates
(what the eq 12 compensation needs). The arm's joints track their velocity commands with a servo lag,
a velocity limit and their mechanical limits. Wind gusts push the vehicle through a linear drag.

The dynamic coupling between the arm and the vehicle is left out: the ARCAS autopilot compensates the arm's
centre-of-mass shift by moving its battery tray (seed 000 section VI-A and its [24]).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.force._checks import as_scalar, as_vector

GRAVITY_MPS2 = 9.81


@dataclass(frozen=True)
class MultirotorParams:
    """Inner-loop and airframe parameters of one multirotor.

    mass_kg: 8.2 kg, the ARCAS octocopter with batteries and arm (seed 000 section VI-A). The paper gives
    no controller numbers (its autopilot is described in its [24]); the gains below are plausible choices:
    an attitude loop of about 0.1 s and a critically damped position loop of about 2.5 rad/s.
    """

    mass_kg: float = 8.2
    pos_kp: float = 6.0  # [1/s^2]
    pos_kd: float = 5.0  # [1/s]
    pos_ki: float = 1.0  # [1/s^3], removes the steady push of the mean wind
    yaw_kp: float = 16.0  # [1/s^2]
    yaw_kd: float = 8.0  # [1/s]
    att_omega: float = 15.0  # attitude loop natural frequency [rad/s]
    att_zeta: float = 0.8  # attitude loop damping ratio
    tilt_max_rad: float = 0.6  # largest roll/pitch the position loop may ask for [rad]
    drag_ns_per_m: float = 1.2  # linear aerodynamic drag coefficient [N s/m]
    joint_tau_s: float = 0.03  # arm servo velocity lag [s]


class WindGust:
    """Wind velocity: a mean plus a first-order Gauss-Markov (Ornstein-Uhlenbeck) gust on each axis.

    mean_mps: mean wind (3,) [m/s]; sigma_mps: stationary standard deviation of the gusts [m/s];
    tau_s: gust correlation time [s]; rng: the random generator (seeded by the scenario).
    """

    def __init__(self, mean_mps: np.ndarray, sigma_mps: float, tau_s: float, rng: np.random.Generator):
        self.mean = as_vector("mean_mps", mean_mps, 3)
        self.sigma = as_scalar("sigma_mps", sigma_mps, low=0.0)
        self.tau = as_scalar("tau_s", tau_s, low=0.0, strict_low=True)
        self.rng = rng
        self.gust = self.sigma * rng.standard_normal(3)

    def step(self, dt_s: float) -> np.ndarray:
        """Advance the gust by ``dt_s`` [s] (exact discretisation); returns the wind velocity (3,) [m/s]."""
        a = np.exp(-dt_s / self.tau)
        self.gust = a * self.gust + self.sigma * np.sqrt(1.0 - a * a) * self.rng.standard_normal(3)
        return self.mean + self.gust


def attitude_from_thrust(f_world: np.ndarray, yaw: float) -> tuple[float, float]:
    """Pitch and roll [rad] (ZYX) that point the body z axis along ``f_world`` at heading ``yaw``.

    With R = Rz(yaw) Ry(pitch) Rx(roll): Rz(yaw)^T R e3 = [cos(roll) sin(pitch), -sin(roll),
    cos(roll) cos(pitch)], which is solved for roll and pitch.
    """
    c, s = np.cos(yaw), np.sin(yaw)
    fx = c * f_world[0] + s * f_world[1]
    fy = -s * f_world[0] + c * f_world[1]
    fz = f_world[2]
    norm = np.sqrt(fx * fx + fy * fy + fz * fz)
    roll = float(np.arcsin(np.clip(-fy / norm, -1.0, 1.0)))
    pitch = float(np.arctan2(fx, fz))
    return pitch, roll


def body_z_axis(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """Third column of R = Rz(yaw) Ry(pitch) Rx(roll): the thrust direction in the world frame."""
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    return np.array([cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr])


class MultirotorPlant:
    """One aerial manipulator: vehicle dynamics under its inner loop plus velocity-tracking arm joints.

    zeta0: initial zeta = [x, y, z, yaw, pitch, roll, q] (6 + n_arm,) [m, rad].
    q_lower, q_upper: mechanical joint limits (n_arm,) [rad]; q_dot_max: joint speed limits (n_arm,) [rad/s].
    dt_s: integration step [s] (0.002 s: 500 Hz, ten steps per 50 Hz kinematic period).
    wind: the gust model, or None for still air.
    """

    def __init__(self, zeta0: np.ndarray, q_lower: np.ndarray, q_upper: np.ndarray, q_dot_max: np.ndarray,
                 params: MultirotorParams | None = None, wind: WindGust | None = None, dt_s: float = 0.002):
        zeta0 = as_vector("zeta0", zeta0)
        if zeta0.size < 6:
            raise ShapeError(f"zeta0: expected shape (6 + n_arm,), got {zeta0.shape}")
        n = zeta0.size - 6
        self.n_arm = n
        self.q_lower = as_vector("q_lower", q_lower, n)
        self.q_upper = as_vector("q_upper", q_upper, n)
        self.q_dot_max = as_vector("q_dot_max", q_dot_max, n)
        if np.any(self.q_lower >= self.q_upper):
            raise BoundsError("q_lower: every lower joint limit must be below its upper limit")
        if np.any(self.q_dot_max <= 0.0):
            raise BoundsError("q_dot_max: joint speed limits must be > 0")
        if np.any(zeta0[6:] < self.q_lower) or np.any(zeta0[6:] > self.q_upper):
            raise BoundsError("zeta0: the initial joint positions lie outside [q_lower, q_upper]")
        self.dt_s = as_scalar("dt_s", dt_s, low=0.0, strict_low=True)
        self.params = params or MultirotorParams()
        self.wind = wind
        self.t = 0.0
        self.p = zeta0[:3].copy()
        self.v = np.zeros(3)
        self.yaw, self.pitch, self.roll = (float(x) for x in zeta0[3:6])
        self.yaw_rate = self.pitch_rate = self.roll_rate = 0.0
        self.q = zeta0[6:].copy()
        self.q_dot = np.zeros(n)
        self.p_ref = self.p.copy()
        self.yaw_ref = self.yaw
        self.v_ref = np.zeros(3)
        self.yaw_rate_ref = 0.0
        self.q_dot_cmd = np.zeros(n)
        self.pos_int = np.zeros(3)
        self.wind_mps = np.zeros(3) if wind is None else wind.mean + wind.gust

    @property
    def zeta(self) -> np.ndarray:
        """Measured zeta = [x, y, z, yaw, pitch, roll, q] (6 + n_arm,)."""
        return np.concatenate([self.p, [self.yaw, self.pitch, self.roll], self.q])

    @property
    def zeta_dot(self) -> np.ndarray:
        """Measured zeta_dot (6 + n_arm,) [m/s, rad/s]."""
        return np.concatenate([self.v, [self.yaw_rate, self.pitch_rate, self.roll_rate], self.q_dot])

    @property
    def zeta_u_dot(self) -> np.ndarray:
        """Measured rates of the non-actuated variables zeta_u = [pitch, roll] (2,) [rad/s]."""
        return np.array([self.pitch_rate, self.roll_rate])

    def command(self, zeta_c_dot: np.ndarray) -> None:
        """Set the reference velocity of the controlled variables [x_dot, y_dot, z_dot, yaw_dot, q_dot].

        Shape (4 + n_arm,); held until the next call (zero-order hold of the kinematic layer).
        """
        cmd = as_vector("zeta_c_dot", zeta_c_dot, 4 + self.n_arm)
        self.v_ref = cmd[:3].copy()
        self.yaw_rate_ref = float(cmd[3])
        self.q_dot_cmd = cmd[4:].copy()

    def advance(self, duration_s: float) -> None:
        """Integrate the closed inner loop for ``duration_s`` [s] (a whole number of steps, at least one)."""
        duration_s = as_scalar("duration_s", duration_s, low=0.0, strict_low=True)
        for _ in range(max(1, int(round(duration_s / self.dt_s)))):
            self._step()

    def _step(self) -> None:
        P, dt = self.params, self.dt_s
        self.p_ref += dt * self.v_ref
        self.yaw_ref += dt * self.yaw_rate_ref
        e_p = self.p_ref - self.p
        self.pos_int += dt * e_p
        a_cmd = P.pos_kp * e_p + P.pos_kd * (self.v_ref - self.v) + P.pos_ki * self.pos_int
        f_cmd = P.mass_kg * (a_cmd + np.array([0.0, 0.0, GRAVITY_MPS2]))
        f_cmd[2] = max(f_cmd[2], 0.2 * P.mass_kg * GRAVITY_MPS2)
        horizontal = np.hypot(f_cmd[0], f_cmd[1])
        horizontal_max = f_cmd[2] * np.tan(P.tilt_max_rad)
        if horizontal > horizontal_max:
            f_cmd[:2] *= horizontal_max / horizontal
        pitch_d, roll_d = attitude_from_thrust(f_cmd, self.yaw)
        w2, zw2 = P.att_omega**2, 2.0 * P.att_zeta * P.att_omega
        self.pitch_rate += dt * (w2 * (pitch_d - self.pitch) - zw2 * self.pitch_rate)
        self.roll_rate += dt * (w2 * (roll_d - self.roll) - zw2 * self.roll_rate)
        e_yaw = float(np.angle(np.exp(1j * (self.yaw_ref - self.yaw))))
        self.yaw_rate += dt * (P.yaw_kp * e_yaw + P.yaw_kd * (self.yaw_rate_ref - self.yaw_rate))
        self.pitch += dt * self.pitch_rate
        self.roll += dt * self.roll_rate
        self.yaw += dt * self.yaw_rate
        z_body = body_z_axis(self.yaw, self.pitch, self.roll)
        thrust = float(f_cmd @ z_body)
        if self.wind is not None:
            self.wind_mps = self.wind.step(dt)
        force = thrust * z_body + P.drag_ns_per_m * (self.wind_mps - self.v)
        force[2] -= P.mass_kg * GRAVITY_MPS2
        self.v += dt * force / P.mass_kg
        self.p += dt * self.v
        q_dot_target = np.clip(self.q_dot_cmd, -self.q_dot_max, self.q_dot_max)
        self.q_dot += (dt / P.joint_tau_s) * (q_dot_target - self.q_dot)
        q_next = self.q + dt * self.q_dot
        at_limit = (q_next <= self.q_lower) | (q_next >= self.q_upper)
        self.q = np.clip(q_next, self.q_lower, self.q_upper)
        self.q_dot[at_limit] = 0.0
        self.t += dt
