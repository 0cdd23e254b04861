"""Low-level control building blocks: joint PIDs, signal filters and derivative estimators."""

from aeroqp.control.filters import SecondOrderLowPass
from aeroqp.control.pid import PID

__all__ = ["PID", "SecondOrderLowPass"]
