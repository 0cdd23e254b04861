"""Adaptive admittance control of the end-effector contact wrench (seed 002, section III-A).

A compliant frame is attached to the stiff desired end-effector frame by a virtual mass-spring-damper
(seed 002 eq 1); the stiffness adapts itself so that the contact wrench reaches its desired value
(seed 002 eq 2). The offset eta_tilde = [x, y, z | roll, pitch, yaw] (m, rad) is expressed in the axes of
the stiff desired frame {E_d}; the compliant frame is ``T_world_ed @ T(eta_tilde)`` with the rotation
``Rz(yaw) Ry(pitch) Rx(roll)``.

Sign convention: ``h_ee`` is the wrench the environment applies to the end-effector, expressed in {E_d}
and taken about the end-effector origin ([f (N); tau (N m)]). The compliant frame therefore yields in
the direction of the contact wrench, as eq 1 is written.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from scipy.spatial.transform import Rotation

from aeroqp.errors import BoundsError
from aeroqp.force._checks import as_rotation, as_scalar, as_transform, as_vector

N_AXES = 6
"""Admittance axes: x, y, z (m) and roll, pitch, yaw (rad) of the stiff desired frame."""


@dataclass(frozen=True)
class AdmittanceParams:
    """Per-axis impedance parameters of seed 002 eq 1-2 (each a (6,) vector, axes [x y z | roll pitch yaw]).

    mass: M, kg (translation) / kg m^2 (rotation), > 0.
    damping: K_D, N s/m / N m s/rad, >= 0.
    stiffness: initial K_S, N/m / N m/rad, > 0.
    stiffness_gain: K_P of eq 2, (N/m) per (N s) on translation axes; 0 keeps the axis at constant stiffness.
    stiffness_min, stiffness_max: bounds keeping the adapted K_S positive and finite (the paper gives none;
    the integral of eq 2 stops winding up while K_S sits on a bound).
    """

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray
    stiffness_gain: np.ndarray = field(default_factory=lambda: np.zeros(N_AXES))
    stiffness_min: np.ndarray = field(default_factory=lambda: np.full(N_AXES, 1e-3))
    stiffness_max: np.ndarray = field(default_factory=lambda: np.full(N_AXES, 1e6))

    def __post_init__(self) -> None:
        for name in ("mass", "damping", "stiffness", "stiffness_gain", "stiffness_min", "stiffness_max"):
            object.__setattr__(self, name, as_vector(name, getattr(self, name), N_AXES))
        if np.any(self.mass <= 0.0):
            raise BoundsError(f"mass must be > 0 on every axis, got {self.mass}")
        if np.any(self.damping < 0.0):
            raise BoundsError(f"damping must be >= 0 on every axis, got {self.damping}")
        if np.any(self.stiffness_gain < 0.0):
            raise BoundsError(f"stiffness_gain must be >= 0 on every axis, got {self.stiffness_gain}")
        if np.any(self.stiffness_min <= 0.0) or np.any(self.stiffness_min > self.stiffness_max):
            raise BoundsError(
                f"need 0 < stiffness_min <= stiffness_max, got {self.stiffness_min} and {self.stiffness_max}"
            )
        if np.any(self.stiffness < self.stiffness_min) or np.any(self.stiffness > self.stiffness_max):
            raise BoundsError(f"stiffness {self.stiffness} must lie within [stiffness_min, stiffness_max]")


class AdmittanceModel:
    """Discrete-time adaptive admittance filter (seed 002 eq 1-2), one independent axis per diagonal entry.

    Each :meth:`step` holds the measured wrench constant over ``dt`` (zero-order hold), first integrates
    the stiffness law of eq 2 over that interval, then advances eq 1 exactly (closed-form matrix
    exponential) at the new stiffness. With constant stiffness the discrete states equal the
    continuous solution at the sample instants.
    """

    def __init__(self, params: AdmittanceParams) -> None:
        if not isinstance(params, AdmittanceParams):
            raise BoundsError(f"params must be an AdmittanceParams, got {type(params).__name__}")
        self.params = params
        self.reset()

    def reset(self) -> None:
        """Back to rest: zero offset and rate, stiffness at its initial value."""
        self.offset = np.zeros(N_AXES)
        """eta_tilde: pose offset of the compliant frame in {E_d}, (6,) [m, m, m, rad, rad, rad]."""
        self.rate = np.zeros(N_AXES)
        """d(eta_tilde)/dt, (6,) [m/s, rad/s]."""
        self.stiffness = self.params.stiffness.copy()
        """Current K_S(t), (6,)."""

    def step(self, h_ee: np.ndarray, h_ee_desired: np.ndarray, dt: float, adapt: bool = True) -> np.ndarray:
        """Advance ``dt`` s with the measured wrench ``h_ee`` (6,) and the desired one ``h_ee_desired`` (6,).

        Both wrenches act on the end-effector, expressed in {E_d} ([N, N, N, N m, N m, N m]).
        ``adapt=False`` holds the stiffness (the paper's "default parameters" before the desired force is
        set). Returns the new offset eta_tilde (6,).
        """
        h = as_vector("h_ee", h_ee, N_AXES)
        h_d = as_vector("h_ee_desired", h_ee_desired, N_AXES)
        dt = as_scalar("dt", dt, low=0.0, strict_low=True)
        if adapt:
            self._adapt_stiffness(h, h_d, dt)
        self._advance(h, dt)
        return self.offset.copy()

    def _adapt_stiffness(self, h: np.ndarray, h_d: np.ndarray, dt: float) -> None:
        # seed 002 eq 2: K_S(t) = K_P * integral(h_d - h) dt, with K_S(0) the initial stiffness.
        # Eq 2 is written for a desired wrench along the positive axis (8 N along z of {E} in the paper);
        # the sign of h_d makes a stiffer spring push harder along a negative axis too.
        direction = np.where(h_d < 0.0, -1.0, 1.0)
        k = self.stiffness + self.params.stiffness_gain * direction * (h_d - h) * dt
        self.stiffness = np.clip(k, self.params.stiffness_min, self.params.stiffness_max)

    def _advance(self, h: np.ndarray, dt: float) -> None:
        # seed 002 eq 1: M eta'' + K_D eta' + K_S eta = h_ee, per axis, stepped exactly for h held over dt.
        # With e = eta - h/K_S the system is homogeneous, e' = A e with A = [[0, 1], [-K_S/M, -K_D/M]], and
        # exp(A t) = exp(mu t) [C(t) I + S(t) (A - mu I)], mu = -K_D/(2M), beta^2 = mu^2 - K_S/M,
        # C = cosh(beta t), S = sinh(beta t)/beta (cos/sin when beta^2 < 0, S = t when beta = 0).
        p = self.params
        k = self.stiffness
        mu = -p.damping / (2.0 * p.mass)
        beta = np.sqrt((mu * mu - k / p.mass).astype(complex))
        bt = beta * dt
        c = np.cosh(bt).real
        small = np.abs(bt) < 1e-8
        s = np.where(small, dt, (np.sinh(bt) / np.where(small, 1.0, beta)).real)
        g = np.exp(mu * dt)
        x_ss = h / k
        e, v = self.offset - x_ss, self.rate
        # A - mu I = [[-mu, 1], [-K_S/M, -K_D/M - mu]]
        e_new = g * (c * e + s * (-mu * e + v))
        v_new = g * (c * v + s * (-(k / p.mass) * e + (-p.damping / p.mass - mu) * v))
        self.offset, self.rate = e_new + x_ss, v_new

    def compliant_pose(self, T_world_ed: np.ndarray) -> np.ndarray:
        """The compliant desired frame ``T_world_ed @ T(eta_tilde)`` (4x4) for a stiff desired frame (4x4)."""
        T_world_ed = as_transform("T_world_ed", T_world_ed)
        T_ed_c = np.eye(4)
        T_ed_c[:3, :3] = Rotation.from_euler("ZYX", self.offset[5:2:-1]).as_matrix()
        T_ed_c[:3, 3] = self.offset[:3]
        return T_world_ed @ T_ed_c

    def compliant_twist(self, R_world_ed: np.ndarray, twist_world_ed: np.ndarray) -> np.ndarray:
        """World-aligned twist [v; w] (6,) of the compliant frame, given the stiff frame's rotation and twist.

        The offset rate enters to first order in the offset angles (the admittance offsets stay small).
        """
        R = as_rotation("R_world_ed", R_world_ed)
        tw = as_vector("twist_world_ed", twist_world_ed, N_AXES)
        v, w = tw[:3], tw[3:]
        r_world = R @ self.offset[:3]
        v_c = v + np.cross(w, r_world) + R @ self.rate[:3]
        w_c = w + R @ self.rate[3:]
        return np.concatenate([v_c, w_c])
