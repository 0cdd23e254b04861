"""Closed-form inverse kinematics of the seed 001 arm (eq 5-8) against its forward kinematics (eq 1-3)."""

import numpy as np
import pytest

from aeroqp.errors import NonFiniteError, ShapeError
from aeroqp.models import grasp_arm, grasp_octocopter

A1, A2 = grasp_arm.A1, grasp_arm.A2
LOWER, UPPER = grasp_octocopter.JOINT_LOWER, grasp_octocopter.JOINT_UPPER


def _random_q(n, seed):
    return np.random.default_rng(seed).uniform(LOWER, UPPER, (n, 4))


def test_both_solutions_reach_random_reachable_poses():
    q = _random_q(2000, seed=0)
    T = grasp_arm.ee_pose(q)
    sol = grasp_arm.ik(T)
    assert sol.reachable.all() and sol.in_plane.all()
    T_back = grasp_arm.ee_pose(sol.q)  # (2000, 2, 4, 4)
    err = np.abs(T_back - T[:, None]).max(axis=(-1, -2))
    assert err[sol.valid].max() < 1e-12
    # one of the two solutions is the configuration the pose came from (up to 2 pi)
    back = np.abs(grasp_arm.wrap(sol.q - q[:, None])).max(axis=-1).min(axis=-1)
    assert back.max() < 1e-9
    # the two solutions are the two elbow branches: opposite signs of q2
    distinct = np.abs(sol.q[:, 0, 1]) > 1e-6
    assert np.all(np.sign(sol.q[distinct, 0, 1]) == -np.sign(sol.q[distinct, 1, 1]))


def test_validity_flag_follows_joint_limits():
    q = _random_q(500, seed=1)
    sol = grasp_arm.ik(grasp_arm.ee_pose(q))
    within = np.all((sol.q >= LOWER) & (sol.q <= UPPER), axis=-1)
    np.testing.assert_array_equal(sol.valid, within)
    tight = grasp_arm.ik(grasp_arm.ee_pose(q), lower=LOWER / 2, upper=UPPER / 2)
    assert tight.valid.sum() < sol.valid.sum()
    assert np.all(np.abs(tight.q[tight.valid]) <= UPPER / 2 + 1e-15)


@pytest.mark.parametrize("r", [A1 + A2, A1 - A2])
def test_workspace_boundary_stretched_and_folded(r):
    rng = np.random.default_rng(2)
    phi = rng.uniform(-np.pi, np.pi, 200)  # direction of the wrist point
    q123 = rng.uniform(-np.pi, np.pi, 200)
    q2 = 0.0 if np.isclose(r, A1 + A2) else np.pi
    q1 = phi
    q = np.column_stack([q1, np.full(200, q2), q123 - q1 - q2, rng.uniform(-3, 3, 200)])
    q = grasp_arm.wrap(q)
    T = grasp_arm.ee_pose(q)
    sol = grasp_arm.ik(T, lower=np.full(4, -np.pi), upper=np.full(4, np.pi))
    assert sol.reachable.all()
    np.testing.assert_allclose(grasp_arm.ee_pose(sol.q), np.broadcast_to(T[:, None], sol.q.shape[:-1] + (4, 4)),
                               atol=1e-6)
    # at the boundary the two solutions coincide (s = 0 in eq 8)
    np.testing.assert_allclose(np.abs(grasp_arm.wrap(sol.q[:, 0] - sol.q[:, 1])), 0.0, atol=2e-4)


