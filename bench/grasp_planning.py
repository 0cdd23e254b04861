"""Seed 001 grasp planning: one NSGA-II plan with the paper's settings, a warm re-plan, and their parts.

Goals (issue 6): a plan <= 1.0 s, a warm re-plan <= 0.2 s. Wall times in seconds (median and p99 after one
warm-up plan), the population evaluation in milliseconds. The scene is the ``grasp`` scenario's nominal one;
the re-plan moves the goal by (1.5, -1) cm. For comparison: the generation loop alone on a trivial problem
(what NSGA-II costs besides the evaluation), pymoo's ``NSGA2`` class on the same trivial problem and on the
grasp problem (the same populations as the array loop, with pymoo's per-individual bookkeeping). The load
average is recorded before and after: on a shared machine the times are upper bounds.

usage: python bench/grasp_planning.py [--json out.json] [--repeats N]
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from _common import cli, stats

from aeroqp.models import grasp_arm
from aeroqp.planning.grasp_planner import N_VAR, GraspPlanningProblem, NSGA2Settings, initial_population, plan
from aeroqp.planning.nsga2 import nsga2
from aeroqp.scenarios.grasp import PARAMS, box_points


def _trivial(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.column_stack([X[:, 0], np.sum(X[:, 1:] ** 2, axis=1)]), X[:, :4] - 0.9


def _pymoo_class(evaluate, xl, xu, X0, s: NSGA2Settings, seed: int) -> float:
    """Wall time of pymoo's own NSGA2 class (same settings, no duplicate elimination) from X0."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.problem import Problem
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.optimize import minimize

    class Wrapped(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=N_VAR, n_obj=2, n_ieq_constr=4, xl=xl, xu=xu)

        def _evaluate(self, X, out, *args, **kwargs):
            out["F"], out["G"] = evaluate(X)

    algorithm = NSGA2(pop_size=s.pop_size, sampling=X0, crossover=SBX(prob=s.sbx_prob, eta=s.sbx_eta),
                      mutation=PM(prob=s.pm_prob, eta=s.pm_eta), eliminate_duplicates=False)
    t0 = time.perf_counter()
    minimize(Wrapped(), algorithm, ("n_gen", s.generations), seed=seed, verbose=False)
    return time.perf_counter() - t0


def _loop(evaluate, xl, xu, X0, s: NSGA2Settings, seed: int) -> float:
    t0 = time.perf_counter()
    nsga2(evaluate, xl, xu, X0, s.generations, sbx_eta=s.sbx_eta, sbx_prob=s.sbx_prob, pm_eta=s.pm_eta,
          pm_prob=s.pm_prob, seed=seed)
    return time.perf_counter() - t0


def run(build_dir: str | Path = "build/dev", repeats: int = 9) -> dict:
    """Timings of the planner on the nominal grasp scene (``build_dir`` unused: Python + the _core module)."""
    if repeats < 1:
        raise ValueError(f"repeats must be >= 1, got {repeats}")
    del build_dir
    load_before = [round(x, 2) for x in os.getloadavg()]
    t0 = time.perf_counter()
    import pymoo.operators.crossover.sbx  # noqa: F401  (one-time import cost, reported apart)

    import_s = time.perf_counter() - t0
    q_start = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.start_ee_base)).q[PARAMS.start_solution, :3]
    q_goal = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.target_ee_base)).q[1, :3]
    moved = grasp_arm.ik(grasp_arm.planar_pose(*(np.array(PARAMS.target_ee_base) + [0.015, -0.01]))).q[1, :3]
    spacing = PARAMS.obstacle_spacing_m
    obstacles = np.vstack([box_points(np.array(c), np.array(s), spacing) for c, s in PARAMS.obstacles])
    problem = GraspPlanningProblem(q_start, q_goal, obstacles, PARAMS.d_safe_m)
    problem_moved = problem.with_goal(moved)
    settings = NSGA2Settings()
    first = plan(problem, settings, seed=0, progress=False)  # warm-up
    cold, warm, cold_q, warm_q, fresh_q, verified = [], [], [], [], [], []
    for seed in range(1, repeats + 1):
        t0 = time.perf_counter()
        result = plan(problem, settings, seed=seed, progress=False)
        cold.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        replanned = plan(problem_moved, settings, seed=seed, warm_start=result, progress=False)
        warm.append(time.perf_counter() - t0)
        fresh = plan(problem_moved, settings, seed=seed, progress=False)  # cold plan for the moved goal
        cold_q.append((result.t_g, result.arc_length_m))
        warm_q.append((replanned.t_g, replanned.arc_length_m))
        fresh_q.append((fresh.t_g, fresh.arc_length_m))
        verified += [r.verification.limits_respected for r in (result, replanned, fresh)]
    X = initial_population(problem, settings.pop_size, seed=0)
    for _ in range(20):
        problem.evaluate(X)
    evals = []
    for _ in range(30 * repeats):
        t0 = time.perf_counter_ns()
        problem.evaluate(first.population_X)
        evals.append((time.perf_counter_ns() - t0) / 1e6)
    box = -np.ones(N_VAR), np.ones(N_VAR)
    X_box = np.random.default_rng(0).uniform(*box, (settings.pop_size, N_VAR))
    n_compare = min(3, repeats)  # pymoo's class is slow: at most three runs each
    loop_trivial = [_loop(_trivial, *box, X_box, settings, k) for k in range(n_compare)]
    pymoo_trivial = [_pymoo_class(_trivial, *box, X_box, settings, k) for k in range(n_compare)]
    pymoo_plan = [_pymoo_class(problem.evaluate, problem.xl, problem.xu, X, settings, k) for k in range(n_compare)]

    def medians(q: list[tuple[float, float]]) -> dict[str, float]:
        a = np.asarray(q)
        return {"f1_s_median": float(np.median(a[:, 0])), "f2_m_median": float(np.median(a[:, 1]))}

    return {
        "unit": "seconds (evaluation: milliseconds)",
        "load_average_before": load_before,
        "load_average_after": [round(x, 2) for x in os.getloadavg()],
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
        "plan_s": stats(cold),
        "warm_replan_s": stats(warm),
        "population_evaluation_ms": stats(evals),
        "nsga2_loop_trivial_problem_s": stats(loop_trivial),
        "pymoo_nsga2_class_trivial_problem_s": stats(pymoo_trivial),
        "pymoo_nsga2_class_plan_s": stats(pymoo_plan),
        "plan_quality": medians(cold_q),
        "warm_replan_quality": medians(warm_q),
        "cold_replan_quality_same_goal": medians(fresh_q),
        "all_plans_verified": bool(all(verified)),
        "goal_plan_s": 1.0,
        "goal_warm_replan_s": 0.2,
    }


def main(argv: list[str] | None = None) -> int:
    def options(parser: argparse.ArgumentParser) -> None:
        parser.add_argument("--repeats", type=int, default=9, help="timed plans (default 9)")

    return cli(run, __doc__, argv, options)


if __name__ == "__main__":
    raise SystemExit(main())
