"""aeroqp: whole-body strict hierarchical QP control for floating-base manipulators.

The C++ kernel lives in :mod:`aeroqp._core`; this package orchestrates it.
"""

from aeroqp import models, tasks
from aeroqp._core import __version__
from aeroqp.robot import VehicleManipulator

__all__ = ["VehicleManipulator", "__version__", "models", "tasks"]
