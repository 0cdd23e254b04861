"""bench/grasp_planning.py runs and reports what issue 6 asks for (its times are measured, never asserted)."""

import importlib.util
from pathlib import Path

import pytest

BENCH = Path(__file__).resolve().parents[2] / "bench"


@pytest.fixture
def grasp_planning(monkeypatch):
    """bench/grasp_planning.py as a module, with bench/ importable (its shared helpers live in bench/_common.py)."""
    monkeypatch.syspath_prepend(str(BENCH))
    spec = importlib.util.spec_from_file_location("grasp_planning_bench", BENCH / "grasp_planning.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bench_reports_plan_and_warm_replan_statistics(grasp_planning):
    out = grasp_planning.run(repeats=1)
    for key in ("plan_s", "warm_replan_s", "population_evaluation_ms", "nsga2_loop_trivial_problem_s",
                "pymoo_nsga2_class_trivial_problem_s", "pymoo_nsga2_class_plan_s"):
        assert set(out[key]) == {"median", "p99", "min", "runs"}
        assert 0.0 < out[key]["min"] <= out[key]["median"] <= out[key]["p99"]
    assert out["settings"] == {"pop_size": 60, "generations": 150, "warm_generations": 25, "sbx_eta": 50.0,
                               "sbx_prob": 1.0, "pm_eta": 20.0, "pm_prob": 0.5}  # seed 001 Sec. 7.1
    assert out["all_plans_verified"] is True
    assert len(out["load_average_before"]) == 3
