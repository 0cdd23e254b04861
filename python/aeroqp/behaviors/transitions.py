"""Smooth transitions between compound behaviors (seed 000 Remark 5.1 and section VI-C).

Switching the compound behavior makes the reference velocities of the controlled variables jump. Two ways
to keep them continuous are provided:

- :class:`VelocityScalingFilter`, the paper's scaling law (seed 000 eq 18-19, after Dahl and Nielsen): the
  stacked reference velocities of every UAVM are tracked under an acceleration saturation, and the nominal
  time profile is slowed down (gamma < 1) while the saturation is active;
- :class:`ActivationBlend`, an alternative: for a fixed time after a switch the outgoing and incoming
  compound behaviors are both solved and their velocities are blended with a C2 activation profile.
"""

from __future__ import annotations

import numpy as np

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.force._checks import as_scalar, as_vector
from aeroqp.planning.quintic import evaluate_quintic, quintic_coefficients


def _positive_vector(value: float | np.ndarray, n: int, what: str) -> np.ndarray:
    arr = as_vector(what, value, n)
    if np.any(arr <= 0.0):
        raise BoundsError(f"{what}: every entry must be > 0")
    return arr


class VelocityScalingFilter:
    """Velocity scaling filter with acceleration saturation and adaptive gamma (seed 000 eq 18-19).

    n: size of the stacked reference velocity vector zeta*_c,r of all UAVMs.
    dt_s: update period [s] (the kinematic layer's, 0.02 s at 50 Hz).
    accel_limit: saturation of each filtered acceleration, scalar or (n,) [unit/s^2].
    gain_av: the diagonal of A_v, scalar or (n,) [1/s].
    alpha_gamma, alpha_f: the positive gains of the adaptive law eq 19.

    Discretised with forward Euler at ``dt_s``; the nominal acceleration in eq 18 is the difference of two
    successive nominal velocities (the nominal references are only known at the sampling instants).
    """

    def __init__(self, n: int, dt_s: float, accel_limit: float | np.ndarray, gain_av: float | np.ndarray,
                 alpha_gamma: float = 1.0, alpha_f: float = 1.0):
        if n < 1:
            raise BoundsError(f"n must be >= 1, got {n}")
        self.n = n
        self.dt_s = as_scalar("dt_s", dt_s, low=0.0, strict_low=True)
        self.accel_limit = _positive_vector(accel_limit, n, "accel_limit")
        self.gain_av = _positive_vector(gain_av, n, "gain_av")
        self.alpha_gamma = as_scalar("alpha_gamma", alpha_gamma, low=0.0, strict_low=True)
        self.alpha_f = as_scalar("alpha_f", alpha_f, low=0.0, strict_low=True)
        self.x_f = 0.0
        self.velocity = np.zeros(n)
        self.acceleration = np.zeros(n)
        self._nominal_prev: np.ndarray | None = None

    @property
    def gamma(self) -> float:
        """Current scaling factor gamma = 1 + alpha_gamma x_f (seed 000 eq 19)."""
        return 1.0 + self.alpha_gamma * self.x_f

    def reset(self, velocity: np.ndarray | None = None) -> None:
        """Restart from ``velocity`` (default zero) with gamma = 1."""
        self.velocity = np.zeros(self.n) if velocity is None else as_vector("velocity", velocity, self.n)
        self.acceleration = np.zeros(self.n)
        self.x_f = 0.0
        self._nominal_prev = None

    def step(self, nominal_velocity: np.ndarray) -> np.ndarray:
        """Advance one period with the nominal stacked velocity zeta*_c,r; returns the filtered one, (n,).

        Each period integrates eq 18-19 from the previous sample (previous nominal and filtered
        velocities), so that in the unsaturated regime with gamma = 1 the output equals the nominal.
        """
        nominal = as_vector("nominal_velocity", nominal_velocity, self.n)
        previous = nominal if self._nominal_prev is None else self._nominal_prev
        nominal_accel = (nominal - previous) / self.dt_s
        self._nominal_prev = nominal
        gamma = self.gamma
        # seed 000 eq 18: filtered acc = sat(gamma * nominal acc + A_v (gamma * nominal vel - filtered vel))
        raw = gamma * nominal_accel + self.gain_av * (gamma * previous - self.velocity)
        self.acceleration = np.clip(raw, -self.accel_limit, self.accel_limit)
        # seed 000 eq 19 (infinity norms)
        norm_hat = float(np.max(np.abs(self.velocity)))
        norm_nom = float(np.max(np.abs(previous)))
        if gamma * norm_nom >= norm_hat:
            x_f_dot = (-self.alpha_f * self.x_f + 1.0) * norm_hat - gamma * norm_nom
        else:
            x_f_dot = -self.alpha_f * self.x_f * norm_hat
        self.velocity = self.velocity + self.dt_s * self.acceleration
        # In continuous time eq 19 keeps gamma in [0, 1] when x_f starts at 0; the clamp stops a forward-Euler
        # step from overshooting that interval.
        self.x_f = float(np.clip(self.x_f + self.dt_s * x_f_dot, -1.0 / self.alpha_gamma, 0.0))
        return self.velocity.copy()


_REST_TO_REST = quintic_coefficients(0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0)  # 10 s^3 - 15 s^4 + 6 s^5


def quintic_activation(s: float) -> tuple[float, float, float]:
    """The rest-to-rest quintic h(s) = 10 s^3 - 15 s^4 + 6 s^5 on s clipped to [0, 1], with dh/ds, d2h/ds2.

    h rises from 0 to 1 with zero first and second derivatives at both ends (C2 once clipped).
    """
    if s <= 0.0:
        return 0.0, 0.0, 0.0
    if s >= 1.0:
        return 1.0, 0.0, 0.0
    h, dh, ddh = evaluate_quintic(_REST_TO_REST, s)
    return float(h), float(dh), float(ddh)


class ActivationBlend:
    """Continuous activation blend between the outgoing and the incoming compound behavior.

    duration_s: length of the blend [s]. After :meth:`start` at time t_s, :meth:`blend` returns
    (1 - h) v_old + h v_new with h the quintic profile of (t - t_s) / duration_s; while :attr:`active` the caller
    solves both compound behaviors.
    """

    def __init__(self, duration_s: float):
        self.duration_s = as_scalar("duration_s", duration_s, low=0.0, strict_low=True)
        self.previous: str | None = None
        self._t_start = -np.inf

    def start(self, t: float, previous: str) -> None:
        """A switch happened at ``t`` [s]; ``previous`` names the outgoing compound behavior."""
        self._t_start = as_scalar("t", t)
        self.previous = previous

    def weight(self, t: float) -> float:
        """Activation h(t) in [0, 1] of the incoming behavior (1 once the blend is over)."""
        return quintic_activation((t - self._t_start) / self.duration_s)[0]

    def active(self, t: float) -> bool:
        """Whether the outgoing behavior still contributes at time ``t``."""
        return self.previous is not None and self.weight(t) < 1.0

    def blend(self, t: float, v_old: np.ndarray, v_new: np.ndarray) -> np.ndarray:
        """(1 - h(t)) v_old + h(t) v_new; shapes must match."""
        v_old = np.asarray(v_old, dtype=float)
        v_new = np.asarray(v_new, dtype=float)
        if v_old.shape != v_new.shape:
            raise ShapeError(f"v_old: expected shape {v_new.shape} like v_new, got {v_old.shape}")
        h = self.weight(t)
        return (1.0 - h) * v_old + h * v_new
