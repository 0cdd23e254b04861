"""Re-planning from a moving arm after the target moved (warm start), and the ``--moving-target`` scenario."""

import numpy as np
import pytest

from aeroqp import batch, scenarios
from aeroqp.errors import BoundsError
from aeroqp.models import grasp_arm
from aeroqp.planning.clearance import segment_point_distance
from aeroqp.planning.grasp_planner import (
    GraspPlanningProblem,
    NSGA2Settings,
    initial_population,
    plan,
    warm_population,
)
from aeroqp.planning.quintic import evaluate_quintic, quintic_coefficients
from aeroqp.scenarios.grasp import PARAMS, box_points, simulate

D_SAFE = PARAMS.d_safe_m
T_SWITCH = 0.8  # s into the first plan: the arm is moving fast there
MOVED_EE = np.array(PARAMS.target_ee_base) + [-0.14, 0.01]  # a 14 cm relocation toward the vehicle


@pytest.fixture(scope="module")
def first():
    q_start = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.start_ee_base)).q[PARAMS.start_solution, :3]
    q_goal = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.target_ee_base)).q[1, :3]
    obstacles = np.vstack([box_points(np.array(c), np.array(s), 0.01) for c, s in PARAMS.obstacles])
    return plan(GraspPlanningProblem(q_start, q_goal, obstacles, D_SAFE), seed=5, progress=False)


@pytest.fixture(scope="module")
def state(first):
    """(theta, omega, alpha) (4,) each of the first plan at T_SWITCH."""
    return tuple(v[:, 0] for v in first.joint_trajectory(np.array([T_SWITCH])))


@pytest.fixture(scope="module")
def replan(first, state):
    theta, omega, alpha = state
    sol = grasp_arm.ik(grasp_arm.planar_pose(*MOVED_EE))
    q_goal = sol.q[int(np.argmin(np.where(sol.valid, np.abs(sol.q - theta).max(axis=-1), np.inf)))]
    problem = first.problem.replanned(theta[:3], omega[:3], alpha[:3], q_goal[:3], first.problem.obstacles_base)
    return plan(problem, seed=6, warm_start=first, progress=False, q4_start=theta[3], q4_goal=q_goal[3],
                q4_start_rate=omega[3], q4_start_accel=alpha[3])


def test_the_state_replanned_from_is_moving(state):
    _, omega, alpha = state
    assert np.abs(omega[:3]).max() > 0.5 and np.abs(alpha[:3]).max() > 0.5  # not a rest start


def test_replan_starts_exactly_at_the_state_it_was_planned_from(replan, state):
    at_start = [v[:, 0] for v in replan.joint_trajectory(np.array([0.0]))]
    for x, x0 in zip(at_start, state, strict=True):  # position, velocity and acceleration of all four joints
        np.testing.assert_allclose(x, x0, atol=1e-12)
    np.testing.assert_allclose(replan.x[2:5], state[2][:3], atol=0.0)  # A_s of eq 17 is the measured one
    # the first millisecond continues smoothly (finite differences of the new trajectory at its start)
    h = 1e-5
    th = replan.joint_trajectory(np.array([0.0, h, 2 * h]))[0]
    np.testing.assert_allclose((th[:, 1] - th[:, 0]) / h, state[1], atol=1e-3)


def test_replan_is_warm_started_and_reaches_the_moved_target_at_rest(replan, first):
    assert replan.warm and not first.warm
    assert replan.generations == NSGA2Settings().warm_generations < first.generations
    theta, omega, alpha = replan.joint_trajectory(np.array([replan.t_g]))
    np.testing.assert_allclose(grasp_arm.planar_points(theta[:3, 0])[-1], MOVED_EE, atol=1e-9)
    np.testing.assert_allclose(omega[:, 0], 0.0, atol=1e-9)


def test_replan_respects_every_constraint_checked_independently(replan):
    v = replan.verification
    assert v.limits_respected and v.min_clearance_m > D_SAFE and v.velocity_ratio <= 1 and v.acceleration_ratio <= 1
    t = np.arange(0.0, replan.t_g, 2e-3)
    theta, omega, alpha = replan.joint_trajectory(t)
    lim = replan.problem.limits
    assert np.all(np.abs(omega[:3]) <= lim.velocity[:, None] + 1e-12)
    assert np.all(np.abs(alpha[:3]) <= lim.acceleration[:, None] + 1e-12)
    assert np.all((theta[:3] >= lim.lower[:, None]) & (theta[:3] <= lim.upper[:, None]))
    frames = grasp_arm.fk_frames(theta.T)[..., :3, 3]  # the generic DH chain (eq 1-3), not the planner's closed form
    d = segment_point_distance(frames[:, :-1, None], frames[:, 1:, None], replan.problem.obstacles_base)
    assert d.min() > D_SAFE
    F, G = replan.problem.evaluate(replan.front_X)
    np.testing.assert_allclose(F, replan.front_F, rtol=1e-12)
    assert np.all(G <= 1e-12)


