"""Simulated CARMA arm on a fixed base: DC gearmotors, joint friction, potentiometers (seed 003 Sec. IV).

Dynamics. The four motors sit in the base and each drives one link's absolute angle theta_i through bevel
gears and belts (models.carma). With the reflected rotor inertia J_r on every theta_i, the motion obeys

    (M_theta(theta) + J_r I) theta_ddot = tau_motor + tau_friction - b_theta(theta, theta_dot),

where M_theta = D^T M_q D and b_theta = D^T h_q come from the Pinocchio model of the URDF (relative joints
q = D theta). Pinocchio's ABA gives y = M_theta^-1 (tau - b_theta) = D^-1 aba(q, q_dot, D^-T tau) and its
inverse inertia W = M_theta^-1 (computeMinverse, the same recursion), so that the rotor inertia enters as
theta_ddot = (I + W J_r)^-1 y.

Motors: tau_motor = tau_stall (u - theta_dot / omega_0) for the normalised voltage u in [-1, 1] (a DC motor
with negligible inductance, back-EMF as damping). Friction per joint: viscous b theta_dot plus dry friction
with a static (breakaway) level above the Coulomb (sliding) level, integrated by a time-stepping scheme
(semi-implicit Euler): each substep solves for the dry-friction torques, within their bounds, that stop the
joints they can stop (a box-constrained problem in the coupled inverse inertia, projected Gauss-Seidel), so
a joint at rest stays exactly at rest until the load exceeds its static friction.

Sensors: linear potentiometers read by a 10-bit ADC (seed 003 Sec. IV-A): angle + Gaussian noise, quantised.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from aeroqp.control._checks import channel_array, positive
from aeroqp.dynamics.planar_rnea import STANDARD_GRAVITY_M_S2
from aeroqp.errors import BoundsError, ShapeError
from aeroqp.models import carma


@dataclass(frozen=True)
class CarmaPlantParameters:
    """Actuators, friction and sensors of the CARMA prototype. Torques in N m at the joint, angles in rad."""

    stall_torque_nm: float = 2 * 0.49
    """Joint torque at u = 1 with the motor stalled. The Pololu 298:1 Micro Metal Gearmotor HP of seed 003
    Sec. IV-A gives ~0.49 N m (~5 kg cm) at its rated 6 V (Pololu data); driven here at 12 V (plausible motor
    shield supply, not in seed 003), which doubles stall torque and no-load speed. 1:1 bevel-gear and belt
    transmission to the joint (plausible, not in seed 003)."""
    no_load_speed_rad_s: float = 2 * 10.5
    """Same gearmotor, ~100 rpm at 6 V (Pololu data), doubled at 12 V (see ``stall_torque_nm``)."""
    rotor_inertia_kgm2: float = 5e-9 * 298.0**2
    """Reflected rotor inertia: plausible 5e-9 kg m^2 for a 10x12 mm micro motor times the 298:1 ratio squared."""
    static_friction_nm: float = 0.025
    """Not in seed 003 (which blames static friction for most of its tracking error): plausible breakaway
    torque of gearbox, bevel gears, belt tensioners and potentiometer slider, ~5 % of stall."""
    coulomb_friction_nm: float = 0.018
    """Not in seed 003: plausible sliding friction, below the static level."""
    viscous_friction_nms: float = 2e-3
    """Not in seed 003: plausible viscous friction of gears and belts (back-EMF damping is in the motor)."""
    pot_noise_rad: float = 1.5e-3
    """Not in seed 003: plausible potentiometer + ADC noise (standard deviation, ~0.5 ADC count)."""
    pot_range_rad: float = np.pi
    """Not in seed 003: plausible joint range spread over the potentiometer travel (the +-90 deg limits)."""
    adc_counts: int = 1024
    """Arduino Mega 2560 10-bit ADC (seed 003 Sec. IV-A names the board)."""
    gravity_m_s2: float = STANDARD_GRAVITY_M_S2
    """Gravity along x_0 (level base)."""

    def __post_init__(self) -> None:
        for name in ("stall_torque_nm", "no_load_speed_rad_s", "pot_range_rad"):
            positive(getattr(self, name), name)
        for name in ("rotor_inertia_kgm2", "static_friction_nm", "coulomb_friction_nm",
                     "viscous_friction_nms", "pot_noise_rad", "gravity_m_s2"):
            if not np.isfinite(getattr(self, name)) or getattr(self, name) < 0.0:
                raise BoundsError(f"{name}: must be finite and >= 0, got {getattr(self, name)}")
        if self.coulomb_friction_nm > self.static_friction_nm:
            raise BoundsError("coulomb_friction_nm must not exceed static_friction_nm")
        if int(self.adc_counts) < 2:
            raise BoundsError(f"adc_counts: need at least 2 counts, got {self.adc_counts}")


_REST_RAD_S = 1e-9  # below this a joint counts as at rest (static friction applies)
_GAUSS_SEIDEL_SWEEPS = 50


def _dry_friction(v_free: list[float], h: list[list[float]], bound: list[float]) -> np.ndarray:
    """Torques f, |f_i| <= bound_i, making v_free + h f zero where possible (projected Gauss-Seidel).

    ``h`` = dt G is symmetric positive definite. Each sweep sets f_i to the torque that stops joint i given
    the others, clipped to its bound: a joint that can be stopped stops, one that cannot gets the full
    friction against its motion. Plain floats: this runs at every substep on 4 joints.
    """
    n = len(v_free)
    f = [0.0] * n
    v = list(v_free)
    for _ in range(_GAUSS_SEIDEL_SWEEPS):
        largest_change = 0.0
        for i in range(n):
            f_new = min(max(f[i] - v[i] / h[i][i], -bound[i]), bound[i])
            change = f_new - f[i]
            if change != 0.0:
                column = h[i]  # h is symmetric: column i = row i
                for j in range(n):
                    v[j] += column[j] * change
                f[i] = f_new
                largest_change = max(largest_change, abs(change))
        if largest_change <= 1e-12 * max(bound + [1e-300]):
            break
    return np.array(f)


class CarmaPlant:
    """The arm's joint dynamics, stepped at the controller period ``ts`` [s] with ``substeps`` substeps.

    State: absolute link angles ``theta`` (4,) [rad] and rates ``theta_dot`` (4,) [rad/s].
    """

    def __init__(self, ts: float, substeps: int = 11, params: CarmaPlantParameters | None = None,
                 theta0: object = carma.THETA_RETRACTED_RAD, seed: int = 0,
                 arm: carma.CarmaParameters | None = None) -> None:
        self.params = params or CarmaPlantParameters()
        self.ts = positive(ts, "ts")
        if int(substeps) < 1:
            raise BoundsError(f"substeps: need at least 1, got {substeps}")
        self.substeps = int(substeps)
        self.dt = self.ts / self.substeps
        self.model = pin.buildModelFromXML(carma.urdf(arm))
        # Level base: gravity along x_0 (down), i.e. R_world_base (g, 0, 0) in the root frame.
        self.model.gravity.linear = carma.R_VEHICLE_BASE @ np.array([self.params.gravity_m_s2, 0.0, 0.0])
        self.data = self.model.createData()
        self.theta = channel_array(theta0, "theta0", carma.N_JOINTS).copy()
        self.theta_dot = np.zeros(carma.N_JOINTS)
        self.theta_ddot = np.zeros(carma.N_JOINTS)
        self.rng = np.random.default_rng(seed)
        p = self.params
        self._identity = np.eye(carma.N_JOINTS)
        self._lsb = p.pot_range_rad / (int(p.adc_counts) - 1)

    def motor_torque(self, u: np.ndarray, theta_dot: np.ndarray) -> np.ndarray:
        """Joint torque (4,) [N m] of the gearmotors at normalised voltage u (4,) and joint rate theta_dot."""
        p = self.params
        return p.stall_torque_nm * (u - theta_dot / p.no_load_speed_rad_s)

    def accelerations(self, theta: np.ndarray, theta_dot: np.ndarray, tau_theta: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """theta_ddot (4,) under torques tau_theta (4,) [N m], and the inverse inertia G (4, 4).

        G = (M_theta + J_r I)^-1 maps extra torques to extra accelerations (the friction in :meth:`step`).
        """
        d, d_inv = carma.Q_FROM_THETA, carma.THETA_FROM_Q
        q = d @ theta
        tau_q = d_inv.T @ tau_theta  # D^-T tau_theta, from tau_theta . dtheta = tau_q . dq
        y = d_inv @ pin.aba(self.model, self.data, q, d @ theta_dot, tau_q)  # M_theta^-1 (tau - b_theta)
        w_theta = d_inv @ pin.computeMinverse(self.model, self.data, q) @ d_inv.T  # D^-1 M_q^-1 D^-T
        # (M_theta + J_r I)^-1 = (I + J_r W)^-1 W with W = M_theta^-1
        rotor = np.linalg.inv(self._identity + self.params.rotor_inertia_kgm2 * w_theta)
        return rotor @ y, rotor @ w_theta

    def step(self, u: object, log: np.ndarray | None = None) -> None:
        """Advance one controller period under normalised motor voltages u (4,), clipped to [-1, 1].

        ``log``: optional (substeps, 3, 4) array; row i receives [theta, theta_dot, theta_ddot] at the start of
        substep i (time i * dt into the period), theta_ddot being the acceleration applied over that substep.
        """
        u_k = np.clip(channel_array(u, "u", carma.N_JOINTS), -1.0, 1.0)
        if log is not None and log.shape != (self.substeps, 3, carma.N_JOINTS):
            raise ShapeError(f"log: expected shape ({self.substeps}, 3, {carma.N_JOINTS}), got {log.shape}")
        p, dt = self.params, self.dt
        for i in range(self.substeps):
            tau = self.motor_torque(u_k, self.theta_dot) - p.viscous_friction_nms * self.theta_dot
            acc_free, g_inv = self.accelerations(self.theta, self.theta_dot, tau)
            v_free = self.theta_dot + dt * acc_free
            at_rest = np.abs(self.theta_dot) < _REST_RAD_S
            bound = np.where(at_rest, p.static_friction_nm, p.coulomb_friction_nm)
            friction = _dry_friction(v_free.tolist(), (dt * g_inv).tolist(), bound.tolist())
            v_next = v_free + dt * (g_inv @ friction)
            v_next[np.abs(v_next) < _REST_RAD_S] = 0.0
            self.theta_ddot = (v_next - self.theta_dot) / dt
            if log is not None:
                log[i, 0], log[i, 1], log[i, 2] = self.theta, self.theta_dot, self.theta_ddot
            self.theta_dot = v_next
            self.theta = self.theta + dt * v_next

    def base_wrench(self, theta: object, theta_dot: object, theta_ddot: object) -> np.ndarray:
        """True wrench [F_x, F_y, M_z] (..., 3) of the arm on the base, from Pinocchio's RNEA.

        The reference the estimate of dynamics.planar_rnea is compared with: data.f[1], the spatial force the
        base applies on the subtree of joint 1, turned into the base frame (a rotation by theta_1 about z_0),
        with its sign flipped. Inputs (..., 4): absolute angles, rates and accelerations.
        """
        th = np.asarray(theta, dtype=float)
        arrays = np.broadcast_arrays(th, np.asarray(theta_dot, dtype=float), np.asarray(theta_ddot, dtype=float))
        if th.shape[-1:] != (carma.N_JOINTS,):
            raise ShapeError(f"theta: expected shape (..., {carma.N_JOINTS}), got {th.shape}")
        flat = [a.reshape(-1, carma.N_JOINTS) @ carma.Q_FROM_THETA.T for a in arrays]
        out = np.empty((flat[0].shape[0], 3))
        for k in range(out.shape[0]):
            pin.rnea(self.model, self.data, flat[0][k], flat[1][k], flat[2][k])
            f_joint1 = self.data.f[1]
            c, s = np.cos(flat[0][k, 0]), np.sin(flat[0][k, 0])
            fx, fy = f_joint1.linear[0], f_joint1.linear[1]
            out[k] = (-(c * fx - s * fy), -(s * fx + c * fy), -f_joint1.angular[2])
        return out.reshape(arrays[0].shape[:-1] + (3,))

    def read_potentiometers(self) -> np.ndarray:
        """Measured absolute joint angles (4,) [rad]: true angle + noise, quantised to the ADC step."""
        noisy = self.theta + self.rng.normal(scale=self.params.pot_noise_rad, size=carma.N_JOINTS)
        return self._lsb * np.round(noisy / self._lsb)
