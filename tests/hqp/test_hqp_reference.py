"""Both QP backends against an independent level-by-level reference (Clarabel through qpsolvers, null
spaces by numpy SVD), on seeded random hierarchies with rank-deficient, conflicting, infeasible and
degenerate levels, with and without variable bounds; on selection rows, the two backends against each other."""

from __future__ import annotations

import numpy as np
import pytest
from hqp_problems import KINDS, bound_heavy_hierarchy, build, random_hierarchy, selection_levels_hierarchy
from hqp_reference import Level, level_value, lexicographic

import aeroqp as aq

# 400 seeds x 5 kinds = 2000 seeded random problems, each solved by both backends against one reference.
SEEDS = range(400)
TOL = 1e-7
# The cascade solves each level to proxqp's accuracy and freezes that level's slacks: an error of ~1e-10 on
# a level propagates to the levels below through the conditioning of the hierarchy (conflicting seed 268:
# level 1 high by 8e-11, level 2 low by 1.2e-6), so its agreement is checked to 1e-5.
TOL_CASCADE = 1e-5


@pytest.mark.parametrize("kind", KINDS)
def test_per_level_optimal_values_match_reference(kind: str) -> None:
    for seed in SEEDS:
        n, levels, lb, ub = random_hierarchy(seed, kind, bounds=seed % 2 == 0)
        ref = lexicographic(n, levels, lb, ub)
        for backend in ("active_set", "cascade"):
            h = build(n, levels, lb, ub, backend=backend)
            x = h.solve()
            ours = np.array([level_value(L, x) for L in levels])
            tol = TOL if backend == "active_set" else TOL_CASCADE
            np.testing.assert_allclose(ours, ref.values, rtol=tol, atol=tol, err_msg=f"{backend} {kind} seed {seed}")
            # The residual norms the solver reports are those of its own x.
            np.testing.assert_allclose(h.results.level_residuals ** 2, ours, rtol=1e-9, atol=1e-12)
            if lb is not None:
                # proxqp meets the bounds to its accuracy (up to 1.3e-9 over on generic seed 262).
                slack = 1e-9 if backend == "active_set" else 1e-8
                assert np.all(x >= lb - slack) and np.all(x <= ub + slack), f"{backend} {kind} seed {seed}"
            if backend == "active_set":
                # The minimum-norm choice makes the lexicographic solution unique.
                np.testing.assert_allclose(x, ref.x, atol=1e-6, err_msg=f"{kind} seed {seed}")
                assert h.results.status == "solved"


@pytest.mark.parametrize("kind", ("generic", "selection"))
def test_large_hierarchies_backends_agree(kind: str) -> None:
    # 40 variables: the active set's large-Z paths (null space rotated in compact WY form, blocked products).
    # Against the proxqp cascade: at this size the level-by-level reference's Clarabel QPs are not accurate
    # enough (x off by 8e-3 on generic seed 500, a NumericalError on another seed).
    for seed in range(10):
        n, levels, lb, ub = random_hierarchy(500 + seed, kind, bounds=seed % 2 == 0, n=40)
        values, xs = {}, {}
        for backend in ("active_set", "cascade"):
            h = build(n, levels, lb, ub, backend=backend)
            xs[backend] = h.solve()
            values[backend] = np.array([level_value(L, xs[backend]) for L in levels])
        err = f"{kind} seed {500 + seed}"
        tol = TOL_CASCADE
        np.testing.assert_allclose(values["active_set"], values["cascade"], rtol=tol, atol=tol, err_msg=err)
        np.testing.assert_allclose(xs["active_set"], xs["cascade"], atol=1e-6, err_msg=err)


