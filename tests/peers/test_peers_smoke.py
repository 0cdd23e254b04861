"""Smoke test of the peer benchmark (aeroqp.benchmarks): models, harness, result structure. No timing assertions.

Runs in the main venv, where most peers are not installed: they must be reported as skipped, never crash.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pinocchio as pin
import pytest

import aeroqp as aq
from aeroqp.benchmarks import problem as P
from aeroqp.benchmarks import robots
from aeroqp.benchmarks.harness import SolverUnavailable, run_closed_loop, summarize
from aeroqp.benchmarks.run import format_table, run_benchmark
from aeroqp.benchmarks.solvers import SOLVERS, load


@pytest.mark.parametrize("name", list(robots.ROBOTS))
def test_peer_model_has_aeroqp_kinematics(name):
    """The peer URDF (vehicle as x, y, z, yaw joints) gives aeroqp's EE pose and actuated Jacobian."""
    problem = robots.problem(name, "free", 200)
    robot = aq.models.load(name)
    model = problem.reference
    data = model.createData()
    fid = model.getFrameId("ee")
    rng = np.random.default_rng(1)
    for _ in range(20):
        q = np.concatenate([rng.uniform(-2.0, 2.0, 4), rng.uniform(problem.lower[4:], problem.upper[4:])])
        zeta = np.concatenate([q[:4], [0.0, 0.0], q[4:]])
        np.testing.assert_allclose(problem.ee_pose(q), robot.ee_pose(zeta), atol=1e-12)
        J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        np.testing.assert_allclose(J, robot.jacobian(zeta)[:, robot.actuated_indices], atol=1e-12)


@pytest.mark.skipif(importlib.util.find_spec("mujoco") is None, reason="mujoco is not installed here")
def test_peer_mjcf_matches_urdf():
    import mujoco

    problem = robots.problem("arcas", "free", 200)
    model = mujoco.MjModel.from_xml_string(problem.mjcf_text)
    data = mujoco.MjData(model)
    rng = np.random.default_rng(2)
    for _ in range(20):
        q = np.concatenate([rng.uniform(-2.0, 2.0, 4), rng.uniform(problem.lower[4:], problem.upper[4:])])
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        T = problem.ee_pose(q)
        np.testing.assert_allclose(data.site("ee").xpos, T[:3, 3], atol=1e-12)
        np.testing.assert_allclose(data.site("ee").xmat.reshape(3, 3), T[:3, :3], atol=1e-12)


def test_limit_case_narrows_the_arm_around_the_start():
    free = robots.problem("girona500", "free", 200)
    limits = robots.problem("girona500", "limits", 200)
    np.testing.assert_array_equal(free.q0, limits.q0)
    assert np.all(limits.upper[4:] - limits.lower[4:] <= 2 * P.LIMIT_HALF_RANGE_RAD + 1e-15)
    assert np.all(limits.lower <= limits.q0) and np.all(limits.q0 <= limits.upper)
    np.testing.assert_allclose(free.target(0.0), free.T_world_ee0, atol=1e-15)


def test_position_limit_bounds_never_cross_a_limit():
    problem = robots.problem("grasp_octocopter", "limits", 200)
    rng = np.random.default_rng(3)
    for _ in range(100):
        q = problem.q0 + np.concatenate([rng.uniform(-1, 1, 4), rng.uniform(-0.05, 0.05, problem.n - 4)])
        q = np.clip(q, problem.lower, problem.upper)
        lo, hi = P.position_limit_bounds(problem, q)
        assert np.all(lo <= hi)
        for v in (lo, hi):
            q_next = q + problem.dt * v
            assert np.all(q_next >= problem.lower - 1e-15) and np.all(q_next <= problem.upper + 1e-15)
            assert np.all(np.abs(v) <= problem.vmax + 1e-15)


def _aeroqp_or_skip(problem):
    if "aeroqp" not in SOLVERS:
        pytest.skip("no aeroqp adapter registered (aeroqp's HQP is not on this branch yet)")
    try:
        return load("aeroqp")(problem)
    except SolverUnavailable as exc:
        pytest.skip(f"aeroqp adapter unavailable: {exc}")


@pytest.mark.parametrize("case", P.CASES)
def test_aeroqp_tracking_converges_without_violations(case):
    """From an arm posture 0.1 rad off, the EE error falls by > 5x in 50 steps; no limit is ever crossed."""
    problem = robots.problem("girona500", case, 50)
    solver = _aeroqp_or_skip(problem)
    q_start = problem.q0.copy()
    if case == "free":
        q_start[4:] += 0.1
    else:
        q_start[4:] = problem.upper[4:]
    trace = run_closed_loop(problem, solver, q_start)
    if case == "free":
        assert trace.pos_err_m[-1] < 0.2 * trace.pos_err_m[0]
        assert trace.rot_err_rad[-1] < 0.2 * trace.rot_err_rad[0]
    else:
        assert trace.pos_err_m[-1] < 0.01  # the vehicle still places the EE; orientation is limited
    stats = summarize(trace, warmup=10)
    assert stats["limit_violations"] == 0
    assert stats["velocity_violations"] == 0


def test_benchmark_result_structure_and_skips():
    """Every solver is either run or skipped with a reason; rows carry every metric; the table prints."""
    result = run_benchmark(list(SOLVERS), ["grasp_octocopter"], ["limits"], steps=50, warmup=10, log=lambda _: None)
    assert set(result) == {"meta", "results", "skipped"}
    assert result["meta"]["steps"] == 50 and result["meta"]["dt_s"] == P.DT_S
    skipped = {s["solver"] for s in result["skipped"]}
    ran = {r["solver"] for r in result["results"]}
    assert skipped | ran == set(SOLVERS) and not skipped & ran
    assert all(s["reason"] for s in result["skipped"])
    for row in result["results"]:
        assert row["robot"] == "grasp_octocopter" and row["case"] == "limits"
        if row["status"] == "ok":
            for key in (
                "median_us",
                "p99_us",
                "ee_pos_rms_m",
                "ee_rot_max_rad",
                "limit_violations",
                "velocity_violations",
                "at_limit_fraction",
                "ratio_to_aeroqp",
                "repeat_medians_us",
            ):
                assert key in row
            assert row["median_us"] > 0 and row["p99_us"] >= row["median_us"]
        else:
            assert row["reason"]
    text = format_table(result["results"], "grasp_octocopter / limits")
    assert all(r["solver"] in text for r in result["results"])


def test_daqp_hierarchical_keeps_limits_and_tracks_position():
    """The DAQP peer (in the main venv through qpsolvers' test extra) on the limit-active case."""
    problem = robots.problem("arcas", "limits", 200)
    try:
        solver = load("daqp-hier")(problem)
    except SolverUnavailable as exc:
        pytest.skip(str(exc))
    stats = summarize(run_closed_loop(problem, solver), warmup=10)
    assert stats["limit_violations"] == 0
    assert stats["at_limit_fraction"] > 0.5
    assert stats["ee_pos_max_m"] < 0.02
