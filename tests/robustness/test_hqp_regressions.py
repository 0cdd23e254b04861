"""Regressions of the HQP fuzz campaigns (bench/fuzz, tests/robustness): each test names what was found."""

from __future__ import annotations

import numpy as np
import pytest

import aeroqp as aq

BIG = np.finfo(float).max


def _hierarchy(scale: float, backend: str) -> aq.HQP:
    """Two equality levels (the second conflicts with the first) and a box, every row of size ``scale``."""
    rng = np.random.default_rng(0)
    h = aq.HQP(3, backend=backend)
    A, B = scale * rng.standard_normal((2, 3)), scale * rng.standard_normal((2, 3))
    h.add_level([aq.Equality(A, A @ [1.0, 2.0, 3.0])])
    h.add_level([aq.Equality(B, B @ [3.0, 2.0, 1.0])])
    h.add_level([aq.Inequality(scale * np.eye(3), -10.0 * scale, 10.0 * scale)])
    return h


@pytest.mark.parametrize("backend", ["active_set", "cascade"])
@pytest.mark.parametrize("scale", [1e-8, 1e-6, 1e-4, 1.0, 1e4, 1e8])
def test_status_and_solution_do_not_depend_on_the_scale(backend, scale):
    """Found: satisfied_tol was absolute (a 1e-8-scale level left entirely unmet was "satisfied", a 1e8-scale
    one met to round-off was "best_effort"), and the cascade returned x = 0 below scale ~1e-4 (proxqp's
    absolute tolerances met at once) and hit max_iterations above 1e4. Now the status is decided on
    residual / level_scales and the cascade scales each level before proxqp: same x, status and relative
    residuals at every scale."""
    h = _hierarchy(scale, backend)
    x = h.solve()
    reference = _hierarchy(1.0, "active_set")
    np.testing.assert_allclose(x, reference.solve(), rtol=1e-6)
    assert h.results.status == "solved"
    assert list(h.results.level_status) == ["satisfied", "best_effort", "satisfied"]
    relative = np.asarray(h.results.level_residuals) / np.asarray(h.results.level_scales)
    np.testing.assert_allclose(relative[1], 0.0383853345, rtol=1e-6)
    assert relative[0] <= 1e-9


def test_unmet_tiny_level_is_not_satisfied():
    """A level of scale 1e-9 whose target is missed by all of its size is best effort, not satisfied."""
    h = aq.HQP(1)
    h.add_level([aq.Equality([[1e-9]], [1e-9])])
    h.add_level([aq.Equality([[1e-9]], [2e-9])])
    h.solve()
    assert list(h.results.level_status) == ["satisfied", "best_effort"]


@pytest.mark.parametrize("backend", ["active_set", "cascade", "recursion", "nsb", "activation"])
def test_overflowing_rows_give_no_nan_residual(backend):
    """Found by the hqp fuzz target: rows near DBL_MAX (times a weight's sqrt, or times a huge x) gave
    inf - inf = NaN in level_residuals, and the NaN level was reported "satisfied". The residual is now
    computed on scaled rows (+inf only when the true value overflows) and such a level is never met."""
    h = aq.HQP(2, backend=backend)
    h.add_level([aq.Equality(np.array([[BIG, -BIG], [BIG, 0.5 * BIG]]), [-5.0, 1.0], weight=[4.0, 4.0])])
    h.add_level([aq.Equality(np.eye(2), [1.0, 2.0])])
    h.solve()
    residuals = np.asarray(h.results.level_residuals)
    assert not np.isnan(residuals).any(), residuals
    assert h.results.level_status[0] != "satisfied" or residuals[0] == 0.0


@pytest.mark.parametrize("backend", ["active_set", "recursion", "nsb", "activation", "cascade"])
def test_row_whose_norm_overflows_is_not_reported_satisfied(backend):
    """Found by the hqp fuzz target (2026-12-17): level 0 = [BIG, 0, 0, 0] x = 1 with BIG ~ DBL_MAX. Its row
    norm overflowed at assembly (the square first), the level scale became +inf and any residual, 9e307 here,
    passed as "satisfied". The scale now takes the overflow-free row norm, and an infinite scale vouches for
    no nonzero residual."""
    h = aq.HQP(4, backend=backend)
    h.add_level([aq.Equality(np.array([[BIG, 0.0, 0.0, 0.0]]), [1.0])])
    h.add_level([aq.Equality(np.eye(4), [0.5, 0.5, 0.5, 0.5])])
    x = h.solve()
    res = h.results
    residual, scale = res.level_residuals[0], res.level_scales[0]
    if res.level_status[0] == "satisfied":  # the documented rule, on a scale that could be evaluated
        assert np.isfinite(scale) and residual <= 1e-6 * scale, (x, residual, scale)
    if x[0] == 0.5:  # x left level 0 where level 1 wants it: BIG * 0.5 - 1 is half the level's scale
        assert res.level_status[0] != "satisfied", (x, residual, scale)


