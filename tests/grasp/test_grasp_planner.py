"""NSGA-II grasp planning (seed 001 eq 14-17): objectives, constraints, the front and warm re-planning."""

import numpy as np
import pytest

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.models import grasp_arm
from aeroqp.planning.clearance import segment_point_distance
from aeroqp.planning.grasp_planner import (
    N_VAR,
    GraspPlanningProblem,
    NSGA2Settings,
    initial_population,
    plan,
)
from aeroqp.scenarios.grasp import PARAMS, box_points

D_SAFE = PARAMS.d_safe_m


@pytest.fixture(scope="module")
def problem():
    q_start = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.start_ee_base)).q[1, :3]
    q_goal = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.target_ee_base)).q[1, :3]
    obstacles = np.vstack([box_points(np.array(c), np.array(s), 0.01) for c, s in PARAMS.obstacles])
    return GraspPlanningProblem(q_start, q_goal, obstacles, D_SAFE)


@pytest.fixture(scope="module")
def result(problem):
    return plan(problem, seed=3, progress=False)


def test_decision_vector_is_eq_17(problem):
    assert N_VAR == 17 == problem.xl.size == problem.xu.size
    assert problem.xl[0] > 0 and problem.xu[0] == 5.0 and problem.xu[1] == 5.0  # T_a, T_b in (0, 5]
    np.testing.assert_allclose(problem.xu[5:8], problem.limits.upper)  # Theta_m within the joint limits
    np.testing.assert_allclose(problem.xu[8:11], np.pi / 2)  # Omega_m within the velocity limit
    X = initial_population(problem, 60, seed=0)
    assert X.shape == (60, 17) and np.all(X >= problem.xl) and np.all(X <= problem.xu)


def test_objectives_and_constraints_against_an_independent_evaluation(problem):
    X = initial_population(problem, 12, seed=1)
    F, G = problem.evaluate(X)
    traj = problem.trajectories(X)
    for k in range(len(X)):
        T_a, T_b = X[k, 0], X[k, 1]
        n = problem.n_per_stage
        t = np.concatenate([np.linspace(0.0, T_a, n + 1), T_a + np.linspace(0.0, T_b, n + 1)[1:]])
        theta, omega, alpha = (v[k] for v in traj.evaluate(np.broadcast_to(t, (len(X), t.size))))
        q = np.column_stack([theta.T, np.zeros(t.size)])
        frames = grasp_arm.fk_frames(q)[..., :3, 3]  # generic DH chain, eq 1-3
        arc = np.linalg.norm(np.diff(frames[:, -1], axis=0), axis=1).sum()  # eq 15
        np.testing.assert_allclose(F[k], [T_a + T_b, arc], rtol=1e-9)
        d = segment_point_distance(frames[:, :-1, None], frames[:, 1:, None], problem.obstacles_base).min()
        d_plan = D_SAFE * 1.1  # the 1 % sample margin widens d_safe by 10 %
        np.testing.assert_allclose(G[k, 3], (d_plan - min(d, d_plan)) / d_plan, atol=1e-12)
        lim = problem.limits
        assert np.isclose(G[k, 1] <= 0, np.all(np.abs(omega) <= 0.99 * lim.velocity[:, None]))
        assert np.isclose(G[k, 2] <= 0, np.all(np.abs(alpha) <= 0.99 * lim.acceleration[:, None]))


def test_plan_is_feasible_on_a_fine_grid_and_starts_and_ends_at_rest(result, problem):
    v = result.verification
    assert v.limits_respected and v.min_clearance_m > D_SAFE
    assert v.velocity_ratio <= 1.0 and v.acceleration_ratio <= 1.0 and v.angle_margin_rad > 0
    assert 0.0 < result.x[0] <= 5.0 and 0.0 < result.x[1] <= 5.0
    theta, omega, _ = result.joint_trajectory(np.array([0.0, result.t_g]))
    np.testing.assert_allclose(theta[:3, 0], problem.q_start, atol=1e-12)
    np.testing.assert_allclose(theta[:3, 1], problem.q_goal, atol=1e-9)
    np.testing.assert_allclose(omega[:, [0, 1]], 0.0, atol=1e-9)
    # the planned motion is shorter than the direct single quintic would be, and avoids what it crosses
    assert result.arc_length_m < 0.5


def test_front_is_nondominated_and_consistent(result, problem):
    F, G = problem.evaluate(result.front_X)
    np.testing.assert_allclose(F, result.front_F, rtol=1e-12)
    assert np.all(G <= 1e-12)
    for i in range(len(F)):
        dominated = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        assert not dominated.any()
    assert np.all(np.diff(result.front_F[:, 0]) >= 0)  # sorted by t_g
    earlier = [problem.verify(x).limits_respected for x in result.front_X[: result.chosen]]
    assert not any(earlier)  # the chosen one is the fastest member that passes the fine-grid check


def test_same_seed_same_front(problem):
    quick = NSGA2Settings(generations=15)
    a = plan(problem, quick, seed=7, progress=False)
    b = plan(problem, quick, seed=7, progress=False)
    np.testing.assert_array_equal(a.front_X, b.front_X)


def test_warm_start_replans_for_a_moved_target(result, problem):
    moved = grasp_arm.ik(grasp_arm.planar_pose(*(np.array(PARAMS.target_ee_base) + [0.015, -0.01]))).q[1, :3]
    warm = plan(problem.with_goal(moved), seed=4, warm_start=result, progress=False)
    assert warm.generations == NSGA2Settings().warm_generations
    assert warm.verification.limits_respected
    theta, _, _ = warm.joint_trajectory(np.array([warm.t_g]))
    np.testing.assert_allclose(theta[:3, 0], moved, atol=1e-9)


def test_bad_problem_inputs_raise(problem):
    with pytest.raises(ShapeError, match="q_start"):
        GraspPlanningProblem(np.zeros(4), problem.q_goal, problem.obstacles_base, D_SAFE)
    with pytest.raises(BoundsError, match="q_goal"):
        GraspPlanningProblem(problem.q_start, np.full(3, 4.0), problem.obstacles_base, D_SAFE)
    with pytest.raises(BoundsError, match="d_safe"):
        GraspPlanningProblem(problem.q_start, problem.q_goal, problem.obstacles_base, 0.0)
    with pytest.raises(ShapeError, match="X"):
        problem.evaluate(np.zeros((3, 16)))
    with pytest.raises(BoundsError, match="NSGA2Settings"):
        plan(problem, NSGA2Settings(pop_size=2), progress=False)
