"""Damped least squares, projectors and manipulability (seed 002 eq 21) through the bindings, against
numpy's pseudo-inverse and determinant."""

from __future__ import annotations

import numpy as np
import pytest

import aeroqp as aq
from aeroqp import _core


def _damping(mode: str, **kw) -> _core.DampingSettings:
    d = _core.DampingSettings()
    d.mode = getattr(_core.DampingMode, mode)
    for k, v in kw.items():
        setattr(d, k, v)
    return d


@pytest.mark.parametrize("shape", [(3, 7), (6, 8), (5, 5), (8, 4)])
def test_pseudo_inverse_and_projector(shape: tuple[int, int]) -> None:
    rng = np.random.default_rng(shape[0] * 10 + shape[1])
    m, n = shape
    for rank in range(1, min(m, n) + 1):
        J = rng.standard_normal((m, rank)) @ rng.standard_normal((rank, n))
        d = aq.DampedPseudoInverse(m, n)
        d.compute(J)
        assert d.rank == rank
        np.testing.assert_allclose(d.pseudo_inverse(), np.linalg.pinv(J, rcond=1e-10), atol=1e-9)
        N = d.null_space_projector()
        np.testing.assert_allclose(J @ N, 0.0, atol=1e-10)  # J N = 0
        np.testing.assert_allclose(N @ N, N, atol=1e-10)  # N N = N
        # Damped step -> pseudo-inverse step as lambda -> 0.
        b = rng.standard_normal(m)
        prev = np.inf
        for lam in (1e-1, 1e-3, 1e-5, 1e-8):
            assert d.compute(J, _damping("constant", lambda_=lam)) == lam
            err = np.linalg.norm(d.solve(b) - np.linalg.pinv(J, rcond=1e-10) @ b)
            assert err <= prev + 1e-12
            prev = err
        assert prev < 1e-6


def test_weighted_pseudo_inverse_minimises_the_metric() -> None:
    rng = np.random.default_rng(1)
    J = rng.standard_normal((3, 6))
    w = rng.uniform(0.2, 5.0, 6)
    d = aq.DampedPseudoInverse(3, 6)
    d.set_metric(w)
    d.compute(J)
    Winv = np.diag(1 / w)
    np.testing.assert_allclose(d.pseudo_inverse(), Winv @ J.T @ np.linalg.inv(J @ Winv @ J.T), atol=1e-10)
    N = d.null_space_projector()
    np.testing.assert_allclose(J @ N, 0.0, atol=1e-10)
    np.testing.assert_allclose(N @ N, N, atol=1e-10)
    # Damped, weighted: argmin |J x - b|^2 + lambda^2 x^T W x.
    b = rng.standard_normal(3)
    d.compute(J, _damping("constant", lambda_=0.3))
    x = d.solve(b)
    x_ref = np.linalg.solve(J.T @ J + 0.09 * np.diag(w), J.T @ b)
    np.testing.assert_allclose(x, x_ref, atol=1e-10)


def test_variable_damping_law() -> None:
    d = _damping("variable", lambda_max=0.2, sigma_threshold=0.1)
    assert _core.damping_factor(d, 0.5) == 0.0
    assert _core.damping_factor(d, 0.0) == pytest.approx(0.2)
    assert _core.damping_factor(d, 0.05) == pytest.approx(0.2 * np.sqrt(1 - 0.25))


def test_manipulability_is_seed002_eq21() -> None:
    rng = np.random.default_rng(2)
    for m, n in [(6, 8), (3, 4), (1, 5), (6, 6)]:
        J = rng.standard_normal((m, n))
        assert aq.manipulability(J) == pytest.approx(np.sqrt(np.linalg.det(J @ J.T)), rel=1e-10)
    assert aq.manipulability(rng.standard_normal((5, 3))) == 0.0