def test_huge_x_times_cancelling_rows_gives_the_true_residual():
    """x ~ 1e300 against rows (1, -1): the plain dot product overflows to inf - inf; the scaled one gives
    the exact residual."""
    h = aq.HQP(2)
    h.add_level([aq.Equality(np.eye(2), [1e300, 1e300])])
    h.add_level([aq.Equality(np.array([[1e10, -1e10]]), [3.0])])
    np.testing.assert_allclose(h.solve(), [1e300, 1e300])
    np.testing.assert_allclose(h.results.level_residuals, [0.0, 3.0])


@pytest.mark.parametrize(
    ("lower", "upper"), [([0.0, -1.0], [0.0, 1.0]), ([0.0, 0.0], [2.0, 2.0]), ([-0.2, -0.2], [0.0, 0.0])]
)
def test_activation_keeps_x_within_the_variable_bounds(lower, upper):
    """Found (seed 002 eq 17-18, activation backend): with little room left (bounds [0, 0]) the active
    row's recovery target K (room - delta) = -0.1 pushed x past its other bound; the target is now kept
    inside the row's bounds."""
    h = aq.HQP(2, backend="activation", lower=lower, upper=upper)
    h.add_level([aq.Equality(np.array([[1.0, 1.0]]), [0.5])])
    x = h.solve()
    assert np.all(x >= np.asarray(lower) - 1e-12) and np.all(x <= np.asarray(upper) + 1e-12), x


def test_activation_inequality_row_stays_within_its_bounds():
    """The same for an inequality level: 0 <= x <= 2 at 100 Hz has a room of 0.02 < alpha, the row activates
    and must not be driven to x = -0.08."""
    h = aq.HQP(1, backend="activation")
    h.add_level([aq.Inequality([[1.0]], [0.0], [2.0])])
    h.add_level([aq.Equality([[1.0]], [0.5])])
    x = h.solve()
    assert 0.0 <= x[0] <= 2.0
    assert h.results.level_status[0] == "satisfied"


def test_unconverged_cascade_stays_within_the_variable_bounds():
    """Found by `make fuzz` (hqp target): when proxqp hit its iteration cap (here an unreachable upper bound
    of -1.1e307 on a row of size 1e-9) the cascade returned its unconverged iterate, x ~ (600, -1300) outside
    bounds of +-2.6; it now keeps the last feasible point and reports max_iterations."""
    A = np.array([[40220282.484725125, 19915510.465374008], [-87176019.13623127, -43166154.342566244]])
    C = np.array([[2.6427404487449318e-11, 1.3476816091616709e-10], [3.4350791715864289e-10, 1.751739573123759e-09]])
    bound = np.array([2.5741538393852035, 2.7061371466498754])
    h = aq.HQP(2, backend="cascade", lower=-bound, upper=bound)
    h.add_level([aq.Equality(A, [0.738724789194805, 3.0510998768595634], weight=[3.5, 4.7]),
                 aq.Inequality(C, [-1.4700145620400563e308, -np.inf], [2.769575731095168, -1.103217301602804e307])])
    x = h.solve()
    assert np.all(np.abs(x) <= bound), x
    assert h.results.level_status[0] == "infeasible"


def test_cascade_skips_overflowed_levels_at_once():
    """Found by `make fuzz` (slow calls): a target near DBL_MAX times a weight's sqrt overflows to Inf at
    assembly and proxqp ran to its iteration cap (~0.5 s per solve); the level is now skipped and reported."""
    h = aq.HQP(2, backend="cascade")
    h.add_level([aq.Equality([[1.0, 2.0]], [1.6881579810147759e308], weight=[4.0])])
    h.add_level([aq.Equality(np.eye(2), [2.0, -1.0])])  # (in the null space of level 0's row)
    x = h.solve()
    assert np.isfinite(x).all() and h.results.status == "numerical_failure"
    assert h.results.level_iterations[0] == 0
    np.testing.assert_allclose(x, [2.0, -1.0], atol=1e-8)


