"""The peer-benchmark problems: the same robots, tasks, limits and moving target for every solver.

A problem is one robot (GIRONA500, ARCAS, the seed 001 octocopter, all from ``aeroqp.models``) in one case:

- ``free``: the arm keeps its own joint ranges, the target stays well inside them (a free-space run);
- ``limits``: every arm joint range is narrowed to ``q0 +- LIMIT_HALF_RANGE_RAD`` around the start, so the
  target orientation (which the vehicle's x, y, z, yaw cannot give) keeps the arm on its limits most of the
  time and the end-effector task becomes unreachable.

Decision variables, for every solver: the actuated velocities ``v = [x_dot, y_dot, z_dot, yaw_dot,
q_arm_dot]`` (aeroqp's zeta_c_dot). Peers without partial actuation see the vehicle as four joints of a
fixed-base model: prismatic ``vehicle_x``, ``vehicle_y``, ``vehicle_z`` (world axes) and revolute
``vehicle_yaw`` (world z), carrying the arm's root link; roll = pitch = 0 throughout (they are passive in
aeroqp and nothing here moves them), so that model has exactly aeroqp's kinematics with roll = pitch = 0.
:func:`peer_urdf` and :func:`peer_mjcf` write it from the aeroqp model's own joint placements and axes.

Tasks (strict solvers: one level each, in this order; weighted solvers: the costs below + hard limits):

0. joint position limits (as velocity bounds, see :func:`position_limit_bounds`) and velocity limits;
1. 6-D end-effector pose tracking the moving target (proportional gain, no feed-forward for anyone);
2. vehicle yaw held at its start value;
3. arm posture held at its start value.
"""

from __future__ import annotations

import tempfile
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path

import numpy as np
import pinocchio as pin

from aeroqp.errors import BoundsError, ShapeError, UnknownNameError

DT_S = 0.01
"""Control period (s): 100 Hz, the issue's closed loop."""
STEPS = 2000
"""Closed-loop steps per run (20 s)."""

GAIN_EE_PER_S = 20.0
"""End-effector task gain (1/s): task velocity = gain * error. Chosen: 0.2 of the error per 10 ms step."""
GAIN_YAW_PER_S = 20.0
"""Vehicle-yaw task gain (1/s); same choice as the end effector."""
GAIN_POSTURE_PER_S = 20.0
"""Arm-posture task gain (1/s); same choice as the end effector."""
LIMIT_GAIN = 0.5
"""Fraction of the remaining distance to a position limit that one step may cover (Pink's default 0.5)."""

COST_EE = 1.0
"""Weighted solvers: residual scale of the end-effector task (Pink/mink ``cost``; PlaCo weight = cost**2)."""
COST_YAW = 0.1
"""Weighted solvers: residual scale of the yaw task (1/10 of the end effector, i.e. 1/100 in the QP cost)."""
COST_POSTURE = 0.01
"""Weighted solvers: residual scale of the posture task (1/100 of the end effector)."""

VEHICLE_JOINTS: tuple[str, ...] = ("vehicle_x", "vehicle_y", "vehicle_z", "vehicle_yaw")
"""Peer-model joints standing for aeroqp's actuated vehicle DOF x, y, z, yaw (in that order)."""
VEHICLE_VMAX: tuple[float, float, float, float] = (0.5, 0.5, 0.5, 0.5)
"""Vehicle velocity limits (m/s, m/s, m/s, rad/s). Not from the papers: a plausible 0.5 m/s, 0.5 rad/s for
both the GIRONA500 AUV and the octocopters (well above the target's peak speed)."""
VEHICLE_POSITION_BOUND_M = 1e3
"""Peer URDFs need finite prismatic/revolute ranges; the vehicle joints get +-1e3 (never reached)."""
ARM_VMAX_DEFAULT = 1.0
"""Arm velocity limit (rad/s) used when a model gives none (infinite)."""

TARGET_PERIOD_S = 10.0
"""Period of the target motion (s): two periods in a 20 s run."""
TARGET_POSITION_AMPLITUDE_M = (0.15, 0.10, 0.05)
"""Target position excursion along world x, y, z (m): a Lissajous figure starting at the initial pose."""
TARGET_ROTATION_AMPLITUDE_RAD = (0.25, 0.25, 0.3)
"""Target orientation excursion about world x, y, z (rad)."""
LIMIT_HALF_RANGE_RAD = 0.05
"""Limit-active case: arm joint ranges narrowed to q0 +- this (rad; m for prismatic joints)."""
AT_LIMIT_TOL = 1e-3
"""A joint within this distance (rad or m) of a bound counts as 'on its limit' for the activity metric."""
VIOLATION_TOL = 1e-6
"""A joint beyond a bound by more than this (rad or m), or faster than its limit by more than this relative
margin, counts as a violation (QP solvers' primal tolerance is ~1e-6..1e-9)."""


