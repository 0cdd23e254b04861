"""Recursive Newton-Euler inverse dynamics of a planar serial arm in absolute link angles (seed 003 Sec. III-A).

The arm moves in the (x_0, y_0) plane of its base frame; link i has length l_i, its CoG on its x_i axis at
c_i from joint O_i, mass m_i and inertia I_iz about its CoG along z_0. The coordinates are the *absolute*
link angles theta_i (angle of x_i from x_0 towards y_0), as in seed 003 where each motor drives one link's
orientation through belts. Every routine broadcasts over leading batch dimensions, so a whole log of
joint readings is processed in one call.

Wrench convention: [F_x, F_y, M_z] is the wrench the arm exerts on the vehicle base at O_0 (= O_1),
expressed in the base frame. At rest under gravity g_base it is the arm's weight (F = sum m_i g_base) and
its moment about O_0, so it is what a force/torque sensor between base and vehicle reads (seed 003 Sec. V-C).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroqp.errors import ModelError, NonFiniteError, ShapeError

STANDARD_GRAVITY_M_S2 = 9.80665


def _cross2(ax: np.ndarray, ay: np.ndarray, bx: np.ndarray, by: np.ndarray) -> np.ndarray:
    """z component of the cross product of planar vectors a and b."""
    return ax * by - ay * bx


@dataclass(frozen=True)
class PlanarArm:
    """Inertial description of a planar serial arm; arrays of shape (n,) in m, kg, kg m^2.

    ``gravity_base_m_s2``: gravity (2,) in the base frame's (x_0, y_0) plane. The default, (g, 0), is a level
    vehicle with x_0 pointing down as in seed 003 Fig. 4. For a tilted or accelerating vehicle pass the in-plane
    part of R_world_base^T (g_world - a_world_base).
    """

    link_length_m: np.ndarray
    com_x_m: np.ndarray
    mass_kg: np.ndarray
    izz_kgm2: np.ndarray
    gravity_base_m_s2: np.ndarray = (STANDARD_GRAVITY_M_S2, 0.0)

    def __post_init__(self) -> None:
        n = np.asarray(self.link_length_m).shape
        if len(n) != 1 or n[0] < 1:
            raise ShapeError(f"link_length_m: expected shape (n,) with n >= 1, got {n}")
        for name in ("link_length_m", "com_x_m", "mass_kg", "izz_kgm2", "gravity_base_m_s2"):
            value = np.array(getattr(self, name), dtype=float)
            expected = (2,) if name == "gravity_base_m_s2" else n
            if value.shape != expected:
                raise ShapeError(f"{name}: expected shape {expected}, got {value.shape}")
            if not np.all(np.isfinite(value)):
                raise NonFiniteError(f"{name}: values must be finite, got {value}")
            value.setflags(write=False)
            object.__setattr__(self, name, value)
        if np.any(self.mass_kg < 0.0) or np.any(self.izz_kgm2 < 0.0):
            raise ModelError("mass_kg and izz_kgm2 must be non-negative")

    @classmethod
    def carma(cls, gravity_base_m_s2: object = (STANDARD_GRAVITY_M_S2, 0.0), **overrides: object) -> PlanarArm:
        """The CARMA arm of seed 003 Table I (``overrides``: fields of models.carma.CarmaParameters)."""
        from aeroqp.models import carma

        p = carma.parameters(**overrides)
        return cls(np.array(p.link_length_m), np.array(p.com_x_m), np.array(p.link_mass_kg),
                   np.array(p.link_izz_kgm2), np.asarray(gravity_base_m_s2, dtype=float))

    @property
    def n_joints(self) -> int:
        """Number of revolute joints (= links) of the planar arm."""
        return int(self.link_length_m.shape[0])

    def _check(self, name: str, value: object) -> np.ndarray:
        arr = np.asarray(value, dtype=float)
        if arr.shape[-1:] != (self.n_joints,):
            raise ShapeError(f"{name}: expected shape (..., {self.n_joints}), got {arr.shape}")
        if not np.all(np.isfinite(arr)):
            raise NonFiniteError(f"{name}: values must be finite")
        return arr

    def inverse_dynamics(self, theta: object, theta_dot: object, theta_ddot: object,
                         gravity: bool = True) -> tuple[np.ndarray, np.ndarray]:
        """Base wrench and joint torques of the motion (theta, theta_dot, theta_ddot), each (..., n) [rad, /s, /s^2].

        seed 003 eq 1 by the recursion of Sec. III-A: a forward pass gives the acceleration of every joint
        O_i and CoG, a backward pass from the free tip (no contact force at E) gives the force F_i and the
        moment M_i (about O_i) that link i-1 applies on link i.

        Returns ``(w_base, tau_theta)``: w_base (..., 3) = [F_x, F_y, M_z] exerted by the arm on the base
        [N, N, N m] and tau_theta (..., n) the torques on the absolute coordinates theta [N m] (motor torques
        with an ideal transmission). ``gravity=False`` drops the gravity terms.
        """
        th = self._check("theta", theta)
        thd = self._check("theta_dot", theta_dot)
        thdd = self._check("theta_ddot", theta_ddot)
        th, thd, thdd = np.broadcast_arrays(th, thd, thdd)
        ux, uy = np.cos(th), np.sin(th)
        # Acceleration of a point at distance s along link i relative to O_i: s (thdd n_i - thd^2 u_i),
        # with n_i = (-uy, ux) the normal of the link.
        rel_x = -thdd * uy - thd**2 * ux
        rel_y = thdd * ux - thd**2 * uy
        ax_joint = np.cumsum(self.link_length_m * rel_x, axis=-1) - self.link_length_m * rel_x
        ay_joint = np.cumsum(self.link_length_m * rel_y, axis=-1) - self.link_length_m * rel_y
        g = self.gravity_base_m_s2 if gravity else np.zeros(2)
        # m_i (a_ci - g): net force the neighbours must supply to link i.
        fx = self.mass_kg * (ax_joint + self.com_x_m * rel_x - g[0])
        fy = self.mass_kg * (ay_joint + self.com_x_m * rel_y - g[1])
        inertial_moment = self.izz_kgm2 * thdd + self.com_x_m * _cross2(ux, uy, fx, fy)
        F_x = np.zeros(th.shape[:-1])
        F_y = np.zeros(th.shape[:-1])
        M_z = np.zeros(th.shape[:-1])
        moments = np.empty_like(th)
        for i in range(self.n_joints - 1, -1, -1):
            # F_i = m_i (a_ci - g) + F_(i+1);  M_i = I_i thdd_i + c_i u_i x m_i (a_ci - g) + l_i u_i x F_(i+1)
            #       + M_(i+1)
            M_z = (M_z + inertial_moment[..., i]
                   + self.link_length_m[i] * _cross2(ux[..., i], uy[..., i], F_x, F_y))
            F_x = F_x + fx[..., i]
            F_y = F_y + fy[..., i]
            moments[..., i] = M_z
        w_base = -np.stack([F_x, F_y, M_z], axis=-1)
        tau_theta = moments.copy()
        tau_theta[..., :-1] -= moments[..., 1:]
        return w_base, tau_theta

    def base_wrench(self, theta: object, theta_dot: object, theta_ddot: object) -> np.ndarray:
        """[F_x, F_y, M_z] (..., 3) exerted by the arm on the base [N, N, N m] (seed 003 eq 1)."""
        return self.inverse_dynamics(theta, theta_dot, theta_ddot)[0]

    def wrench_terms(self, theta: object, theta_dot: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The compact form of seed 003 eq 1: w_base = B(q) q_ddot + C(q, q_dot) q_dot + g(q).

        Returns B (..., 3, n), C (..., 3, n), g (..., 3). In absolute planar coordinates the velocity terms
        carry no products of different joint rates (every CoG acceleration is a sum of l_j thd_j^2 terms), so
        C(q, q_dot) = K(q) diag(q_dot) with K's column j the wrench of unit rate of joint j alone.
        """
        th = self._check("theta", theta)
        thd = self._check("theta_dot", theta_dot)
        n = self.n_joints
        zeros = np.zeros_like(th)
        g_q = self.base_wrench(th, zeros, zeros)
        unit = np.eye(n)
        th_batch = th[..., None, :]
        B = np.swapaxes(self.inverse_dynamics(th_batch, 0.0 * unit, unit, gravity=False)[0], -1, -2)
        K = np.swapaxes(self.inverse_dynamics(th_batch, unit, 0.0 * unit, gravity=False)[0], -1, -2)
        return B, K * thd[..., None, :], g_q
