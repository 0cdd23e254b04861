"""Scenario ``grasp``: a small batch of randomized trials, the options, the JSON and the figure."""

import json

import numpy as np
import pytest

from aeroqp import batch, cli, scenarios
from aeroqp.scenarios.grasp import PARAMS

KEYS = ("plan_time_s", "f1_s", "f2_m", "min_clearance_m", "limits_respected", "grasp_success",
        "grasp_success_no_compensation")


@pytest.fixture(scope="module")
def trials():
    return batch.run_trials("grasp", 4, seed=100, workers=1)


def test_small_batch_grasps_with_compensation(trials):
    for metrics in trials:
        assert all(k in metrics for k in KEYS)
        assert metrics["limits_respected"] is True
        assert metrics["min_clearance_m"] > PARAMS.d_safe_m
        assert metrics["executed_min_clearance_m"] > PARAMS.link_radius_m
        assert metrics["grasp_success"] is True, metrics["grasp_result"]
        assert metrics["grasp_error_m"] < metrics["grasp_error_no_compensation_m"] + 0.01
        assert 0.0 < metrics["max_shake_m"] < 0.12
    summary = batch.summarize(trials, scenarios.get("grasp").success_metric)
    assert summary["trials"] == len(trials)
    assert summary["success_rate"] == summary["grasp_success_rate"] >= 0.95
    assert summary["success_rate_no_compensation"] == summary["grasp_success_no_compensation_rate"]
    assert summary["limits_respected_rate"] == 1.0


def test_cli_batch_json_has_success_rate_and_trials(tmp_path):
    out = tmp_path / "batch.json"
    argv = ["scenario", "grasp", "--trials", "2", "--workers", "1", "--duration", "1.0", "--no-compensation"]
    assert cli.main([*argv, "--json", str(out)]) == 0
    payload = json.loads(out.read_text())
    assert payload["trials"] == 2 and len(payload["per_trial"]) == 2
    assert payload["success_rate"] == 0.0  # the gripper never closes within 1 s
    assert "success_rate_no_compensation" not in payload


def test_no_compensation_option_runs_only_the_plain_execution():
    result = scenarios.run("grasp", seed=100, no_compensation=True)
    assert result.metrics["mode"] == "no_compensation"
    assert "grasp_success_no_compensation" not in result.metrics
    assert isinstance(result.metrics["grasp_success"], bool)


def test_cli_writes_json_and_figure(tmp_path):
    out, fig = tmp_path / "grasp.json", tmp_path / "grasp.png"
    assert cli.main(["scenario", "grasp", "--seed", "101", "--json", str(out), "--plot", str(fig)]) == 0
    metrics = json.loads(out.read_text())
    assert all(k in metrics for k in KEYS)
    assert fig.stat().st_size > 50_000


def test_short_duration_ends_before_the_gripper_closes():
    result = scenarios.run("grasp", seed=100, duration=1.0)
    assert result.metrics["grasp_success"] is False
    assert "duration" in result.metrics["grasp_result"]
    assert np.isfinite(result.metrics["plan_time_s"])
