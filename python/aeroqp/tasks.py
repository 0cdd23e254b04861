"""Elementary behaviors (tasks) of the C++ kernel.

Every task is built on a kinematics model (an :class:`aeroqp.VehicleManipulator` or its ``core_model``),
has a fixed number of rows, and is refreshed with ``task.update(robot.core_data)`` after
``robot.update(zeta)``. It then exposes read-only NumPy views (valid until its next update):

- ``value`` sigma, ``jacobian`` J (rows x n_dof, w.r.t. zeta_dot over the full model: actuated and passive
  columns), ``error`` (equality: sigma_d - sigma; inequality: lower - sigma, 0 without a lower bound),
  ``lower`` / ``upper`` (inequality bounds on sigma), ``drift`` (task motion caused by something else: a
  moving target, the other vehicle);
- the velocity-level rows a solver uses: equality ``J zeta_dot = target_velocity`` with
  ``target_velocity = feedforward + gain * error - drift`` (seed 002 eq 16); inequality
  ``velocity_lower <= J zeta_dot <= velocity_upper`` with ``gain * (bound - sigma) - drift``.

Tasks (paper equations in the C++ headers, cpp/include/aeroqp/tasks/):
``EndEffectorConfiguration`` (seed 000 eq 14-15, seed 002 eq 20), ``VehiclePosition``, ``VehicleYaw``
(seed 002 eq 19), ``JointLimits`` (seed 002 eq 17-18), ``MechanicalJointLimits`` (seed 000 Sec. VI-B3),
``InterVehicleDistance`` (seed 000 Sec. VI-B2), ``FieldOfView`` (seed 000 eq 16-17, index eq 20),
``Manipulability`` (seed 002 eq 21), ``JointLocks`` (seed 002 Algorithm 1), ``ArmPosture``,
``ObstacleSphere`` (seed 000 Remark 4.1).
"""

from __future__ import annotations

from aeroqp._core import (
    ArmPosture,
    EndEffectorConfiguration,
    FieldOfView,
    InterVehicleDistance,
    JointLimits,
    JointLocks,
    Manipulability,
    MechanicalJointLimits,
    ObstacleSphere,
    SelectionTask,
    Task,
    TaskKind,
    VehiclePosition,
    VehicleYaw,
)

__all__ = [
    "ArmPosture",
    "EndEffectorConfiguration",
    "FieldOfView",
    "InterVehicleDistance",
    "JointLimits",
    "JointLocks",
    "Manipulability",
    "MechanicalJointLimits",
    "ObstacleSphere",
    "SelectionTask",
    "Task",
    "TaskKind",
    "VehiclePosition",
    "VehicleYaw",
]
