"""Coordination layer of seed 000 section IV: eq 8-10 against finite differences and scipy."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aeroqp.coordination import (
    Formation,
    FrameMotion,
    QuinticSegment,
    absolute_frame,
    chordal_mean_rotation,
    exp_so3,
    log_so3,
    member_reference,
    relative_motion,
    skew,
)
from aeroqp.errors import BoundsError, EmptyLevelError, NonFiniteError, ShapeError, UnknownNameError

RNG = np.random.default_rng(4)


def _random_motion(rng):
    return FrameMotion(rng.normal(size=3), Rotation.random(random_state=rng).as_matrix(),
                       rng.normal(size=3), rng.normal(size=3))


def _vee(W):
    return np.array([W[2, 1], W[0, 2], W[1, 0]])


def test_eq8_and_eq9_are_inverse():
    for _ in range(50):
        a, m = _random_motion(RNG), _random_motion(RNG)
        rel = relative_motion(a, m)
        back = member_reference(a, rel)
        for x, y in ((back.p, m.p), (back.R, m.R), (back.v, m.v), (back.w, m.w)):
            np.testing.assert_allclose(x, y, atol=1e-12)
        # eq 8 written with homogeneous transforms
        np.testing.assert_allclose(rel.T, np.linalg.inv(a.T) @ m.T, atol=1e-12)


def _abs_traj(t):
    p = np.array([np.sin(t), 0.5 * t**2, np.cos(2 * t)])
    R = Rotation.from_rotvec([0.3 * t, -0.2 * np.sin(t), 0.1 * t**2]).as_matrix()
    return p, R


def _rel_traj(t):
    p = np.array([1.0 + 0.2 * t, -0.5 * np.cos(t), 0.3])
    R = Rotation.from_euler("ZYX", [0.4 * t, 0.1, -0.3 * t]).as_matrix()
    return p, R


def _motion(traj, t, h=1e-6):
    """Pose from ``traj`` and velocities by central differences (w from R_dot R^T, in the parent frame)."""
    p, R = traj(t)
    pp, Rp = traj(t + h)
    pm, Rm = traj(t - h)
    R_dot = (Rp - Rm) / (2 * h)
    return FrameMotion(p, R, (pp - pm) / (2 * h), _vee(R_dot @ R.T))


def test_eq10_velocities_equal_finite_differences_of_eq9():
    for t in np.linspace(0.0, 3.0, 7):
        ref = member_reference(_motion(_abs_traj, t), _motion(_rel_traj, t))

        def world(s):
            pa, Ra = _abs_traj(s)
            pr, Rr = _rel_traj(s)
            return pa + Ra @ pr, Ra @ Rr

        fd = _motion(world, t)
        np.testing.assert_allclose(ref.p, fd.p, atol=1e-12)
        np.testing.assert_allclose(ref.R, fd.R, atol=1e-12)
        np.testing.assert_allclose(ref.v, fd.v, atol=1e-6)
        np.testing.assert_allclose(ref.w, fd.w, atol=1e-6)


def test_chordal_mean_equals_scipy_rotation_mean():
    for _ in range(20):
        base = Rotation.random(random_state=RNG)
        rots = [base * Rotation.from_rotvec(0.4 * RNG.normal(size=3)) for _ in range(4)]
        weights = RNG.uniform(0.2, 1.0, size=4)
        ours = chordal_mean_rotation([r.as_matrix() for r in rots], weights)
        theirs = Rotation.concatenate(rots).mean(weights=weights).as_matrix()
        np.testing.assert_allclose(ours, theirs, atol=1e-9)


def test_absolute_frame_of_a_rigid_team_and_its_formation():
    obj = _random_motion(RNG)
    offsets = [FrameMotion(RNG.normal(size=3), Rotation.random(random_state=RNG).as_matrix()) for _ in range(3)]
    # members grasping a rigid object: same angular velocity, eq 10 with constant relative poses
    members = [member_reference(obj, off) for off in offsets]
    a = absolute_frame(members)
    np.testing.assert_allclose(a.p, np.mean([m.p for m in members], axis=0), atol=1e-12)
    np.testing.assert_allclose(a.w, obj.w, atol=1e-12)
    # the centroid's velocity is the mean velocity; check it against the rigid-body formula directly
    centroid_offset = np.mean([obj.R @ off.p for off in offsets], axis=0)
    np.testing.assert_allclose(a.v, obj.v + np.cross(obj.w, centroid_offset), atol=1e-12)
    formation = Formation.from_poses(a, {f"m{k}": m for k, m in enumerate(members)})
    refs = formation.references(a, 0.0)
    for k, m in enumerate(members):
        np.testing.assert_allclose(refs[f"m{k}"].p, m.p, atol=1e-12)
        np.testing.assert_allclose(refs[f"m{k}"].R, m.R, atol=1e-12)
    with pytest.raises(UnknownNameError):
        formation.relative("nobody", 0.0)


def test_so3_helpers_against_scipy():
    for _ in range(50):
        rv = RNG.normal(size=3)
        rv *= RNG.uniform(0.0, 3.1) / np.linalg.norm(rv)
        np.testing.assert_allclose(exp_so3(rv), Rotation.from_rotvec(rv).as_matrix(), atol=1e-12)
        np.testing.assert_allclose(log_so3(exp_so3(rv)), rv, atol=1e-9)
        x = RNG.normal(size=3)
        np.testing.assert_allclose(skew(rv) @ x, np.cross(rv, x), atol=1e-12)
    for _ in range(20):
        axis = RNG.normal(size=3)
        near_pi = axis / np.linalg.norm(axis) * (np.pi - 10.0 ** RNG.uniform(-9, -6.5))
        np.testing.assert_allclose(exp_so3(log_so3(exp_so3(near_pi))), exp_so3(near_pi), atol=1e-7)


def test_quintic_segment_is_rest_to_rest_and_its_velocities_are_derivatives():
    R0 = Rotation.from_euler("z", 0.2).as_matrix()
    R1 = Rotation.from_euler("ZYX", [1.2, 0.3, -0.4]).as_matrix()
    seg = QuinticSegment([0, 0, 1], [0, 5, 1.5], R0, R1, t0=2.0, duration=10.0)
    start, end = seg(1.0), seg(13.0)
    np.testing.assert_allclose(start.p, [0, 0, 1])
    np.testing.assert_allclose(end.R, R1, atol=1e-12)
    assert np.allclose(start.v, 0) and np.allclose(end.w, 0)
    for t in np.linspace(2.5, 11.5, 7):
        fd = _motion(lambda s: (seg(s).p, seg(s).R), t)
        np.testing.assert_allclose(seg(t).v, fd.v, atol=1e-7)
        np.testing.assert_allclose(seg(t).w, fd.w, atol=1e-7)


def test_bad_input():
    with pytest.raises(ShapeError):
        FrameMotion(np.zeros(2), np.eye(3))
    with pytest.raises(BoundsError):
        FrameMotion(np.zeros(3), 2 * np.eye(3))
    with pytest.raises(NonFiniteError):
        FrameMotion(np.zeros(3), np.eye(3), v=np.array([np.nan, 0, 0]))
    with pytest.raises(EmptyLevelError):
        absolute_frame([])
    with pytest.raises(EmptyLevelError):
        Formation({})
    with pytest.raises(BoundsError):
        QuinticSegment(np.zeros(3), np.ones(3), np.eye(3), np.eye(3), 0.0, 0.0)


def test_safety_sphere_replanning_keeps_the_obstacle_out_and_returns_to_the_plan():
    """Remark 4.1: the absolute frame goes around an obstacle on its straight path, then rejoins the plan."""
    from aeroqp.coordination import SafetySphereReplanner

    dt, radius = 0.02, 1.0
    seg = QuinticSegment([0.0, 0.0, 2.0], [8.0, 0.0, 2.0], np.eye(3), np.eye(3), t0=0.0, duration=16.0)
    obstacle = np.array([[4.0, 0.15, 2.0]])  # slightly off the path: the NSB can slide around it
    planner = SafetySphereReplanner(radius, dt, gain_track=1.0, gain_avoid=5.0)
    planner.reset(seg(0.0).p)
    clearance, deviation, active = [], [], []
    for k in range(int(24.0 / dt)):
        planned = seg(k * dt)
        out = planner.step(planned, obstacle)
        clearance.append(np.linalg.norm(out.p - obstacle[0]))
        deviation.append(np.linalg.norm(out.p - planned.p))
        active.append(planner.active)
        np.testing.assert_allclose(out.R, planned.R)  # the formation orientation is kept
    assert min(clearance) > radius - 0.05  # the sphere keeps the obstacle out (one-step activation lag)
    assert any(active) and max(deviation) > 0.3  # the plan was actually modified
    assert deviation[-1] < 1e-3  # and rejoined after the obstacle
    free = SafetySphereReplanner(radius, dt)
    free.reset(seg(0.0).p)
    for k in range(50):
        out = free.step(seg(k * dt), np.zeros((0, 3)))
        np.testing.assert_allclose(out.p, seg(k * dt).p, atol=3e-3)  # Euler lag dt a / (2 gain)
