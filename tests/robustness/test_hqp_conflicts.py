"""Infeasibility attribution (aq.HQP.conflicts, cpp/include/aeroqp/hqp/conflicts.hpp): for every level a
solve leaves unsatisfied, the violated rows and the higher-priority rows or bounds that block them."""

from __future__ import annotations

import numpy as np
from hqp_strategies import hierarchies
from hypothesis import given
from hypothesis import strategies as st
from robust_strategies import PROFILE

import aeroqp as aq


def _refs(rows) -> set[tuple[int, int, int]]:
    return {(r.level, r.task, r.row) for r in rows}


def test_conflicts_name_levels_and_rows():
    """x0 = 1 (level 0); x0 = 3, x1 = 2 (level 1); x0 + x1 >= 10 (level 2); x1 = 5, x1 = 7 (level 3)."""
    h = aq.HQP(2)
    h.add_level([aq.Equality(np.array([[1.0, 0.0]]), [1.0])])
    h.add_level([aq.Equality(np.array([[1.0, 0.0], [0.0, 1.0]]), [3.0, 2.0])])
    h.add_level([aq.Inequality(np.array([[1.0, 1.0]]), [10.0], [np.inf])])
    h.add_level([aq.Equality(np.array([[0.0, 1.0], [0.0, 1.0]]), [5.0, 7.0])])
    h.solve()
    conflicts = {c.level: c for c in h.conflicts()}
    assert sorted(conflicts) == [1, 2, 3]  # level 0 is satisfied
    c1, c2, c3 = conflicts[1], conflicts[2], conflicts[3]
    assert _refs(c1.violated) == {(1, 0, 0)} and _refs(c1.blocking) == {(0, 0, 0)} and not c1.internal
    np.testing.assert_allclose([c1.violated[0].value], [-2.0])
    # x0 is frozen by level 0 and level 1 (the same row twice), x1 by level 1's second row.
    assert _refs(c2.violated) == {(2, 0, 0)} and _refs(c2.blocking) == {(1, 0, 1), (1, 0, 0), (0, 0, 0)}
    assert _refs(c3.blocking) == {(1, 0, 1)} and c3.internal  # 5 and 7 contradict; x1 = 2 frozen anyway


def test_conflicts_with_variable_bounds():
    """x0 + x1 = 3 with |x| <= 1: blocked by both bounds (level -1, row = the variable)."""
    h = aq.HQP(3, lower=-np.ones(3), upper=np.ones(3))
    h.add_level([aq.Equality(np.array([[1.0, 1.0, 0.0]]), [3.0])])
    h.solve()
    (c,) = h.conflicts()
    assert c.level == 0 and _refs(c.blocking) == {(-1, -1, 0), (-1, -1, 1)} and not c.internal


def test_conflicts_of_full_model_tasks():
    """Tasks over the full model (3 velocities, the middle one passive and moving at 2): the passive motion
    is part of each row's target (seed 000 eq 12) and the attribution uses it."""
    h = aq.HQP(2, n_full=3, actuated=[0, 2])
    h.set_unactuated_velocity([2.0])
    h.add_level([aq.Equality(np.array([[1.0, 1.0, 0.0]]), [3.0])])  # x0 + 2 = 3: x0 = 1
    h.add_level([aq.Equality(np.array([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]), [4.0, 5.0])])
    np.testing.assert_allclose(h.solve(), [1.0, 5.0], atol=1e-9)
    (c,) = h.conflicts()
    assert c.level == 1 and _refs(c.violated) == {(1, 0, 0)} and _refs(c.blocking) == {(0, 0, 0)}


def test_satisfied_hierarchy_has_no_conflict():
    h = aq.HQP(3)
    h.add_level([aq.Equality(np.eye(2, 3), [1.0, 2.0])])
    h.add_level([aq.Inequality(np.ones((1, 3)), [-1.0], [1.0])])
    h.solve()
    assert h.conflicts() == []


@PROFILE
@given(n=st.integers(2, 8), data=st.data())
def test_planted_conflicts_are_found(n, data):
    """Level 0 fixes the variables S, level 1 asks other values for S' (and feasible ones elsewhere): the
    violated rows are those of S' & S, each blocked by exactly the level-0 row of the same variable."""
    S = data.draw(st.sets(st.integers(0, n - 1), min_size=1), label="S")
    S2 = data.draw(st.sets(st.integers(0, n - 1), min_size=1), label="S'")
    fixed, asked = sorted(S), sorted(S2)
    h = aq.HQP(n)
    h.add_level([aq.Equality(np.eye(n)[fixed], np.ones(len(fixed)))])
    h.add_level([aq.Equality(np.eye(n)[asked], 3.0 * np.ones(len(asked)))])
    h.solve()
    clash = sorted(S & S2)
    conflicts = h.conflicts()
    if not clash:
        assert conflicts == []
        return
    (c,) = conflicts
    assert _refs(c.violated) == {(1, 0, asked.index(j)) for j in clash}
    assert _refs(c.blocking) == {(0, 0, fixed.index(j)) for j in clash}
    assert not c.internal


@PROFILE
@given(hierarchy=hierarchies(max_n=8))
def test_blocking_rows_balance_the_gradient(hierarchy):
    """On random hierarchies: every reported violated row is violated, every unsatisfied level with a
    non-internal conflict is balanced by its blocking rows (g + sum lambda_b c_b = 0), satisfied levels are
    never reported."""
    h = hierarchy.build()
    x = h.solve()
    status = list(h.results.level_status)
    rows = {}  # (level, task, row) -> (a, kind, target(s))
    for k, level in enumerate(hierarchy.levels):
        for t, spec in enumerate(level):
            for i in range(spec.A.shape[0]):
                rows[(k, t, i)] = (spec.A[i], spec)
    for c in h.conflicts():
        assert status[c.level] != "satisfied"
        g = np.zeros(hierarchy.n)
        for r in c.violated:
            a, spec = rows[(r.level, r.task, r.row)]
            v = a @ x
            if spec.lower is None:
                expected = v - spec.b[r.row]
            else:
                expected = v - np.clip(v, spec.lower[r.row], spec.upper[r.row])
            np.testing.assert_allclose(r.value, expected, rtol=1e-6, atol=1e-9)
            g += r.value * a
        balance = g.copy()
        for b in c.blocking:
            normal = np.eye(hierarchy.n)[b.row] if b.level < 0 else rows[(b.level, b.task, b.row)][0]
            balance += b.value * normal
            assert b.level < c.level or (b.level == c.level and c.internal)
        if c.blocking and np.linalg.norm(g) > 1e-6 * max(1.0, np.abs(x).max()):
            assert np.linalg.norm(balance) <= 1e-5 * np.linalg.norm(g) + 1e-9
