"""pymoo's NSGA-II run on plain arrays: the same generations as ``pymoo.algorithms.moo.nsga2.NSGA2``, without
pymoo's per-individual objects.

pymoo stores every candidate in an ``Individual`` and moves them through ``Population`` object arrays; for a
population of 60 that bookkeeping costs ~4 ms per generation here, several times a vectorised evaluation
of the whole population. :func:`nsga2` runs the generation loop of pymoo's ``NSGA2`` (no duplicate
elimination, no repair, ``n_offsprings = pop_size``) on numpy arrays and calls pymoo's own parts for
everything that draws random numbers or ranks: the random permutations of the binary tournament,
``SBX._do``, ``PM._do``, ``NonDominatedSorting`` and the crowding distance with ``randomized_argsort``. It
draws from the random generator in pymoo's order, so for the same seed and initial population it returns
the population pymoo's ``NSGA2`` returns (tests/grasp/test_nsga2.py compares them). The steps, as in pymoo
0.6.2 (Deb et al. 2002, NSGA-II):

1. binary tournament with constraint domination (pymoo's ``binary_tournament``, "comp_by_dom_and_crowding"):
   if either candidate is infeasible the smaller violation wins; else a dominating one wins, else the larger
   crowding distance; ties are broken at random;
2. SBX crossover of each pair with probability ``sbx_prob``; polynomial mutation of each child with
   probability ``pm_prob`` (per variable ``min(0.5, 1 / n_var)``, pymoo's default);
3. survival of parents + children: the feasible ones by non-dominated rank and crowding distance (the split
   front by a randomised sort of its crowding distances), then the infeasible ones by violation.

The constraint violation is pymoo's default: the sum of the positive parts of G.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError

Evaluate = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass(frozen=True)
class NSGA2Result:
    """The final population of :func:`nsga2`, survivors in pymoo's order.

    X (P, n) decision vectors, F (P, n_obj) objectives, G (P, n_constr) constraints (<= 0 holds),
    CV (P,) violations, rank (P,) non-dominated front index of the feasible members (-1 for infeasible ones),
    crowding (P,) crowding distance (NaN for infeasible ones), generations: generations run (the first one
    evaluates the initial population).
    """

    X: np.ndarray
    F: np.ndarray
    G: np.ndarray
    CV: np.ndarray
    rank: np.ndarray
    crowding: np.ndarray
    generations: int

    @property
    def optimum(self) -> np.ndarray:
        """Indices of pymoo's ``res.opt``: the first front, or the least violating member if none is feasible."""
        first = np.flatnonzero(self.rank == 0)
        return first if first.size else np.array([int(np.argmin(self.CV))])


def constraint_violation(G: np.ndarray) -> np.ndarray:
    """pymoo's default constraint violation of G (P, m): sum of max(G, 0) per row, (P,)."""
    return np.maximum(G, 0.0).sum(axis=1)


def _tournament(F: np.ndarray, CV: np.ndarray, crowding: np.ndarray, n_select: int, rng) -> np.ndarray:
    """Parent pairs (n_select, 2) by pymoo's binary tournament (``TournamentSelection(binary_tournament)``)."""
    from pymoo.util.misc import random_permutations

    n = len(F)
    n_random = n_select * 2 * 2  # parents per mating x tournament pressure
    P = random_permutations(math.ceil(n_random / n), n, random_state=rng)[:n_random].reshape(-1, 2)
    a, b = P[:, 0], P[:, 1]
    cv_a, cv_b, F_a, F_b = CV[a], CV[b], F[a], F[b]
    a_dom = np.all(F_a <= F_b, axis=1) & np.any(F_a < F_b, axis=1)
    b_dom = np.all(F_b <= F_a, axis=1) & np.any(F_b < F_a, axis=1)
    infeasible = (cv_a > 0.0) | (cv_b > 0.0)
    with np.errstate(invalid="ignore"):
        a_wins = np.where(infeasible, cv_a < cv_b, a_dom | (~b_dom & (crowding[a] > crowding[b])))
        b_wins = np.where(infeasible, cv_b < cv_a, b_dom | (~a_dom & (crowding[b] > crowding[a])))
    S = np.where(a_wins, a, np.where(b_wins, b, -1))
    for i in np.flatnonzero(S < 0):  # ties: one draw each, in tournament order, as pymoo's compare()
        S[i] = rng.choice([a[i], b[i]])
    return S.reshape(n_select, 2)


