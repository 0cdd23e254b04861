"""CARMA, the Compact AeRial MAnipulator of seed 003: a planar 4-DOF arm under an ASCTEC NEO multirotor.

Frames (seed 003 Fig. 4):

- ``vehicle``: the multirotor body, the URDF root link (x forward, y left, z up; world z up, gravity -z).
- ``carma_base``: the arm base frame (O_0, x_0, y_0, z_0). x_0 points down (seed 003 calls F_x the vertical
  force), y_0 points forward (horizontal), z_0 = x_0 x y_0 is the common axis of the four joints.
- ``link1`` .. ``link4``: link i has its origin at joint O_i and its x_i axis along the link towards O_{i+1}.
- ``ee``: the end-effector point E at the tip of link 4.

Joint coordinates. The four motors sit in the base and drive the joints through belts and pulleys, so that
"the rotation of a single joint will cause only the corresponding link to rotate and translate, while the
ones toward the tip only translate" (seed 003 Sec. II): the paper's joint coordinate theta_i is the
*absolute* angle of link i in the base frame (from x_0 towards y_0). A URDF chain has relative joints, so the
URDF joint ``joint_i`` carries q_i = theta_i - theta_(i-1) (theta_0 = 0). :func:`q_from_theta`,
:func:`theta_from_q` and :func:`tau_q_from_tau_theta` convert positions/velocities and torques.

Table I naming. The text of Sec. III-A calls a_i the distance O_i -> O_(i+1) and l_i the CoG abscissa, but
the table's l_i column is exactly twice its a_i column, and with a_i as link lengths the arm (193 mm in
total) could not reach the pick-and-place trajectory of eq 2-5 (|E| up to 0.37 m). So the table's l_i are
the link lengths and a_i the CoG abscissae (every link has its CoG at mid-length); this module uses
``link_length_m`` and ``com_x_m`` to avoid the ambiguity.
"""

from __future__ import annotations

from dataclasses import dataclass, fields, replace
from typing import TYPE_CHECKING

import numpy as np

from aeroqp.errors import BoundsError, ModelError, NonFiniteError, ShapeError, UnknownNameError

if TYPE_CHECKING:
    from aeroqp import VehicleManipulator

N_JOINTS = 4
JOINT_NAMES = ("joint1", "joint2", "joint3", "joint4")
LINK_NAMES = ("link1", "link2", "link3", "link4")
BASE_FRAME = "carma_base"
EE_FRAME = "ee"


@dataclass(frozen=True)
class CarmaParameters:
    """Geometric and inertial parameters of CARMA and its carrier (lengths m, masses kg, inertias kg m^2)."""

    link_length_m: tuple[float, float, float, float] = (0.173, 0.122, 0.071, 0.020)
    """Distance O_i -> O_(i+1): seed 003 Table I, column l_i (see module docstring on the column naming)."""
    com_x_m: tuple[float, float, float, float] = (0.0865, 0.061, 0.03555, 0.010)
    """x_i coordinate of link i's CoG (y, z are zero, seed 003 Sec. III-A): Table I, column a_i."""
    link_mass_kg: tuple[float, float, float, float] = (0.0578, 0.0463, 0.0358, 0.025)
    """m_i: seed 003 Table I."""
    link_izz_kgm2: tuple[float, float, float, float] = (253e-6, 109e-6, 34.7e-6, 34.2e-6)
    """I_iz along z_i: seed 003 Table I, taken about the link CoG (the Newton-Euler convention)."""
    link_iyy_over_izz: float = 1.0
    """Not in seed 003 (only I_iz matters in the plane): plausible slender link along x_i, I_yy = I_zz."""
    link_ixx_over_izz: float = 0.1
    """Not in seed 003: plausible torsional inertia of a thin carbon plate, I_xx = 0.1 I_zz."""
    base_mass_kg: float = 0.350 - (0.0578 + 0.0463 + 0.0358 + 0.025)
    """Base + four motors: seed 003 Sec. II gives 350 g for the whole arm, minus the four links of Table I."""
    base_box_m: tuple[float, float, float] = (0.050, 0.200, 0.130)
    """Not in seed 003: plausible base box (x_0, y_0, z_0) within the 200x130x130 mm retracted envelope."""
    base_com_m: tuple[float, float, float] = (-0.025, 0.0, 0.0)
    """Not in seed 003: plausible base CoG, 25 mm above joint 1 (towards the vehicle) in carma_base."""
    mount_offset_m: float = 0.080
    """Not in seed 003: plausible distance from the vehicle CoG down to O_0 for a belly-mounted arm."""
    vehicle_mass_kg: float = 2.42
    """Not in seed 003: plausible ASCTEC NEO hexarotor mass with battery."""
    vehicle_inertia_kgm2: tuple[float, float, float] = (0.0347, 0.0458, 0.0977)
    """Not in seed 003: plausible principal inertias (x, y, z) of a ~2.4 kg hexarotor."""
    theta_min_rad: tuple[float, float, float, float] = (-np.pi / 2,) * 4
    """Not in seed 003: plausible absolute joint limits, every link stays in the half-plane below the base."""
    theta_max_rad: tuple[float, float, float, float] = (np.pi / 2,) * 4
    """Not in seed 003: see ``theta_min_rad``."""
    velocity_limit_rad_s: float = 10.5
    """No-load speed of the Pololu 298:1 Micro Metal Gearmotor HP 6V (~100 rpm, Pololu data, not seed 003),
    with a 1:1 bevel-gear and belt transmission (plausible, not in seed 003)."""
    effort_limit_nm: float = 0.49
    """Stall torque of the same gearmotor (~5 kg cm, Pololu data, not seed 003), 1:1 transmission."""

    def __post_init__(self) -> None:
        for f in ("link_length_m", "com_x_m", "link_mass_kg", "link_izz_kgm2", "theta_min_rad",
                  "theta_max_rad"):
            value = np.asarray(getattr(self, f), dtype=float)
            if value.shape != (N_JOINTS,):
                raise ShapeError(f"CarmaParameters.{f}: expected {N_JOINTS} values, got shape {value.shape}")
            if not np.all(np.isfinite(value)):
                raise ModelError(f"CarmaParameters.{f}: values must be finite, got {value}")
        for f in ("link_length_m", "link_mass_kg", "link_izz_kgm2"):
            if np.any(np.asarray(getattr(self, f)) <= 0.0):
                raise ModelError(f"CarmaParameters.{f}: values must be positive, got {getattr(self, f)}")
        if np.any(np.asarray(self.theta_min_rad) >= np.asarray(self.theta_max_rad)):
            raise BoundsError("CarmaParameters.theta_min_rad must be below theta_max_rad for every joint")
        for f in ("base_mass_kg", "vehicle_mass_kg", "mount_offset_m", "velocity_limit_rad_s",
                  "effort_limit_nm", "link_iyy_over_izz", "link_ixx_over_izz"):
            if not np.isfinite(getattr(self, f)) or getattr(self, f) < 0.0:
                raise ModelError(f"CarmaParameters.{f}: must be finite and >= 0, got {getattr(self, f)}")