@pytest.mark.parametrize("bounded", [False, True])
def test_cascade_scales_rows_near_dbl_max(bounded):
    """Found by the 1e6-call `make fuzz` run (one slow call, 0.49 s): the norm of a row with an entry near
    DBL_MAX overflows (its square first), so the cascade left such rows unscaled; proxqp then ran to its
    iteration cap (49900 iterations here, max_iterations, the last level unsolved). The rows are now scaled
    in two factors (largest entry, then norm): every level converges and x is the hierarchy's solution."""
    kwargs = {"lower": -np.ones(4), "upper": np.ones(4)} if bounded else {}
    h = aq.HQP(4, backend="cascade", **kwargs)
    C = np.array([[BIG, 1.0, 0.0, 0.0], [0.0, 1.0, BIG, 0.0]])
    h.add_level([aq.Inequality(C, [1.0, 1.0], [2.0, 2.0])])
    h.add_level([aq.Equality(np.eye(4), [0.5, 0.2, 0.3, 0.4])])
    x = h.solve()
    assert h.results.status == "solved", (h.results.status, list(h.results.level_iterations))
    assert list(h.results.level_status) == ["satisfied", "best_effort"]
    # Level 0 holds x_0 and x_2 within ~1e-308 of 0 (level 1 cannot move them); x_1 and x_3 are level 1's.
    np.testing.assert_allclose(x, [0.0, 0.2, 0.0, 0.4], atol=1e-9)


def test_cascade_freezes_the_rows_of_a_skipped_level():
    """Found by `make fuzz` (slow calls, 0.6-0.8 s): a level skipped for overflowed data left its inequality
    rows unfrozen, so the lower levels inherited them as hard constraints, here contradictory (x_0 <= -1 and
    x_0 >= 1), and proxqp ran to its cap on each of them. The rows y violates are now frozen at their value."""
    h = aq.HQP(2, backend="cascade")
    h.add_level([aq.Equality([[1.0, 2.0]], [1.6881579810147759e308], weight=[4.0]),
                 aq.Inequality(np.array([[1.0, 0.0], [1.0, 0.0]]), [-np.inf, 1.0], [-1.0, np.inf])])
    h.add_level([aq.Equality(np.eye(2), [2.0, -1.0])])
    x = h.solve()
    assert h.results.status == "numerical_failure" and h.results.level_iterations[0] == 0
    assert h.results.level_iterations[1] < 500, list(h.results.level_iterations)
    np.testing.assert_allclose(x, [0.0, 0.0], atol=1e-8)  # level 0 frozen: x_0 + 2 x_1 = 0, x_0 = 0


def test_cascade_skips_a_level_whose_bounds_are_beyond_proxqp_range():
    """Found by `make fuzz` (a slow call, 0.5 s): a row whose lower bound, scaled, is above proxqp's infinity
    (1e20) was clipped to it, a slack of ~1e20 that proxqp's absolute tolerance cannot resolve: proxqp ran to
    its cap. The level is now skipped and reported, its violated row frozen; the level below is solved."""
    h = aq.HQP(2, backend="cascade")
    h.add_level([aq.Inequality([[1.0, 0.0]], [9.5e307], [np.inf])])
    h.add_level([aq.Equality(np.eye(2), [2.0, -1.0])])
    x = h.solve()
    assert h.results.status == "numerical_failure" and h.results.level_iterations[0] == 0
    assert h.results.level_status[0] == "infeasible"
    assert h.results.level_iterations[1] < 500, list(h.results.level_iterations)
    np.testing.assert_allclose(x, [0.0, -1.0], atol=1e-6)  # x_0 frozen at its value, x_1 free for level 1


def test_cascade_skips_a_level_whose_target_is_beyond_proxqp_range():
    """Found by `make fuzz` (a slow call, 1 s): level 0's rows (~1e-14) with targets ~4.6e18, scaled by their
    largest row norm, ask for values ~1e31, beyond proxqp's infinity; its minimiser at ~4e31 gave level 1's
    unit-scaled rows values ~1e26 that their clipped infinite bounds (1e20) cut off, and proxqp ran 47000
    iterations to its cap there. Such a level is now skipped and reported, like one with a bound beyond."""
    level0 = aq.Equality(
        [[-7.13e-16, -5.70e-15], [6.76e-14, 5.41e-13], [-2.09e-14, -1.67e-13], [-7.13e-16, -5.70e-15]],
        [4.6e18, 4.6e18, -4.6e18, -4.6e18],
        weight=[5.0, 5.0, 5.0, 5.0],
    )
    inf = np.inf
    level1 = [
        aq.Inequality(
            [[1.55e-6, -1.63e-5], [-3.30e-6, -4.93e-6], [1.55e-6, -1.63e-5]], [-inf, -inf, -1.08], [3.44, -3.16, 4.66]
        ),
        aq.Inequality([[0.090, 0.107], [-0.055, -0.059]], [-inf, -inf], [-1.08, -2.43]),
    ]
    h = aq.HQP(2, backend="cascade")
    h.add_level([level0])
    h.add_level(level1)
    x = h.solve()
    assert h.results.status == "numerical_failure" and h.results.level_iterations[0] == 0
    assert h.results.level_iterations[1] < 500, list(h.results.level_iterations)
    assert np.all(np.isfinite(x))
