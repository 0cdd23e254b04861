"""Quintic curves (seed 001 eq 10-12) and the two-stage trajectory, against a direct linear solve."""

import numpy as np
import pytest

from aeroqp.errors import BoundsError, NonFiniteError
from aeroqp.planning.quintic import TwoStageQuintic, evaluate_quintic, quintic_coefficients


def _solve(ths, ws, als, thg, wg, alg, T):
    """The six boundary conditions of eq 10 solved as a linear system."""
    M = np.array(
        [
            [1, 0, 0, 0, 0, 0],
            [0, 1, 0, 0, 0, 0],
            [0, 0, 2, 0, 0, 0],
            [1, T, T**2, T**3, T**4, T**5],
            [0, 1, 2 * T, 3 * T**2, 4 * T**3, 5 * T**4],
            [0, 0, 2, 6 * T, 12 * T**2, 20 * T**3],
        ]
    )
    return np.linalg.solve(M, [ths, ws, als, thg, wg, alg])


def test_coefficients_equal_the_linear_solve():
    rng = np.random.default_rng(0)
    B = rng.normal(size=(200, 6)) * [1.0, 1.0, 2.0, 1.0, 1.0, 2.0]
    T = rng.uniform(0.05, 5.0, 200)
    c = quintic_coefficients(*B.T, T)  # vectorised over 200 curves
    for k in range(200):
        np.testing.assert_allclose(c[k], _solve(*B[k], T[k]), rtol=1e-9, atol=1e-9)
    th0, w0, a0 = evaluate_quintic(c, 0.0)
    th1, w1, a1 = evaluate_quintic(c, T)
    np.testing.assert_allclose(np.column_stack([th0, w0, a0, th1, w1, a1]), B, atol=1e-9)


def test_derivatives_are_consistent():
    c = quintic_coefficients(0.3, -0.2, 0.5, 1.1, 0.4, -0.7, 1.7)
    t = np.linspace(0.0, 1.7, 101)
    th, w, a = evaluate_quintic(c, t)
    h = 1e-6
    np.testing.assert_allclose(w, (evaluate_quintic(c, t + h)[0] - evaluate_quintic(c, t - h)[0]) / (2 * h), atol=1e-7)
    np.testing.assert_allclose(a, (evaluate_quintic(c, t + h)[1] - evaluate_quintic(c, t - h)[1]) / (2 * h), atol=1e-7)


def _two_stage(rng, P=50, m=3):
    return TwoStageQuintic.from_boundary(
        rng.uniform(0.1, 5.0, P),
        rng.uniform(0.1, 5.0, P),
        (rng.normal(size=m), 0.0, rng.normal(size=(P, m))),
        (rng.normal(size=(P, m)), rng.normal(size=(P, m)), rng.normal(size=(P, m))),
        (rng.normal(size=m), 0.0, rng.normal(size=(P, m))),
    )


def test_two_stage_is_continuous_at_t_m_and_meets_its_boundary():
    rng = np.random.default_rng(1)
    tr = _two_stage(rng)
    end_a = evaluate_quintic(tr.C_a, tr.T_a[:, None])  # stage a at its end, stage b at its start
    start_b = evaluate_quintic(tr.C_b, 0.0)
    for x0, x1 in zip(end_a, start_b, strict=True):
        np.testing.assert_allclose(x0, x1, rtol=1e-9, atol=1e-8)
    th_g, w_g, _ = tr.evaluate(tr.t_g[:, None])
    np.testing.assert_allclose(w_g, 0.0, atol=1e-9)
    assert th_g.shape == (50, 3, 1)


def test_sampling_equals_evaluation():
    rng = np.random.default_rng(2)
    tr = _two_stage(rng)
    t, th, w, a = tr.sample(12)
    assert t.shape == (50, 25) and th.shape == (50, 3, 25)
    np.testing.assert_allclose(t[:, 12], tr.T_a)
    np.testing.assert_allclose(t[:, -1], tr.t_g)
    for x, y in zip((th, w, a), tr.evaluate(t), strict=True):
        np.testing.assert_allclose(x, y, rtol=1e-9, atol=1e-9)


def test_bad_durations_raise():
    z = (np.zeros(3), 0.0, 0.0)
    with pytest.raises(BoundsError, match="T_a"):
        TwoStageQuintic.from_boundary(np.array([0.0]), np.array([1.0]), z, z, z)
    with pytest.raises(NonFiniteError, match="T_b"):
        TwoStageQuintic.from_boundary(np.array([1.0]), np.array([np.nan]), z, z, z)
