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
    """Per-cycle times of task updates + HQP.solve from Python for the 8-DOF 4-level problem of bench_hqp."""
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


def run(build_dir: str | Path = "build/dev", solves: int = 5000) -> dict:
    """{"cpp": [...per problem and backend...], "python": {...}} in ns per solve."""
    exe = Path(build_dir) / "bench_hqp"
    cpp = json.loads(subprocess.run([str(exe), "--solves", str(solves)], check=True, capture_output=True,
                                    text=True).stdout)  # fmt: skip
    return {
        "unit": "ns per solve",
        "cpp": cpp,
        "python": {
            "uvms_eq_8 (updates + solve)": python_uvms(8, with_limits=False, solves=solves),
            "uvms_ineq_8 (updates + solve)": python_uvms(8, with_limits=True, solves=solves),
        },
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default="build/dev")
    parser.add_argument("--json", default=None)
    parser.add_argument("--solves", type=int, default=5000)
    args = parser.parse_args()
    result = run(args.build_dir, args.solves)
    for row in result["cpp"]:
        print(f"{row['problem']:<16} {row['backend']:<11} median {row['median_ns'] / 1e3:9.2f} us  "
              f"p99 {row['p99_ns'] / 1e3:10.2f} us  iterations {row['mean_iterations']:.1f}")  # fmt: skip
    for name, row in result["python"].items():
        print(f"python {name:<32} median {row['median_ns'] / 1e3:9.2f} us  p99 {row['p99_ns'] / 1e3:10.2f} us")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
