"""Independent PID controllers with output clipping and back-calculation anti-windup (seed 003 Sec. III-B)."""

from __future__ import annotations

import numpy as np

from aeroqp.control._checks import channel_array, positive
from aeroqp.errors import BoundsError


class PID:
    """n independent PIDs in parallel form u = clip(Kp e + Ki int(e) dt + Kd de/dt, u_min, u_max).

    Gains are continuous-time (Kp [u/e], Ki [u/(e s)], Kd [u s/e]), discretised at period ``ts`` [s]:

        v_k = Kp e_k + I_k + Kd d_k,        u_k = clip(v_k, u_min, u_max),
        I_(k+1) = I_k + ts (Ki e_k + Kb (u_k - v_k)),

    where d_k is the backward difference (e_k - e_(k-1)) / ts (zero at the first step) unless the caller
    passes a rate. The last term is back-calculation anti-windup: while the output saturates, the integral
    is driven back at rate Kb towards the value that just reaches the limit. Kb defaults to 1 / T_t with the
    tracking time T_t = sqrt(T_i T_d) = sqrt(Kd / Ki) (Astrom and Hagglund's rule; T_t = T_i when Kd = 0).
    Every gain and limit may be a scalar or one value per channel.
    """

    def __init__(self, kp: object, ki: object, kd: object, ts: float, u_min: object = -1.0,
                 u_max: object = 1.0, kb: object | None = None, n: int = 1) -> None:
        if int(n) < 1:
            raise BoundsError(f"n: need at least one channel, got {n}")
        self.n = int(n)
        self.ts = positive(ts, "ts")
        self.kp = channel_array(kp, "kp", self.n)
        self.ki = channel_array(ki, "ki", self.n)
        self.kd = channel_array(kd, "kd", self.n)
        self.u_min = channel_array(u_min, "u_min", self.n)
        self.u_max = channel_array(u_max, "u_max", self.n)
        if np.any(self.u_min >= self.u_max):
            raise BoundsError(f"u_min must be below u_max, got {self.u_min} and {self.u_max}")
        if kb is None:
            with np.errstate(divide="ignore", invalid="ignore"):
                tracking_time = np.where(self.kd > 0.0, np.sqrt(self.kd / self.ki), self.kp / self.ki)
                kb = np.where(self.ki > 0.0, 1.0 / tracking_time, 0.0)
        self.kb = channel_array(kb, "kb", self.n)
        if np.any(self.kb < 0.0):
            raise BoundsError(f"kb: back-calculation gain must be >= 0, got {self.kb}")
        self._integral = np.zeros(self.n)
        self._last_error = np.zeros(self.n)
        self._started = False
        self._v = np.zeros(self.n)
        self._u = np.zeros(self.n)

    def reset(self) -> None:
        """Clear the integral and the derivative memory."""
        self._integral[:] = 0.0
        self._last_error[:] = 0.0
        self._started = False

    @property
    def integral(self) -> np.ndarray:
        """Current integral term I_k (n,), in output units."""
        return self._integral.copy()

    def update(self, error: object, error_rate: object | None = None) -> np.ndarray:
        """One control step: the clipped output u_k (n,) for the error e_k (n,) and, optionally, its rate."""
        e = channel_array(error, "error", self.n)
        if error_rate is None:
            rate = (e - self._last_error) / self.ts if self._started else np.zeros(self.n)
        else:
            rate = channel_array(error_rate, "error_rate", self.n)
        np.multiply(self.kp, e, out=self._v)
        self._v += self._integral
        self._v += self.kd * rate
        np.clip(self._v, self.u_min, self.u_max, out=self._u)
        self._integral += self.ts * (self.ki * e + self.kb * (self._u - self._v))
        self._last_error[:] = e
        self._started = True
        return self._u.copy()