DEFAULT = CarmaParameters()

THETA_RETRACTED_RAD = np.array([np.pi / 2, -np.pi / 2, np.pi / 2, -np.pi / 2])
"""Retracted state (seed 003 Fig. 2a, no numbers in the paper): links folded flat under the base in a zigzag,
link 1 forward along y_0, link 2 back, link 3 forward, link 4 back; within the 200x130x130 mm envelope."""


def parameters(**overrides: object) -> CarmaParameters:
    """Default :class:`CarmaParameters` with fields replaced; unknown names raise UnknownNameError."""
    known = {f.name for f in fields(CarmaParameters)}
    unknown = sorted(set(overrides) - known)
    if unknown:
        raise UnknownNameError(f"unknown CARMA parameter(s) {unknown}; known: {sorted(known)}")
    return replace(DEFAULT, **overrides)


# R_vehicle_base: columns are x_0 = -z_vehicle (down), y_0 = +x_vehicle (forward), z_0 = -y_vehicle.
R_VEHICLE_BASE = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, -1.0], [-1.0, 0.0, 0.0]])
# The same rotation as URDF fixed-axis roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
_MOUNT_RPY = (np.pi / 2, np.pi / 2, 0.0)


def _inertial(mass: float, com: tuple[float, float, float], diag: tuple[float, float, float]) -> str:
    ixx, iyy, izz = diag
    return (
        f'<inertial><origin xyz="{com[0]:.17g} {com[1]:.17g} {com[2]:.17g}" rpy="0 0 0"/>'
        f'<mass value="{mass:.17g}"/>'
        f'<inertia ixx="{ixx:.17g}" ixy="0" ixz="0" iyy="{iyy:.17g}" iyz="0" izz="{izz:.17g}"/></inertial>'
    )


