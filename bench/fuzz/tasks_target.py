"""The ``tasks`` target of the fuzz harness: the C++ elementary behaviors (aeroqp.tasks) built with
arbitrary parameters (frames by name or index, gains, margins, distances: any double), fed arbitrary
targets, references, bounds and feed-forwards, updated at fuzzed configurations; every output read.

Outputs that must be finite: value, jacobian, error, drift, feedforward, target_velocity. Bounds (lower,
upper, velocity_lower, velocity_upper) may be +-inf (an unbounded joint) but never NaN.
"""

from __future__ import annotations

import numpy as np
from oracle import ROBOTS, STATS, call, consume_array, rarely

from aeroqp import tasks

FINITE_OUTPUTS = ("value", "jacobian", "error", "drift", "feedforward", "target_velocity")
BOUND_OUTPUTS = ("lower", "upper", "velocity_lower", "velocity_upper")


def _number(fdp) -> float:
    """A parameter: usually moderate and positive, sometimes any double (NaN, Inf, negative, huge)."""
    return fdp.ConsumeFloat() if rarely(fdp, 6) else fdp.ConsumeFloatInRange(0.01, 3.0)


def _frame(fdp, robot):
    if rarely(fdp, 8):
        return (fdp.ConsumeUnicodeNoSurrogates(6), fdp.ConsumeInt(4), 1.5, None)[fdp.ConsumeIntInRange(0, 3)]
    return fdp.PickValueInList(robot.frame_names) if fdp.ConsumeBool() else fdp.ConsumeIntInRange(0, 6)


def _build(fdp, robot):
    model = robot if fdp.ConsumeBool() else robot.core_model
    kind = fdp.ConsumeIntInRange(0, 10)
    g = _number(fdp)
    if kind == 0:
        return tasks.EndEffectorConfiguration(model, _frame(fdp, robot), g)
    if kind == 1:
        return tasks.VehiclePosition(model, g)
    if kind == 2:
        return tasks.VehicleYaw(model, g)
    if kind == 3:
        indices = [fdp.ConsumeIntInRange(-2, robot.n_dof + 1) for _ in range(fdp.ConsumeIntInRange(0, 4))]
        return tasks.JointLocks(model, indices, g)
    if kind == 4:
        return tasks.ArmPosture(model, g)
    if kind == 5:
        return tasks.JointLimits(model, _number(fdp), _number(fdp), g)
    if kind == 6:
        return tasks.MechanicalJointLimits(model, _number(fdp), g)
    if kind == 7:
        kind = (tasks.TaskKind.Inequality, tasks.TaskKind.Equality)[fdp.ConsumeIntInRange(0, 1)]
        return tasks.InterVehicleDistance(model, fdp.ConsumeIntInRange(0, 14), _number(fdp), kind, g)
    if kind == 8:
        return tasks.FieldOfView(model, _frame(fdp, robot), g)
    if kind == 9:
        return tasks.ObstacleSphere(model, _frame(fdp, robot), _number(fdp), _number(fdp), g)
    return tasks.Manipulability(model, _frame(fdp, robot), _number(fdp), fdp.ConsumeBool(), g)


def _configure(fdp, task, robot) -> None:
    """Calls the task's setters with fuzzed arguments (each under the oracle)."""
    t = "tasks"
    name = type(task).__name__
    for _ in range(fdp.ConsumeIntInRange(0, 3)):
        op = fdp.ConsumeIntInRange(0, 6)
        if op == 0 and hasattr(task, "set_target") and isinstance(task, tasks.EndEffectorConfiguration):
            T = np.eye(4)
            T[:3, 3] = [fdp.ConsumeFloat() if rarely(fdp) else fdp.ConsumeFloatInRange(-2.0, 2.0) for _ in range(3)]
            arg = consume_array(fdp, (4, 4)) if rarely(fdp, 4) else T
            call(t, f"{name}.set_target", task.set_target, arg, core=True)
        elif op == 0 and hasattr(task, "set_target"):
            call(t, f"{name}.set_target", task.set_target, consume_array(fdp, (3,)), core=True)
        elif op == 1 and hasattr(task, "set_reference"):
            call(t, f"{name}.set_reference", task.set_reference, consume_array(fdp, (task.value_size,)), core=True)
        elif op == 2:
            call(t, f"{name}.set_bounds", task.set_bounds, consume_array(fdp, (task.rows,)),
                 consume_array(fdp, (task.rows,)), core=True)  # fmt: skip
        elif op == 3:
            call(t, f"{name}.set_feedforward", task.set_feedforward, consume_array(fdp, (task.rows,)), core=True)
        elif op == 4 and hasattr(task, "set_other"):
            call(t, f"{name}.set_other", task.set_other, consume_array(fdp, (3,)), core=True)
        elif op == 5 and hasattr(task, "set_obstacle"):
            call(t, f"{name}.set_obstacle", lambda: task.set_obstacle(consume_array(fdp, (3,)), radius=_number(fdp)),
                 core=True)  # fmt: skip
        elif op == 6:
            call(t, f"{name}.gain", setattr, task, "gain", _number(fdp), core=True)


def tasks_target(fdp) -> None:
    robot = fdp.PickValueInList(ROBOTS)
    task = call("tasks", "tasks.<constructor>", _build, fdp, robot)
    if task is None:
        return
    name = type(task).__name__
    _configure(fdp, task, robot)
    zeta = np.array([fdp.ConsumeFloatInRange(-2.0, 2.0) for _ in range(robot.n_dof)])
    robot.update(zeta)
    if not call("tasks", f"{name}.update", lambda: task.update(robot.core_data) or True):
        return  # a refused update (overflow): the task's outputs are not to be used
    _configure(fdp, task, robot)
    for attr in FINITE_OUTPUTS + BOUND_OUTPUTS:
        out = np.asarray(getattr(task, attr))
        bad = np.isnan(out).any() if attr in BOUND_OUTPUTS else not np.isfinite(out).all()
        if bad:
            STATS.finding("tasks", "non-finite output", f"{name}.{attr} after update")
