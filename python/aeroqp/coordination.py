"""The centralized first layer of seed 000 (section IV): absolute frame, formation, end-effector references.

The mission is given as the motion of the absolute frame F_a (position, orientation, linear and angular
velocity in the world frame F) and the formation: each member's end-effector frame relative to F_a. This
layer turns them into every member's end-effector reference with velocities (eq 9-10), builds the
absolute frame of a team from its members (eq 8, centroid of the end-effectors), and re-plans the absolute
trajectory around unexpected obstacles with a safety sphere centred at F_a (Remark 4.1).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

import numpy as np

import aeroqp as aq
from aeroqp.behaviors.transitions import quintic_activation
from aeroqp.errors import BoundsError, EmptyLevelError, NonFiniteError, UnknownNameError
from aeroqp.force._checks import as_rotation, as_scalar, as_vector


def skew(v: np.ndarray) -> np.ndarray:
    """S(v), the 3x3 skew-symmetric matrix with S(v) x = v x x."""
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def exp_so3(rotvec: np.ndarray) -> np.ndarray:
    """Rotation matrix of the rotation vector ``rotvec`` (axis times angle [rad]), Rodrigues' formula."""
    angle = float(np.linalg.norm(rotvec))
    K = skew(rotvec)
    if angle < 1e-9:
        return np.eye(3) + K
    return np.eye(3) + np.sin(angle) / angle * K + (1.0 - np.cos(angle)) / angle**2 * (K @ K)