def urdf(params: CarmaParameters | None = None, **overrides: object) -> str:
    """URDF text of CARMA on its vehicle: root link ``vehicle``, arm base ``carma_base``, relative joints.

    Joint limits of the URDF are on the relative angles q_i; joint 1's equal the absolute limits of theta_1,
    the others are the widest the absolute limits allow (the absolute limits are the binding ones).
    """
    p = params if params is not None else parameters(**overrides)
    if params is not None and overrides:
        p = replace(params, **overrides)
    bx, by, bz = p.base_box_m
    mb = p.base_mass_kg
    base_inertia = (mb * (by**2 + bz**2) / 12.0, mb * (bx**2 + bz**2) / 12.0, mb * (bx**2 + by**2) / 12.0)
    parts = [
        '<?xml version="1.0"?>',
        '<robot name="carma">',
        f'<link name="vehicle">{_inertial(p.vehicle_mass_kg, (0.0,) * 3, p.vehicle_inertia_kgm2)}</link>',
        f'<link name="{BASE_FRAME}">{_inertial(mb, p.base_com_m, base_inertia)}</link>',
        '<joint name="mount" type="fixed"><parent link="vehicle"/>'
        f'<child link="{BASE_FRAME}"/><origin xyz="0 0 {-p.mount_offset_m:.17g}" '
        f'rpy="{_MOUNT_RPY[0]:.17g} {_MOUNT_RPY[1]:.17g} {_MOUNT_RPY[2]:.17g}"/></joint>',
    ]
    lo_theta, hi_theta = np.asarray(p.theta_min_rad), np.asarray(p.theta_max_rad)
    parent, offset = BASE_FRAME, 0.0
    for i in range(N_JOINTS):
        izz = p.link_izz_kgm2[i]
        diag = (p.link_ixx_over_izz * izz, p.link_iyy_over_izz * izz, izz)
        lo, hi = (lo_theta[0], hi_theta[0]) if i == 0 else (lo_theta[i] - hi_theta[i - 1],
                                                             hi_theta[i] - lo_theta[i - 1])
        parts.append(f'<link name="{LINK_NAMES[i]}">'
                     f'{_inertial(p.link_mass_kg[i], (p.com_x_m[i], 0.0, 0.0), diag)}</link>')
        parts.append(
            f'<joint name="{JOINT_NAMES[i]}" type="revolute"><parent link="{parent}"/>'
            f'<child link="{LINK_NAMES[i]}"/><origin xyz="{offset:.17g} 0 0" rpy="0 0 0"/>'
            f'<axis xyz="0 0 1"/><limit lower="{lo:.17g}" upper="{hi:.17g}" '
            f'effort="{p.effort_limit_nm:.17g}" velocity="{p.velocity_limit_rad_s:.17g}"/></joint>'
        )
        parent, offset = LINK_NAMES[i], p.link_length_m[i]
    parts.append(f'<link name="{EE_FRAME}"/>')
    parts.append(f'<joint name="ee_joint" type="fixed"><parent link="{parent}"/><child link="{EE_FRAME}"/>'
                 f'<origin xyz="{offset:.17g} 0 0" rpy="0 0 0"/></joint>')
    parts.append("</robot>")
    return "\n".join(parts)


def build(actuated: tuple[str, ...] = ("x", "y", "z", "yaw"), **overrides: object) -> VehicleManipulator:
    """The CARMA vehicle-manipulator (vehicle DOF + 4 relative arm joints q, see :func:`q_from_theta`).

    ``actuated``: the vehicle DOF the multirotor controls (a hexarotor: x, y, z, yaw; roll and pitch passive).
    ``overrides``: fields of :class:`CarmaParameters` to replace.
    """
    from aeroqp import VehicleManipulator

    return VehicleManipulator.from_urdf_string(urdf(**overrides), ee_frame=EE_FRAME, actuated=actuated)


Q_FROM_THETA = np.eye(N_JOINTS) - np.eye(N_JOINTS, k=-1)
"""D in q = D theta: relative URDF joint angles from the absolute link angles of seed 003."""
THETA_FROM_Q = np.tril(np.ones((N_JOINTS, N_JOINTS)))
"""D^-1 in theta = D^-1 q (a cumulative sum)."""


def _joint_vector(x: object, name: str) -> np.ndarray:
    arr = np.asarray(x, dtype=float)
    if arr.shape[-1:] != (N_JOINTS,):
        raise ShapeError(f"{name}: expected shape (..., {N_JOINTS}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name}: values must be finite, got {arr}")
    return arr


def q_from_theta(theta: object) -> np.ndarray:
    """Relative URDF joint angles q (..., 4) [rad] from absolute link angles theta (..., 4); also rates."""
    return _joint_vector(theta, "theta") @ Q_FROM_THETA.T


def theta_from_q(q: object) -> np.ndarray:
    """Absolute link angles theta (..., 4) [rad] from relative URDF joint angles q (..., 4); also rates."""
    return np.cumsum(_joint_vector(q, "q"), axis=-1)


def tau_q_from_tau_theta(tau_theta: object) -> np.ndarray:
    """URDF joint torques (..., 4) [N m] equivalent to motor torques on the absolute angles (virtual work).

    tau_theta . dtheta = tau_q . dq with dq = D dtheta gives tau_theta = D^T tau_q, so tau_q = D^-T tau_theta.
    """
    tau = _joint_vector(tau_theta, "tau_theta")
    return np.cumsum(tau[..., ::-1], axis=-1)[..., ::-1]
