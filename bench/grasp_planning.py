"""Seed 001 grasp planning: one NSGA-II plan with the paper's settings, a warm re-plan, the population cost.

Goals (issue 6): a plan <= 1.0 s, a warm re-plan <= 0.2 s. Wall times in seconds (median and p99 after one
warm-up plan); the population evaluation in milliseconds; pymoo's own overhead measured on a trivial problem
with the same settings (the planner's: no duplicate elimination). The scene is the ``grasp`` scenario's nominal one.

usage: python bench/grasp_planning.py [--json out.json] [--repeats N]
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from aeroqp.models import grasp_arm
from aeroqp.planning.grasp_planner import N_VAR, GraspPlanningProblem, NSGA2Settings, initial_population, plan
from aeroqp.scenarios.grasp import PARAMS, box_points


def _stats(samples: list[float]) -> dict[str, float]:
    a = np.asarray(samples)
    return {"median": float(np.median(a)), "p99": float(np.percentile(a, 99)), "min": float(a.min()), "runs": len(a)}


def _pymoo_overhead(settings: NSGA2Settings, repeats: int) -> dict[str, float]:
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.optimize import minimize

    class Trivial(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=N_VAR, n_obj=2, n_ieq_constr=4, xl=-np.ones(N_VAR), xu=np.ones(N_VAR))

        def _evaluate(self, X, out, *args, **kwargs):
            out["F"] = np.column_stack([X[:, 0], np.sum(X[:, 1:] ** 2, axis=1)])
            out["G"] = X[:, :4] - 0.9

    times = []
    for seed in range(repeats):
        algorithm = NSGA2(
            pop_size=settings.pop_size,
            crossover=SBX(prob=settings.sbx_prob, eta=settings.sbx_eta),
            mutation=PM(prob=settings.pm_prob, eta=settings.pm_eta),
            eliminate_duplicates=False,
        )
        t0 = time.perf_counter()
        minimize(Trivial(), algorithm, ("n_gen", settings.generations), seed=seed, verbose=False)
        times.append(time.perf_counter() - t0)
    return _stats(times)


def run(build_dir: str | Path = "build/dev", repeats: int = 7) -> dict:
    """Timings of the planner on the nominal grasp scene (``build_dir`` unused: Python + the _core module)."""
    del build_dir
    t0 = time.perf_counter()
    import pymoo.algorithms.moo.nsga2  # noqa: F401  (one-time import cost, reported apart)

    import_s = time.perf_counter() - t0
    q_start = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.start_ee_base)).q[PARAMS.start_solution, :3]
    q_goal = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.target_ee_base)).q[1, :3]
    moved = grasp_arm.ik(grasp_arm.planar_pose(*(np.array(PARAMS.target_ee_base) + [0.015, -0.01]))).q[1, :3]
    spacing = PARAMS.obstacle_spacing_m
    obstacles = np.vstack([box_points(np.array(c), np.array(s), spacing) for c, s in PARAMS.obstacles])
    problem = GraspPlanningProblem(q_start, q_goal, obstacles, PARAMS.d_safe_m)
    settings = NSGA2Settings()
    first = plan(problem, settings, seed=0, progress=False)  # warm-up
    cold, warm, quality = [], [], []
    for seed in range(1, repeats + 1):
        t0 = time.perf_counter()
        result = plan(problem, settings, seed=seed, progress=False)
        cold.append(time.perf_counter() - t0)
        quality.append((result.t_g, result.arc_length_m, result.verification.limits_respected))
        t0 = time.perf_counter()
        replanned = plan(problem.with_goal(moved), settings, seed=seed, warm_start=result, progress=False)
        warm.append(time.perf_counter() - t0)
        quality.append((replanned.t_g, replanned.arc_length_m, replanned.verification.limits_respected))
    X = initial_population(problem, settings.pop_size, seed=0)
    for _ in range(20):
        problem.evaluate(X)
    evals = []
    for _ in range(300):
        t0 = time.perf_counter_ns()
        problem.evaluate(first.population_X)
        evals.append((time.perf_counter_ns() - t0) / 1e6)
    q = np.array([(a, b) for a, b, _ in quality])
    return {
        "unit": "seconds (evaluation: milliseconds)",
        "settings": {
            "pop_size": settings.pop_size,
            "generations": settings.generations,
            "warm_generations": settings.warm_generations,
            "sbx_eta": settings.sbx_eta,
            "sbx_prob": settings.sbx_prob,
            "pm_eta": settings.pm_eta,
            "pm_prob": settings.pm_prob,
        },
        "pymoo_import_s": import_s,
        "plan_s": _stats(cold),
        "warm_replan_s": _stats(warm),
        "pymoo_overhead_trivial_problem_s": _pymoo_overhead(settings, 3),
        "population_evaluation_ms": _stats(evals),
        "f1_s_median": float(np.median(q[:, 0])),
        "f2_m_median": float(np.median(q[:, 1])),
        "all_plans_verified": bool(all(ok for _, _, ok in quality)),
        "goal_plan_s": 1.0,
        "goal_warm_replan_s": 0.2,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", default=None, help="output file (default: print)")
    parser.add_argument("--repeats", type=int, default=7, help="timed plans (default 7)")
    args = parser.parse_args(argv)
    text = json.dumps(run(repeats=args.repeats), indent=2)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
