"""Pink (weighted QP over Pinocchio): EE pose, yaw and posture costs, hard configuration + velocity limits.

Per step: ``Configuration.update`` (Pinocchio joint Jacobians + frame placements), the EE target set as a
``pin.SE3``, and ``pink.solve_ik`` (numpy QP assembly, then qpsolvers with the chosen backend). Pink's task
gain is the fraction of the error corrected per step, so gain = GAIN * dt matches the other solvers.
"""

from __future__ import annotations

import numpy as np
import pink
import pinocchio as pin
import qpsolvers
from pink.limits import ConfigurationLimit, VelocityLimit
from pink.tasks import FrameTask, PostureTask

from .. import problem as P
from ..harness import SolverUnavailable
from ..problem import Problem


class PinkIK:
    """One weighted QP per step through qpsolvers' ``qp`` backend."""

    def __init__(self, problem: Problem, qp: str) -> None:
        if qp not in qpsolvers.available_solvers:
            raise SolverUnavailable(f"qpsolvers has no {qp!r} backend here")
        self.qp = qp
        self.dt = problem.dt
        model = pin.buildModelFromXML(problem.urdf_text)
        self.configuration = pink.Configuration(model, model.createData(), problem.q0)
        self.ee = FrameTask(
            "ee", position_cost=P.COST_EE, orientation_cost=P.COST_EE, gain=P.GAIN_EE_PER_S * problem.dt
        )
        yaw_cost, posture_cost = P.joint_task_costs(problem)
        self.yaw = PostureTask(cost=yaw_cost, gain=P.GAIN_YAW_PER_S * problem.dt)
        self.posture = PostureTask(cost=posture_cost, gain=P.GAIN_POSTURE_PER_S * problem.dt)
        self.yaw.set_target(problem.q0)
        self.posture.set_target(problem.q0)
        self.tasks = [self.ee, self.yaw, self.posture]
        self.limits = [ConfigurationLimit(model, config_limit_gain=P.LIMIT_GAIN), VelocityLimit(model)]

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        """Actuated velocities v (n,; m/s, rad/s) at configuration q (n,; peer order), target pose (4 x 4, m)."""
        self.configuration.update(q)
        self.ee.set_target(pin.SE3(T_world_target))
        return pink.solve_ik(
            self.configuration, self.tasks, self.dt, solver=self.qp, limits=self.limits, safety_break=False
        )


def make(problem: Problem, qp: str) -> PinkIK:
    """The Pink solver of ``problem`` on qpsolvers' ``qp`` backend."""
    return PinkIK(problem, qp)
