"""Closed-loop control-step benchmark: the peer benchmark's robots and moving target through aq.ControlStep.

The problems are those of the peer benchmark (``aeroqp.benchmarks.robots.problem``: GIRONA500 8 DOF, ARCAS
10 DOF, the seed 001 octocopter 8 DOF; free space and limit-active, 2000 steps at 100 Hz): joint position
and velocity limits, 6-D end-effector pose, vehicle yaw, arm posture.

- C++ (bench/cpp/bench_control, fed with the robot's aeroqp-chain file and the problem written here):
  solve, kinematics + task update, and whole step (target + update + solve) for three hierarchies:
  ``equality`` (EE > yaw > posture > vehicle position, no limits), ``limits_level`` (limits as a top
  inequality level, 4 levels) and ``limits_bounds`` (limits as variable bounds + 3 levels).
- Python: the whole step from Python, ``aeroqp.benchmarks.solvers.aeroqp_ik`` (one call: ControlStep.track) timed
  by the peer harness (``aeroqp.benchmarks.harness.run_closed_loop``), limits as bounds and as a level, with
  its tracking errors, limit violations and limit activity.

Median and p99 after 100 warm-up steps per run; the C++ runs repeat the loop, the Python runs keep the
least-disturbed of ``repeats`` runs (lowest median), as the peer benchmark does.

usage: python bench/control.py [--build-dir build/dev] [--json out.json] [--steps N] [--repeats R]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import tempfile
from pathlib import Path

import numpy as np

import aeroqp as aq
from aeroqp.benchmarks import problem as P
from aeroqp.benchmarks import robots
from aeroqp.benchmarks.harness import run_closed_loop, summarize
from aeroqp.benchmarks.solvers.aeroqp_ik import LIMIT_PLACEMENTS, ROTATION_GAIN_SCALE, AeroqpIK


def _values(v) -> str:
    return " ".join(repr(float(x)) for x in np.ravel(v))


def write_problem(problem: P.Problem, path: Path) -> None:
    """The problem file read by bench_control (format in bench/cpp/bench_control.cpp)."""
    robot = aq.models.load(problem.robot)
    lines = [
        f"ee_frame {robot.ee_frame}",
        f"dt {problem.dt!r}",
        f"gains {P.GAIN_EE_PER_S!r} {P.GAIN_YAW_PER_S!r} {P.GAIN_POSTURE_PER_S!r}",
        f"position_gain {P.LIMIT_GAIN / problem.dt!r}",
        f"rotation_scale {ROTATION_GAIN_SCALE!r}",
        f"q0 {_values(problem.q0)}",
        f"q_min {_values(problem.lower)}",
        f"q_max {_values(problem.upper)}",
        f"v_max {_values(problem.vmax)}",
    ]
    lines += [f"target {_values(problem.target(k * problem.dt))}" for k in range(problem.steps)]
    path.write_text("\n".join(lines) + "\n")


def bench_cpp(problem: P.Problem, build_dir: Path, repeats: int) -> list[dict] | str:
    exe = build_dir / "bench_control"
    if not exe.exists():
        return f"not built: {exe} (configure with -DAEROQP_BUILD_BENCH=ON)"
    with tempfile.TemporaryDirectory() as tmp:
        chain, spec = Path(tmp) / "robot.chain", Path(tmp) / "problem.txt"
        aq.models.load(problem.robot).save_chain(chain)
        write_problem(problem, spec)
        out = subprocess.run([str(exe), str(chain), str(spec), "--repeats", str(repeats)], check=True,
                             capture_output=True, text=True).stdout  # fmt: skip
    return json.loads(out)


def bench_python(problem: P.Problem, limits: str, repeats: int) -> dict:
    runs = [summarize(run_closed_loop(problem, AeroqpIK(problem, limits))) for _ in range(repeats)]
    best = min(runs, key=lambda r: r["median_us"])
    return {**best, "repeat_medians_us": [r["median_us"] for r in runs]}


def run(build_dir: str | Path = "build/dev", steps: int = P.STEPS, repeats: int = 3) -> dict:
    """{"robot/case": {"cpp": [...per hierarchy...], "python": {"limits_bounds": ..., "limits_level": ...}}}."""
    out: dict = {"unit": "us per step", "steps": steps, "repeats": repeats}
    for name in robots.ROBOTS:
        for case in P.CASES:
            problem = robots.problem(name, case, steps)
            out[f"{name}/{case}"] = {
                "n": problem.n,
                "cpp": bench_cpp(problem, Path(build_dir), repeats),
                "python": {f"limits_{lim}": bench_python(problem, lim, repeats) for lim in LIMIT_PLACEMENTS},
            }
    return out


def format_table(result: dict) -> str:
    lines = [
        f"{'robot/case':<26} {'hierarchy':<14} {'C++ solve':>16} {'C++ step':>16} {'Python step':>16} "
        f"{'pos rms mm':>10} {'rot rms mrad':>12} {'at limit':>8}",
    ]
    for key, row in result.items():
        if not isinstance(row, dict) or "cpp" not in row or isinstance(row["cpp"], str):
            continue
        for c in row["cpp"]:
            py = row["python"].get(c["hierarchy"])
            py_step = f"{py['median_us']:7.2f} / {py['p99_us']:6.1f}" if py else "-"
            lines.append(
                f"{key:<26} {c['hierarchy']:<14} {c['solve_us']['median']:7.2f} / {c['solve_us']['p99']:6.1f} "
                f"{c['step_us']['median']:7.2f} / {c['step_us']['p99']:6.1f} {py_step:>16} "
                f"{1e3 * c['ee_pos_rms_m']:10.3f} {1e3 * c['ee_rot_rms_rad']:12.2f} "
                f"{100 * c['at_limit_fraction']:7.0f}%"
            )
    return "\n".join(lines) + "\n(times: median / p99, us)"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--build-dir", default="build/dev", help="CMake build directory holding bench_control")
    parser.add_argument("--json", help="write the results here")
    parser.add_argument("--steps", type=int, default=P.STEPS)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    result = run(args.build_dir, args.steps, args.repeats)
    print(format_table(result))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
