"""The Python surface of the hierarchical solver: names fixed by DESIGN.md, typed errors naming the
argument, in-place updates, full-model tasks (seed 000 eq 12), warm starts, results, threads."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from hqp_problems import build, random_hierarchy

import aeroqp as aq
from aeroqp.errors import BoundsError, EmptyLevelError, NonFiniteError, ShapeError, UnknownNameError


def test_design_example() -> None:
    rng = np.random.default_rng(0)
    A, b = rng.standard_normal((2, 5)), rng.standard_normal(2)
    C = rng.standard_normal((3, 5))
    A2, b2 = rng.standard_normal((2, 5)), rng.standard_normal(2)
    h = aq.HQP(5)
    h.add_level([aq.Equality(A, b)])
    h.add_level([aq.Inequality(C, -0.1 * np.ones(3), 0.1 * np.ones(3)), aq.Equality(A2, b2)])
    x = h.solve()
    assert x.shape == (5,)
    np.testing.assert_allclose(A @ x, b, atol=1e-10)
    r = h.results
    assert r.level_status[0] == "satisfied"
    assert r.backend == "active_set" and r.status == "solved"
    assert r.active.dtype == np.int8 and r.active.shape == (3,)
    assert r.level_residuals.shape == (2,) and r.level_iterations.shape == (2,)
    np.testing.assert_array_equal(aq.solve_hqp([aq.Equality(A, b), [aq.Inequality(C, -0.1, 0.1),
                                                                      aq.Equality(A2, b2)]]), x)


@pytest.mark.parametrize(
    ("build_call", "error", "match"),
    [
        (lambda: aq.Equality(np.ones(3), np.ones(1)), ShapeError, "A"),
        (lambda: aq.Equality(np.ones((2, 3)), np.ones(3)), ShapeError, "b"),
        (lambda: aq.Inequality(np.ones((2, 3)), np.ones(2), np.ones(3)), ShapeError, "upper"),
        (lambda: aq.Equality(np.ones((2, 3)), np.ones(2), weight=np.ones(1)), ShapeError, "weight"),
        (lambda: aq.HQP(0), ShapeError, "n"),
        (lambda: aq.HQP(3, backend="simplex"), UnknownNameError, "backend"),
        (lambda: aq.HQP(3, tolerance=1.0), UnknownNameError, "tolerance"),
        (lambda: aq.HQP(3, metric=np.ones(2)), ShapeError, "metric"),
        (lambda: aq.HQP(3).add_level([]), EmptyLevelError, "level 0"),
        (lambda: aq.HQP(3).add_level([np.eye(3)]), ShapeError, "tasks"),
        (lambda: aq.HQP(3).add_level([aq.Equality(np.ones((2, 4)), np.ones(2))]), ShapeError, "A .*3"),
        (lambda: aq.HQP(3).add_level([aq.Equality(np.zeros((0, 3)), np.zeros(0))]), EmptyLevelError, "row"),
        (lambda: aq.HQP(2).add_level([aq.Equality(np.array([[np.nan, 1.0]]), [0.0])]), NonFiniteError, "A"),
        (lambda: aq.HQP(2).add_level([aq.Equality(np.eye(2), [np.inf, 0.0])]), NonFiniteError, "b"),
        (lambda: aq.HQP(2).add_level([aq.Inequality(np.eye(2), [1.0, 0.0], [0.0, 1.0])]), BoundsError, "lower"),
        (lambda: aq.HQP(2).add_level([aq.Inequality(np.eye(2), [np.nan, 0.0], 1.0)]), NonFiniteError, "lower"),
        (lambda: aq.HQP(2, lower=[0.0, 2.0], upper=[1.0, 1.0]), BoundsError, "variable bounds"),
        (lambda: aq.HQP(2).add_level([aq.Equality(np.eye(2), [0.0, 0.0], weight=[-1.0, 1.0])]), BoundsError,
         "weight"),
    ],
)
def test_bad_input_raises_typed_errors(build_call, error, match) -> None:
    with pytest.raises(error, match=match):
        build_call()


def test_bad_settings_raise_at_solve() -> None:
    h = aq.HQP(2, activation={"alpha": 0.2, "delta": 0.1})
    h.add_level([aq.Equality(np.eye(2), np.zeros(2))])
    with pytest.raises(BoundsError, match="delta > alpha"):
        h.solve()
    h = aq.HQP(2, damping=-1.0)
    h.add_level([aq.Equality(np.eye(2), np.zeros(2))])
    with pytest.raises(BoundsError, match="lambda"):
        h.solve()
    h = aq.HQP(2)
    with pytest.raises(EmptyLevelError):
        h.solve()
    h = aq.HQP(2, redundancy={"enabled": True})
    h.add_level([aq.Equality(np.eye(2), np.zeros(2))])
    with pytest.raises(aq.errors.ModelError, match="set_joint_state"):
        h.solve()


def test_in_place_update_equals_a_fresh_build() -> None:
    rng = np.random.default_rng(1)
    n, levels, lb, ub = random_hierarchy(7, "generic", bounds=True)
    h = build(n, levels, lb, ub)
    h.solve()
    for level in h.levels:
        for t in level:
            if isinstance(t, aq.Equality):
                t.update(A=t.A + 0.1 * rng.standard_normal(t.A.shape), b=rng.standard_normal(t.rows))
            else:
                t.update(lower=t.lower - 0.2, upper=t.upper + 0.1)
    x = h.solve()
    fresh = aq.HQP(n, lower=lb, upper=ub)
    for level in h.levels:
        fresh.add_level([aq.Equality(t.A, t.b, t.weight) if isinstance(t, aq.Equality)
                         else aq.Inequality(t.C, t.lower, t.upper) for t in level])
    np.testing.assert_allclose(x, fresh.solve(), atol=1e-10)
    with pytest.raises(ShapeError, match="b"):
        h.levels[0][0].update(b=np.ones(99))
    with pytest.raises(ShapeError, match="already added"):
        aq.HQP(n).add_level([h.levels[0][0]])


def test_memory_layouts_give_the_same_solution() -> None:
    rng = np.random.default_rng(2)
    A = rng.standard_normal((4, 6))
    b = rng.standard_normal(4)
    xs = [aq.solve_hqp([aq.Equality(M, b)]) for M in (A, np.asfortranarray(A), A.astype(np.float32),
                                                       np.repeat(A, 2, axis=1)[:, ::2])]
    for x in xs[1:]:
        np.testing.assert_allclose(x, xs[0], atol=1e-6)


def test_full_model_tasks_move_the_unactuated_drift_to_the_right_hand_side() -> None:
    """seed 000 eq 12: J_c x = b - J_u zeta_u_dot, with J_c / J_u the actuated / non-actuated columns."""
    rng = np.random.default_rng(3)
    actuated, unactuated = [0, 1, 2, 5, 6, 7], [3, 4]
    J1, J2 = rng.standard_normal((3, 8)), rng.standard_normal((4, 8))
    b1, b2 = rng.standard_normal(3), rng.standard_normal(4)
    C, zu = rng.standard_normal((2, 8)), rng.standard_normal(2)
    h = aq.HQP(6, n_full=8, actuated=actuated, lower=-np.ones(6), upper=np.ones(6))
    h.add_level([aq.Equality(J1, b1), aq.Inequality(C, -0.2, 0.2)])
    h.add_level([aq.Equality(J2, b2), aq.Equality(np.eye(6)[:2], np.zeros(2))])  # mixed widths
    h.set_unactuated_velocity(zu)
    x = h.solve()
    ref = aq.HQP(6, lower=-np.ones(6), upper=np.ones(6))
    drift = lambda J: J[:, unactuated] @ zu  # noqa: E731
    ref.add_level([aq.Equality(J1[:, actuated], b1 - drift(J1)),
                   aq.Inequality(C[:, actuated], -0.2 - drift(C), 0.2 - drift(C))])
    ref.add_level([aq.Equality(J2[:, actuated], b2 - drift(J2)), aq.Equality(np.eye(6)[:2], np.zeros(2))])
    np.testing.assert_allclose(x, ref.solve(), atol=1e-12)
    with pytest.raises(ShapeError, match="zeta_u_dot"):
        h.set_unactuated_velocity(np.zeros(3))
    with pytest.raises(ShapeError, match="actuated"):
        aq.HQP(3, n_full=5, actuated=[0, 0, 1])


@pytest.mark.parametrize("backend", ["active_set", "cascade"])
def test_warm_start_over_a_moving_target(backend: str) -> None:
    """A closed-loop-like sequence: warm-started solves equal cold ones, and the active set keeps most
    levels at one iteration."""
    rng = np.random.default_rng(4)
    n = 8
    J = rng.standard_normal((6, n))
    limits = aq.Inequality(np.eye(n)[4:], -0.3, 0.3)
    ee = aq.Equality(J, np.zeros(6))
    posture = aq.Equality(np.eye(n)[4:], np.zeros(4))
    warm = aq.HQP(n, backend=backend, lower=-np.ones(n), upper=np.ones(n))
    cold = aq.HQP(n, backend=backend, lower=-np.ones(n), upper=np.ones(n), warm_start=False)
    copies = [aq.Inequality(limits.C, limits.lower, limits.upper), aq.Equality(J, np.zeros(6)),
              aq.Equality(posture.A, posture.b)]
    for h, tasks in ((warm, [limits, ee, posture]), (cold, copies)):
        for t in tasks:
            h.add_level([t])
    one_iteration = 0
    for k in range(200):
        b = 2.0 * np.array([np.sin(0.02 * k + i) for i in range(6)])
        Jk = J + 0.05 * np.sin(0.01 * k)
        ee.update(A=Jk, b=b)
        copies[1].update(A=Jk, b=b)
        xw, xc = warm.solve(), cold.solve()
        np.testing.assert_allclose(xw, xc, atol=1e-6 if backend == "cascade" else 1e-9)
        one_iteration += int(np.all(warm.results.level_iterations <= 1))
    if backend == "active_set":
        assert one_iteration > 150


def test_solves_from_threads_release_the_gil() -> None:
    hs = [build(*random_hierarchy(s, "generic", bounds=True)) for s in range(4)]
    expected = [h.solve() for h in hs]
    out: dict[int, np.ndarray] = {}

    def work(i: int) -> None:
        for _ in range(200):
            out[i] = hs[i].solve()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i, x in enumerate(expected):
        np.testing.assert_allclose(out[i], x, atol=1e-12)


def test_metric_weights_the_minimum_norm_choice() -> None:
    # One equality on two variables: the metric decides how the motion is shared (x_i proportional to 1/w_i).
    A, b = np.array([[1.0, 1.0]]), np.array([3.0])
    for backend in ("active_set", "cascade", "recursion", "nsb"):
        x = aq.solve_hqp([aq.Equality(A, b)], backend=backend, metric=[1.0, 2.0])
        np.testing.assert_allclose(x, [2.0, 1.0], atol=1e-8)


def test_stubs_declare_the_hqp_and_linalg_bindings() -> None:
    import ast
    from pathlib import Path

    from aeroqp import _core

    tree = ast.parse(Path(_core.__file__).with_name("_core.pyi").read_text())
    declared = {n.name for n in tree.body if isinstance(n, ast.ClassDef | ast.FunctionDef)}
    names = {
        "DampingMode", "DampingSettings", "damping_factor", "DampedPseudoInverse", "manipulability", "Backend",
        "backend_from_string", "ActivationSettings", "RedundancySettings", "CascadeSettings", "HqpSettings",
        "HqpResults", "HqpProblem", "HqpSolver", "locking_cost", "select_locks",
    }  # fmt: skip
    assert names <= declared
    assert all(hasattr(_core, name) for name in names)


def test_level_residuals_and_scales_follow_their_definition() -> None:
    """Per level, the residual is |(E x - f, violation of the inequality rows)| and the scale is
    |A|_F |x| + |b| with b the equality targets and the violated bounds (unit metric, no weights): level 1's
    bound x0 <= 0.5 is violated by 0.5 since level 0 holds x0 >= 1."""
    h = aq.HQP(3)
    h.add_level([aq.Inequality(np.array([[1.0, 0.0, 0.0]]), [1.0], [np.inf])])
    h.add_level(
        [
            aq.Equality(np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]), [2.0, 3.0]),
            aq.Inequality(np.array([[1.0, 0.0, 0.0]]), [-np.inf], [0.5]),
        ]
    )
    x = h.solve()
    np.testing.assert_allclose(x, [1.0, 2.0, 3.0], atol=1e-12)
    norm_x = np.linalg.norm(x)
    np.testing.assert_allclose(h.results.level_residuals, [0.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(
        h.results.level_scales, [norm_x, np.sqrt(3.0) * norm_x + np.linalg.norm([2.0, 3.0, 0.5])], rtol=1e-12
    )
