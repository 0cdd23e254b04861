"""The active-set backend on extreme inputs (entries up to 1e300, products beyond double range): x stays
finite and inside the variable bounds, and a solve whose arithmetic broke down is reported as a numerical
failure (or an iteration cap), never as a bound-violating "solved".

Regression: an overflowed step norm (|d| = inf) made every blocking test pass, so the step went through
the variable bounds to x ~ 1e300 and the solve was reported as solved."""

from __future__ import annotations

import numpy as np

import aeroqp as aq

EXPONENTS = (0, 0, 12, 100, 150, 200, 300)


def _extreme_hierarchy(rng: np.random.Generator) -> tuple[aq.HQP, np.ndarray, np.ndarray]:
    n = int(rng.integers(1, 9))
    lo, up = -rng.uniform(0.05, 3.0, n), rng.uniform(0.05, 3.0, n)
    h = aq.HQP(n, lower=lo, upper=up, backend="active_set")
    for _ in range(int(rng.integers(1, 5))):
        tasks = []
        for _ in range(int(rng.integers(1, 3))):
            m = int(rng.integers(1, 7))
            A = rng.standard_normal((m, n)) * 10.0 ** rng.choice(EXPONENTS, size=(m, n))
            c = rng.standard_normal(m) * 10.0 ** rng.choice((0, 150, 300))
            if rng.random() < 0.5:
                tasks.append(aq.Equality(A, c))
            else:
                width = np.abs(c) * rng.uniform(0.0, 1.0, m) + 1.0
                tasks.append(aq.Inequality(A, c - width, c + width))
        h.add_level(tasks)
    return h, lo, up


def test_extreme_entries_keep_x_inside_the_bounds() -> None:
    rng = np.random.default_rng(20261214)
    for trial in range(400):
        h, lo, up = _extreme_hierarchy(rng)
        x = h.solve()
        slack = 1e-7 * (1.0 + np.abs(x))
        assert np.isfinite(x).all(), (trial, x)
        assert np.all(x >= lo - slack) and np.all(x <= up + slack), (trial, x, lo, up)
        assert h.results.status in ("solved", "max_iterations", "numerical_failure")


def test_overflowing_step_is_blocked_by_the_bounds() -> None:
    """One variable, a target of 1e300: the bound stops the step. A step beyond double range (target 1e300
    on a 1e-150 row, cold start) leaves x at its last feasible value with a numerical-failure status;
    warm-started from the bound it is the (exact) optimum at the bound."""
    h = aq.HQP(1, lower=[-0.75], upper=[1.1], backend="active_set")
    task = aq.Equality(np.array([[1.0]]), [-1e300])
    h.add_level([task])
    np.testing.assert_allclose(h.solve(), [-0.75])
    assert h.results.status == "solved"
    task.update(np.array([[1e-150]]), [-1e300])
    np.testing.assert_allclose(h.solve(), [-0.75])
    assert h.results.status == "solved"
    cold = aq.HQP(1, lower=[-0.75], upper=[1.1], backend="active_set")
    cold.add_level([aq.Equality(np.array([[1e-150]]), [-1e300])])
    x = cold.solve()
    assert -0.75 <= x[0] <= 1.1 and cold.results.status == "numerical_failure"


def test_tiny_scales_are_solved_exactly() -> None:
    """Regression: the squared norms of rows below ~1e-154 underflowed to 0, so the level counted as rank 0
    and was ignored (x = 0); the factorizations are scaled now."""
    for scale in (1e-300, 1e-200, 1e-170):
        h = aq.HQP(3, backend="active_set")
        h.add_level([aq.Equality(np.array([[scale, 0.0, 0.0]]), [scale])])
        h.add_level([aq.Equality(np.array([[0.0, scale, scale]]), [2.0 * scale])])
        np.testing.assert_allclose(h.solve(), [1.0, 1.0, 1.0], rtol=1e-12)
        assert h.results.status == "solved"
