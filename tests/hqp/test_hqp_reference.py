"""Both QP backends against an independent level-by-level reference (Clarabel through qpsolvers, null
spaces by numpy SVD), on seeded random hierarchies with rank-deficient, conflicting, infeasible and
degenerate levels, with and without variable bounds."""

from __future__ import annotations

import numpy as np
import pytest
from hqp_problems import KINDS, build, random_hierarchy
from hqp_reference import level_value, lexicographic

SEEDS = range(36)
TOL = 1e-7


def _solve(seed: int, kind: str, backend: str):
    n, levels, lb, ub = random_hierarchy(seed, kind, bounds=seed % 2 == 0)
    h = build(n, levels, lb, ub, backend=backend)
    x = h.solve()
    return n, levels, lb, ub, h, x


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("backend", ["active_set", "cascade"])
def test_per_level_optimal_values_match_reference(backend: str, kind: str) -> None:
    for seed in SEEDS:
        n, levels, lb, ub, h, x = _solve(seed, kind, backend)
        ref = lexicographic(n, levels, lb, ub)
        ours = np.array([level_value(L, x) for L in levels])
        np.testing.assert_allclose(ours, ref.values, rtol=TOL, atol=TOL, err_msg=f"{backend} {kind} seed {seed}")
        # The residual norms the solver reports are those of its own x.
        np.testing.assert_allclose(h.results.level_residuals ** 2, ours, rtol=1e-9, atol=1e-12)
        if lb is not None:
            assert np.all(x >= lb - 1e-9) and np.all(x <= ub + 1e-9)
        if backend == "active_set":
            # The minimum-norm choice makes the lexicographic solution unique.
            np.testing.assert_allclose(x, ref.x, atol=1e-6, err_msg=f"{kind} seed {seed}")
            assert h.results.status == "solved"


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
