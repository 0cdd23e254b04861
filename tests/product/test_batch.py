"""Batch runs give identical per-seed results in-process, on a process pool and on a local Dask cluster."""

import json

import numpy as np
import pytest

from aeroqp import batch, cli, scenarios


@scenarios.register("test-noise", "seeded random metrics, for the batch-runner tests")
def _noise(seed=0, duration=None, **options):
    rng = np.random.default_rng(seed)
    value = float(rng.normal()) * (duration or 1.0)
    return scenarios.ScenarioResult("test-noise", {"value": value, "ok": value > 0.0, "seed": seed})


def test_in_process_and_pool_agree():
    serial = batch.run_trials("test-noise", 6, seed=3, workers=1)
    pooled = batch.run_trials("test-noise", 6, seed=3, workers=2)
    assert serial == pooled
    assert [t["seed"] for t in serial] == [3, 4, 5, 6, 7, 8]


def test_dask_local_cluster_agrees():
    distributed = pytest.importorskip("dask.distributed")
    serial = batch.run_trials("test-noise", 5, seed=11, duration=2.0, workers=1)
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None) as c:
        on_dask = batch.run_trials("test-noise", 5, seed=11, duration=2.0, dask_address=c.scheduler_address)
    assert on_dask == serial


def test_summary_rates_and_ranges():
    per_trial = [{"x": 1.0, "ok": True}, {"x": 3.0, "ok": False}, {"x": 2.0, "ok": True}]
    s = batch.summarize(per_trial)
    assert s["trials"] == 3
    assert s["ok_rate"] == pytest.approx(2 / 3)
    assert (s["x_mean"], s["x_min"], s["x_max"]) == (2.0, 1.0, 3.0)


def test_cli_trials_json(tmp_path):
    out = tmp_path / "batch.json"
    assert cli.main(["scenario", "test-noise", "--trials", "4", "--workers", "1", "--json", str(out)]) == 0
    payload = json.loads(out.read_text())
    assert payload["trials"] == 4 and len(payload["per_trial"]) == 4


def test_bad_inputs():
    with pytest.raises(ValueError, match="trials"):
        batch.run_trials("test-noise", 0)
    with pytest.raises(KeyError, match="unknown scenario"):
        batch.run_trials("no-such-scenario", 2)
