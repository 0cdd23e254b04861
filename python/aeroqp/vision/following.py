"""Trajectory following with the time-differential filter of seed 001 (Sec. 6.3, eq 23, Fig. 4).

Every compensation period T2 the follower receives target joint angles Theta_et; from the angles Theta_st
measured by the servos at that instant it interpolates linearly so as to reach Theta_et after the execution
time T1, and outputs the interpolated angles at 100 Hz. With T2 < T1 a new target arrives before the ramp
ends, which filters the jumps of the compensated targets (seed 001: T1 = 0.2 s, T2 = 0.1 s, 100 Hz).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aeroqp.errors import BoundsError
from aeroqp.force._checks import as_scalar, as_vector

# seed 001 Sec. 6.3 and 7.2
FOLLOW_RATE_HZ = 100.0
T1_S = 0.2
T2_S = 0.1


@dataclass
class TimeDifferentialFilter:
    """Theta(t) = Theta_st + (Theta_et - Theta_st) (t - t_st) / T1 for t < t_st + T1, else Theta_et (eq 23).

    n: number of joints; T1: execution time (s).
    """

    n: int
    T1: float = T1_S
    _t_st: float = field(default=0.0, repr=False)
    _theta_st: np.ndarray | None = field(default=None, repr=False)
    _theta_et: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.n < 1:
            raise BoundsError(f"n must be >= 1, got {self.n}")
        self.T1 = as_scalar("T1", self.T1, low=0.0, strict_low=True)

    def command(self, t: float, theta_et: np.ndarray, theta_st: np.ndarray) -> None:
        """A new target theta_et (n,) received at time t (s), from the measured angles theta_st (n,)."""
        self._t_st = float(t)
        self._theta_et = as_vector("theta_et", theta_et, self.n)
        self._theta_st = as_vector("theta_st", theta_st, self.n)

    def output(self, t: float) -> np.ndarray:
        """The joint output Theta(t) (n,) of eq 23; before the first command, raises BoundsError."""
        if self._theta_et is None:
            raise BoundsError("TimeDifferentialFilter.output called before any command")
        ratio = min(max((float(t) - self._t_st) / self.T1, 0.0), 1.0)
        return self._theta_st + (self._theta_et - self._theta_st) * ratio
