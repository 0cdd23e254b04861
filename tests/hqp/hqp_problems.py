"""Seeded random hierarchies for the solver tests: generic, rank-deficient, conflicting, infeasible and
degenerate levels (KINDS), and robot-like "selection" rows (joint limits and a posture task on the same
variables), with and without variable bounds."""

from __future__ import annotations

import numpy as np
from hqp_reference import Level

import aeroqp as aq

KINDS = ("generic", "rank_deficient", "conflicting", "infeasible", "degenerate")


def _matrix(rng: np.random.Generator, m: int, n: int, rank: int | None = None) -> np.ndarray:
    """m x n with singular values in [0.5, 2] (well-conditioned) or an exact lower rank."""
    if m == 0:
        return np.zeros((0, n))
    r = min(m, n) if rank is None else rank
    U = np.linalg.qr(rng.standard_normal((m, m)))[0][:, :r]
    V = np.linalg.qr(rng.standard_normal((n, n)))[0][:, :r]
    return U @ np.diag(rng.uniform(0.5, 2.0, r)) @ V.T


def _inequality(rng: np.random.Generator, m: int, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    C = _matrix(rng, m, n)
    center = rng.standard_normal(m)
    lo = center - rng.uniform(0.05, 1.0, m)
    up = center + rng.uniform(0.05, 1.0, m)
    one_sided = rng.random(m) < 0.3
    lo[one_sided & (rng.random(m) < 0.5)] = -np.inf
    up[one_sided & ~np.isinf(lo)] = np.inf
    return C, lo, up


def random_hierarchy(seed: int, kind: str, bounds: bool, n: int | None = None):
    """(n, levels, lb, ub) of the given kind (n variables, or 3 to 8)."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 9)) if n is None else n
    levels: list[Level] = []
    for _ in range(int(rng.integers(2, 5))):
        me, mi = int(rng.integers(0, 4)), int(rng.integers(0, 4))
        if me + mi == 0:
            me = 1
        E = _matrix(rng, me, n, rank=max(1, min(me, n) - 1) if kind == "rank_deficient" and me > 1 else None)
        f = rng.standard_normal(me)
        C, lo, up = _inequality(rng, mi, n)
        if kind == "rank_deficient" and mi > 1:
            C[-1] = C[0] - C[1] if mi > 2 else 2.0 * C[0]
        levels.append(Level(E, f, C, lo, up, weight=rng.uniform(0.5, 2.0, me) if rng.random() < 0.3 else None))
    if kind == "conflicting":
        # A lower level asks the same rows as a higher one for different values.
        top = levels[0]
        E = top.E.copy() if top.E.shape[0] else _matrix(rng, 2, n)
        levels.append(Level(E, rng.standard_normal(E.shape[0]), np.zeros((0, n)), np.zeros(0), np.zeros(0)))
    if kind == "infeasible":
        # An inequality level that cannot hold: c x >= 3 and c x <= -3 on the same direction.
        c = rng.standard_normal(n)
        levels.insert(int(rng.integers(0, len(levels))), Level(
            np.zeros((0, n)), np.zeros(0), np.vstack([c, c]), np.array([3.0, -np.inf]), np.array([np.inf, -3.0])))
    if kind == "degenerate":
        # Duplicated rows, an inequality pinned (lower == upper), rows active at the same point, a zero row.
        L = levels[0]
        c = rng.standard_normal(n)
        C = np.vstack([L.C, c, c, 2.0 * c, np.zeros(n)])
        lo = np.concatenate([L.lower, [0.0, 0.0, -np.inf, -1.0]])
        up = np.concatenate([L.upper, [0.0, np.inf, 0.0, 1.0]])
        levels[0] = Level(L.E, L.f, C, lo, up, L.weight)
        if len(levels) > 1 and levels[1].E.shape[0]:
            E = np.vstack([levels[1].E, levels[1].E[:1]])
            f = np.concatenate([levels[1].f, levels[1].f[:1] + 0.5])
            w = None if levels[1].weight is None else np.concatenate([levels[1].weight, [1.0]])
            levels[1] = Level(E, f, levels[1].C, levels[1].lower, levels[1].upper, w)
    if kind == "selection":
        # Narrow limits on a subset of the variables (rows of the identity) on top, a posture task on the same
        # variables (in another order, targets mostly beyond the limits) below a dense level: the limits the
        # posture presses on are active when the posture level is frozen.
        sel = rng.permutation(n)[: int(rng.integers(1, n))]
        half = rng.uniform(0.02, 0.2, sel.size)
        center = rng.uniform(-0.05, 0.05, sel.size)  # inside the variable bounds (|bound| >= 0.3)
        none = np.zeros((0, n)), np.zeros(0)
        levels.insert(0, Level(*none, np.eye(n)[sel], center - half, center + half))
        posture = np.eye(n)[rng.permutation(sel)]
        weight = rng.uniform(0.5, 2.0, sel.size) if rng.random() < 0.5 else None
        at = int(rng.integers(2, len(levels) + 1))
        levels.insert(at, Level(posture, rng.standard_normal(sel.size), *none, np.zeros(0), weight=weight))
    lb = ub = None
    if bounds:
        lb = -rng.uniform(0.3, 1.5, n)
        ub = rng.uniform(0.3, 1.5, n)
        if kind == "degenerate":
            lb[0] = ub[0] = 0.25  # a fixed variable
    return n, levels, lb, ub


def bound_heavy_hierarchy(seed: int):
    """(n, levels, lb, ub) with many variable bounds and selection rows active at once, at several levels:
    narrow variable bounds, joint-limit-like selection rows on random subsets at two levels (some the same
    variable twice, some duplicating a variable bound, one pinned lo == up), dense tasks and a posture task
    (targets beyond the limits) pressing the variables onto them. The active-set backend then eliminates the
    fixed variables instead of factorizing its working set."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(5, 13))
    none = np.zeros((0, n)), np.zeros(0)
    lb = -rng.uniform(0.05, 0.4, n)
    ub = rng.uniform(0.05, 0.4, n)
    levels: list[Level] = []
    for _ in range(2):
        sel = rng.choice(n, size=int(rng.integers(1, n + 1)), replace=rng.random() < 0.3)
        half = rng.uniform(0.01, 0.3, sel.size)
        center = rng.uniform(-0.1, 0.1, sel.size)
        lo, up = center - half, center + half
        if rng.random() < 0.3:  # a row that repeats a variable bound exactly
            lo[0], up[0] = lb[sel[0]], ub[sel[0]]
        if rng.random() < 0.2:  # a pinned row
            lo[-1] = up[-1] = center[-1]
        scale = rng.uniform(0.5, 2.0, sel.size)
        levels.append(Level(*none, scale[:, None] * np.eye(n)[sel], scale * lo, scale * up))
        me = int(rng.integers(1, 4))
        levels.append(Level(_matrix(rng, me, n), rng.standard_normal(me), np.zeros((0, n)), np.zeros(0), np.zeros(0)))
    posture = np.eye(n)[rng.permutation(n)[: int(rng.integers(1, n + 1))]]
    levels.append(Level(posture, 2.0 * rng.standard_normal(posture.shape[0]), np.zeros((0, n)), np.zeros(0),
                        np.zeros(0)))
    return n, levels, lb, ub


def selection_levels_hierarchy(seed: int):
    """(n, levels, lb, ub) whose top equality levels are selection rows (a yaw, a vehicle position): scaled
    and signed, some on a variable a level above already selected, some repeating a variable within the level,
    some with a coefficient below the rank tolerance; with a dense level and a posture task between and below
    them, sometimes under a level of inequality rows and narrow variable bounds that the selected targets
    press against."""
    rng = np.random.default_rng(seed)
    n = int(rng.integers(4, 11))
    none = np.zeros((0, n)), np.zeros(0)
    levels: list[Level] = []
    if rng.random() < 0.4:
        C, lo, up = _inequality(rng, int(rng.integers(1, 3)), n)
        levels.append(Level(*none, C, lo, up))
    selected: list[int] = []
    for _ in range(int(rng.integers(1, 4))):
        rows = int(rng.integers(1, 4))
        cols = rng.choice(n, size=rows, replace=False)
        if selected and rng.random() < 0.3:
            cols[0] = rng.choice(selected)  # frozen above: a zero row in the null space
        if rows > 1 and rng.random() < 0.15:
            cols[-1] = cols[0]  # the same variable twice in one level
        selected.extend(int(c) for c in cols)
        coef = rng.choice([-1.0, 1.0], rows) * rng.uniform(0.5, 2.0, rows)
        if rows > 1 and rng.random() < 0.15:
            coef[-1] = 1e-13  # below the rank tolerance: left out of the level's factorization
        E = np.zeros((rows, n))
        E[np.arange(rows), cols] = coef
        weight = rng.uniform(0.5, 2.0, rows) if rng.random() < 0.3 else None
        levels.append(Level(E, 2.0 * rng.standard_normal(rows), *none, np.zeros(0), weight=weight))
        if rng.random() < 0.3:
            me = int(rng.integers(1, 3))
            levels.append(Level(_matrix(rng, me, n), rng.standard_normal(me), *none, np.zeros(0)))
    me = int(rng.integers(1, n))
    levels.append(Level(_matrix(rng, me, n), rng.standard_normal(me), *none, np.zeros(0)))
    posture = np.eye(n)[rng.permutation(n)[: int(rng.integers(1, n + 1))]]
    levels.append(Level(posture, rng.standard_normal(posture.shape[0]), *none, np.zeros(0)))
    lb = ub = None
    if rng.random() < 0.5:
        lb = -rng.uniform(0.2, 1.5, n)
        ub = rng.uniform(0.2, 1.5, n)
    return n, levels, lb, ub


def build(n: int, levels: list[Level], lb, ub, **options) -> aq.HQP:
    h = aq.HQP(n, lower=lb, upper=ub, **options)
    for L in levels:
        tasks = []
        if L.E.shape[0]:
            tasks.append(aq.Equality(L.E, L.f, weight=L.weight))
        if L.C.shape[0]:
            tasks.append(aq.Inequality(L.C, L.lower, L.upper))
        h.add_level(tasks)
    return h