@dataclass(frozen=True)
class ArmJoint:
    """One movable joint of the arm, as placed by the aeroqp model.

    ``T_parent_joint`` (4 x 4) is the joint frame in the previous joint's frame (the vehicle body frame for
    the first joint), ``axis`` (3,) the motion axis in the joint frame.
    """

    name: str
    prismatic: bool
    T_parent_joint: np.ndarray
    axis: np.ndarray
    lower: float
    upper: float
    velocity: float


@dataclass(frozen=True)
class ArmChain:
    """The serial arm of an aeroqp model: its joints and the end-effector frame in the last joint's frame."""

    robot: str
    vehicle_link: str
    joints: tuple[ArmJoint, ...]
    T_last_ee: np.ndarray

    @property
    def n_arm(self) -> int:
        """Number of arm joints."""
        return len(self.joints)


def _rpy(R: np.ndarray) -> np.ndarray:
    return np.asarray(pin.rpy.matrixToRpy(np.asarray(R, dtype=float)), dtype=float)


def _fmt(v) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.ravel(v))


def _quat_wxyz(R: np.ndarray) -> np.ndarray:
    x, y, z, w = pin.Quaternion(np.asarray(R, dtype=float)).coeffs()
    return np.array([w, x, y, z])


@dataclass(frozen=True)
class Problem:
    """One robot in one case; every solver adapter builds its own model and tasks from this.

    Vectors are in peer-model order ``[x, y, z, yaw, q_arm]`` (n = 4 + n_arm), SI units.
    """

    robot: str
    case: str
    chain: ArmChain
    q0: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    vmax: np.ndarray
    dt: float = DT_S
    steps: int = STEPS

    @property
    def n(self) -> int:
        """Number of peer-model variables: 4 vehicle joints + n_arm."""
        return self.q0.shape[0]

    @property
    def joint_names(self) -> tuple[str, ...]:
        """Peer-model joint names (n,): vehicle_x, vehicle_y, vehicle_z, vehicle_yaw, then the arm's."""
        return (*VEHICLE_JOINTS, *(j.name for j in self.chain.joints))

    @property
    def arm_slice(self) -> slice:
        """The arm joints' slice of a peer-order vector (n,)."""
        return slice(len(VEHICLE_JOINTS), self.n)

    @cached_property
    def reference(self) -> pin.Model:
        """Pinocchio model of :func:`peer_urdf` (the harness's metric kinematics, never timed)."""
        return pin.buildModelFromXML(self.urdf_text)

    @cached_property
    def urdf_text(self) -> str:
        """URDF of the fixed-base peer model (:func:`peer_urdf`) with this case's limits."""
        return peer_urdf(self.chain, self.lower, self.upper, self.vmax)

    @cached_property
    def mjcf_text(self) -> str:
        """MJCF of the same peer model for mink (:func:`peer_mjcf`)."""
        return peer_mjcf(self.chain, self.lower, self.upper)

    @cached_property
    def urdf_path(self) -> str:
        """:attr:`urdf_text` written to ``<tmp>/aeroqp-peers/<robot>_<case>.urdf`` (PlaCo and EmbodiK load files)."""
        path = Path(tempfile.gettempdir()) / "aeroqp-peers" / f"{self.robot}_{self.case}.urdf"
        path.parent.mkdir(exist_ok=True)
        path.write_text(self.urdf_text)
        return str(path)

    @cached_property
    def _reference_data(self) -> pin.Data:
        return self.reference.createData()

    def ee_pose(self, q: np.ndarray) -> np.ndarray:
        """T_world_ee (4 x 4) at peer configuration ``q`` (n,), from the reference Pinocchio model."""
        model, data = self.reference, self._reference_data
        pin.framesForwardKinematics(model, data, np.asarray(q, dtype=float))
        return data.oMf[model.getFrameId("ee")].homogeneous

    @cached_property
    def T_world_ee0(self) -> np.ndarray:
        """End-effector pose (4 x 4, m) at the start configuration q0: the target's origin."""
        return self.ee_pose(self.q0)

    def target(self, t: float) -> np.ndarray:
        """T_world_target (4 x 4) at time ``t`` (s): a Lissajous motion starting at the initial EE pose."""
        w = 2.0 * np.pi / TARGET_PERIOD_S
        ax, ay, az = TARGET_POSITION_AMPLITUDE_M
        rx, ry, rz = TARGET_ROTATION_AMPLITUDE_RAD
        dp = np.array([ax * np.sin(w * t), ay * np.sin(2.0 * w * t), az * (1.0 - np.cos(w * t))])
        rot = np.array([rx * np.sin(w * t), ry * np.sin(0.5 * w * t), rz * np.sin(w * t) * np.cos(w * t)])
        T = np.eye(4)
        T[:3, :3] = pin.exp3(rot) @ self.T_world_ee0[:3, :3]
        T[:3, 3] = self.T_world_ee0[:3, 3] + dp
        return T


