"""EmbodiK (strict-priority velocity IK, C++ core over its own Pinocchio): EE > yaw > posture, hard limits.

Per step: the EE target pose and ``KinematicsSolver.solve_velocity(q)``, which runs EmbodiK's forward
kinematics at q itself, with position and velocity limits applied as hard bounds (acceleration limits off,
as for every solver here). A task's ``weight`` is EmbodiK's gain: task velocity = weight * error.
The EE task runs in EmbodiK's MIN_ERROR mode (least-squares best effort when the limits make it unreachable,
like the other strict solvers) rather than its default SCALE mode (which shrinks the whole task velocity).
"""

from __future__ import annotations

import embodik
import numpy as np

from ..harness import SolverUnavailable
from ..problem import GAIN_EE_PER_S, GAIN_POSTURE_PER_S, GAIN_YAW_PER_S, Problem


class EmbodikIK:
    """One ``solve_velocity`` per step."""

    def __init__(self, problem: Problem) -> None:
        self.model = embodik.RobotModel(problem.urdf_path, False)
        names = list(self.model.get_joint_names())
        if names != list(problem.joint_names):
            raise SolverUnavailable(f"embodik orders the joints {names}, expected {list(problem.joint_names)}")
        self.solver = embodik.KinematicsSolver(self.model)
        self.solver.dt = problem.dt
        self.solver.enable_position_limits(True)
        self.solver.enable_velocity_limits(True)
        self.solver.enable_acceleration_limits(False)
        self.model.update_configuration(problem.q0)
        self.ee = self.solver.add_frame_task("ee_pose", "ee")
        self.ee.priority = 0
        self.ee.weight = GAIN_EE_PER_S
        self.ee.solve_mode = embodik.TaskSolveMode.MIN_ERROR
        self.yaw = self.solver.add_joint_task("yaw", "vehicle_yaw", float(problem.q0[3]))
        self.yaw.priority = 1
        self.yaw.weight = GAIN_YAW_PER_S
        arm = list(range(problem.arm_slice.start, problem.n))
        self.posture = self.solver.add_posture_task("posture", arm)
        self.posture.set_controlled_joint_targets(problem.q0[problem.arm_slice])
        self.posture.priority = 2
        self.posture.weight = GAIN_POSTURE_PER_S

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        """Actuated velocities v (n,; m/s, rad/s) at configuration q (n,; peer order), target pose (4 x 4, m)."""
        self.ee.set_target_pose(T_world_target[:3, 3], T_world_target[:3, :3])
        result = self.solver.solve_velocity(q)
        if result.status != embodik.SolverStatus.SUCCESS:
            raise RuntimeError(f"embodik solve_velocity: {result.status}")
        return np.asarray(result.joint_velocities)


def make(problem: Problem) -> EmbodikIK:
    """The EmbodiK solver of ``problem``."""
    return EmbodikIK(problem)