def test_beyond_the_boundary_is_unreachable():
    q = _random_q(300, seed=3)
    T = grasp_arm.ee_pose(q)
    # push the wrist point radially beyond a1 + a2 and inside |a1 - a2|
    for r_out in (A1 + A2 + 0.01, A1 - A2 - 0.01):
        q_out = q.copy()
        q_out[:, 1] = 0.0 if r_out > A1 else np.pi  # stretched or folded, then moved radially
        q_out[:, 3] = 0.0  # then n = x3 and the wrist point is p - a3 n - d4 a
        T = grasp_arm.ee_pose(q_out)
        wrist = T[:, :2, 3] - grasp_arm.A3 * T[:, :2, 0] - grasp_arm.D4 * T[:, :2, 2]
        T[:, :2, 3] += wrist / np.linalg.norm(wrist, axis=1, keepdims=True) * (
            r_out - np.linalg.norm(wrist, axis=1, keepdims=True)
        )
        sol = grasp_arm.ik(T)
        assert not sol.reachable.any()
        assert not sol.valid.any()


def test_out_of_plane_poses_are_flagged_and_projected():
    q = _random_q(200, seed=4)
    T = grasp_arm.ee_pose(q)
    T_off = T.copy()
    T_off[:, 2, 3] += 0.02
    assert not grasp_arm.ik(T_off).in_plane.any()
    np.testing.assert_allclose(grasp_arm.project_to_plane(T_off), T, atol=1e-12)
    np.testing.assert_allclose(grasp_arm.project_to_plane(T), T, atol=1e-12)
    # a tilted approach axis projects onto the plane, keeping the in-plane direction and the roll
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, np.cos(0.2), -np.sin(0.2)], [0.0, np.sin(0.2), np.cos(0.2)]])
    T_tilt = T.copy()
    T_tilt[:, :3, :3] = T[:, :3, :3] @ tilt
    P = grasp_arm.project_to_plane(T_tilt)
    assert grasp_arm.ik(P).in_plane.all()
    a_in_plane = T_tilt[:, :2, 2] / np.linalg.norm(T_tilt[:, :2, 2], axis=1, keepdims=True)
    np.testing.assert_allclose(P[:, :2, 2], a_in_plane, atol=1e-12)


def test_paper_formula_matches_a_numerical_solution():
    """eq 6-8 against scipy's root finder on the wrist equations (independent of the half-angle form)."""
    from scipy.optimize import fsolve

    q = _random_q(30, seed=5)
    sol = grasp_arm.ik(grasp_arm.ee_pose(q))
    for k in range(len(q)):
        T = grasp_arm.ee_pose(q[k])
        q123 = np.arctan2(T[0, 2], -T[1, 2])
        n = T[0, 3] - grasp_arm.A3 * np.cos(q123) - grasp_arm.D4 * np.sin(q123)
        m = T[1, 3] - grasp_arm.A3 * np.sin(q123) + grasp_arm.D4 * np.cos(q123)

        def wrist(x, n=n, m=m):
            return [A1 * np.cos(x[0]) + A2 * np.cos(x[0] + x[1]) - n, A1 * np.sin(x[0]) + A2 * np.sin(x[0] + x[1]) - m]

        for j in range(2):
            root = fsolve(wrist, sol.q[k, j, :2] + 0.05, xtol=1e-13)
            np.testing.assert_allclose(grasp_arm.wrap(root - sol.q[k, j, :2]), 0.0, atol=1e-8)


def test_bad_poses_raise():
    with pytest.raises(ShapeError, match="T_base_ee"):
        grasp_arm.ik(np.eye(3))
    T = np.eye(4)
    T[0, 3] = np.inf
    with pytest.raises(NonFiniteError, match="T_base_ee"):
        grasp_arm.ik(T)


def test_planar_pose_is_the_arm_forward_kinematics():
    q = _random_q(300, seed=6)
    T = grasp_arm.ee_pose(q)
    P = grasp_arm.planar_pose(T[:, 0, 3], T[:, 1, 3], q[:, :3].sum(axis=1), q[:, 3])
    np.testing.assert_allclose(P, T, atol=1e-12)
    horizontal = grasp_arm.planar_pose(0.27, -0.16)
    np.testing.assert_allclose(horizontal[:3, 2], [1.0, 0.0, 0.0], atol=1e-15)  # approach along +x0
