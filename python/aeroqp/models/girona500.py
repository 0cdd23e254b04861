"""GIRONA500 I-AUV with the ECA 5E Micro 4-DOF electric arm (seed 002, Sec. V-A and Fig. 2).

World frame: NED (x north, y east, z down; gravity +z). Vehicle body frame: x forward (surge), y starboard
(sway), z down (heave). zeta = [x, y, z, yaw, pitch, roll, q1 .. q4] (8 DOF used by the controller: surge,
sway, heave, yaw + 4 joints); roll and pitch are passive, the vehicle being passively stable in both
(seed 002 Sec. V-A). The end-effector frame "ee" sits at the tip of the flat-headed tool with its z axis
along the tool axis (the axis of the desired contact force in seed 002).

Seed 002 gives the kinematic structure only as a figure (Fig. 2, no dimensions): every length, limit and
velocity below is a plausible value chosen for this package, not a number from the paper.
"""

from __future__ import annotations

from aeroqp.models._urdf import chain_urdf, revolute_arm, tool_along_x
from aeroqp.robot import DEFAULT_ACTUATED, VehicleManipulator

WORLD_FRAME = "NED"
GRAVITY = (0.0, 0.0, 9.81)  # m/s^2 in the NED world frame
ACTUATED = DEFAULT_ACTUATED  # seed 002 Sec. V-A: 4 DOF configuration (yaw, surge, sway, heave)
EE_FRAME = "ee"

# Arm base under the front of the hull, in the vehicle frame (m). Chosen: GIRONA500 is ~1.5 m long; the arm
# hangs below its bow (seed 002 Fig. 3 shows it in front of and below the vehicle).
ARM_BASE_XYZ = (0.53, 0.0, 0.36)
# ECA 5E Micro joints (seed 002 Fig. 2: slew, elevation, elbow, wrist roll, all revolute, screw driven).
# Link lengths (m), chosen for a ~0.7 m reach.
SLEW_TO_SHOULDER = 0.10
UPPER_ARM = 0.26
FOREARM_TO_WRIST = 0.09
WRIST_TO_TIP = 0.26  # wrist roll + F/T sensor + rigid tool (seed 002 Sec. V-A, "cylindrical tip")
JOINT_NAMES = ("slew", "shoulder", "elbow", "wrist_roll")
JOINT_AXES = ((0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0), (1.0, 0.0, 0.0))
# Position limits (rad), chosen plausible for the ECA 5E Micro (seed 002 Fig. 8 plots them but gives no
# numbers). The elbow reaches -2.3 rad so that, with the shoulder near level, the tool can point straight
# down and beyond: the pipe inspection of seed 002 Fig. 4 runs across the top of the pipe.
LOWER = (-1.0, -0.2, -2.3, -3.0)
UPPER = (1.0, 1.45, 0.2, 3.0)
# Velocity limits (rad/s): "powerful but slow" screw drives (seed 002 Sec. V-A); value chosen.
VELOCITY_LIMIT = (0.3, 0.3, 0.3, 0.6)
EFFORT = 30.0  # N m, chosen; kinematics does not use it


def urdf() -> str:
    """The URDF text of the model (root link "vehicle")."""
    links = ("arm_base", "slew_link", "upper_arm", "forearm", "wrist")
    origins = (
        (0.0, 0.0, 0.0),
        (SLEW_TO_SHOULDER, 0.0, 0.0),
        (UPPER_ARM, 0.0, 0.0),
        (FOREARM_TO_WRIST, 0.0, 0.0),
    )
    joints = revolute_arm(
        "vehicle", ARM_BASE_XYZ, links, JOINT_NAMES, origins, JOINT_AXES, LOWER, UPPER, VELOCITY_LIMIT, EFFORT
    )
    joints.append(tool_along_x("tool_tip", "wrist", EE_FRAME, WRIST_TO_TIP))  # tool z along the wrist x axis
    return chain_urdf("girona500_eca5e", "vehicle", joints)


def build(*, ee_frame: str = EE_FRAME, actuated=ACTUATED) -> VehicleManipulator:
    """The GIRONA500 + ECA 5E Micro model (8 controlled DOF, 10 in zeta)."""
    return VehicleManipulator.from_urdf_string(urdf(), ee_frame=ee_frame, actuated=actuated)