def test_selection_rows_backends_agree() -> None:
    # Joint limits and a posture task on the same variables: the active set freezes the posture level
    # through the working set's factorization. Checked against the proxqp cascade, not the level-by-level
    # reference: on seeds 10, 75, 81, 209 and 263 that reference ends lexicographically worse than both
    # backends (which agree), and on seeds 66 and 104 its QP reports primal infeasibility.
    for seed in SEEDS:
        n, levels, lb, ub = random_hierarchy(seed, "selection", bounds=seed % 2 == 0)
        values = {}
        for backend in ("active_set", "cascade"):
            h = build(n, levels, lb, ub, backend=backend)
            x = h.solve()
            values[backend] = np.array([level_value(L, x) for L in levels])
            if lb is not None:
                assert np.all(x >= lb - 1e-8) and np.all(x <= ub + 1e-8), f"{backend} seed {seed}"
        np.testing.assert_allclose(values["active_set"], values["cascade"], rtol=TOL_CASCADE, atol=TOL_CASCADE,
                                   err_msg=f"selection seed {seed}")


def test_many_active_bounds_match_reference() -> None:
    # Variable bounds and selection rows active at several levels (repeated, duplicated and pinned ones
    # among them): the active set's variable elimination against the level-by-level reference.
    # On 14 of the 300 seeds the reference's Clarabel QP stops at its iteration cap: there the proxqp cascade
    # is the reference instead.
    cascade_seeds = []
    for seed in range(300):
        n, levels, lb, ub = bound_heavy_hierarchy(seed)
        h = build(n, levels, lb, ub, backend="active_set")
        x = h.solve()
        ours = np.array([level_value(L, x) for L in levels])
        assert np.all(x >= lb - 1e-9) and np.all(x <= ub + 1e-9), f"seed {seed}"
        assert h.results.status == "solved"
        try:
            ref = lexicographic(n, levels, lb, ub)
        except RuntimeError:
            cascade_seeds.append(seed)
            c = build(n, levels, lb, ub, backend="cascade")
            x_c = c.solve()
            values = np.array([level_value(L, x_c) for L in levels])
            np.testing.assert_allclose(ours, values, rtol=TOL_CASCADE, atol=TOL_CASCADE, err_msg=f"seed {seed}")
            continue
        np.testing.assert_allclose(ours, ref.values, rtol=TOL, atol=TOL, err_msg=f"seed {seed}")
        np.testing.assert_allclose(x, ref.x, atol=1e-6, err_msg=f"seed {seed}")
    assert len(cascade_seeds) <= 20, cascade_seeds


def test_selection_levels_match_reference() -> None:
    # Equality levels of selection rows while the null space is still a selection of the variables: the
    # active set solves them and updates the null space without a factorization (also on repeated, frozen
    # and negligible rows, and under variable bounds that the selected targets would break). Against the
    # level-by-level reference, over three warm-started cycles with moving targets. Where that reference fails
    # or ends lexicographically worse (its Clarabel QPs at active bounds: 17 of the 900 solves), the proxqp
    # cascade is the reference, on the levels without their rows below the rank tolerance (which it would
    # keep as constraints).
    cascade_solves = []
    for seed in range(300):
        n, levels, lb, ub = selection_levels_hierarchy(seed)
        h = aq.HQP(n, backend="active_set", lower=lb, upper=ub)
        eqs = []
        for L in levels:
            tasks = []
            if L.E.shape[0]:
                eqs.append((L, aq.Equality(L.E, L.f, weight=L.weight)))
                tasks.append(eqs[-1][1])
            if L.C.shape[0]:
                tasks.append(aq.Inequality(L.C, L.lower, L.upper))
            h.add_level(tasks)
        for cycle in range(3):
            for i, (L, e) in enumerate(eqs):
                L.f = L.f + 0.3 * np.sin(cycle + i + np.arange(L.f.size))
                e.update(b=L.f)
            x = h.solve()
            err = f"seed {seed} cycle {cycle}"
            assert h.results.status == "solved", err
            ours = np.array([level_value(L, x) for L in levels])
            try:
                ref = lexicographic(n, levels, lb, ub)
                differ = np.flatnonzero(np.abs(ours - ref.values) > TOL * (1.0 + np.abs(ref.values)))
                if differ.size == 0 or ours[differ[0]] > ref.values[differ[0]]:
                    np.testing.assert_allclose(ours, ref.values, rtol=TOL, atol=TOL, err_msg=err)
                    np.testing.assert_allclose(x, ref.x, atol=1e-6, err_msg=err)
                    continue
            except RuntimeError:
                pass
            cascade_solves.append((seed, cycle))
            kept = []
            for L in levels:
                rows = np.abs(L.E).max(axis=1, initial=0.0) > 1e-9
                weight = None if L.weight is None else L.weight[rows]
                kept.append(Level(L.E[rows], L.f[rows], L.C, L.lower, L.upper, weight))
            x_c = build(n, kept, lb, ub, backend="cascade").solve()
            values = [np.array([level_value(L, v) for L in kept]) for v in (x, x_c)]
            np.testing.assert_allclose(values[0], values[1], rtol=TOL_CASCADE, atol=TOL_CASCADE, err_msg=err)
            np.testing.assert_allclose(x, x_c, atol=1e-5, err_msg=err)
    assert len(cascade_solves) <= 30, cascade_solves


