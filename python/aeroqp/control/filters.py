"""Causal derivative estimation with a second-order low-pass filter, discretised by zero-order hold."""

from __future__ import annotations

import numpy as np

from aeroqp.control._checks import channel_array, positive
from aeroqp.errors import BoundsError, ShapeError


class SecondOrderLowPass:
    """n independent filters x_ddot + 2 zeta/tau x_dot + x/tau^2 = u/tau^2 giving x, x_dot and x_ddot.

    With zeta = 1 this is seed 003 eq 6 (tau = 45 ms there), used to estimate joint rates and accelerations
    from sampled positions. The state s = [x, x_dot] is discretised by zero-order hold at period ``ts`` with
    scipy.signal.cont2discrete (exact for inputs held constant between samples): s_(k+1) = A_d s_k + B_d u_k.

    Each sample returns x_k, x_dot_k and the filter's mean acceleration over the hold interval that u_k
    starts, (x_dot_(k+1) - x_dot_k) / ts, known at step k. (The instantaneous x_ddot of a filter driven by a
    held input jumps by (u_k - u_(k-1)) / tau^2 at every sample: useless as an estimate.) The low-frequency
    delay of x and x_dot is 2 zeta tau + ts / 2 (filter + hold), that of the acceleration 2 zeta tau. The
    state starts at rest on the first sample unless :meth:`reset` gives an initial value.
    """

    def __init__(self, tau: float, ts: float, n: int = 1, zeta: float = 1.0) -> None:
        if int(n) < 1:
            raise BoundsError(f"n: need at least one channel, got {n}")
        self.n = int(n)
        self.tau = positive(tau, "tau")
        self.ts = positive(ts, "ts")
        self.zeta = positive(zeta, "zeta")
        w2 = 1.0 / self.tau**2
        a_c = np.array([[0.0, 1.0], [-w2, -2.0 * self.zeta / self.tau]])  # seed 003 eq 6
        b_c = np.array([[0.0], [w2]])
        # Imported here, not at module level: scipy.signal takes seconds to import, and every ``aeroqp``
        # command imports this module through the scenario registry.
        from scipy.signal import cont2discrete

        a_d, b_d, _, _, _ = cont2discrete((a_c, b_c, np.eye(2), np.zeros((2, 1))), self.ts, method="zoh")
        self.a_d, self.b_d = a_d, b_d[:, 0]
        self._state = np.zeros((2, self.n))
        self._next = np.zeros((2, self.n))
        self._started = False

    def reset(self, x0: object | None = None) -> None:
        """Rest the filter on x0 (n,) (x = x0, x_dot = 0); without x0, on the next sample."""
        self._state[:] = 0.0
        self._started = x0 is not None
        if x0 is not None:
            self._state[0] = channel_array(x0, "x0", self.n)

    def update(self, u: object) -> np.ndarray:
        """Feed one sample u_k (n,); returns [x_k, x_dot_k, x_ddot_k] as an array (3, n)."""
        u_k = channel_array(u, "u", self.n)
        if not self._started:
            self._state[0] = u_k
            self._started = True
        np.matmul(self.a_d, self._state, out=self._next)
        self._next += self.b_d[:, None] * u_k
        out = np.empty((3, self.n))
        out[:2] = self._state
        out[2] = (self._next[1] - self._state[1]) / self.ts
        self._state[:] = self._next
        return out

    def filter(self, u: object) -> np.ndarray:
        """Filter a whole record u (N, n) from the current state; returns (N, 3, n) = per sample [x, x_dot, x_ddot]."""
        seq = np.asarray(u, dtype=float)
        if seq.ndim != 2 or seq.shape[1] != self.n:
            raise ShapeError(f"u: expected shape (N, {self.n}), got {seq.shape}")
        out = np.empty((seq.shape[0], 3, self.n))
        for k in range(seq.shape[0]):
            out[k] = self.update(seq[k])
        return out
