"""Simulated underwater vehicle-manipulator touching a pipe (the plant of seed 002's pipe-inspection test).

What is modelled, and why (seed 002 Sec. II and V):
- Vehicle: a rigid body with diagonal rigid-body + added mass, linear + quadratic drag and the restoring
  moment of a centre of buoyancy above the centre of gravity (neutrally buoyant), so roll and pitch are
  passive and stable. Coriolis and centripetal terms are left out (the inspection runs at a few cm/s).
  Its velocity controller (the paper's PID layer with feed-forward thruster compensation) is a PI on surge,
  sway, heave and yaw with drag feed-forward; the commanded wrench plus the feed-forward contact wrench
  (seed 002 eq 3) passes through first-order thruster dynamics and per-axis thrust saturation. Heave has a
  lower gain and slower thrusters, as the paper reports poor heave velocity control (Sec. V-C).
- Arm: screw-driven joints that follow their velocity command through a first-order lag, with a friction
  velocity dead-band and a speed limit (Sec. V-A); the drives are not back-drivable, so contact forces reach
  the vehicle and do not move the joints. Mechanical stops sit just outside the model's joint limits.
- Contact: the tool tip (origin of the end-effector frame) against the real pipe, a unilateral spring-damper
  along the outward surface normal with Coulomb-like (smoothed) friction.
- F/T sensor at the wrist: the contact wrench moved to the sensor frame, plus white Gaussian noise.

Frames: world as the robot model states it (NED for GIRONA500), vehicle body frame {B} at the centre of
gravity, body twist nu = [u, v, w, p, q, r] (m/s, rad/s, in {B}), zeta = [x, y, z, yaw, pitch, roll, q].
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aeroqp import _core
from aeroqp.errors import BoundsError
from aeroqp.force._checks import as_scalar, as_vector, instance_of, scalar_field, unit_vector, within
from aeroqp.planning.pipe_path import Pipe

VEHICLE_AXES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
"""Body-twist / body-wrench axes, in the order of nu = [u, v, w, p, q, r]."""
VELOCITY_CONTROLLED = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 1.0])
"""Axes closed by the vehicle velocity controller (GIRONA500 4-DOF configuration, seed 002 Sec. V-A)."""


@dataclass(frozen=True)
class VehicleParams:
    """Vehicle dynamics, velocity control and thrusters; every (6,) vector in body axes [u v w p q r].

    None of these numbers is in seed 002: they are plausible values for a GIRONA500-class vehicle
    (~140 kg, 1.5 m x 1 m x 1 m, SeaBotix-class thrusters; Ribas et al. 2011, the paper's ref [17]).
    """

    mass: np.ndarray = field(default_factory=lambda: np.array([190.0, 260.0, 260.0, 18.0, 28.0, 22.0]))
    """Rigid-body + added mass / inertia, kg and kg m^2."""
    linear_damping: np.ndarray = field(default_factory=lambda: np.array([30.0, 60.0, 60.0, 20.0, 30.0, 20.0]))
    """N s/m and N m s/rad."""
    quadratic_damping: np.ndarray = field(
        default_factory=lambda: np.array([60.0, 120.0, 120.0, 10.0, 10.0, 10.0])
    )
    """N s^2/m^2 and N m s^2/rad^2."""
    weight: float = 1400.0
    """Weight = buoyancy, N (neutrally buoyant)."""
    metacentric_height: float = 0.12
    """Distance of the centre of buoyancy above the centre of gravity, m (passive roll/pitch stability; the
    GIRONA500's buoyant upper hulls sit well above its lower hull)."""
    velocity_gain: np.ndarray = field(default_factory=lambda: np.array([500.0, 500.0, 200.0, 0.0, 0.0, 60.0]))
    """Proportional gain of the velocity controller, N/(m/s) and N m/(rad/s); heave lower (Sec. V-C)."""
    velocity_integral_gain: np.ndarray = field(
        default_factory=lambda: np.array([100.0, 100.0, 30.0, 0.0, 0.0, 10.0])
    )
    """Integral gain, N/m and N m/rad; heave lower (Sec. V-C)."""
    thrust_limit: np.ndarray = field(default_factory=lambda: np.array([50.0, 25.0, 50.0, 0.0, 15.0, 17.0]))
    """Saturation of the thrust wrench, N and N m: two surge, one sway and two heave thrusters; the heave
    pair also gives a pitch torque (used by the feed-forward wrench only, Sec. V-A); roll is not actuated."""
    thruster_time_constant: np.ndarray = field(
        default_factory=lambda: np.array([0.15, 0.15, 0.3, 0.15, 0.3, 0.15])
    )
    """First-order thruster response, s; the heave thrusters are slower (poor heave control, Sec. V-C)."""

    def __post_init__(self) -> None:
        for name in (
            "mass", "linear_damping", "quadratic_damping", "velocity_gain", "velocity_integral_gain",
            "thrust_limit", "thruster_time_constant",
        ):
            arr = as_vector(name, getattr(self, name), 6)
            if np.any(arr < 0.0):
                raise BoundsError(f"{name} must be >= 0, got {arr}")
            object.__setattr__(self, name, arr)
        if np.any(self.mass <= 0.0) or np.any(self.thruster_time_constant <= 0.0):
            raise BoundsError("mass and thruster_time_constant must be > 0 on every axis")
        scalar_field(self, "weight", low=0.0)
        scalar_field(self, "metacentric_height")


@dataclass(frozen=True)
class ArmParams:
    """Screw-driven arm joints (seed 002 Sec. V-A: "powerful but slow", friction velocity dead-band).

    The paper gives no numbers; these are plausible for an ECA 5E Micro-class electric arm.
    """

    dead_band: float = 0.01
    """Commanded speeds below this do not move the joint, rad/s."""
    time_constant: float = 0.1
    """First-order response of the joint velocity, s."""
    stop_margin: float = 0.05
    """Mechanical stops this far outside the model's joint limits, rad."""

    def __post_init__(self) -> None:
        for name in ("dead_band", "stop_margin"):
            scalar_field(self, name, low=0.0)
        scalar_field(self, "time_constant", low=0.0, strict_low=True)


@dataclass(frozen=True)
class ContactParams:
    """Tool-tip/pipe contact and the wrist F/T sensor; not in seed 002, values chosen as plausible.

    stiffness (N/m) lumps the PVC pipe, its aluminium rig, the tool and the sensor; damping (N s/m) makes
    the impact of the 260 kg (with added mass) vehicle on that spring about 0.4 of critical, so a slow touch
    does not bounce;
    friction: Coulomb coefficient, smoothed below ``slip_speed`` m/s; force_noise (N) and torque_noise
    (N m): standard deviation of the sensor noise (strain-gauge class).
    """

    stiffness: float = 2500.0
    damping: float = 600.0
    friction: float = 0.3
    slip_speed: float = 0.005
    force_noise: float = 0.15
    torque_noise: float = 0.01

    def __post_init__(self) -> None:
        for name in ("stiffness", "damping", "friction", "force_noise", "torque_noise"):
            scalar_field(self, name, low=0.0)
        scalar_field(self, "slip_speed", low=0.0, strict_low=True)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a x b for 3-vectors (numpy.cross costs ~20x more on single vectors; this runs every plant step)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def rotation_zyx(yaw: float, pitch: float, roll: float) -> np.ndarray:
    """R_world_body = Rz(yaw) Ry(pitch) Rx(roll) (3, 3)."""
    cy, sy = np.cos(yaw), np.sin(yaw)
    cp, sp = np.cos(pitch), np.sin(pitch)
    cr, sr = np.cos(roll), np.sin(roll)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def euler_rates(pitch: float, roll: float, omega_body: np.ndarray) -> np.ndarray:
    """(yaw_dot, pitch_dot, roll_dot) from the body angular velocity [p, q, r] (ZYX angles, rad/s)."""
    p, q, r = omega_body
    cr, sr = np.cos(roll), np.sin(roll)
    cp, tp = np.cos(pitch), np.tan(pitch)
    return np.array([(sr * q + cr * r) / cp, cr * q - sr * r, p + tp * (sr * q + cr * r)])


def body_rates(pitch: float, roll: float, rates_zyx: np.ndarray) -> np.ndarray:
    """Body angular velocity [p, q, r] from the ZYX angle rates (yaw_dot, pitch_dot, roll_dot), rad/s; the
    inverse of :func:`euler_rates`."""
    yaw_dot, pitch_dot, roll_dot = rates_zyx
    cr, sr = np.cos(roll), np.sin(roll)
    cp, sp = np.cos(pitch), np.sin(pitch)
    return np.array([roll_dot - sp * yaw_dot, cr * pitch_dot + sr * cp * yaw_dot, -sr * pitch_dot + cr * cp * yaw_dot])


class UnderwaterPlant:
    """Vehicle + arm + pipe contact + wrist F/T sensor, stepped with semi-implicit Euler.

    robot: an aeroqp VehicleManipulator (ee frame = tool tip, frame ``sensor_frame`` = F/T sensor), used by
    the plant alone (it overwrites the model's kinematics data at every step).
    pipe: the real pipe the tool touches (its radius is the true one).
    zeta0: initial configuration (n_dof,); the vehicle starts at rest.
    gravity_world: (3,) gravity vector of the robot's world frame (its direction sets "up" for buoyancy).
    dt: integration step, s.
    """

    def __init__(
        self,
        robot,
        pipe: Pipe,
        zeta0,
        gravity_world,
        *,
        vehicle: VehicleParams | None = None,
        arm: ArmParams | None = None,
        contact: ContactParams | None = None,
        sensor_frame: str = "wrist",
        dt: float = 0.005,
        seed: int = 0,
    ) -> None:
        self.robot = robot
        self.pipe = instance_of("pipe", pipe, Pipe)
        self.vehicle = vehicle or VehicleParams()
        self.arm = arm or ArmParams()
        self.contact = contact or ContactParams()
        self.dt = as_scalar("dt", dt, low=0.0, strict_low=True)
        self.sensor_frame = sensor_frame
        robot.frame_id(sensor_frame)  # UnknownNameError when the model has no such frame
        self._ee_id = robot.frame_id(robot.ee_frame)
        self._J_tip = np.zeros((6, robot.n_dof), order="F")
        self._down_world = unit_vector("gravity_world", gravity_world)
        n = robot.n_dof
        self.zeta = as_vector("zeta0", zeta0, n)
        self.n_arm = n - 6
        self._q_lo = robot.lower - self.arm.stop_margin
        self._q_hi = robot.upper + self.arm.stop_margin
        self._qdot_max = np.where(np.isfinite(robot.velocity_limit), robot.velocity_limit, np.inf)
        within("zeta0 joints", self.zeta[6:], self._q_lo, self._q_hi, "the mechanical stops")
        # exact discretisation of the first-order lags over one step
        self._thrust_alpha = 1.0 - np.exp(-self.dt / self.vehicle.thruster_time_constant)
        self._joint_alpha = 1.0 - np.exp(-self.dt / self.arm.time_constant)
        self.nu = np.zeros(6)
        self.qdot = np.zeros(self.n_arm)
        self.thrust = np.zeros(6)
        self._vel_integral = np.zeros(6)
        self.time = 0.0
        self._rng = np.random.default_rng(seed)
        self.contact_wrench_world = np.zeros(6)
        """Wrench of the pipe on the tool tip [f; tau about the tip], world axes (N, N m)."""
        self.penetration = 0.0
        """Depth of the tool tip inside the real pipe surface, m (0 when not touching)."""

    # ---- outputs ----------------------------------------------------------------------------------------
    @property
    def R_world_body(self) -> np.ndarray:
        """Body-to-world rotation R_world_body (3 x 3) of the current yaw, pitch, roll (ZYX)."""
        return rotation_zyx(*self.zeta[3:6])

    def sensor_reading(self) -> np.ndarray:
        """Noisy F/T measurement (6,) [f (N); tau (N m)]: the pipe's wrench on the tool, in the sensor frame
        about its origin."""
        T_world_s = self.robot.frame_pose(self.zeta, self.sensor_frame)
        p_tip = self.robot.ee_pose(self.zeta)[:3, 3]
        f_w, tau_tip_w = self.contact_wrench_world[:3], self.contact_wrench_world[3:]
        tau_s_w = tau_tip_w + _cross(p_tip - T_world_s[:3, 3], f_w)
        R_ws = T_world_s[:3, :3]
        noise = self._rng.normal(size=6) * np.repeat([self.contact.force_noise, self.contact.torque_noise], 3)
        return np.concatenate([R_ws.T @ f_w, R_ws.T @ tau_s_w]) + noise

    # ---- dynamics ---------------------------------------------------------------------------------------
    def _contact(self, T_world_ee: np.ndarray, v_world_tip: np.ndarray) -> np.ndarray:
        """Contact force (3,) of the real pipe on the tool tip, world axes; updates ``penetration``."""
        c = self.contact
        pipe = self.pipe
        p = T_world_ee[:3, 3]
        l_p, phi, dist = pipe.cylindrical_unchecked(p)
        depth = pipe.radius - dist
        if depth <= 0.0 or abs(l_p) > pipe.length / 2.0:
            self.penetration = 0.0
            return np.zeros(3)
        self.penetration = depth
        n = pipe.normal(phi)
        v_n = float(v_world_tip @ n)
        f_n = max(c.stiffness * depth - c.damping * v_n, 0.0)
        v_t = v_world_tip - v_n * n
        speed_t = float(np.linalg.norm(v_t))
        friction = np.zeros(3)
        if speed_t > 0.0:
            friction = -c.friction * f_n * np.tanh(speed_t / c.slip_speed) * v_t / speed_t
        return f_n * n + friction

    def _restoring(self, R_wb: np.ndarray) -> np.ndarray:
        """Hydrostatic wrench (6,) in {B}: neutral buoyancy, centre of buoyancy above the CG."""
        down_body = R_wb.T @ self._down_world
        # the centre of buoyancy is fixed in the body, above the CG along "up" of the body at zero attitude
        r_cb = -self.vehicle.metacentric_height * self._down_world
        buoyancy = -self.vehicle.weight * down_body
        return np.concatenate([np.zeros(3), _cross(r_cb, buoyancy)])

    def step(self, nu_ref, qdot_ref, wrench_ff=None, duration: float | None = None) -> None:
        """Advance ``duration`` s (default one ``dt``) holding the commands.

        nu_ref: (6,) body-twist reference; only surge, sway, heave and yaw rate are used.
        qdot_ref: (n_arm,) joint velocity commands, rad/s.
        wrench_ff: (6,) feed-forward thrust wrench in {B} (seed 002 eq 3), added before saturation.
        """
        nu_ref = as_vector("nu_ref", nu_ref, 6) * VELOCITY_CONTROLLED
        qdot_ref = as_vector("qdot_ref", qdot_ref, self.n_arm)
        ff = np.zeros(6) if wrench_ff is None else as_vector("wrench_ff", wrench_ff, 6)
        duration = self.dt if duration is None else as_scalar("duration", duration, low=0.0)
        n_steps = max(int(round(duration / self.dt)), 1)
        for _ in range(n_steps):
            self._substep(nu_ref, qdot_ref, ff)

    def _substep(self, nu_ref: np.ndarray, qdot_ref: np.ndarray, ff: np.ndarray) -> None:
        vp, dt = self.vehicle, self.dt
        R_wb = self.R_world_body
        robot = self.robot
        robot.update(self.zeta)
        T_world_ee = robot.core_data.frame_pose(self._ee_id)
        _core.frame_jacobian_body_twist(robot.core_model, robot.core_data, self._ee_id, self._J_tip)
        v_tip = self._J_tip[:3] @ np.concatenate([self.nu, self.qdot])
        f_world = self._contact(T_world_ee, v_tip)
        self.contact_wrench_world = np.concatenate([f_world, np.zeros(3)])
        f_body = R_wb.T @ f_world
        r_body_tip = R_wb.T @ (T_world_ee[:3, 3] - self.zeta[:3])
        tau_contact = np.concatenate([f_body, _cross(r_body_tip, f_body)])

        # velocity controller: PI + drag feed-forward on the controlled axes
        err = (nu_ref - self.nu) * VELOCITY_CONTROLLED
        self._vel_integral += err * dt
        drag_ff = (vp.linear_damping + vp.quadratic_damping * np.abs(nu_ref)) * nu_ref
        command = vp.velocity_gain * err + vp.velocity_integral_gain * self._vel_integral + drag_ff
        command = command * VELOCITY_CONTROLLED + ff
        # first-order thrusters, then saturation
        self.thrust += (command - self.thrust) * self._thrust_alpha
        tau_thr = np.clip(self.thrust, -vp.thrust_limit, vp.thrust_limit)

        drag = (vp.linear_damping + vp.quadratic_damping * np.abs(self.nu)) * self.nu
        nu_dot = (tau_thr + tau_contact + self._restoring(R_wb) - drag) / vp.mass
        self.nu = self.nu + dt * nu_dot
        self.zeta[:3] += dt * (R_wb @ self.nu[:3])
        self.zeta[3:6] += dt * euler_rates(self.zeta[4], self.zeta[5], self.nu[3:])

        # arm: dead-band, speed limit, first-order response, mechanical stops
        am = self.arm
        target = np.where(np.abs(qdot_ref) < am.dead_band, 0.0, np.clip(qdot_ref, -self._qdot_max, self._qdot_max))
        self.qdot += (target - self.qdot) * self._joint_alpha
        q = self.zeta[6:] + dt * self.qdot
        at_stop = (q <= self._q_lo) | (q >= self._q_hi)
        self.qdot[at_stop] = 0.0
        self.zeta[6:] = np.clip(q, self._q_lo, self._q_hi)
        self.time += dt
