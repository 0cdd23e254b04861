"""PlaCo (weighted QP, C++ core): soft EE frame task, soft yaw and posture joint tasks, hard limits.

PlaCo's kinematics solver has no task gain: each solve moves a task fully onto its target (dead-beat).
To give it the same proportional gain as the other solvers, every step hands it the target moved a fraction
GAIN * dt of the way from the current value (``placo.interpolate_frames`` for the EE, in C++). The EE task
is soft (weight COST_EE**2): a hard EE task fails when the limits make the target unreachable.
PlaCo keeps a floating base (masked here) in front of the peer model's joints.
"""

from __future__ import annotations

import numpy as np
import placo

from .. import problem as P
from ..harness import SolverUnavailable
from ..problem import Problem

_FBASE_NQ = 7
_FBASE_NV = 6


class PlacoIK:
    """One PlaCo ``KinematicsSolver.solve`` per step."""

    def __init__(self, problem: Problem) -> None:
        self.dt = problem.dt
        self.robot = placo.RobotWrapper(problem.urdf_path, 0)
        names = list(self.robot.joint_names())
        if names != list(problem.joint_names):
            raise SolverUnavailable(f"placo orders the joints {names}, expected {list(problem.joint_names)}")
        self.solver = placo.KinematicsSolver(self.robot)
        self.solver.mask_fbase(True)
        self.solver.dt = problem.dt
        self.solver.enable_joint_limits(True)
        self.solver.enable_velocity_limits(True)
        self.robot.state.q[_FBASE_NQ:] = problem.q0
        self.robot.update_kinematics()
        self.ee = self.solver.add_frame_task("ee", problem.T_world_ee0)
        self.ee.configure("ee", "soft", P.COST_EE**2, P.COST_EE**2)
        self.yaw = self.solver.add_joints_task()
        self.yaw.configure("yaw", "soft", P.COST_YAW**2)
        self.posture = self.solver.add_joints_task()
        self.posture.configure("posture", "soft", P.COST_POSTURE**2)
        self.alpha_ee = P.GAIN_EE_PER_S * problem.dt
        self.alpha_yaw = P.GAIN_YAW_PER_S * problem.dt
        self.alpha_posture = P.GAIN_POSTURE_PER_S * problem.dt
        self.yaw0 = float(problem.q0[3])
        self.arm_names = [j.name for j in problem.chain.joints]
        self.q_arm0 = problem.q0[problem.arm_slice]

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        """Actuated velocities v (n,; m/s, rad/s) at configuration q (n,; peer order), target pose (4 x 4, m)."""
        self.robot.state.q[_FBASE_NQ:] = q
        self.robot.update_kinematics()
        T_world_ee = self.robot.get_T_world_frame("ee")
        self.ee.T_world_frame = placo.interpolate_frames(T_world_ee, T_world_target, self.alpha_ee)
        self.yaw.set_joint("vehicle_yaw", q[3] + self.alpha_yaw * (self.yaw0 - q[3]))
        q_arm = q[4:]
        posture = q_arm + self.alpha_posture * (self.q_arm0 - q_arm)
        self.posture.set_joints(dict(zip(self.arm_names, posture.tolist(), strict=True)))
        dq = self.solver.solve(False)
        return dq[_FBASE_NV:] / self.dt


def make(problem: Problem) -> PlacoIK:
    """The PlaCo solver of ``problem``."""
    return PlacoIK(problem)
