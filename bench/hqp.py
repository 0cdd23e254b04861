"""Hierarchical-solver benchmark: C++ solve times (bench/cpp/bench_hqp) and Python ``aq.HQP.solve`` times.

C++: an 8-DOF 4-level UVMS-like hierarchy (equality-only, and with joint-limit inequalities kept active by
narrow limits), the same at 50 DOF, and a scaling sweep n = 8, 16, 32, 64 with 1-8 levels; one solve per
cycle of a moving-target sequence (matrices and targets updated in place, warm start), timed one at a
time after warm-up. Python: the same 8-DOF problems through ``aq.HQP`` (task updates + solve per cycle).
Median and p99 in nanoseconds.

usage: python bench/hqp.py [--build-dir build/dev] [--json out.json] [--solves N]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import time
from pathlib import Path

import numpy as np

import aeroqp as aq


def _moving_jacobian(rows: int, n: int, t: float, salt: int) -> np.ndarray:
    i = np.arange(1, rows + 1)[:, None]
    j = np.arange(1, n + 1)[None, :]
    return np.sin(0.37 * i * j + salt + 0.3 * t) + 1.5 * np.eye(rows, n)


def python_uvms(n: int = 8, with_limits: bool = True, solves: int = 5000) -> dict[str, float]:
    """Per-cycle times of task updates + HQP.solve from Python for the n-DOF 4-level problem of bench_hqp."""
    arm = n - 4
    S = np.eye(n)
    h = aq.HQP(n, lower=-np.ones(n) if with_limits else None, upper=np.ones(n) if with_limits else None)
    limits = aq.Inequality(S[4:], -0.1, 0.1)
    ee = aq.Equality(_moving_jacobian(6, n, 0.0, 1), np.zeros(6))
    posture = aq.Equality(S[4:], np.zeros(arm))
    if with_limits:
        h.add_level([limits])
    h.add_level([aq.Equality(S[3:4], np.zeros(1))])
    h.add_level([ee])
    h.add_level([posture])
    if not with_limits:
        h.add_level([aq.Equality(S[:3], np.zeros(3))])
    warmup = solves // 10
    samples = []
    for k in range(warmup + solves):
        t = 0.01 * k
        J = _moving_jacobian(6, n, t, 1)
        b_ee = 0.8 * np.sin(t + 0.5 * np.arange(6))
        b_post = 0.2 * np.cos(0.5 * t + np.arange(arm))
        lo = -0.05 - 0.04 * np.sin(t + np.arange(arm))
        up = 0.05 + 0.04 * np.cos(t + np.arange(arm))
        t0 = time.perf_counter_ns()
        ee.update(J, b_ee)
        posture.update(b=b_post)
        if with_limits:
            limits.update(lower=lo, upper=up)
        h.solve()
        if k >= warmup:
            samples.append(time.perf_counter_ns() - t0)
    return {"median_ns": float(np.median(samples)), "p99_ns": float(np.percentile(samples, 99))}


# The C++ solve targets (strict HQP kernel issue, "Targets"), in microseconds, active-set backend.
TARGETS_US = {"uvms_eq_8": 2.0, "uvms_ineq_8": 10.0, "uvms_ineq_50": 100.0}


def table(result: dict) -> list[dict]:
    """One row per problem: the active-set C++ solve, the other backends, the Python solve, the target."""
    rows: dict[str, dict] = {}
    for r in result["cpp"]:
        row = rows.setdefault(r["problem"], {"problem": r["problem"], "n": r["n"], "levels": r["levels"], "other": {}})
        if r["backend"] == "active_set":
            row.update(median_us=r["median_ns"] / 1e3, p99_us=r["p99_ns"] / 1e3, iterations=r["mean_iterations"],
                       active_fraction=r["active_fraction"])  # fmt: skip
        else:
            row["other"][r["backend"]] = r["median_ns"] / 1e3
    for name, r in result["python"].items():
        if name in rows:
            rows[name]["python_median_us"] = r["median_ns"] / 1e3
    for name, target in TARGETS_US.items():
        if name in rows:
            rows[name]["target_us"] = target
            rows[name]["target_met"] = rows[name]["median_us"] <= target
    return list(rows.values())


def run(build_dir: str | Path = "build/dev", solves: int = 5000) -> dict:
    """{"cpp": [...per problem and backend...], "python": {...}, "table": [...], "load": ...}, ns per solve
    (table in us). The machine is shared: the 1-minute load average is recorded before and after."""
    load_before = os.getloadavg()[0]
    exe = Path(build_dir) / "bench_hqp"
    cpp = json.loads(subprocess.run([str(exe), "--solves", str(solves)], check=True, capture_output=True,
                                    text=True).stdout)  # fmt: skip
    result = {
        "unit": "ns per solve",
        "cpp": cpp,
        "python": {
            "uvms_eq_8": python_uvms(8, with_limits=False, solves=solves),
            "uvms_ineq_8": python_uvms(8, with_limits=True, solves=solves),
            "uvms_ineq_50": python_uvms(50, with_limits=True, solves=max(200, solves // 10)),
        },
    }
    result["table"] = table(result)
    result["load_average_1min"] = [load_before, os.getloadavg()[0]]
    return result


def print_table(result: dict) -> None:
    """The issue's table: problem, C++ solve (active set) median / p99, other backends, Python solve, target."""
    print(f"load average (1 min) before / after: {result['load_average_1min'][0]:.2f} / "
          f"{result['load_average_1min'][1]:.2f}")  # fmt: skip
    print(f"{'problem':<16} {'n':>3} {'lv':>2}  {'C++ solve median':>16} {'p99':>10} {'iter':>5}  "
          f"{'Python solve':>12}  {'target':>7}  other backends (median us)")  # fmt: skip
    for row in result["table"]:
        python = f"{row['python_median_us']:10.2f} us" if "python_median_us" in row else " " * 13
        target = ""
        if "target_us" in row:
            target = f"<= {row['target_us']:g} {'met' if row['target_met'] else 'NOT met'}"
        other = ", ".join(f"{k} {v:.1f}" for k, v in row["other"].items())
        solve = f"{row['median_us']:13.2f} us {row['p99_us']:7.1f} us"
        print(f"{row['problem']:<16} {row['n']:>3} {row['levels']:>2}  {solve} {row['iterations']:5.1f}  {python}  "
              f"{target:<15} {other}")  # fmt: skip


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default="build/dev")
    parser.add_argument("--json", default=None)
    parser.add_argument("--solves", type=int, default=5000)
    args = parser.parse_args()
    result = run(args.build_dir, args.solves)
    print_table(result)
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
