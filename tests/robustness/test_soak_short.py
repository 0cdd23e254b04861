"""Short soak of the GIRONA500 controller (bench/soak.py, `make soak` runs 1e6 steps): 2e4 closed-loop
steps with no NaN, joint limits and velocity bounds held without drift, no memory growth, and identical
commands from the lockstep replicas. No timing assertion (timing is reported by `make soak`)."""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "bench"))

import soak  # noqa: E402


def test_short_soak():
    report = soak.run(20_000, warmup=500)
    assert report["steps"] == 20_000 and report["nan_steps"] == 0
    c = report["constraints"]
    assert c["joint_limit_violation_max"] <= 1e-3 and c["velocity_bound_violation_max"] <= 1e-9
    assert c["joint_limit_violation_last_window"] <= c["joint_limit_violation_first_window"] + 1e-6
    t = report["tracking"]
    assert t["inequality_or_bound_active_fraction"] > 0.1  # the inequalities are exercised
    assert t["ee_position_error_max_last_window_m"] <= 2.0 * t["ee_position_error_max_first_window_m"] + 1e-3
    assert report["rss_mb"]["growth_second_half"] <= 2.0
    # the solve timed inside C++ is part of the Python-timed call, so it is shorter at every percentile
    solver, step = report["solver_cpp"], report["solve"]
    assert 0.0 < solver["median_us"] < step["median_us"] and solver["p99_us"] <= step["p99_us"]
    # the replicas (trailing the controller by soak.REPLICA_LAGS cycles: the last ones solve most of this
    # short run's cycles after it, catching up) solved every cycle, bit for bit as the controller did, and
    # the shortest of the solves of a cycle is never longer than the controller's
    assert report["lockstep"]["mismatch_steps"] == 0 and report["lockstep"]["unsolved_replica_steps"] == 0
    lockstep = report["solver_cpp_lockstep_min"]
    assert 0.0 < lockstep["median_us"] <= solver["median_us"] and lockstep["max_us"] <= solver["max_us"]
    assert report["passed"]
