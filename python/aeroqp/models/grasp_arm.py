"""Kinematics of the seed 001 4-DOF arm, vectorised over many configurations.

Forward kinematics from the DH table (seed 001 eq 1-3) and the closed-form inverse kinematics with its two
solutions (seed 001 eq 5-8). Every function accepts a leading batch shape ``...``; angles in rad, lengths in m.
Frames (those of :mod:`aeroqp.models.grasp_octocopter`): ``base`` is DH frame 0, ``vehicle`` the vehicle body
frame, ``ee`` the gripper frame e.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroqp.force._checks import as_array
from aeroqp.models.grasp_octocopter import DH_TABLE, JOINT_LOWER, JOINT_UPPER, T_VEHICLE_BASE

N_JOINTS = 4
# Link lengths of Table 1 used by the closed forms (eq 8): a1, a2, a3 and d4 (m).
A1, A2, A3 = DH_TABLE[0, 0], DH_TABLE[1, 0], DH_TABLE[2, 0]
D4 = DH_TABLE[3, 2]


def dh_transforms(q: np.ndarray, dh: np.ndarray = DH_TABLE) -> np.ndarray:
    """Standard DH link transforms T_{i-1,i} = Rz(theta_i + q_i) Tz(d_i) Tx(a_i) Rx(alpha_i).

    q: (..., n) joint angles, dh: (n, 4) rows [a, alpha, d, theta_offset]. Returns (..., n, 4, 4).
    """
    dh = np.asarray(dh, dtype=float)
    q = as_array("q", q, (dh.shape[0],))
    a, alpha, d, theta0 = dh.T
    th = q + theta0
    ct, st = np.cos(th), np.sin(th)
    ca, sa = np.cos(alpha), np.sin(alpha)
    T = np.zeros(q.shape + (4, 4))
    T[..., 0, 0], T[..., 0, 1], T[..., 0, 2], T[..., 0, 3] = ct, -st * ca, st * sa, a * ct
    T[..., 1, 0], T[..., 1, 1], T[..., 1, 2], T[..., 1, 3] = st, ct * ca, -ct * sa, a * st
    T[..., 2, 1], T[..., 2, 2], T[..., 2, 3] = sa, ca, d
    T[..., 3, 3] = 1.0
    return T


def fk_frames(q: np.ndarray, dh: np.ndarray = DH_TABLE) -> np.ndarray:
    """Poses T_base_i of DH frames 0..n in the arm base frame (seed 001 eq 1). Returns (..., n + 1, 4, 4)."""
    links = dh_transforms(q, dh)
    out = np.empty(links.shape[:-3] + (links.shape[-3] + 1, 4, 4))
    out[..., 0, :, :] = np.eye(4)
    for i in range(links.shape[-3]):
        out[..., i + 1, :, :] = out[..., i, :, :] @ links[..., i, :, :]
    return out


def ee_pose(q: np.ndarray, dh: np.ndarray = DH_TABLE) -> np.ndarray:
    """T_base_ee of the gripper (seed 001 eq 1). q: (..., 4). Returns (..., 4, 4)."""
    return fk_frames(q, dh)[..., -1, :, :]


def frame_positions_vehicle(q: np.ndarray, T_vehicle_base: np.ndarray = T_VEHICLE_BASE) -> np.ndarray:
    """Origins p_i of frames 0, 1, 2, 3, e in the vehicle frame (seed 001 eq 2-3). q: (..., 4). Returns (..., 5, 3)."""
    T_vehicle_i = np.asarray(T_vehicle_base, dtype=float) @ fk_frames(q)  # eq 2
    return T_vehicle_i[..., :3, 3]  # eq 3


def planar_points(q123: np.ndarray) -> np.ndarray:
    """In-plane coordinates (x0, y0) of frames 0, 1, 2, 3, e of the Table 1 arm (its z0 is always 0).

    The closed form of eq 1 for this table, cheaper than chaining 4 x 4 matrices (used by the planner):
    p1 = a1 (c1, s1), p2 = p1 + a2 (c12, s12), p3 = p2 + a3 (c123, s123), pe = p3 + d4 (s123, -c123).
    The wrist roll q4 moves no origin. q123: (..., 3). Returns (..., 5, 2).
    """
    q123 = np.asarray(q123, dtype=float)
    th = np.cumsum(q123, axis=-1)
    c, s = np.cos(th), np.sin(th)
    out = np.zeros(q123.shape[:-1] + (5, 2))
    out[..., 1, 0], out[..., 1, 1] = A1 * c[..., 0], A1 * s[..., 0]
    out[..., 2, 0], out[..., 2, 1] = out[..., 1, 0] + A2 * c[..., 1], out[..., 1, 1] + A2 * s[..., 1]
    out[..., 3, 0], out[..., 3, 1] = out[..., 2, 0] + A3 * c[..., 2], out[..., 2, 1] + A3 * s[..., 2]
    out[..., 4, 0], out[..., 4, 1] = out[..., 3, 0] + D4 * s[..., 2], out[..., 3, 1] - D4 * c[..., 2]
    return out


@dataclass(frozen=True)
class IKSolution:
    """Both closed-form solutions of seed 001 eq 5-8.

    q: (..., 2, 4) joint angles in (-pi, pi]; index 0 is eq 6, index 1 is eq 7.
    valid: (..., 2) the solution reaches the pose (reachable, pose in the arm's plane) within the joint limits.
    reachable: (...,) the wrist point is inside the annulus |a1 - a2| <= r <= a1 + a2 (s1 s2 >= 0 in eq 8).
    in_plane: (...,) the pose is one the arm can take: p_z = 0 (eq 5) and the approach axis a in the plane.
    """

    q: np.ndarray
    valid: np.ndarray
    reachable: np.ndarray
    in_plane: np.ndarray


def wrap(angle: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi]."""
    return np.pi - np.mod(np.pi - angle, 2.0 * np.pi)


def ik(
    T_base_ee: np.ndarray,
    lower: np.ndarray = JOINT_LOWER,
    upper: np.ndarray = JOINT_UPPER,
    tol: float = 1e-9,
) -> IKSolution:
    """Closed-form inverse kinematics of the Table 1 arm (seed 001 eq 5-8), both solutions.

    T_base_ee: (..., 4, 4) desired gripper pose in the arm base frame. lower, upper: (4,) joint limits (rad).
    tol: tolerance (m, and unit-vector components) for p_z = 0, a_z = 0 and for the annulus boundary.
    """
    T = as_array("T_base_ee", T_base_ee, (4, 4))
    n_z, o_z = T[..., 2, 0], T[..., 2, 1]
    a_x, a_y, a_z = T[..., 0, 2], T[..., 1, 2], T[..., 2, 2]
    p_x, p_y, p_z = T[..., 0, 3], T[..., 1, 3], T[..., 2, 3]
    # seed 001 eq 5. The paper prints theta1 + theta2 + theta3 = arctan(-a_z / a_y); for Table 1 a_z is
    # identically 0 and a = (s123, -c123, 0), so the intended ratio is -a_x / a_y, taken here full-quadrant.
    q4 = np.arctan2(n_z, o_z)
    q123 = np.arctan2(a_x, -a_y)
    in_plane = (np.abs(p_z) <= tol) & (np.abs(a_z) <= tol)
    # seed 001 eq 8
    c123, s123 = np.cos(q123), np.sin(q123)
    m = p_y - A3 * s123 + D4 * c123
    n = p_x - A3 * c123 - D4 * s123
    r2 = m * m + n * n
    s1 = r2 - A1**2 + 2 * A1 * A2 - A2**2
    s2 = -r2 + A1**2 + 2 * A1 * A2 + A2**2
    e1 = r2 + A1**2 + 2 * A1 * n - A2**2
    e2 = r2 - A1**2 + 2 * A2 * n + A2**2
    prod = s1 * s2
    scale = (A1 + A2) ** 2
    reachable = prod >= -2.0 * tol * scale * (A1 + A2)
    s = np.sqrt(np.maximum(prod, 0.0))
    # seed 001 eq 6 (index 0) and eq 7 (index 1); 2 atan2 keeps the half-angle form finite where e_i = 0.
    q1 = np.stack([2 * np.arctan2(s + 2 * A1 * m, e1), 2 * np.arctan2(-s + 2 * A1 * m, e1)], axis=-1)
    q12 = np.stack([2 * np.arctan2(2 * A2 * m - s, e2), 2 * np.arctan2(2 * A2 * m + s, e2)], axis=-1)
    q = np.empty(T.shape[:-2] + (2, N_JOINTS))
    q[..., 0] = wrap(q1)
    q[..., 1] = wrap(q12 - q1)
    q[..., 2] = wrap(q123[..., None] - q12)
    q[..., 3] = q4[..., None]
    lo, hi = np.asarray(lower, dtype=float), np.asarray(upper, dtype=float)
    within = np.all((q >= lo) & (q <= hi), axis=-1)
    valid = within & (reachable & in_plane)[..., None]
    return IKSolution(q=q, valid=valid, reachable=reachable, in_plane=in_plane)


def planar_pose(x: np.ndarray, y: np.ndarray, q123: np.ndarray = np.pi / 2, q4: np.ndarray = 0.0) -> np.ndarray:
    """The gripper poses the Table 1 arm can take (..., 4, 4): position (x, y, 0) in the base frame and
    orientation R = Rz(q1 + q2 + q3) Rx(pi/2) Rz(q4) (eq 1 with Table 1). The default q123 = pi/2 points the
    approach axis a along +x0: the horizontal grasp of seed 001 Sec. 7.1. Inputs broadcast together.
    """
    x, y, q123, q4 = np.broadcast_arrays(*(np.asarray(v, dtype=float) for v in (x, y, q123, q4)))
    c, s = np.cos(q123), np.sin(q123)
    c4, s4 = np.cos(q4), np.sin(q4)
    out = np.zeros(x.shape + (4, 4))
    # columns n = c4 x3 + s4 y3, o = -s4 x3 + c4 y3, a = z3 with x3 = (c, s, 0), y3 = (0, 0, 1), z3 = (s, -c, 0)
    out[..., 0, 0], out[..., 1, 0], out[..., 2, 0] = c4 * c, c4 * s, s4
    out[..., 0, 1], out[..., 1, 1], out[..., 2, 1] = -s4 * c, -s4 * s, c4
    out[..., 0, 2], out[..., 1, 2] = s, -c
    out[..., 0, 3], out[..., 1, 3] = x, y
    out[..., 3, 3] = 1.0
    return out


def project_to_plane(T_base_ee: np.ndarray) -> np.ndarray:
    """The gripper pose the arm can take that is nearest to T_base_ee (..., 4, 4).

    The Table 1 arm reaches only poses with p_z = 0 and the approach axis a in the plane z = 0 (eq 5),
    see :func:`planar_pose`. The projection drops p_z, keeps the in-plane direction of a
    (q1 + q2 + q3 = atan2(a_x, -a_y)) and the roll q4 = atan2(n_z, o_z) of eq 5. Returns (..., 4, 4).
    """
    T = as_array("T_base_ee", T_base_ee, (4, 4))
    q123 = np.arctan2(T[..., 0, 2], -T[..., 1, 2])
    q4 = np.arctan2(T[..., 2, 0], T[..., 2, 1])
    return planar_pose(T[..., 0, 3], T[..., 1, 3], q123, q4)
