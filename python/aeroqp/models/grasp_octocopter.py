"""The seed 001 aerial manipulator: an X8 coaxial octocopter (actuated x, y, z, yaw) with a 4-DOF arm.

Source: seed 001 (aerial grasping with a lightweight manipulator), Section 4, Table 1 and Section 7.
The arm is given twice, as its Denavit-Hartenberg table (:data:`DH_TABLE`) and as a URDF generated from the
same table (:func:`urdf`); both forms must give the same kinematics (tests/grasp/test_grasp_model.py).

Frames: ``vehicle`` is the vehicle body frame (x forward, y left, z up; world z up, gravity -z). ``base``
is DH frame 0, ``link1`` .. ``link3`` are DH frames 1-3 and ``ee`` is frame e (DH frame 4, the gripper).
The arm moves in the plane z0 = 0 of its base frame (seed 001 eq 5, p_z = 0).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from aeroqp.errors import ModelError, UnknownNameError
from aeroqp.models._urdf import UrdfJoint, chain_urdf

# seed 001 Table 1, rows [a (m), alpha (rad), d (m), theta_offset (rad)]; the paper lists mm.
# Convention: standard DH, T_{i-1,i} = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i). Table 1 does not name
# the convention; the standard one is the one that reproduces the paper's inverse kinematics (eq 8:
# n = p_x - a3 c123 - d4 s123, m = p_y - a3 s123 + d4 c123).
DH_TABLE: np.ndarray = np.array(
    [
        [0.179, 0.0, 0.0, 0.0],
        [0.110, 0.0, 0.0, 0.0],
        [0.013, np.pi / 2, 0.0, 0.0],
        [0.0, 0.0, 0.130, 0.0],
    ]
)
DH_CONVENTION = "standard"

JOINT_NAMES: tuple[str, ...] = ("joint1", "joint2", "joint3", "joint4")
LINK_NAMES: tuple[str, ...] = ("link1", "link2", "link3", "ee")
ACTUATED: tuple[str, ...] = ("x", "y", "z", "yaw")  # seed 001 Section 3: 4-DoF octocopter

# Placement of the arm base (DH frame 0) in the vehicle frame. Not given in seed 001; chosen plausible: under
# the body, 8 cm ahead and 10 cm below its centre, arm plane = body x-z plane with y0 = body z (up), so that
# the end-effector coordinates of seed 001 Fig. 7 ((0.0, -0.19) -> (0.27, -0.16) m) lie ahead and below.
T_VEHICLE_BASE: np.ndarray = np.array(
    [
        [1.0, 0.0, 0.0, 0.08],
        [0.0, 0.0, -1.0, 0.0],
        [0.0, 1.0, 0.0, -0.10],
        [0.0, 0.0, 0.0, 1.0],
    ]
)

# Joint angle limits (rad). Seed 001 says only that they "depend on the specifications of servo motors";
# chosen: +-3.04 rad (+-174 deg, the ~350 deg range of a Dynamixel-class servo) for joints 1-3, which
# contains Table 2's Theta_m (2.79 rad on joint 2), and +-pi for the wrist roll joint 4.
JOINT_LOWER: np.ndarray = np.array([-3.04, -3.04, -3.04, -np.pi])
JOINT_UPPER: np.ndarray = np.array([3.04, 3.04, 3.04, np.pi])
# seed 001 Section 7.1: joint velocity limits [-pi/2, pi/2] rad/s and acceleration limits [-pi, pi] rad/s^2.
VELOCITY_LIMIT: np.ndarray = np.full(4, np.pi / 2)
ACCELERATION_LIMIT: np.ndarray = np.full(4, np.pi)
# Servo effort for the URDF <limit> tag (N m); not in seed 001, chosen for a high-torque hobby servo.
EFFORT_LIMIT = 2.0

# seed 001 Section 7: total mass 5.45 kg, arm 0.545 kg, wheelbase 0.55 m.
MASS_TOTAL_KG = 5.45
MASS_ARM_KG = 0.545
WHEELBASE_M = 0.55


def _rpy(R: np.ndarray) -> tuple[float, float, float]:
    """URDF roll-pitch-yaw of a rotation matrix, R = Rz(yaw) Ry(pitch) Rx(roll)."""
    pitch = float(np.arctan2(-R[2, 0], np.hypot(R[0, 0], R[1, 0])))
    roll = float(np.arctan2(R[2, 1], R[2, 2]))
    yaw = float(np.arctan2(R[1, 0], R[0, 0]))
    return roll, pitch, yaw


def urdf(
    dh: np.ndarray | None = None,
    T_vehicle_base: np.ndarray | None = None,
    lower: np.ndarray | None = None,
    upper: np.ndarray | None = None,
    velocity_limit: np.ndarray | None = None,
) -> str:
    """The seed 001 arm as a URDF string generated from its standard DH table (root link ``vehicle``).

    A fixed joint places ``base`` (DH frame 0). Standard DH row i splits into the revolute ``joint{i}``
    about z (its origin carries the offset ``Rz(theta_i)``, its motion ``Rz(q_i)``), moving
    ``link{i}_root``, and a fixed joint carrying ``Tz(d_i) Tx(a_i) Rx(alpha_i)`` to ``link{i}``, which
    coincides with DH frame i. The last DH frame is named ``ee``. Frame names match those of :func:`build`.
    """
    dh = DH_TABLE if dh is None else np.asarray(dh, dtype=float)
    T0 = T_VEHICLE_BASE if T_vehicle_base is None else np.asarray(T_vehicle_base, dtype=float)
    lo = JOINT_LOWER if lower is None else np.asarray(lower, dtype=float)
    hi = JOINT_UPPER if upper is None else np.asarray(upper, dtype=float)
    vmax = VELOCITY_LIMIT if velocity_limit is None else np.asarray(velocity_limit, dtype=float)
    joints = [UrdfJoint("arm_mount", "fixed", "vehicle", "base", xyz=tuple(T0[:3, 3]), rpy=_rpy(T0[:3, :3]))]
    parent = "base"
    n = dh.shape[0]
    for i, (a, alpha, d, theta0) in enumerate(dh):
        root, child = f"link{i + 1}_root", ("ee" if i == n - 1 else f"link{i + 1}")
        joints.append(
            UrdfJoint(
                f"joint{i + 1}",
                "revolute",
                parent,
                root,
                rpy=(0.0, 0.0, float(theta0)),
                lower=float(lo[i]),
                upper=float(hi[i]),
                velocity=float(vmax[i]),
                effort=EFFORT_LIMIT,
            )
        )
        joints.append(UrdfJoint(f"link{i + 1}_dh", "fixed", root, child, xyz=(a, 0.0, d), rpy=(alpha, 0.0, 0.0)))
        parent = child
    return chain_urdf("grasp_octocopter", "vehicle", joints)


def _parameters() -> dict[str, Any]:
    return {
        "dh": DH_TABLE.copy(),
        "convention": DH_CONVENTION,
        "ee_frame": "ee",
        "actuated": ACTUATED,
        "T_vehicle_base": T_VEHICLE_BASE.copy(),
        "lower": JOINT_LOWER.copy(),
        "upper": JOINT_UPPER.copy(),
        "velocity_limit": VELOCITY_LIMIT.copy(),
    }


def _merged(overrides: dict[str, Any]) -> dict[str, Any]:
    params = _parameters()
    unknown = sorted(set(overrides) - set(params))
    if unknown:
        raise UnknownNameError(
            f"grasp_octocopter.build: unknown override(s) {', '.join(unknown)}; known: {', '.join(params)}"
        )
    params.update(overrides)
    return params


def build(**overrides: Any):
    """The seed 001 octocopter + arm as an :class:`aeroqp.VehicleManipulator` built from the DH table.

    Keyword overrides replace any of ``dh``, ``convention``, ``ee_frame``, ``actuated``, ``T_vehicle_base``,
    ``lower``, ``upper``, ``velocity_limit``; anything else raises :class:`aeroqp.errors.UnknownNameError`.
    zeta = [x, y, z, yaw, pitch, roll, q1..q4] (10 DOF).
    """
    import aeroqp

    params = _merged(overrides)
    dh = params.pop("dh")
    return aeroqp.VehicleManipulator.from_dh(dh, **params)


def build_from_urdf(**overrides: Any):
    """The same robot as :func:`build`, built from the generated URDF (:func:`urdf`) with Pinocchio's parser."""
    import aeroqp

    params = _merged(overrides)
    if params["convention"] != "standard":
        raise ModelError("grasp_octocopter.build_from_urdf: the URDF is generated from a standard DH table")
    xml = urdf(params["dh"], params["T_vehicle_base"], params["lower"], params["upper"], params["velocity_limit"])
    return aeroqp.VehicleManipulator.from_urdf_string(xml, ee_frame=params["ee_frame"], actuated=params["actuated"])
