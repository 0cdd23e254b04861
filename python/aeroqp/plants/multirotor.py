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

import math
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
    an attitude loop of about 0.1 s and a critically damped position loop of 2 rad/s.

    vel_feedforward: the share of the reference velocity fed straight to the velocity loop. With the arm
    hanging below the centre of mass, a forward acceleration first pitches the vehicle, which swings the end
    effector backward; with the whole reference velocity fed forward, the eq 12 compensation of that measured
    tilt rate then commands more forward velocity and closes a positive loop through the vehicle's own
    tilting (measured in arcas-fov: a 0.2 m end-effector oscillation near 1.5 Hz). Half of it keeps the
    compensation stable while the position loop still follows ramps without a steady lag.
    """

    mass_kg: float = 8.2
    pos_kp: float = 4.0  # [1/s^2]
    pos_kd: float = 4.0  # [1/s]
    pos_ki: float = 1.0  # [1/s^3], removes the steady push of the mean wind
    vel_feedforward: float = 0.5  # share of the reference velocity fed forward, see above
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

    def sample(self, dt_s: float, n: int) -> np.ndarray:
        """Advance the gust by ``n`` steps of ``dt_s`` [s] (exact discretisation); wind velocities (n, 3) [m/s]."""
        a = math.exp(-dt_s / self.tau)
        noise = (self.sigma * math.sqrt(1.0 - a * a) * self.rng.standard_normal((n, 3))).tolist()
        gx, gy, gz = self.gust.tolist()
        out = []
        for nx, ny, nz in noise:
            gx, gy, gz = a * gx + nx, a * gy + ny, a * gz + nz
            out.append((gx, gy, gz))
        self.gust = np.array([gx, gy, gz])
        return self.mean + np.array(out)


def attitude_from_thrust(f_world: tuple[float, float, float], yaw: float) -> tuple[float, float]:
    """Pitch and roll [rad] (ZYX) that point the body z axis along ``f_world`` at heading ``yaw``.

    With R = Rz(yaw) Ry(pitch) Rx(roll): Rz(yaw)^T R e3 = [cos(roll) sin(pitch), -sin(roll),
    cos(roll) cos(pitch)], which is solved for roll and pitch.
    """
    c, s = math.cos(yaw), math.sin(yaw)
    fx = c * f_world[0] + s * f_world[1]
    fy = -s * f_world[0] + c * f_world[1]
    fz = f_world[2]
    norm = math.sqrt(fx * fx + fy * fy + fz * fz)
    roll = math.asin(min(max(-fy / norm, -1.0), 1.0))
    pitch = math.atan2(fx, fz)
    return pitch, roll


def body_z_axis(yaw: float, pitch: float, roll: float) -> tuple[float, float, float]:
    """Third column of R = Rz(yaw) Ry(pitch) Rx(roll): the thrust direction in the world frame."""
    cy, sy = math.cos(yaw), math.sin(yaw)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cr, sr = math.cos(roll), math.sin(roll)
    return (cy * sp * cr + sy * sr, sy * sp * cr - cy * sr, cp * cr)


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
        """Integrate the closed inner loop for ``duration_s`` [s] (a whole number of steps, at least one).

        The vehicle is integrated with semi-implicit Euler at ``dt_s``; the arm joints' first-order velocity
        lag has an exact solution over the whole interval, clamped at the mechanical limits.
        """
        duration_s = as_scalar("duration_s", duration_s, low=0.0, strict_low=True)
        n = max(1, int(round(duration_s / self.dt_s)))
        winds = self.wind.sample(self.dt_s, n) if self.wind is not None else np.zeros((n, 3))
        self._advance_vehicle(winds)
        self._advance_arm(n * self.dt_s)
        self.wind_mps = winds[-1].copy()
        self.t += n * self.dt_s

    def _advance_vehicle(self, winds: np.ndarray) -> None:
        P, dt = self.params, self.dt_s
        m, g, c = P.mass_kg, GRAVITY_MPS2, P.drag_ns_per_m
        kp, kd, ki, ff = P.pos_kp, P.pos_kd, P.pos_ki, P.vel_feedforward
        w2, zw2 = P.att_omega**2, 2.0 * P.att_zeta * P.att_omega
        tan_tilt = math.tan(P.tilt_max_rad)
        px, py, pz = self.p
        vx, vy, vz = self.v
        rx, ry, rz = self.p_ref
        ix, iy, iz = self.pos_int
        vrx, vry, vrz = self.v_ref
        yaw, pitch, roll = self.yaw, self.pitch, self.roll
        yaw_rate, pitch_rate, roll_rate = self.yaw_rate, self.pitch_rate, self.roll_rate
        yaw_ref, yaw_rate_ref = self.yaw_ref, self.yaw_rate_ref
        for wx, wy, wz in winds.tolist():
            rx += dt * vrx
            ry += dt * vry
            rz += dt * vrz
            yaw_ref += dt * yaw_rate_ref
            ex, ey, ez = rx - px, ry - py, rz - pz
            ix += dt * ex
            iy += dt * ey
            iz += dt * ez
            # position loop -> commanded force; its direction sets the attitude (under-actuation)
            fx = m * (kp * ex + kd * (ff * vrx - vx) + ki * ix)
            fy = m * (kp * ey + kd * (ff * vry - vy) + ki * iy)
            fz = max(m * (kp * ez + kd * (ff * vrz - vz) + ki * iz + g), 0.2 * m * g)
            horizontal = math.hypot(fx, fy)
            if horizontal > fz * tan_tilt:
                scale = fz * tan_tilt / horizontal
                fx, fy = fx * scale, fy * scale
            pitch_d, roll_d = attitude_from_thrust((fx, fy, fz), yaw)
            pitch_rate += dt * (w2 * (pitch_d - pitch) - zw2 * pitch_rate)
            roll_rate += dt * (w2 * (roll_d - roll) - zw2 * roll_rate)
            e_yaw = math.remainder(yaw_ref - yaw, 2.0 * math.pi)
            yaw_rate += dt * (P.yaw_kp * e_yaw + P.yaw_kd * (yaw_rate_ref - yaw_rate))
            pitch += dt * pitch_rate
            roll += dt * roll_rate
            yaw += dt * yaw_rate
            zx, zy, zz = body_z_axis(yaw, pitch, roll)
            thrust = fx * zx + fy * zy + fz * zz
            vx += dt * (thrust * zx + c * (wx - vx)) / m
            vy += dt * (thrust * zy + c * (wy - vy)) / m
            vz += dt * ((thrust * zz + c * (wz - vz)) / m - g)
            px += dt * vx
            py += dt * vy
            pz += dt * vz
        self.p = np.array([px, py, pz])
        self.v = np.array([vx, vy, vz])
        self.p_ref = np.array([rx, ry, rz])
        self.pos_int = np.array([ix, iy, iz])
        self.yaw, self.pitch, self.roll = yaw, pitch, roll
        self.yaw_rate, self.pitch_rate, self.roll_rate = yaw_rate, pitch_rate, roll_rate
        self.yaw_ref = yaw_ref

    def _advance_arm(self, duration_s: float) -> None:
        tau = self.params.joint_tau_s
        target = np.clip(self.q_dot_cmd, -self.q_dot_max, self.q_dot_max)
        decay = math.exp(-duration_s / tau)
        q_next = self.q + target * duration_s + (self.q_dot - target) * tau * (1.0 - decay)
        self.q_dot = target + (self.q_dot - target) * decay
        at_limit = (q_next <= self.q_lower) | (q_next >= self.q_upper)
        self.q = np.clip(q_next, self.q_lower, self.q_upper)
        self.q_dot[at_limit] = 0.0
