"""aeroqp through its one-call control step, ``aq.ControlStep`` (kinematics, C++ tasks and the strict HQP).

Per step, one call into C++, ``ControlStep.track(ee, T_world_target, q, None, None, v)``: it sets the
end-effector target, assembles zeta = [x, y, z, yaw, 0, 0, q_arm] from the actuated coordinates q (roll and
pitch are passive, at zero here), runs the forward kinematics, updates the C++ tasks of :mod:`aeroqp.tasks`
(end-effector configuration with quaternion error, vehicle yaw, arm posture: full-model Jacobians and
velocity-level targets) and the actuation limits, writes them into the hierarchy in place and solves, with
the GIL released, then writes the command into the adapter's buffer v and returns it (the public 1 kHz form
of :mod:`aeroqp.control_step`: no array allocated per step; v holds this step's command until the next
step, which is all the harness needs). ``track`` is a CPython fast call without pybind11's dispatcher; the
arguments are positional, the cheapest form. The joint position and velocity limits are
``aq.Limits`` with the benchmark's numbers: ``clamp(g (lower - q), -vmax, vmax) <= v <= min(vmax, g (upper -
q))`` with g = LIMIT_GAIN / dt, the bounds of :func:`aeroqp.benchmarks.problem.position_limit_bounds` while q is within
its limits (always here); by default hard variable bounds above EE > yaw > posture (``limits="bounds"``),
or an inequality level on top (``limits="level"``, the 4-level form). The tasks carry the full-model
Jacobian; the step keeps the actuated columns (roll and pitch are passive, at rest here).

Orientation gain: aeroqp's end-effector error is seed 000 eq 15's quaternion vector part,
|eps| = sin(theta / 2), so the task's rotational rows get a gain scale of ROTATION_GAIN_SCALE to give the same
small-angle gain (GAIN_EE_PER_S per radian) as the other solvers' angle-axis errors.

This module is the only place that knows how aeroqp is driven.
"""

from __future__ import annotations

import numpy as np

import aeroqp as aq
from aeroqp import tasks
from aeroqp.errors import UnknownNameError

from .. import problem as P
from ..harness import SolverUnavailable
from ..problem import Problem

if not hasattr(aq, "ControlStep"):
    raise SolverUnavailable("this aeroqp has no aq.ControlStep (the one-call control step)")

ROTATION_GAIN_SCALE = 2.0
"""Gain scale of the end-effector task's rotational rows: sin(theta / 2) ~ theta / 2 (seed 000 eq 15)."""
LIMIT_PLACEMENTS: tuple[str, ...] = ("bounds", "level")


class AeroqpIK:
    """Limits (variable bounds or a top inequality level) > EE pose > yaw > posture, one step call."""

    def __init__(self, problem: Problem, limits: str = "bounds") -> None:
        if limits not in LIMIT_PLACEMENTS:
            raise UnknownNameError(f"limits: unknown placement {limits!r}; known: {', '.join(LIMIT_PLACEMENTS)}")
        self.problem = problem
        robot = aq.models.load(problem.robot)
        self.ee = tasks.EndEffectorConfiguration(robot, robot.ee_frame, P.GAIN_EE_PER_S)
        yaw = tasks.VehicleYaw(robot, P.GAIN_YAW_PER_S)
        posture = tasks.ArmPosture(robot, P.GAIN_POSTURE_PER_S)
        bounds = aq.Limits(P.LIMIT_GAIN / problem.dt, problem.lower, problem.upper, problem.vmax)
        levels = [[self.ee], [yaw], [posture]]
        if limits == "level":
            step = aq.ControlStep(robot, [[bounds], *levels])
        else:
            step = aq.ControlStep(robot, levels, bounds=bounds)
        step.set_reference(yaw, problem.q0[3:4])
        step.set_reference(posture, problem.q0[problem.arm_slice])
        step.set_gain_scale(self.ee, [1.0, 1.0, 1.0, *[ROTATION_GAIN_SCALE] * 3])
        self.control = step
        self.core = step.core
        self.v = np.empty(problem.n)
        self._track = step.core.track

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        """Actuated velocities v (n,; m/s, rad/s) at configuration q (n,; peer order = actuated order), target
        pose (4 x 4, m); v is the adapter's buffer, overwritten by the next step."""
        return self._track(self.ee, T_world_target, q, None, None, self.v)


def make(problem: Problem, limits: str = "bounds") -> AeroqpIK:
    """The aeroqp solver of ``problem`` (limits as ``"bounds"`` or as a ``"level"``)."""
    return AeroqpIK(problem, limits)