def test_many_active_bounds_warm_equals_cold() -> None:
    # Moving targets over hierarchies with many active bounds and selection rows: a warm start brings last
    # cycle's working set, whose members are not yet at their bounds, so the eliminated EQP's step must take
    # them there while keeping the frozen rows. Warm-started solves equal cold ones.
    for seed in range(40):
        n, levels, lb, ub = bound_heavy_hierarchy(seed)
        solvers, equalities = [], []
        for warm in (True, False):
            h = aq.HQP(n, backend="active_set", lower=lb, upper=ub, warm_start=warm)
            eqs = []
            for L in levels:
                tasks = []
                if L.E.shape[0]:
                    eqs.append(aq.Equality(L.E, L.f))
                    tasks.append(eqs[-1])
                if L.C.shape[0]:
                    tasks.append(aq.Inequality(L.C, L.lower, L.upper))
                h.add_level(tasks)
            solvers.append(h)
            equalities.append(eqs)
        base = [L.f for L in levels if L.E.shape[0]]
        for k in range(30):
            xs = []
            for h, eqs in zip(solvers, equalities, strict=True):
                for e, f in zip(eqs, base, strict=True):
                    e.update(b=f + 0.5 * np.sin(0.3 * k + np.arange(f.size)))
                xs.append(h.solve())
                assert h.results.status == "solved", f"seed {seed} cycle {k}"
            np.testing.assert_allclose(xs[0], xs[1], atol=1e-9, err_msg=f"seed {seed} cycle {k}")


@pytest.mark.parametrize("kind", KINDS)
def test_lower_levels_never_change_higher_residuals(kind: str) -> None:
    for seed in range(12):
        n, levels, lb, ub = random_hierarchy(100 + seed, kind, bounds=seed % 2 == 0)
        full = build(n, levels, lb, ub, backend="active_set")
        x_full = full.solve()
        for k in range(1, len(levels)):
            top = build(n, levels[:k], lb, ub, backend="active_set")
            x_top = top.solve()
            for L in levels[:k]:
                assert level_value(L, x_full) == pytest.approx(level_value(L, x_top), rel=1e-9, abs=1e-10)


def test_status_names_the_infeasible_and_conflicting_levels() -> None:
    for seed in range(20):
        n, levels, lb, ub = random_hierarchy(seed, "infeasible", bounds=False)
        h = build(n, levels, lb, ub)
        h.solve()
        r = h.results
        for k, L in enumerate(levels):
            viol = L.C @ r.x
            violated = np.any((viol > L.upper + 1e-6) | (viol < L.lower - 1e-6))
            assert (r.level_status[k] == "infeasible") == violated
            if not violated:
                expected = "satisfied" if r.level_residuals[k] <= 1e-6 else "best_effort"
                assert r.level_status[k] == expected
        # The injected c x >= 3, c x <= -3 level cannot hold: its residual is at least sqrt(18), reached with
        # c x = 0 when it is the top level.
        bad = next(k for k, L in enumerate(levels) if L.C.shape[0] == 2 and L.lower[0] == 3.0 and L.upper[1] == -3.0)
        assert r.level_status[bad] == "infeasible"
        assert r.level_residuals[bad] >= np.sqrt(18.0) - 1e-9
        if bad == 0:
            assert r.level_residuals[bad] == pytest.approx(np.sqrt(18.0), rel=1e-9)


