"""aeroqp through its fastest public Python path on main: kinematics, C++ tasks and the strict HQP.

Per step: C++ forward kinematics of zeta = [x, y, z, yaw, 0, 0, q_arm] (``_core.forward_kinematics`` on
the model's ``core_model`` / ``core_data``, the hot path :mod:`aeroqp.robot` documents); the C++ tasks of
:mod:`aeroqp.tasks` refreshed on it (end-effector configuration with quaternion error, vehicle yaw, arm
posture: full-model Jacobians and velocity-level targets); the limit bounds of
:func:`peers.problem.position_limit_bounds`; one ``aq.HQP.solve``: the joint position/velocity limits as hard
variable bounds (above every level), then EE > yaw > posture as three strict levels. The tasks carry the
full-model Jacobian; the HQP keeps the actuated columns (roll and pitch are passive, at rest here).

Orientation gain: aeroqp's end-effector error is seed 000 eq 15's quaternion vector part,
|eps| = sin(theta / 2), so the task's rotational rows are scaled by 2 to give the same small-angle gain
(GAIN_EE_PER_S per radian) as the other solvers' angle-axis errors.

This module is the only place that knows how aeroqp is driven: replacing this class by aeroqp's one-call
control step changes nothing else in the benchmark.
"""

from __future__ import annotations

import numpy as np

import aeroqp as aq
from aeroqp import _core, tasks

from .. import problem as P
from ..harness import SolverUnavailable
from ..problem import Problem

if not hasattr(aq, "HQP"):
    raise SolverUnavailable("this aeroqp has no aq.HQP (the strict hierarchical QP kernel)")


class AeroqpIK:
    """Limits (variable bounds) > EE pose > yaw > posture, one ``HQP.solve`` per step."""

    def __init__(self, problem: Problem) -> None:
        self.problem = problem
        robot = aq.models.load(problem.robot)
        self.model, self.data = robot.core_model, robot.core_data
        self.actuated = robot.actuated_indices
        self.zeta = np.zeros(robot.n_dof)
        self.zeta[self.actuated] = problem.q0
        self.ee = tasks.EndEffectorConfiguration(robot, robot.ee_frame, P.GAIN_EE_PER_S)
        self.yaw = tasks.VehicleYaw(robot, P.GAIN_YAW_PER_S)
        self.yaw.set_reference(problem.q0[3:4])
        self.posture = tasks.ArmPosture(robot, P.GAIN_POSTURE_PER_S)
        self.posture.set_reference(problem.q0[problem.arm_slice])
        self.ee_row_scale = np.array([1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
        self.ee_target = np.empty(6)
        _core.forward_kinematics(self.model, self.data, self.zeta)
        self.ee.set_target(problem.T_world_ee0)
        for task in (self.ee, self.yaw, self.posture):
            task.update(self.data)
        self.ee_level = aq.Equality(self.ee.jacobian, self.ee.target_velocity)
        self.yaw_level = aq.Equality(self.yaw.jacobian, self.yaw.target_velocity)
        self.posture_level = aq.Equality(self.posture.jacobian, self.posture.target_velocity)
        self.hqp = aq.HQP(problem.n, n_full=robot.n_dof, actuated=self.actuated)
        for level in (self.ee_level, self.yaw_level, self.posture_level):
            self.hqp.add_level([level])

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        self.zeta[self.actuated] = q
        _core.forward_kinematics(self.model, self.data, self.zeta)
        self.ee.set_target(T_world_target)
        self.ee.update(self.data)
        self.yaw.update(self.data)
        self.posture.update(self.data)
        np.multiply(self.ee.target_velocity, self.ee_row_scale, out=self.ee_target)
        self.ee_level.update(self.ee.jacobian, self.ee_target)
        self.yaw_level.update(b=self.yaw.target_velocity)  # selection Jacobians are constant
        self.posture_level.update(b=self.posture.target_velocity)
        self.hqp.set_bounds(*P.position_limit_bounds(self.problem, q))
        return self.hqp.solve()


def make(problem: Problem) -> AeroqpIK:
    return AeroqpIK(problem)
