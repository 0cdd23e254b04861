"""Quintic joint curves and the two-stage quintic trajectory of seed 001 (eq 10-12), vectorised.

Every function broadcasts over leading batch dimensions (many candidates, many joints). Angles rad,
velocities rad/s, accelerations rad/s^2, times s. Coefficients are ordered c0..c5 (ascending powers of t).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError


def quintic_coefficients(
    theta_s: np.ndarray,
    omega_s: np.ndarray,
    alpha_s: np.ndarray,
    theta_g: np.ndarray,
    omega_g: np.ndarray,
    alpha_g: np.ndarray,
    t_g: np.ndarray,
) -> np.ndarray:
    """Coefficients c (..., 6) of the quintic meeting angle, velocity, acceleration at t = 0 and t = t_g.

    seed 001 eq 12. The paper's fourth row is misprinted (it reads 30 theta_s + 30 theta_g over -2 t_g^4);
    solving the six boundary conditions gives
    c4 = (30 theta_s - 30 theta_g + 16 t_g omega_s + 14 t_g omega_g + 3 alpha_s t_g^2 - 2 alpha_g t_g^2) / (2 t_g^4),
    which is what is used (rows 1-3, 5, 6 are the paper's). All inputs broadcast together; t_g > 0.
    """
    ths, ws, als, thg, wg, alg, T = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (theta_s, omega_s, alpha_s, theta_g, omega_g, alpha_g, t_g))
    )
    T2 = T * T
    c = np.empty(T.shape + (6,))
    c[..., 0] = ths
    c[..., 1] = ws
    c[..., 2] = als / 2.0
    c[..., 3] = (20 * ths - 20 * thg + 12 * T * ws + 8 * T * wg + 3 * als * T2 - alg * T2) / (-2 * T2 * T)
    c[..., 4] = (30 * ths - 30 * thg + 16 * T * ws + 14 * T * wg + 3 * als * T2 - 2 * alg * T2) / (2 * T2 * T2)
    c[..., 5] = (12 * ths - 12 * thg + 6 * T * ws + 6 * T * wg + als * T2 - alg * T2) / (-2 * T2 * T2 * T)
    return c


@functools.lru_cache(maxsize=8)
def _stage_basis(n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Normalised sample times s = 0, 1/n, .., 1 and the basis rows of eq 10 there, each (6, n + 1):
    [s^k], [k s^(k-1)], [k (k-1) s^(k-2)] (read-only, cached per n)."""
    s = np.linspace(0.0, 1.0, n + 1)
    k = np.arange(6)[:, None]
    pos = s[None, :] ** k
    vel = np.zeros((6, s.size))
    acc = np.zeros((6, s.size))
    vel[1:] = k[1:] * s[None, :] ** (k[1:] - 1)
    acc[2:] = k[2:] * (k[2:] - 1) * s[None, :] ** (k[2:] - 2)
    for a in (s, pos, vel, acc):
        a.setflags(write=False)
    return s, pos, vel, acc


def evaluate_quintic(c: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Angle, velocity and acceleration of the quintic c (..., 6) at times t (seed 001 eq 10-11).

    t broadcasts against c[..., 0]. Returns three arrays of that broadcast shape.
    """
    t = np.asarray(t, dtype=float)
    c = np.asarray(c, dtype=float)
    c0, c1, c2, c3, c4, c5 = (c[..., k] for k in range(6))
    theta = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * c5))))
    omega = c1 + t * (2 * c2 + t * (3 * c3 + t * (4 * c4 + t * 5 * c5)))
    alpha = 2 * c2 + t * (6 * c3 + t * (12 * c4 + t * 20 * c5))
    return theta, omega, alpha


@dataclass(frozen=True)
class TwoStageQuintic:
    """Two-stage quintic joint trajectories of seed 001 (Fig. 3), for a batch of candidates.

    C_a, C_b: (..., m, 6) coefficients of stages a and b (each in its local time), T_a, T_b: (...,) stage
    durations (s); t_m = T_a, t_g = T_a + T_b. Built from the boundary set B of Sec. 5.1 by :meth:`from_boundary`.
    """

    C_a: np.ndarray
    C_b: np.ndarray
    T_a: np.ndarray
    T_b: np.ndarray

    @classmethod
    def from_boundary(
        cls,
        T_a: np.ndarray,
        T_b: np.ndarray,
        start: tuple[np.ndarray, np.ndarray, np.ndarray],
        middle: tuple[np.ndarray, np.ndarray, np.ndarray],
        goal: tuple[np.ndarray, np.ndarray, np.ndarray],
    ) -> TwoStageQuintic:
        """Trajectories from B = (t_m, t_g, Theta_s, Omega_s, A_s, Theta_m, Omega_m, A_m, Theta_g, Omega_g, A_g).

        T_a, T_b: (...,) stage durations (> 0). start, middle, goal: (angle, velocity, acceleration), each
        broadcastable to (..., m). Stage a goes start -> middle in T_a, stage b middle -> goal in T_b (eq 12).
        """
        T_a = np.asarray(T_a, dtype=float)
        T_b = np.asarray(T_b, dtype=float)
        for name, T in (("T_a", T_a), ("T_b", T_b)):
            if not np.all(np.isfinite(T)):
                raise NonFiniteError(f"{name} holds NaN or Inf")
            if np.any(T <= 0):
                raise BoundsError(f"{name} must be > 0 (seed 001 eq 16), got min {T.min()}")
        for name, triple in (("start", start), ("middle", middle), ("goal", goal)):
            if len(triple) != 3:
                raise ShapeError(f"{name} must be (angle, velocity, acceleration)")
            if not all(np.all(np.isfinite(x)) for x in triple):
                raise NonFiniteError(f"{name} holds NaN or Inf")
        C_a = quintic_coefficients(*start, *middle, T_a[..., None])
        C_b = quintic_coefficients(*middle, *goal, T_b[..., None])
        return cls(C_a=C_a, C_b=C_b, T_a=T_a, T_b=T_b)

    @property
    def t_g(self) -> np.ndarray:
        """Total duration t_g = T_a + T_b (s), shape (...,)."""
        return self.T_a + self.T_b

    def evaluate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Angle, velocity, acceleration at absolute times t (s).

        t: (..., S) per candidate, or (S,) shared. Returns three (..., m, S) arrays. Times are clipped to
        [0, t_g]: before the start and after the goal the trajectory reports its boundary state.
        """
        t = np.asarray(t, dtype=float)
        Ta = self.T_a[..., None]
        tc = np.clip(t, 0.0, (self.T_a + self.T_b)[..., None])
        in_a = (tc <= Ta)[..., None, :]
        la = np.minimum(tc, Ta)[..., None, :]
        lb = np.maximum(tc - Ta, 0.0)[..., None, :]
        qa = evaluate_quintic(self.C_a[..., None, :], la)
        qb = evaluate_quintic(self.C_b[..., None, :], lb)
        return tuple(np.where(in_a, xa, xb) for xa, xb in zip(qa, qb, strict=True))

    def sample(self, n_per_stage: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Samples at n_per_stage + 1 evenly spaced times per stage (the shared t_m counted once).

        Vectorised through normalised time s = t / T: theta = sum_k (c_k T^k) s^k, so a candidate batch is two
        matrix products. Returns (t (..., S), theta, omega, alpha (..., m, S)) with S = 2 n_per_stage + 1.
        """
        s, pos, vel, acc = _stage_basis(int(n_per_stage))
        out_t, out = [], [[], [], []]
        for C, T, first, offset in ((self.C_a, self.T_a, 0, 0.0), (self.C_b, self.T_b, 1, self.T_a)):
            Tk = np.cumprod(np.broadcast_to(T[..., None, None], T.shape + (1, 6)), axis=-1) / T[..., None, None]
            Cs = C * Tk  # c_k T^k, (..., m, 6)
            inv_T = 1.0 / T[..., None, None]
            out[0].append(Cs @ pos[:, first:])
            out[1].append((Cs @ vel[:, first:]) * inv_T)
            out[2].append((Cs @ acc[:, first:]) * inv_T * inv_T)
            out_t.append(np.asarray(offset)[..., None] + T[..., None] * s[first:])
        t = np.concatenate(out_t, axis=-1)
        theta, omega, alpha = (np.concatenate(x, axis=-1) for x in out)
        return t, theta, omega, alpha