def test_warm_equality_level_below_active_bounds_matches_reference() -> None:
    # Level 0 leaves x0 at its upper bound; level 1 (an equality level, nothing guessed after a cycle where it
    # released that bound) moves x0 off it when its target t > 1, and would push x0 beyond it when t < 1:
    # the warm start's lean step drops the inherited working set and checks every bound, and when it fails
    # the iterations run from there. Each cycle against the level-by-level reference.
    n = 3
    lb, ub = -np.ones(n), np.array([0.5, 2.0, 1.0])
    levels = [
        Level(np.array([[1.0, 1.0, 0.0]]), np.array([1.5]), np.zeros((0, n)), np.zeros(0), np.zeros(0)),
        Level(np.array([[0.0, 1.0, 0.0]]), np.array([1.0]), np.zeros((0, n)), np.zeros(0), np.zeros(0)),
        Level(np.array([[0.0, 0.0, 1.0]]), np.array([0.3]), np.zeros((0, n)), np.zeros(0), np.zeros(0)),
    ]
    h = aq.HQP(n, backend="active_set", lower=lb, upper=ub)
    eqs = [aq.Equality(L.E, L.f) for L in levels]
    for e in eqs:
        h.add_level([e])
    for k in range(40):
        levels[1].f = np.array([1.2 + 0.6 * np.sin(0.5 * k)])
        eqs[1].update(b=levels[1].f)
        x = h.solve()
        assert h.results.status == "solved", f"cycle {k}"
        ref = lexicographic(n, levels, lb, ub)
        np.testing.assert_allclose(x, ref.x, atol=1e-9, err_msg=f"cycle {k}")
        np.testing.assert_allclose([level_value(L, x) for L in levels], ref.values, atol=1e-12, err_msg=f"cycle {k}")


def test_level_pressed_into_its_bounds_freezes_them_for_the_levels_below() -> None:
    # Level 0 (6 rows on 8 variables, a far target) drives the 6 boxed variables into their bounds with
    # nonzero multipliers: they are at those bounds at every minimiser of level 0, so they are frozen with its
    # rows, and the 2 free variables are then fixed by its rows too. The levels below have nothing left to
    # search (0 iterations, warm or cold), and their values are the reference's.
    n, pressed = 8, 0
    lb = np.array([-np.inf, -np.inf, *[-0.1] * 6])
    ub = -lb
    for seed in range(20):
        rng = np.random.default_rng(seed)
        no_rows = (np.zeros((0, n)), np.zeros(0), np.zeros(0))
        levels = [
            Level(rng.standard_normal((6, n)), 10.0 * rng.standard_normal(6), *no_rows),
            Level(rng.standard_normal((2, n)), rng.standard_normal(2), *no_rows),
            Level(rng.standard_normal((3, n)), rng.standard_normal(3), *no_rows),
        ]
        ref = lexicographic(n, levels, lb, ub)
        h = build(n, levels, lb, ub, backend="active_set")
        for _ in range(2):  # cold, then warm from the same working sets
            x = h.solve()
            ours = np.array([level_value(L, x) for L in levels])
            np.testing.assert_allclose(ours, ref.values, rtol=TOL, atol=TOL, err_msg=f"seed {seed}")
            if np.all(np.abs(np.abs(x[2:]) - 0.1) < 1e-12):
                pressed += 1
                assert list(h.results.level_iterations[1:]) == [0, 0], f"seed {seed}"
    assert pressed >= 20, pressed


