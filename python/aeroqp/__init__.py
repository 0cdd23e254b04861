"""aeroqp: whole-body strict hierarchical QP control for floating-base manipulators.

The C++ kernel lives in :mod:`aeroqp._core`; this package orchestrates it.
"""

from aeroqp import models, tasks
from aeroqp._core import DampedPseudoInverse, __version__, manipulability
from aeroqp.control_step import ControlStep, Limits, PythonTask
from aeroqp.hqp import HQP, Equality, Inequality, solve_hqp
from aeroqp.robot import VehicleManipulator

__all__ = [
    "HQP",
    "ControlStep",
    "DampedPseudoInverse",
    "Equality",
    "Inequality",
    "Limits",
    "PythonTask",
    "VehicleManipulator",
    "__version__",
    "manipulability",
    "models",
    "solve_hqp",
    "tasks",
]
