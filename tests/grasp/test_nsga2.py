"""The array-level NSGA-II against pymoo's own NSGA2: the same populations for the same seed."""

import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.problem import Problem
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.optimize import minimize

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError
from aeroqp.models import grasp_arm
from aeroqp.planning.grasp_planner import N_VAR, GraspPlanningProblem, NSGA2Settings, initial_population
from aeroqp.planning.nsga2 import constraint_violation, nsga2
from aeroqp.scenarios.grasp import PARAMS, box_points

PAPER = NSGA2Settings()  # seed 001 Sec. 7.1


@pytest.fixture(scope="module")
def problem():
    q_start = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.start_ee_base)).q[PARAMS.start_solution, :3]
    q_goal = grasp_arm.ik(grasp_arm.planar_pose(*PARAMS.target_ee_base)).q[1, :3]
    obstacles = np.vstack([box_points(np.array(c), np.array(s), 0.01) for c, s in PARAMS.obstacles])
    return GraspPlanningProblem(q_start, q_goal, obstacles, PARAMS.d_safe_m)


def _pymoo(evaluate, xl, xu, X0, generations, seed, n_obj, n_constr):
    class Wrapped(Problem):
        def __init__(self) -> None:
            super().__init__(n_var=len(xl), n_obj=n_obj, n_ieq_constr=n_constr, xl=xl, xu=xu)

        def _evaluate(self, X, out, *args, **kwargs):
            out["F"], out["G"] = evaluate(X)

    algorithm = NSGA2(pop_size=len(X0), sampling=X0, crossover=SBX(prob=PAPER.sbx_prob, eta=PAPER.sbx_eta),
                      mutation=PM(prob=PAPER.pm_prob, eta=PAPER.pm_eta), eliminate_duplicates=False)
    return minimize(Wrapped(), algorithm, ("n_gen", generations), seed=seed, verbose=False)


def _ours(evaluate, xl, xu, X0, generations, seed):
    return nsga2(evaluate, xl, xu, X0, generations, sbx_eta=PAPER.sbx_eta, sbx_prob=PAPER.sbx_prob,
                 pm_eta=PAPER.pm_eta, pm_prob=PAPER.pm_prob, seed=seed)


@pytest.mark.parametrize(("pop_size", "generations", "seed"), [(60, 150, 1), (21, 30, 2)])
def test_same_population_as_pymoo_nsga2_on_the_grasp_problem(problem, pop_size, generations, seed):
    X0 = initial_population(problem, pop_size, seed)
    ref = _pymoo(problem.evaluate, problem.xl, problem.xu, X0, generations, seed, 2, 4)
    ours = _ours(problem.evaluate, problem.xl, problem.xu, X0, generations, seed)
    np.testing.assert_array_equal(ours.X, ref.pop.get("X"))
    np.testing.assert_array_equal(ours.F, ref.pop.get("F"))
    np.testing.assert_array_equal(ours.CV, ref.pop.get("CV")[:, 0])
    np.testing.assert_array_equal(ours.X[ours.optimum], ref.opt.get("X"))
    assert ours.generations == generations
    feasible = ours.CV <= 0
    np.testing.assert_array_equal(ours.rank[feasible], ref.pop.get("rank")[feasible].astype(int))


def test_same_population_as_pymoo_when_nothing_is_feasible_at_first():
    """A constrained bi-objective problem whose initial population is entirely infeasible."""

    def evaluate(X):
        F = np.column_stack([X[:, 0], (1.0 + X[:, 1]) / np.maximum(X[:, 0], 1e-9)])
        G = np.column_stack([0.9 - X[:, 1] - 9.0 * X[:, 0], 1.0 - X[:, 1] + 9.0 * X[:, 0]])
        return F, G

    xl, xu = np.array([0.1, 0.0]), np.array([1.0, 5.0])
    X0 = np.random.default_rng(5).uniform([0.1, 0.0], [0.12, 0.05], (16, 2))  # all violate G[0]
    assert np.all(constraint_violation(evaluate(X0)[1]) > 0)
    ref = _pymoo(evaluate, xl, xu, X0, 40, 9, 2, 2)
    ours = _ours(evaluate, xl, xu, X0, 40, 9)
    np.testing.assert_array_equal(ours.X, ref.pop.get("X"))
    assert np.any(ours.rank == 0)


def test_constraint_violation_is_pymoo_default():
    G = np.array([[-1.0, 0.5, 2.0], [-0.1, -0.2, 0.0]])
    np.testing.assert_allclose(constraint_violation(G), [2.5, 0.0])


def test_bad_inputs_raise(problem):
    X0 = initial_population(problem, 8, 0)
    kwargs = dict(sbx_eta=50.0, sbx_prob=1.0, pm_eta=20.0, pm_prob=0.5)
    with pytest.raises(ShapeError, match="X0"):
        nsga2(problem.evaluate, problem.xl, problem.xu, X0[:, :5], 3, **kwargs)
    with pytest.raises(NonFiniteError, match="X0"):
        nsga2(problem.evaluate, problem.xl, problem.xu, np.full((8, N_VAR), np.nan), 3, **kwargs)
    with pytest.raises(BoundsError, match="generations"):
        nsga2(problem.evaluate, problem.xl, problem.xu, X0, 0, **kwargs)
    with pytest.raises(BoundsError, match="sbx_prob"):
        nsga2(problem.evaluate, problem.xl, problem.xu, X0, 3, **{**kwargs, "sbx_prob": 1.5})