def test_member_with_zero_multiplier_stays_free_for_the_levels_below() -> None:
    # Variable 2 starts at its lower bound (0 is outside its range) and level 0's column of it is a
    # combination of the free variables' columns, so its multiplier is zero at level 0's optimum: it is not
    # frozen, and the levels below may move it along the one direction level 0 leaves (its column
    # compensated by variables 0 and 1), which level 1 (variable 2 to 0.4) takes. Variable 3 is pressed
    # into its bound (frozen). Values as the reference's, cold and warm.
    n = 4
    lb = np.array([-np.inf, -np.inf, 0.2, -0.1])
    ub = np.array([np.inf, np.inf, 0.5, 0.1])
    no_rows = (np.zeros((0, n)), np.zeros(0), np.zeros(0))
    for seed in range(20):
        rng = np.random.default_rng(seed)
        E0 = rng.standard_normal((3, n))
        E0[:, 2] = E0[:, :2] @ rng.standard_normal(2)
        levels = [
            Level(E0, 5.0 * rng.standard_normal(3), *no_rows),
            Level(np.eye(n)[2:3], np.array([0.4]), *no_rows),
            Level(rng.standard_normal((2, n)), rng.standard_normal(2), *no_rows),
        ]
        ref = lexicographic(n, levels, lb, ub)
        h = build(n, levels, lb, ub, backend="active_set")
        for _ in range(2):
            x = h.solve()
            ours = np.array([level_value(L, x) for L in levels])
            np.testing.assert_allclose(ours, ref.values, rtol=TOL, atol=TOL, err_msg=f"seed {seed}")


def test_dense_level_under_a_frozen_selection_row_matches_reference() -> None:
    # The soak's shape (GIRONA500: 8 velocities): level 0 keeps variables 4-7 in boxes (selection
    # inequalities), level 1 selects variable 3 (the yaw: the null space becomes a signed selection of the
    # other 7), level 2 asks 6 dense rows for a far target (best effort, pressed into the velocity bounds and
    # level 0's rows: each working-set member fixes one coordinate of that selection, the EQP is a least squares
    # over the free coordinates' columns), level 3 a posture of variables 4-7. Cycles with moving targets and
    # limit rows, warm-started from the previous cycle (pending members, exchanges), against the reference.
    n = 8
    lb, ub = -np.array([0.5, 0.5, 0.3, 0.3, 0.3, 0.3, 0.3, 0.6]), np.array([0.5, 0.5, 0.3, 0.3, 0.3, 0.3, 0.3, 0.6])
    no_eq, no_in = (np.zeros((0, n)), np.zeros(0)), (np.zeros((0, n)), np.zeros(0), np.zeros(0))
    pressed = 0
    for seed in range(40):
        rng = np.random.default_rng(seed)
        C = np.eye(n)[4:] * rng.choice([-1.0, 1.0], 4)[:, None] * rng.uniform(0.5, 2.0, 4)[:, None]
        E2 = rng.standard_normal((6, n))
        levels = [
            Level(*no_eq, C, -0.2 * np.ones(4), 0.2 * np.ones(4)),
            Level(np.eye(n)[3:4] * rng.uniform(0.5, 2.0), rng.uniform(-0.2, 0.2, 1), *no_in),
            Level(E2, np.zeros(6), *no_in),
            Level(np.eye(n)[4:], rng.uniform(-0.1, 0.1, 4), *no_in),
        ]
        h = aq.HQP(n, backend="active_set", lower=lb, upper=ub)
        limits = aq.Inequality(levels[0].C, levels[0].lower, levels[0].upper)
        ee = aq.Equality(E2, levels[2].f)
        h.add_level([limits])
        h.add_level([aq.Equality(levels[1].E, levels[1].f)])
        h.add_level([ee])
        h.add_level([aq.Equality(levels[3].E, levels[3].f)])
        direction = rng.standard_normal(6)
        for cycle in range(8):
            levels[2].f = (2.0 + np.sin(0.7 * cycle)) * direction + 0.5 * np.cos(cycle + np.arange(6))
            ee.update(b=levels[2].f)
            shift = 0.15 * np.sin(0.9 * cycle + np.arange(4))
            levels[0].lower, levels[0].upper = -0.2 + shift, 0.2 + shift
            limits.update(lower=levels[0].lower, upper=levels[0].upper)
            x = h.solve()
            err = f"seed {seed} cycle {cycle}"
            assert h.results.status == "solved", err
            ref = lexicographic(n, levels, lb, ub)
            ours = np.array([level_value(L, x) for L in levels])
            np.testing.assert_allclose(ours, ref.values, rtol=TOL, atol=TOL, err_msg=err)
            pressed += int(np.sum(h.results.bound_active != 0) + np.sum(h.results.active != 0) >= 2)
    assert pressed >= 200, pressed