def log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vector of the rotation matrix ``R`` (angle in [0, pi])."""
    cos_angle = float(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    angle = float(np.arccos(cos_angle))
    axial = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if angle < 1e-9:
        return 0.5 * axial
    if np.pi - angle < 1e-6:
        # near pi the axial part 2 sin(angle) u vanishes: take u from the symmetric part
        # (R + R^T) / 2 = cos(angle) I + (1 - cos(angle)) u u^T, and only its sign from the axial part
        uu = ((R + R.T) / 2.0 - cos_angle * np.eye(3)) / (1.0 - cos_angle)
        k = int(np.argmax(np.diag(uu)))
        u = uu[:, k] / np.sqrt(uu[k, k])
        if u @ axial < 0.0:
            u = -u
        return angle * u
    return angle / (2.0 * np.sin(angle)) * axial


@dataclass(frozen=True)
class FrameMotion:
    """Pose and velocity of a frame relative to a reference frame, expressed in the reference frame.

    p: position [m] (3,); R: orientation (3, 3); v: linear velocity [m/s] (3,); w: angular velocity
    [rad/s] (3,). For the absolute frame and the end-effectors the reference frame is the world F; for the
    formation it is the absolute frame F_a.
    """

    p: np.ndarray
    R: np.ndarray
    v: np.ndarray = field(default_factory=lambda: np.zeros(3))
    w: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "p", as_vector("p", self.p, 3))
        object.__setattr__(self, "R", as_rotation("R", self.R))
        object.__setattr__(self, "v", as_vector("v", self.v, 3))
        object.__setattr__(self, "w", as_vector("w", self.w, 3))

    @property
    def T(self) -> np.ndarray:
        """The 4x4 homogeneous transform of the pose."""
        out = np.eye(4)
        out[:3, :3] = self.R
        out[:3, 3] = self.p
        return out

    @property
    def twist(self) -> np.ndarray:
        """[v; w], shape (6,)."""
        return np.concatenate([self.v, self.w])


def relative_motion(absolute: FrameMotion, member: FrameMotion) -> FrameMotion:
    """A member's frame relative to the absolute frame, seed 000 eq 8, with the matching velocities.

    absolute, member: world-frame motions of F_a and of the member's end-effector F_E.
    Returns p^a_E,a = R_a^T (p_E - p_a), R^a_E = R_a^T R_E and their rates expressed in F_a (the inverse of
    eq 10): p_dot^a = R_a^T (p_E_dot - p_a_dot - w_a x (p_E - p_a)), w^a = R_a^T (w_E - w_a).
    """
    R_world_a = absolute.R
    p_world = member.p - absolute.p
    return FrameMotion(
        p=R_world_a.T @ p_world,
        R=R_world_a.T @ member.R,
        v=R_world_a.T @ (member.v - absolute.v - np.cross(absolute.w, p_world)),
        w=R_world_a.T @ (member.w - absolute.w),
    )


def member_reference(absolute: FrameMotion, relative: FrameMotion) -> FrameMotion:
    """A member's desired end-effector motion in the world frame, seed 000 eq 9-10.

    absolute: desired world-frame motion of F_a (p_ad, R_ad, p_ad_dot, w_ad).
    relative: desired formation entry of the member in F_a (p^a_E,ad, R^a_Ed and their rates in F_a).
    """
    R_world_a = absolute.R
    p_rel_world = R_world_a @ relative.p
    return FrameMotion(
        p=absolute.p + p_rel_world,  # eq 9
        R=R_world_a @ relative.R,  # eq 9
        v=absolute.v - skew(p_rel_world) @ absolute.w + R_world_a @ relative.v,  # eq 10
        w=absolute.w + R_world_a @ relative.w,  # eq 10
    )


def chordal_mean_rotation(rotations: Sequence[np.ndarray], weights: Sequence[float] | None = None) -> np.ndarray:
    """The rotation minimising sum_i w_i ||R - R_i||_F^2: the SO(3) projection of sum_i w_i R_i."""
    if len(rotations) == 0:
        raise EmptyLevelError("rotations: at least one rotation is required")
    w = np.ones(len(rotations)) if weights is None else as_vector("weights", weights, len(rotations))
    if np.any(w < 0.0) or w.sum() <= 0.0:
        raise BoundsError("weights: must be >= 0 with a positive sum")
    M = sum(wi * as_rotation(f"rotations[{i}]", R) for i, (wi, R) in enumerate(zip(w, rotations, strict=True)))
    U, _, Vt = np.linalg.svd(M)
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt))])
    return U @ D @ Vt


def absolute_frame(members: Sequence[FrameMotion]) -> FrameMotion:
    """The absolute frame of a team with no grasped object: at the centroid of the members' end-effectors.

    Orientation: the chordal mean of the members' orientations. Velocities: the mean linear velocity
    (exact, the centroid's rate) and the mean angular velocity, exact when the members rotate together
    (a rigid grasp); otherwise an approximation of the mean orientation's rate.
    """
    if len(members) == 0:
        raise EmptyLevelError("members: at least one end-effector frame is required")
    return FrameMotion(
        p=np.mean([m.p for m in members], axis=0),
        R=chordal_mean_rotation([m.R for m in members]),
        v=np.mean([m.v for m in members], axis=0),
        w=np.mean([m.w for m in members], axis=0),
    )


Trajectory = Callable[[float], FrameMotion]
"""A time-parametrised motion: t [s] -> FrameMotion."""


class QuinticSegment:
    """A rest-to-rest motion from pose 0 to pose 1 over [t0, t0 + duration] with a quintic time law.

    The position moves on the straight line, the orientation about the fixed axis of R0^T R1, both with the
    same profile s(t) (zero velocity and acceleration at both ends); before t0 and after the end the pose is
    held. Used as the desired motion of the absolute frame (p_ad, R_ad, p_ad_dot, w_ad).
    """

    def __init__(self, p0: np.ndarray, p1: np.ndarray, R0: np.ndarray, R1: np.ndarray, t0: float,
                 duration: float):
        self.p0 = as_vector("p0", p0, 3)
        self.p1 = as_vector("p1", p1, 3)
        self.R0 = as_rotation("R0", R0)
        self.rotvec = log_so3(self.R0.T @ as_rotation("R1", R1))
        self.t0 = as_scalar("t0", t0)
        self.duration = as_scalar("duration", duration, low=0.0, strict_low=True)

    def __call__(self, t: float) -> FrameMotion:
        s, ds, _ = quintic_activation((t - self.t0) / self.duration)
        s_dot = ds / self.duration
        R = self.R0 @ exp_so3(s * self.rotvec)
        return FrameMotion(
            p=self.p0 + s * (self.p1 - self.p0),
            R=R,
            v=s_dot * (self.p1 - self.p0),
            w=s_dot * (self.R0 @ self.rotvec),
        )


class Formation:
    """The team formation: each member's end-effector motion relative to the absolute frame (seed 000 eq 8).

    members: name -> relative FrameMotion (constant) or a callable t -> relative FrameMotion.
    """

    def __init__(self, members: Mapping[str, FrameMotion | Trajectory]):
        if not members:
            raise EmptyLevelError("members: a formation needs at least one member")
        self.members = dict(members)

    @classmethod
    def from_poses(cls, absolute: FrameMotion, poses: Mapping[str, FrameMotion]) -> Formation:
        """The rigid formation that keeps the members' current poses relative to ``absolute`` (eq 8)."""
        return cls({name: FrameMotion(rel.p, rel.R) for name, rel in
                    ((n, relative_motion(absolute, m)) for n, m in poses.items())})

    def relative(self, name: str, t: float) -> FrameMotion:
        """Member ``name``'s relative motion at time t [s]."""
        if name not in self.members:
            raise UnknownNameError(f"unknown formation member {name!r}; members: {', '.join(self.members)}")
        entry = self.members[name]
        return entry if isinstance(entry, FrameMotion) else entry(t)

    def references(self, absolute: FrameMotion, t: float) -> dict[str, FrameMotion]:
        """Every member's world-frame end-effector reference for the absolute motion ``absolute`` (eq 9-10)."""
        return {name: member_reference(absolute, self.relative(name, t)) for name in self.members}


class SafetySphereReplanner:
    """On-line re-planning of the absolute trajectory around obstacles (seed 000 Remark 4.1, after its [16]).

    A safety sphere of radius ``radius_m`` centred at F_a encloses the team. The re-planned absolute position
    follows, by NSB composition (seed 000 eq 13) solved by :class:`aeroqp.HQP`:
    level 0, for each obstacle inside the sphere, the distance task sigma = ||p_a - p_o|| with desired value
    radius_m (row (p_a - p_o)^T / sigma, reference gain_avoid (radius_m - sigma)); level 1, the planned
    trajectory (p_ad_dot + gain_track (p_ad - p_a)). The formation and the planned orientation are kept.

    radius_m: safety distance between an obstacle and the absolute frame [m].
    dt_s: period of :meth:`step` [s]; gain_track, gain_avoid: closed-loop gains [1/s].
    """

    def __init__(self, radius_m: float, dt_s: float, gain_track: float = 1.0, gain_avoid: float = 2.0):
        self.radius_m = as_scalar("radius_m", radius_m, low=0.0, strict_low=True)
        self.dt_s = as_scalar("dt_s", dt_s, low=0.0, strict_low=True)
        self.gain_track = as_scalar("gain_track", gain_track, low=0.0, strict_low=True)
        self.gain_avoid = as_scalar("gain_avoid", gain_avoid, low=0.0, strict_low=True)
        self.p_a: np.ndarray | None = None
        self.active = False

    def reset(self, p_a: np.ndarray) -> None:
        """Start the re-planned absolute position at ``p_a`` [m]."""
        self.p_a = as_vector("p_a", p_a, 3)

    def velocity(self, planned: FrameMotion, obstacles: np.ndarray) -> np.ndarray:
        """Re-planned absolute velocity [m/s] at the current position for the obstacles (k, 3) [m]."""
        if self.p_a is None:
            self.reset(planned.p)
        obstacles = np.asarray(obstacles, dtype=float).reshape(-1, 3) if np.size(obstacles) else np.zeros((0, 3))
        if not np.all(np.isfinite(obstacles)):
            raise NonFiniteError("obstacles: holds NaN or Inf")
        v_track = planned.v + self.gain_track * (planned.p - self.p_a)
        rows, refs = [], []
        for p_o in obstacles:
            d = self.p_a - p_o
            sigma = float(np.linalg.norm(d))
            if sigma < self.radius_m and sigma > 0.0:
                rows.append(d / sigma)
                refs.append(self.gain_avoid * (self.radius_m - sigma))
        self.active = bool(rows)
        if not rows:
            return v_track
        hqp = aq.HQP(3, backend="nsb")
        hqp.add_level([aq.Equality(np.array(rows), np.array(refs))])
        hqp.add_level([aq.Equality(np.eye(3), v_track)])
        return np.asarray(hqp.solve(), dtype=float)

    def step(self, planned: FrameMotion, obstacles: np.ndarray) -> FrameMotion:
        """The re-planned absolute motion now (position and velocity re-planned), then advance one period."""
        v = self.velocity(planned, obstacles)
        p_now = np.array(self.p_a if self.p_a is not None else planned.p, dtype=float)
        self.p_a = p_now + self.dt_s * v
        return FrameMotion(p=p_now, R=planned.R, v=v, w=planned.w)
