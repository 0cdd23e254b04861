"""Automatic redundancy reduction (seed 002 Algorithm 1 with the locking cost of eq 22)."""

from __future__ import annotations

import numpy as np
import pytest

import aeroqp as aq
from aeroqp import _core


def _algorithm1(J: np.ndarray, eps: float, cost: np.ndarray) -> list[int]:
    """Algorithm 1 written out literally (vehicle DOF, of infinite cost, are never injected)."""
    locked: set[int] = set()
    for k in range(J.shape[0]):
        A = sorted((cost[j], j) for j in range(J.shape[1]) if J[k, j] > eps)
        if len(A) > 1:
            locked |= {j for c, j in A[:-1] if np.isfinite(c)}
    return sorted(locked)


def test_locking_cost_is_eq22() -> None:
    assert _core.locking_cost(True, 0.3, -1.0, 1.0) == np.inf
    assert _core.locking_cost(False, 0.0, -1.0, 1.0) == 0.0
    assert _core.locking_cost(False, 0.9, -1.0, 1.0) == pytest.approx(-0.9)
    assert _core.locking_cost(False, 0.25, 0.0, 1.0) == pytest.approx(-0.5)


def test_select_locks_matches_algorithm1() -> None:
    rng = np.random.default_rng(0)
    for _ in range(200):
        m, n = int(rng.integers(1, 7)), int(rng.integers(2, 9))
        J = rng.uniform(-1.2, 1.2, (m, n))
        J[rng.random((m, n)) < 0.3] = 0.97  # aligned axes
        cost = rng.uniform(-1, 0, n)
        cost[rng.random(n) < 0.3] = np.inf
        assert _core.select_locks(J, 0.95, cost) == _algorithm1(J, 0.95, cost)


def _uvms_hqp(J_main: np.ndarray, q: np.ndarray) -> aq.HQP:
    """8 variables: 4 vehicle DOF, 4 arm joints with limits [-1, 1]; main task at level 1."""
    h = aq.HQP(8, backend="active_set", redundancy={"enabled": True, "epsilon": 0.95, "main_level": 1})
    h.add_level([aq.Equality(np.eye(8)[3:4], np.array([0.0]))])  # vehicle yaw (nominal)
    h.add_level([aq.Equality(J_main, np.ones(J_main.shape[0]))])
    lim = np.array([np.inf] * 4 + [1.0] * 4)
    h.set_joint_state(q, -lim, lim, vehicle=[True] * 4 + [False] * 4)
    return h


def test_locks_engage_release_and_hold_their_position() -> None:
    J = np.zeros((3, 8))
    J[0, [0, 4, 5]] = 1.0  # vehicle surge and joints 4, 5 move the end effector along x
    J[1, 1] = 1.0
    J[2, [2, 6]] = [1.0, 0.5]
    q = np.array([0, 0, 0, 0, 0.1, 0.8, 0.0, 0.0])
    h = _uvms_hqp(J, q)
    x = h.solve()
    # Row 0 aligns {0, 4, 5}: sorted by cost (5 nearest its limit, then 4, then the vehicle DOF): lock 5 and 4.
    assert h.results.locked == [4, 5]
    np.testing.assert_allclose(x[[4, 5]], 0.0, atol=1e-12)  # nominal tasks at the locking position
    assert np.linalg.norm(h.levels[1][0].A @ x - 1.0) == pytest.approx(h.results.level_residuals[1])
    # The joints drift: the lock tasks drive them back to where they were locked (gain 1).
    q2 = q.copy()
    q2[[4, 5]] += [0.05, -0.02]
    h.set_joint_state(q2, -np.r_[[np.inf] * 4, [1.0] * 4], np.r_[[np.inf] * 4, [1.0] * 4])
    x = h.solve()
    np.testing.assert_allclose(x[[4, 5]], [-0.05, 0.02], atol=1e-12)
    # Leaving the singular configuration releases the locks.
    J2 = J.copy()
    J2[0, [4, 5]] = [0.5, 0.3]
    h.levels[1][0].update(A=J2)
    h.solve()
    assert h.results.locked == []
    # The measure of manipulability of the main task (seed 002 eq 21) is reported.
    assert h.results.manipulability == pytest.approx(aq.manipulability(J2))


def test_vehicle_dofs_are_never_locked_and_locks_stay_below_higher_levels() -> None:
    J = np.zeros((2, 8))
    J[0, [0, 1]] = 1.0  # two vehicle DOF aligned: nothing to lock
    J[1, [3, 7]] = 1.0  # vehicle yaw and joint 7 aligned: lock joint 7
    h = _uvms_hqp(J, np.zeros(8))
    h.solve()
    assert h.results.locked == [7]
    # A higher level moving joint 7 keeps its priority over the injected lock task.
    h2 = aq.HQP(8, redundancy={"enabled": True, "main_level": 1})
    h2.add_level([aq.Equality(np.eye(8)[7:8], np.array([0.3]))])
    h2.add_level([aq.Equality(J, np.ones(2))])
    h2.set_joint_state(np.zeros(8), -np.ones(8), np.ones(8), vehicle=[True] * 4 + [False] * 4)
    x = h2.solve()
    assert h2.results.locked == [7]
    assert x[7] == pytest.approx(0.3)