def test_warm_population_keeps_the_best_half_of_the_previous_one(first, replan):
    X = warm_population(replan.problem, first, 60, seed=1)
    np.testing.assert_array_equal(X[:30], np.clip(first.population_X[:30], replan.problem.xl, replan.problem.xu))
    p = replan.problem
    np.testing.assert_allclose(X[30:, 2:5], np.broadcast_to(p.alpha_start, (30, 3)))  # A_s: the measured one
    # the other half splits single quintics from the moving start to the goal: their middle velocity and
    # acceleration are the quintic's at T_a (eq 12), independently of the 0.3 rad perturbation of Theta_m
    T = (X[30:, 0] + X[30:, 1])[:, None]
    c = quintic_coefficients(p.q_start, p.omega_start, p.alpha_start, p.q_goal, 0.0, 0.0, T)
    _, omega_m, alpha_m = evaluate_quintic(c, X[30:, :1])
    inside = np.all((X[30:] > p.xl) & (X[30:] < p.xu), axis=1)[:, None]  # rows the bounds did not clip
    assert inside.sum() > 10
    np.testing.assert_allclose(np.where(inside, X[30:, 8:11], omega_m), omega_m, atol=1e-12)
    np.testing.assert_allclose(np.where(inside, X[30:, 11:14], alpha_m), alpha_m, atol=1e-12)


def test_rest_start_is_unchanged_by_the_extension(first):
    p = first.problem
    assert not p.moving_start and p.alpha_start is None
    X = initial_population(p, 8, seed=0)
    assert not np.allclose(X[:, 2:5], 0.0)  # A_s stays a decision variable (eq 17) at a rest start
    np.testing.assert_array_equal(p.with_start_acceleration(X), X)


def test_bad_moving_start_raises(first):
    p = first.problem
    with pytest.raises(BoundsError, match="together"):
        GraspPlanningProblem(p.q_start, p.q_goal, p.obstacles_base, D_SAFE, omega_start=np.zeros(3))
    with pytest.raises(BoundsError, match="omega_start"):
        p.replanned(p.q_start, np.full(3, 2.0), np.zeros(3), p.q_goal, p.obstacles_base)
    with pytest.raises(BoundsError, match="alpha_start"):
        p.replanned(p.q_start, np.zeros(3), np.full(3, 4.0), p.q_goal, p.obstacles_base)


@pytest.fixture(scope="module")
def moving_run():
    return simulate(seed=3, moving_target=True)


def test_moving_target_scenario_replans_once_and_grasps(moving_run):
    m = moving_run["metrics"]
    assert 0.10 <= m["relocation_m"] <= 0.18
    assert m["replans_n"] == 1 and m["replan_status"] == ["re-planned"] and len(m["replan_times_s"]) == 1
    assert isinstance(m["replan_within_budget"], bool)  # a wall-time question: reported, never asserted
    assert m["replan_generations_n"] == NSGA2Settings().warm_generations
    assert m["cold_replan_generations_n"] == NSGA2Settings().generations and m["cold_replan_limits_respected"]
    assert m["replan_limits_respected"] and m["limits_respected"] and m["min_clearance_m"] > D_SAFE
    assert m["replan_start_jump_max"] <= 1e-9
    assert m["grasp_success"] is True, m["grasp_result"]
    run = moving_run["runs"]["compensated"]
    first, second = run.segments
    record = run.replans[0]
    assert first.t_start < record["t_detect_s"] < second.t_start == record["t_switch_s"]
    assert record["t_switch_s"] - record["t_detect_s"] == pytest.approx(PARAMS.replan_budget_s)
    # the second trajectory grasps where the target went: its goal is ~ the relocation away from the first
    moved = np.linalg.norm(grasp_arm.planar_points(second.grasp_plan.problem.q_goal)[-1]
                           - grasp_arm.planar_points(first.grasp_plan.problem.q_goal)[-1])
    assert abs(moved - m["relocation_m"]) < 0.05


def test_without_relocation_nothing_replans():
    m = simulate(seed=3, duration=2.0, moving_target=False)["metrics"]
    assert "replans_n" not in m


def test_moving_target_figure_is_written(moving_run, tmp_path):
    from aeroqp.scenarios.grasp import _plot

    path = tmp_path / "moving.png"
    _plot(moving_run, str(path))
    assert path.stat().st_size > 50_000


def test_small_moving_target_batch_succeeds():
    trials = batch.run_trials("grasp", 3, seed=200, workers=1, options={"moving_target": True})
    summary = batch.summarize(trials, scenarios.get("grasp").success_metric)
    assert summary["success_rate"] >= 0.9
    assert summary["limits_respected_rate"] == 1.0 and summary["replan_limits_respected_rate"] == 1.0
    assert all(t["replans_n"] >= 1 for t in trials)