def _survive(F: np.ndarray, CV: np.ndarray, n_survive: int, rng, nds, crowding_function):
    """pymoo's ``RankAndCrowding`` survival with the feasibility split: (indices, rank, crowding) of survivors."""
    from pymoo.util.randomized_argsort import randomized_argsort

    feasible = np.flatnonzero(CV <= 0.0)
    infeasible = np.flatnonzero(CV > 0.0)
    infeasible = infeasible[np.argsort(CV[infeasible])]
    rank = np.full(len(F), -1)
    crowding = np.full(len(F), np.nan)
    survivors: list[int] = []
    if feasible.size:
        n_feasible = min(feasible.size, n_survive)
        F_feasible = F[feasible]
        for k, front in enumerate(nds.do(F_feasible, n_stop_if_ranked=n_feasible)):
            keep = np.arange(len(front))
            n_remove = len(survivors) + len(front) - n_feasible
            cd = crowding_function.do(F_feasible[front], n_remove=max(n_remove, 0))
            if n_remove > 0:
                keep = randomized_argsort(cd, order="descending", method="numpy", random_state=rng)[:-n_remove]
            rank[feasible[front]] = k
            crowding[feasible[front]] = cd
            survivors.extend(feasible[front[keep]])
    survivors.extend(infeasible[: n_survive - len(survivors)])
    idx = np.asarray(survivors, dtype=int)
    return idx, rank[idx], crowding[idx]


def nsga2(
    evaluate: Evaluate,
    xl: np.ndarray,
    xu: np.ndarray,
    X0: np.ndarray,
    generations: int,
    *,
    sbx_eta: float,
    sbx_prob: float,
    pm_eta: float,
    pm_prob: float,
    seed: int = 0,
    callback: Callable[[int], None] | None = None,
) -> NSGA2Result:
    """Run pymoo's NSGA-II for ``generations`` generations from the initial population X0 (P, n).

    evaluate(X (K, n)) -> (F (K, n_obj), G (K, n_constr)) evaluates many candidates at once. xl, xu (n,):
    bounds. The population size is P (children per generation too); the first generation evaluates X0.
    sbx_eta, sbx_prob: SBX distribution index and crossover probability per pair; pm_eta, pm_prob:
    polynomial-mutation index and probability per child. seed: as ``pymoo.optimize.minimize(seed=...)``.
    callback(generation) is called after every generation (1 .. generations).
    """
    from pymoo.operators.crossover.sbx import SBX
    from pymoo.operators.mutation.pm import PM
    from pymoo.operators.survival.rank_and_crowding.metrics import get_crowding_function
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    xl, xu, X = (np.array(v, dtype=float) for v in (xl, xu, X0))
    if X.ndim != 2 or X.shape[0] < 2 or xl.shape != (X.shape[1],) or xu.shape != xl.shape:
        raise ShapeError(f"X0 must be (P >= 2, n) and xl, xu (n,), got {X.shape}, {xl.shape}, {xu.shape}")
    if not (np.all(np.isfinite(X)) and np.all(np.isfinite(xl)) and np.all(np.isfinite(xu))):
        raise NonFiniteError("X0, xl or xu holds NaN or Inf")
    if generations < 1:
        raise BoundsError(f"generations must be >= 1, got {generations}")
    if not (0.0 <= sbx_prob <= 1.0 and 0.0 <= pm_prob <= 1.0):
        raise BoundsError(f"sbx_prob and pm_prob must be in [0, 1], got {sbx_prob}, {pm_prob}")
    rng = np.random.default_rng(seed)
    bounds = SimpleNamespace(xl=xl, xu=xu, n_var=xl.size)  # the attributes pymoo's operators read
    crossover, mutation = SBX(prob=sbx_prob, eta=sbx_eta), PM(prob=pm_prob, eta=pm_eta)
    nds, crowding_function = NonDominatedSorting(), get_crowding_function("cd")
    pop_size = X.shape[0]
    n_matings = math.ceil(pop_size / 2)

    F, G = evaluate(X)
    CV = constraint_violation(G)
    idx, rank, crowding = _survive(F, CV, pop_size, rng, nds, crowding_function)
    X, F, G, CV = X[idx], F[idx], G[idx], CV[idx]
    if callback is not None:
        callback(1)
    for generation in range(2, generations + 1):
        parents = _tournament(F, CV, crowding, n_matings, rng)
        X_parents = np.stack([X[parents[:, 0]], X[parents[:, 1]]])  # (2, matings, n)
        children = X_parents.copy()
        cross = rng.random(n_matings) < sbx_prob
        if cross.any():
            children[:, cross] = crossover._do(bounds, X_parents, random_state=rng)[:, cross]
        children = children.reshape(-1, xl.size)
        mutated = mutation._do(bounds, children, random_state=rng)
        mutate = rng.random(len(children)) <= pm_prob
        children[mutate] = mutated[mutate]
        children = children[:pop_size]  # an odd population drops the last child (after mutation, as pymoo)
        F_c, G_c = evaluate(children)
        X, F, G = np.vstack([X, children]), np.vstack([F, F_c]), np.vstack([G, G_c])
        CV = np.concatenate([CV, constraint_violation(G_c)])
        idx, rank, crowding = _survive(F, CV, pop_size, rng, nds, crowding_function)
        X, F, G, CV = X[idx], F[idx], G[idx], CV[idx]
        if callback is not None:
            callback(generation)
    return NSGA2Result(X=X, F=F, G=G, CV=CV, rank=rank, crowding=crowding, generations=generations)
