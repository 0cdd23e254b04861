"""mink (weighted QP over MuJoCo): the same tasks as Pink on an MJCF of the peer model.

Per step: ``Configuration.update`` (``mj_kinematics`` + ``mj_comPos``), the EE target as a ``mink.SE3``,
and ``mink.solve_ik`` through qpsolvers' DAQP backend. Gains as for Pink (fraction of the error per step).
"""

from __future__ import annotations

import mink
import mujoco
import numpy as np
import qpsolvers

from .. import problem as P
from ..harness import SolverUnavailable
from ..problem import Problem


class MinkIK:
    """One weighted QP per step through qpsolvers' ``qp`` backend."""

    def __init__(self, problem: Problem, qp: str) -> None:
        if qp not in qpsolvers.available_solvers:
            raise SolverUnavailable(f"qpsolvers has no {qp!r} backend here")
        self.qp = qp
        self.dt = problem.dt
        model = mujoco.MjModel.from_xml_string(problem.mjcf_text)
        self.configuration = mink.Configuration(model, problem.q0)
        self.ee = mink.FrameTask(
            "ee", "site", position_cost=P.COST_EE, orientation_cost=P.COST_EE, gain=P.GAIN_EE_PER_S * problem.dt
        )
        yaw_cost, posture_cost = P.joint_task_costs(problem)
        self.yaw = mink.PostureTask(model, cost=yaw_cost, gain=P.GAIN_YAW_PER_S * problem.dt)
        self.posture = mink.PostureTask(model, cost=posture_cost, gain=P.GAIN_POSTURE_PER_S * problem.dt)
        self.yaw.set_target(problem.q0)
        self.posture.set_target(problem.q0)
        self.tasks = [self.ee, self.yaw, self.posture]
        velocities = dict(zip(problem.joint_names, problem.vmax, strict=True))
        self.limits = [mink.ConfigurationLimit(model, gain=P.LIMIT_GAIN), mink.VelocityLimit(model, velocities)]

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        """Actuated velocities v (n,; m/s, rad/s) at configuration q (n,; peer order), target pose (4 x 4, m)."""
        self.configuration.update(q)
        self.ee.set_target(mink.SE3.from_matrix(T_world_target))
        return mink.solve_ik(self.configuration, self.tasks, self.dt, self.qp, limits=self.limits)


def make(problem: Problem, qp: str) -> MinkIK:
    """The mink solver of ``problem`` on qpsolvers' ``qp`` backend."""
    return MinkIK(problem, qp)
