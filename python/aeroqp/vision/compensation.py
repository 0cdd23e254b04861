"""Real-time trajectory compensation of seed 001 (Sec. 6.2, eq 20-22).

The planned gripper trajectory T_e^b(t) was designed for the target pose T_a^b(0) seen at the start; the
target is the position reference, so T_a^e(t) must stay as planned while the vehicle shakes or the target
drifts. The compensated trajectory T_er^b(t) = T_a^b(t) (T_a^b(0))^-1 T_e^b(t) is turned into joint inputs
by the closed-form inverse kinematics of :mod:`aeroqp.models.grasp_arm`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from aeroqp.force._checks import as_array
from aeroqp.models import grasp_arm, grasp_octocopter
from aeroqp.vision.camera import invert_pose


def compensated_ee_pose(
    T_vehicle_target_now: np.ndarray, T_vehicle_target_0: np.ndarray, T_vehicle_ee_planned: np.ndarray
) -> np.ndarray:
    """seed 001 eq 20-22: T_er^b(t) = T_a^b(t) T_b^a(0) T_e^b(t), with T_b^a(0) = [R^T, -R^T t; 0, 1].

    All (..., 4, 4) in the vehicle frame; returns the compensated gripper pose (..., 4, 4).
    """
    T_now = as_array("T_vehicle_target_now", T_vehicle_target_now, (4, 4))
    T_0 = as_array("T_vehicle_target_0", T_vehicle_target_0, (4, 4))
    T_e = as_array("T_vehicle_ee_planned", T_vehicle_ee_planned, (4, 4))
    T_ee_target = invert_pose(T_e) @ T_0  # eq 20: T_a^e(t) = T_b^e(t) T_a^b(0)
    return T_now @ invert_pose(T_ee_target)  # eq 21: T_er^b(t) = T_a^b(t) T_e^a(t)


@dataclass
class TrajectoryCompensator:
    """Joint inputs that follow the planned trajectory relative to the target as it is seen now.

    T_vehicle_target_0: the observation the plan was made for (4, 4). The arm cannot leave its plane, so the
    compensated pose is projected onto the poses it can take (:func:`aeroqp.models.grasp_arm.project_to_plane`);
    the out-of-plane part is left to the yaw tracking of eq 18. Of the two inverse-kinematics solutions the
    one nearest the planned angles (joint-space distance without wrapping: a servo cannot turn through its
    limits) is used; when it is not valid, lies on the other elbow branch (q2 of the other sign, farther
    than ``branch_band_rad`` from the stretched arm where the branches meet) or moves a joint by more than
    ``max_correction_rad`` (no centimetre-level disturbance asks for that; chosen), the planned angles are
    kept: a compensation never swings the elbow through or turns a joint around.
    """

    T_vehicle_target_0: np.ndarray
    T_vehicle_base: np.ndarray = field(default_factory=lambda: grasp_octocopter.T_VEHICLE_BASE.copy())
    lower: np.ndarray = field(default_factory=lambda: grasp_octocopter.JOINT_LOWER.copy())
    upper: np.ndarray = field(default_factory=lambda: grasp_octocopter.JOINT_UPPER.copy())
    branch_band_rad: float = 0.1
    max_correction_rad: float = 1.5

    def joint_targets(self, T_vehicle_target_now: np.ndarray, q_planned: np.ndarray) -> tuple[np.ndarray, bool]:
        """Compensated joint angles (4,) for the planned angles q_planned (4,), and whether they were found
        (False: the planned angles are returned)."""
        q_planned = np.asarray(q_planned, dtype=float)
        T_vehicle_ee = self.T_vehicle_base @ grasp_arm.ee_pose(q_planned)
        T_vehicle_er = compensated_ee_pose(T_vehicle_target_now, self.T_vehicle_target_0, T_vehicle_ee)
        T_base_er = grasp_arm.project_to_plane(invert_pose(self.T_vehicle_base) @ T_vehicle_er)
        sol = grasp_arm.ik(T_base_er, self.lower, self.upper)
        step = np.abs(sol.q - q_planned).max(axis=-1)  # joints do not wrap: no 2 pi shortcut
        k = int(np.argmin(step))
        q2, q2_planned = sol.q[k, 1], q_planned[1]
        same_branch = np.sign(q2) == np.sign(q2_planned) or min(abs(q2), abs(q2_planned)) < self.branch_band_rad
        if not (sol.valid[k] and same_branch and step[k] <= self.max_correction_rad):
            return q_planned.copy(), False
        return sol.q[k], True
