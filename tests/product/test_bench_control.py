"""Smoke test of bench/control.py (the peer problems through aq.ControlStep, from C++ and from Python).

A short run of every robot and case: the result structure, the problem file bench_control reads, and the
C++ and Python loops agreeing on tracking. No timing assertion.
"""

from __future__ import annotations

import importlib.util
import os
import pathlib

import numpy as np
import pytest

from aeroqp.benchmarks import problem as P
from aeroqp.benchmarks import robots

ROOT = pathlib.Path(__file__).resolve().parents[2]


def _load_bench_control():
    spec = importlib.util.spec_from_file_location("bench_control_module", ROOT / "bench" / "control.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


control = _load_bench_control()


def _build_dir() -> pathlib.Path | None:
    env = os.environ.get("AEROQP_BUILD_DIR")
    candidates = [env] if env else ["build/dev", "build/py"]
    for candidate in candidates:
        if (ROOT / candidate / "bench_control").exists():
            return ROOT / candidate
    return None


def test_problem_file_holds_every_step_target(tmp_path):
    problem = robots.problem("arcas", "limits", 30)
    path = tmp_path / "problem.txt"
    control.write_problem(problem, path)
    lines = path.read_text().splitlines()
    records = {line.split()[0] for line in lines}
    assert {"ee_frame", "dt", "gains", "q0", "q_min", "q_max", "v_max", "target"} <= records
    targets = [line for line in lines if line.startswith("target ")]
    assert len(targets) == problem.steps
    T_last = np.array([float(x) for x in targets[-1].split()[1:]]).reshape(4, 4)
    np.testing.assert_allclose(T_last, problem.target((problem.steps - 1) * problem.dt), rtol=0, atol=0)
    q_min = np.array([float(x) for x in next(v for v in lines if v.startswith("q_min ")).split()[1:]])
    np.testing.assert_array_equal(q_min, problem.lower)


def test_run_covers_every_robot_and_case_and_cpp_matches_python():
    build_dir = _build_dir()
    result = control.run(build_dir or ROOT / "no-build", steps=150, repeats=1)
    keys = {f"{name}/{case}" for name in robots.ROBOTS for case in P.CASES}
    assert keys <= set(result)
    for key in keys:
        row = result[key]
        for limits in ("limits_bounds", "limits_level"):
            py = row["python"][limits]
            assert 0 < py["median_us"] <= py["p99_us"]
            assert py["limit_violations"] == 0 and py["velocity_violations"] == 0
        if build_dir is None:
            assert "not built" in row["cpp"]
            continue
        by_hierarchy = {c["hierarchy"]: c for c in row["cpp"]}
        assert set(by_hierarchy) == {"equality", "limits_level", "limits_bounds"}
        # The C++ loop and the Python loop run the same problem through the same kernel: same tracking.
        cpp = by_hierarchy["limits_bounds"]
        np.testing.assert_allclose(cpp["ee_pos_rms_m"], row["python"]["limits_bounds"]["ee_pos_rms_m"], rtol=1e-6)
        np.testing.assert_allclose(cpp["ee_rot_rms_rad"], row["python"]["limits_bounds"]["ee_rot_rms_rad"], rtol=1e-3)
    text = control.format_table(result)
    if build_dir is not None:
        assert "girona500/limits" in text and "limits_bounds" in text
    if build_dir is None:
        pytest.skip("bench_control is not built here; the Python half ran")
