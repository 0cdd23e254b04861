"""Closed-form backends: the task-priority recursion (seed 002 eq 12-14), NSB (seed 000 eq 13) and the
activation-function inequalities (seed 002 eq 17-18), against explicit numpy formulas and the QP backends."""

from __future__ import annotations

import numpy as np
import pytest
from hqp_problems import build, random_hierarchy
from hqp_reference import Level, level_value

import aeroqp as aq
from aeroqp.errors import BoundsError


def _equality_only(seed: int, kind: str):
    n, levels, _, _ = random_hierarchy(seed, kind, bounds=False)
    levels = [Level(L.E, L.f, np.zeros((0, n)), np.zeros(0), np.zeros(0), L.weight) for L in levels if L.E.shape[0]]
    return n, levels


def _pinv(M: np.ndarray) -> np.ndarray:
    return np.linalg.pinv(M, rcond=1e-9)


@pytest.mark.parametrize("kind", ["generic", "rank_deficient", "conflicting"])
def test_recursion_equals_active_set_and_cascade(kind: str) -> None:
    for seed in range(25):
        n, levels = _equality_only(seed, kind)
        if not levels:
            continue
        xs = {b: build(n, levels, None, None, backend=b).solve() for b in ("recursion", "active_set", "cascade")}
        np.testing.assert_allclose(xs["recursion"], xs["active_set"], atol=1e-9, err_msg=f"seed {seed}")
        for L in levels:
            assert level_value(L, xs["recursion"]) == pytest.approx(level_value(L, xs["cascade"]), rel=1e-7, abs=1e-8)


def test_recursion_is_seed002_eq12_to_14() -> None:
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = 7
        Js = [rng.standard_normal((m, n)) for m in (2, 3, 4)]
        xdots = [rng.standard_normal(J.shape[0]) for J in Js]
        zeta, P = np.zeros(n), np.eye(n)  # eq 14
        for J, xd in zip(Js, xdots, strict=True):
            Jbar = J @ P  # eq 13
            zeta = zeta + _pinv(Jbar) @ (xd - J @ zeta)  # eq 12
            P = P - _pinv(Jbar) @ Jbar  # eq 13
        x = aq.solve_hqp([aq.Equality(J, xd) for J, xd in zip(Js, xdots, strict=True)], backend="recursion")
        np.testing.assert_allclose(x, zeta, atol=1e-10)


def test_nsb_is_seed000_eq13() -> None:
    rng = np.random.default_rng(4)
    for _ in range(20):
        n = 8
        Js = [rng.standard_normal((m, n)) for m in (3, 2, 2)]
        xdots = [rng.standard_normal(J.shape[0]) for J in Js]
        zeta = _pinv(Js[0]) @ xdots[0]
        for k in range(1, len(Js)):
            J_aug = np.vstack(Js[:k])  # augmented Jacobian J_{1,k-1}
            N = np.eye(n) - _pinv(J_aug) @ J_aug
            zeta = zeta + N @ _pinv(Js[k]) @ xdots[k]  # each behaviour computed as if alone
        x = aq.solve_hqp([aq.Equality(J, xd) for J, xd in zip(Js, xdots, strict=True)], backend="nsb")
        np.testing.assert_allclose(x, zeta, atol=1e-10)


def test_nsb_equals_qp_on_decoupled_tasks_and_keeps_priorities() -> None:
    rng = np.random.default_rng(5)
    for _ in range(20):
        n = 8
        Q = np.linalg.qr(rng.standard_normal((n, n)))[0]
        # Mutually orthogonal row spaces: NSB equals the lexicographic optimum.
        levels = [aq.Equality(rng.standard_normal((2, 2)) @ Q[:, 2 * k : 2 * k + 2].T, rng.standard_normal(2))
                  for k in range(3)]
        x_nsb = aq.solve_hqp(levels, backend="nsb")
        x_qp = aq.solve_hqp([aq.Equality(t.A, t.b) for t in levels], backend="active_set")
        np.testing.assert_allclose(x_nsb, x_qp, atol=1e-10)
    for seed in range(20):
        # Coupled tasks: NSB is not lexicographic, but a lower behaviour never changes a higher residual.
        n, levels = _equality_only(seed, "generic")
        if len(levels) < 2:
            continue
        x_all = build(n, levels, None, None, backend="nsb").solve()
        x_top = build(n, levels[:1], None, None, backend="nsb").solve()
        assert level_value(levels[0], x_all) == pytest.approx(level_value(levels[0], x_top), rel=1e-9, abs=1e-12)