def pose_error_world(T_world_ee: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
    """6-D error [p_target - p_ee (m); log3(R_target R_ee^T) (rad)], world frame (shape (6,)).

    With world-aligned Jacobians [v; w], ``J v = gain * error`` drives the frame onto the target.
    """
    e = np.empty(6)
    e[:3] = T_world_target[:3, 3] - T_world_ee[:3, 3]
    e[3:] = pin.log3(T_world_target[:3, :3] @ T_world_ee[:3, :3].T)
    return e


def joint_task_costs(problem: Problem) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint residual scales (n,), (n,) of the yaw task (COST_YAW on vehicle_yaw) and of the posture task
    (COST_POSTURE on every arm joint), zero elsewhere: Pink's and mink's posture tasks take such vectors."""
    yaw = np.zeros(problem.n)
    yaw[3] = COST_YAW
    posture = np.zeros(problem.n)
    posture[problem.arm_slice] = COST_POSTURE
    return yaw, posture


def position_limit_bounds(problem: Problem, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Velocity bounds (n,), (n,) from the position limits and velocity limits at configuration ``q``.

    ``LIMIT_GAIN * (lower - q) / dt <= v <= LIMIT_GAIN * (upper - q) / dt`` intersected with ``|v| <= vmax``:
    an explicit-Euler step then covers at most LIMIT_GAIN of the distance left to a bound, so it never
    crosses it. Used by the solvers whose limit rows this benchmark builds (aeroqp, DAQP).
    """
    scale = LIMIT_GAIN / problem.dt
    lo = np.maximum(-problem.vmax, scale * (problem.lower - q))
    hi = np.minimum(problem.vmax, scale * (problem.upper - q))
    return lo, np.maximum(hi, lo)


_INERTIAL_URDF = (
    '<inertial><mass value="0.1"/><inertia ixx="1e-3" iyy="1e-3" izz="1e-3" ixy="0" ixz="0" iyz="0"/></inertial>'
)
"""Kinematics only: every peer link gets the same small inertia (MuJoCo refuses massless moving bodies)."""


def _vehicle_urdf(vehicle_link: str, vmax: np.ndarray) -> list[str]:
    b = VEHICLE_POSITION_BOUND_M
    parts = ['  <link name="world"/>']
    axes = ("1 0 0", "0 1 0", "0 0 1", "0 0 1")
    parent = "world"
    for i, (name, axis) in enumerate(zip(VEHICLE_JOINTS, axes, strict=True)):
        child = vehicle_link if i == len(VEHICLE_JOINTS) - 1 else f"{name}_link"
        kind = "revolute" if name == "vehicle_yaw" else "prismatic"
        parts.append(f'  <link name="{child}">{_INERTIAL_URDF}</link>')
        parts.append(
            f'  <joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="{axis}"/>'
            f'<limit lower="{-b}" upper="{b}" velocity="{vmax[i]:.17g}" effort="1000"/></joint>'
        )
        parent = child
    return parts


def peer_urdf(chain: ArmChain, lower: np.ndarray, upper: np.ndarray, vmax: np.ndarray) -> str:
    """URDF of the fixed-base peer model: vehicle x, y, z, yaw joints, then the arm, then a fixed ``ee`` link.

    ``lower``, ``upper``, ``vmax`` (n,) are in peer order; the vehicle entries of ``lower``/``upper`` are
    ignored (the vehicle joints get +-VEHICLE_POSITION_BOUND_M).
    """
    parts = ['<?xml version="1.0"?>', f'<robot name="peers_{chain.robot}">']
    parts += _vehicle_urdf(chain.vehicle_link, vmax)
    nv = len(VEHICLE_JOINTS)
    parent = chain.vehicle_link
    for i, j in enumerate(chain.joints):
        child = f"{j.name}_link"
        kind = "prismatic" if j.prismatic else "revolute"
        T = j.T_parent_joint
        parts.append(f'  <link name="{child}">{_INERTIAL_URDF}</link>')
        parts.append(
            f'  <joint name="{j.name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_fmt(T[:3, 3])}" rpy="{_fmt(_rpy(T[:3, :3]))}"/><axis xyz="{_fmt(j.axis)}"/>'
            f'<limit lower="{lower[nv + i]:.17g}" upper="{upper[nv + i]:.17g}" velocity="{vmax[nv + i]:.17g}" '
            'effort="1000"/></joint>'
        )
        parent = child
    T = chain.T_last_ee
    parts.append(f'  <link name="ee">{_INERTIAL_URDF}</link>')
    parts.append(
        f'  <joint name="ee_fixed" type="fixed"><parent link="{parent}"/><child link="ee"/>'
        f'<origin xyz="{_fmt(T[:3, 3])}" rpy="{_fmt(_rpy(T[:3, :3]))}"/></joint>'
    )
    parts.append("</robot>")
    return "\n".join(parts) + "\n"


def peer_mjcf(chain: ArmChain, lower: np.ndarray, upper: np.ndarray) -> str:
    """MJCF of the same peer model for mink: nested bodies, slide/hinge joints, an ``ee`` site.

    Velocity limits are not MJCF attributes; the mink adapter passes them to ``mink.VelocityLimit``.
    """
    b = VEHICLE_POSITION_BOUND_M
    inertial = '<inertial pos="0 0 0" mass="0.1" diaginertia="1e-3 1e-3 1e-3"/>'
    lines = [f'<mujoco model="peers_{chain.robot}">', '  <compiler angle="radian" autolimits="true"/>', "  <worldbody>"]
    depth = 2
    axes = ("1 0 0", "0 1 0", "0 0 1", "0 0 1")
    for name, axis in zip(VEHICLE_JOINTS, axes, strict=True):
        kind = "hinge" if name == "vehicle_yaw" else "slide"
        lines.append("  " * depth + f'<body name="{name}_body">{inertial}')
        lines.append("  " * (depth + 1) + f'<joint name="{name}" type="{kind}" axis="{axis}" range="{-b} {b}"/>')
        depth += 1
    nv = len(VEHICLE_JOINTS)
    for i, j in enumerate(chain.joints):
        T = j.T_parent_joint
        kind = "slide" if j.prismatic else "hinge"
        lines.append(
            "  " * depth
            + f'<body name="{j.name}_body" pos="{_fmt(T[:3, 3])}" quat="{_fmt(_quat_wxyz(T[:3, :3]))}">{inertial}'
        )
        lines.append(
            "  " * (depth + 1) + f'<joint name="{j.name}" type="{kind}" axis="{_fmt(j.axis)}" '
            f'range="{lower[nv + i]:.17g} {upper[nv + i]:.17g}"/>'
        )
        depth += 1
    T = chain.T_last_ee
    lines.append("  " * depth + f'<site name="ee" pos="{_fmt(T[:3, 3])}" quat="{_fmt(_quat_wxyz(T[:3, :3]))}"/>')
    for d in range(depth - 1, 1, -1):
        lines.append("  " * d + "</body>")
    lines += ["  </worldbody>", "</mujoco>"]
    return "\n".join(lines) + "\n"


def make_problem(chain: ArmChain, q_arm0: np.ndarray, case: str, steps: int = STEPS) -> Problem:
    """The problem of one robot (its :class:`ArmChain` and start posture) in ``case`` (``free``/``limits``)."""
    if case not in CASES:
        raise UnknownNameError(f"case: unknown case {case!r}; known: {', '.join(CASES)}")
    n_arm = chain.n_arm
    q_arm0 = np.asarray(q_arm0, dtype=float)
    if q_arm0.shape != (n_arm,):
        raise ShapeError(f"q_arm0: expected shape ({n_arm},), got {q_arm0.shape}")
    lower = np.array([-np.inf] * 4 + [j.lower for j in chain.joints])
    upper = np.array([np.inf] * 4 + [j.upper for j in chain.joints])
    if case == "limits":
        lower[4:] = np.maximum(lower[4:], q_arm0 - LIMIT_HALF_RANGE_RAD)
        upper[4:] = np.minimum(upper[4:], q_arm0 + LIMIT_HALF_RANGE_RAD)
    arm_v = np.array([j.velocity if np.isfinite(j.velocity) else ARM_VMAX_DEFAULT for j in chain.joints])
    vmax = np.concatenate([VEHICLE_VMAX, arm_v])
    q0 = np.concatenate([np.zeros(4), q_arm0])
    if np.any(q0 < lower) or np.any(q0 > upper):
        raise BoundsError(f"q_arm0 of {chain.robot} is outside the arm's joint limits")
    return Problem(chain.robot, case, chain, q0, lower, upper, vmax, steps=steps)


CASES: tuple[str, ...] = ("free", "limits")
