"""ARCAS octocopter with its 6-DOF arm (seed 000, Sec. VII-A and Fig. 2).

World frame: z up (x, y horizontal; gravity -z). Vehicle body frame: x forward, y left, z up. zeta =
[x, y, z, yaw, pitch, roll, q1 .. q6]; x, y, z and yaw are actuated, roll and pitch are not (a multirotor
tilts to accelerate horizontally, seed 000 eq 5). The end-effector frame "ee" is at the gripper with its
z axis along the approach direction; "camera" is the camera on the end effector whose z axis is the
pointing direction of the relative field of view behavior (seed 000 eq 16 and eq 20).

Seed 000 reports the platform (eight coaxial rotors, 105 cm tip to tip, 50 cm high, 8.2 kg with the arm)
but no arm dimensions: the arm geometry, limits and velocities below are plausible values chosen for this
package (a compact arm hanging under the landing gear), not numbers from the paper.
"""

from __future__ import annotations

from aeroqp.models._urdf import UrdfJoint, chain_urdf, revolute_arm, tool_along_x
from aeroqp.robot import DEFAULT_ACTUATED, VehicleManipulator

WORLD_FRAME = "z-up"
GRAVITY = (0.0, 0.0, -9.81)  # m/s^2
ACTUATED = DEFAULT_ACTUATED  # seed 000 eq 5: zeta_c = [p_V, yaw, q], zeta_u = [pitch, roll]
EE_FRAME = "ee"
MASS_KG = 8.2  # seed 000 Sec. VII-A, platform with batteries and arm
HEIGHT_M = 0.50  # seed 000 Sec. VII-A

# Arm base below the vehicle centre (m): the platform is 50 cm high (seed 000 Sec. VII-A); chosen 0.25 m.
ARM_BASE_XYZ = (0.0, 0.0, -0.25)
JOINT_NAMES = ("base_yaw", "shoulder", "elbow", "forearm_roll", "wrist_pitch", "wrist_roll")
JOINT_AXES = (
    (0.0, 0.0, 1.0),
    (0.0, 1.0, 0.0),
    (0.0, 1.0, 0.0),
    (1.0, 0.0, 0.0),
    (0.0, 1.0, 0.0),
    (1.0, 0.0, 0.0),
)
# Joint origins in the previous link (m), chosen: shoulder offset, upper arm, forearm, wrist segments.
JOINT_ORIGINS = (
    (0.0, 0.0, 0.0),
    (0.0, 0.0, -0.04),
    (0.20, 0.0, 0.0),
    (0.08, 0.0, 0.0),
    (0.10, 0.0, 0.0),
    (0.04, 0.0, 0.0),
)
WRIST_TO_GRIPPER = 0.08  # m, gripper (2-DOF gripper of seed 000 Sec. VII-A) to its grasp point
CAMERA_IN_EE = (0.03, 0.0, 0.0)  # m, camera beside the gripper in the ee frame, chosen
# Position limits (rad): software limits of seed 000 Sec. VI-B3 sit 5 deg inside these; values chosen.
LOWER = (-2.6, -1.6, -2.3, -2.6, -1.7, -2.6)
UPPER = (2.6, 1.6, 2.3, 2.6, 1.7, 2.6)
VELOCITY_LIMIT = (1.5, 1.5, 1.5, 2.0, 2.0, 2.0)  # rad/s, servo-driven arm, chosen
EFFORT = 5.0  # N m, chosen; kinematics does not use it


def urdf() -> str:
    """The URDF text of the model (root link "vehicle")."""
    links = ("arm_base", "link1", "link2", "link3", "link4", "link5", "link6")
    joints = revolute_arm(
        "vehicle", ARM_BASE_XYZ, links, JOINT_NAMES, JOINT_ORIGINS, JOINT_AXES, LOWER, UPPER, VELOCITY_LIMIT, EFFORT
    )
    joints.append(tool_along_x("gripper", "link6", EE_FRAME, WRIST_TO_GRIPPER))  # gripper z along link6's x
    joints.append(UrdfJoint("camera_mount", "fixed", EE_FRAME, "camera", xyz=CAMERA_IN_EE))
    return chain_urdf("arcas_octocopter", "vehicle", joints)


def build(*, ee_frame: str = EE_FRAME, actuated=ACTUATED) -> VehicleManipulator:
    """The ARCAS octocopter + 6-DOF arm model (10 DOF in zeta, 8 actuated)."""
    return VehicleManipulator.from_urdf_string(urdf(), ee_frame=ee_frame, actuated=actuated)