def test_damping_only_on_the_step() -> None:
    """With constant damping, recursion and active set agree (damped steps, exact projectors); the higher
    level's residual is never touched by the lower one; lambda -> 0 gives back the undamped solution."""
    for seed in range(15):
        n, levels = _equality_only(seed, "generic")
        if len(levels) < 2:
            continue
        x_rec = build(n, levels, None, None, backend="recursion", damping=0.3).solve()
        x_as = build(n, levels, None, None, backend="active_set", damping=0.3).solve()
        np.testing.assert_allclose(x_rec, x_as, atol=1e-9)
        x_top = build(n, levels[:1], None, None, backend="recursion", damping=0.3).solve()
        assert level_value(levels[0], x_rec) == pytest.approx(level_value(levels[0], x_top), rel=1e-9, abs=1e-12)
        x0 = build(n, levels, None, None, backend="recursion").solve()
        x_small = build(n, levels, None, None, backend="recursion", damping=1e-7).solve()
        np.testing.assert_allclose(x_small, x0, atol=1e-6 * (1 + np.abs(x0).max()))


def test_variable_damping_bounded_at_a_singularity() -> None:
    rng = np.random.default_rng(6)
    U = np.linalg.qr(rng.standard_normal((3, 3)))[0]
    V = np.linalg.qr(rng.standard_normal((5, 5)))[0][:, :3]
    damping = {"mode": "variable", "lambda_max": 0.1, "sigma_threshold": 0.2}
    b = np.ones(3)
    norms = []
    for eps in (1e-1, 1e-2, 1e-4, 1e-6, 1e-12):
        J = U @ np.diag([2.0, 1.0, eps]) @ V.T
        h = aq.HQP(5, backend="recursion", damping=damping)
        h.add_level([aq.Equality(J, b)])
        x = h.solve()
        norms.append(np.linalg.norm(x))
        if 1e-6 <= eps <= 1e-2:
            # Damped singular direction: its contribution is at most |b| / (2 lambda).
            assert h.results.level_damping[0] > 0.09
            assert np.linalg.norm(x) <= np.linalg.norm(b) / (2 * h.results.level_damping[0]) + 2.0
        if eps == 1e-12:
            # Below the rank threshold the direction is dropped by the exact projector: no damping needed.
            assert h.results.level_damping[0] == 0.0
    assert max(norms) < 20.0
    # Undamped, the same singular task blows up as 1 / eps.
    J = U @ np.diag([2.0, 1.0, 1e-6]) @ V.T
    assert np.linalg.norm(aq.solve_hqp([aq.Equality(J, b)], backend="recursion")) > 1e4


def test_closed_form_backends_refuse_inequalities() -> None:
    h = aq.HQP(2, backend="recursion")
    h.add_level([aq.Inequality(np.eye(2), -np.ones(2), np.ones(2))])
    with pytest.raises(BoundsError, match="recursion"):
        h.solve()
    h = aq.HQP(2, backend="nsb", lower=-np.ones(2), upper=np.ones(2))
    h.add_level([aq.Equality(np.eye(2), np.ones(2))])
    with pytest.raises(BoundsError, match="variable bounds"):
        h.solve()


def test_activation_hysteresis_and_recompute() -> None:
    """seed 002 eq 17-18 on one joint: u = (q_max - q) / dt is the room left; the row activates when the room
    drops to alpha, then drives the joint to q_max - delta, and releases once the room is back to delta."""
    dt, alpha, delta, gain = 0.01, 0.05, 0.10, 2.0
    limit = aq.Inequality(np.array([[1.0]]), -np.inf, 1.0)
    goal = aq.Equality(np.array([[1.0]]), np.array([0.5]))
    h = aq.HQP(1, backend="activation", activation={"alpha": alpha, "delta": delta, "gain": gain, "dt": dt})
    h.add_level([limit])
    h.add_level([goal])
    q_max = 1.0

    def step(q: float) -> tuple[float, int]:
        limit.update(upper=np.array([(q_max - q) / dt]))
        x = h.solve()
        return float(x[0]), int(h.results.active[0])

    # Far from the limit and the step stays inside: inactive, the goal is tracked.
    assert step(0.5) == (0.5, 0)
    # Room 0.04 <= alpha: active; target gain * (room - delta) drives back to q_max - delta.
    x, a = step(0.96)
    assert a == 1 and x == pytest.approx(gain * (0.04 - delta))
    # Room 0.08 in (alpha, delta): hysteresis keeps it active.
    x, a = step(0.92)
    assert a == 1 and x == pytest.approx(gain * (0.08 - delta))
    # Room 0.12 >= delta: released; the goal's step 0.5 * dt stays inside the room.
    assert step(0.88) == (0.5, 0)
    # Integrate-check-recompute: room 0.003 * ... inactive by eq 18 (room > alpha) but the goal's step would
    # cross the limit, so the row is activated and the hierarchy recomputed.
    goal.update(b=np.array([8.0]))
    x, a = step(0.93)
    assert a == 1 and x == pytest.approx(gain * (0.07 - delta))
    assert h.results.iterations == 1
