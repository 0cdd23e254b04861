"""Compound behaviors mapped onto HQP levels: against an independent numpy NSB (seed 000 eq 12-13)."""

import numpy as np
import pytest

import aeroqp as aq
from aeroqp import tasks
from aeroqp.behaviors import (
    EEC_MJL,
    FOV_MJL,
    IV_FOV_MJL,
    MJL_EEC,
    PREDEFINED,
    CompoundBehavior,
    CompoundHierarchy,
)
from aeroqp.errors import EmptyLevelError, UnknownNameError

RNG = np.random.default_rng(11)


def test_predefined_compound_behaviors():
    assert set(PREDEFINED) == {"EEC+MJL", "MJL+EEC", "FoV+MJL", "IV+FoV+MJL"}
    assert EEC_MJL.levels == (("EEC",), ("MJL",)) and MJL_EEC.levels == (("MJL",), ("EEC",))
    assert IV_FOV_MJL.elementary == ("IV", "FoV", "MJL") and IV_FOV_MJL.priority_of("MJL") == 2
    assert FOV_MJL.priority_of("FoV") == 0
    with pytest.raises(UnknownNameError):
        FOV_MJL.priority_of("IV")
    with pytest.raises(EmptyLevelError):
        CompoundBehavior("empty", ())
    two = CompoundBehavior("IV,FoV+MJL", (("IV", "FoV"), ("MJL",)))
    assert two.priority_of("FoV") == 0 and len(two.levels) == 2


def _pinv(A):
    U, S, Vt = np.linalg.svd(A, full_matrices=False)
    keep = S > 1e-9 * max(1.0, S.max(initial=0.0))
    return (Vt[keep].T / S[keep]) @ U[:, keep].T


def _nsb_reference(rows, act, un, zeta_u_dot):
    """Seed 000 eq 13 with eq 12 rows: each behavior's own velocity, projected on the higher levels' null space."""
    n = len(act)
    x, stack = np.zeros(n), np.zeros((0, n))
    for J, b in rows:
        own = _pinv(J[:, act]) @ (b - J[:, un] @ zeta_u_dot)
        N = np.eye(n) - _pinv(stack) @ stack if stack.size else np.eye(n)
        x += N @ own
        stack = np.vstack([stack, J[:, act]])
    return x


def _arcas_tasks(zeta):
    robot = aq.models.load("arcas")
    eec = tasks.EndEffectorConfiguration(robot, "ee", 2.0)
    mjl = tasks.MechanicalJointLimits(robot, gain=2.0)
    T = robot.ee_pose(zeta)
    T_d = T.copy()
    T_d[:3, 3] += RNG.normal(scale=0.05, size=3)
    eec.set_target(T_d, RNG.normal(scale=0.1, size=6))
    robot.update(zeta)
    eec.update(robot.core_data)
    mjl.update(robot.core_data)
    return robot, {"EEC": eec, "MJL": mjl}


@pytest.mark.parametrize("behavior", [EEC_MJL, MJL_EEC])
@pytest.mark.parametrize("compensate", [True, False])
def test_hierarchy_equals_an_independent_nsb(behavior, compensate):
    for _ in range(10):
        robot = aq.models.load("arcas")
        zeta = np.r_[RNG.normal(size=3), RNG.uniform(-0.3, 0.3, 3), RNG.uniform(robot.lower, robot.upper)]
        zeta[6 + 1] = robot.upper[1] - 0.01  # shoulder inside the 5 deg margin: MJL active
        robot, ts = _arcas_tasks(zeta)
        assert ts["MJL"].value[0] > 0.0
        zeta_u_dot = RNG.normal(scale=0.3, size=2)
        h = CompoundHierarchy(behavior, ts, robot, compensate=compensate)
        x = h.solve(zeta_u_dot)
        rows = [(ts[name].jacobian, ts[name].target_velocity) for (name,) in behavior.levels]
        ref = _nsb_reference(rows, robot.actuated_indices, robot.unactuated_indices,
                             zeta_u_dot if compensate else np.zeros(2))
        np.testing.assert_allclose(x, ref, atol=1e-8)
        top = ts[behavior.levels[0][0]]
        J = top.jacobian
        drift = J[:, robot.unactuated_indices] @ zeta_u_dot if compensate else 0.0
        np.testing.assert_allclose(J[:, robot.actuated_indices] @ x + drift, top.target_velocity, atol=1e-8)


def test_hierarchy_follows_the_tasks_each_cycle_and_checks_names():
    robot = aq.models.load("arcas")
    zeta = np.r_[0.0, 0.0, 1.5, 0.3, 0.0, 0.0, 0.1, 0.3, -0.5, 0.2, 0.4, 0.0]
    robot, ts = _arcas_tasks(zeta)
    h = CompoundHierarchy(EEC_MJL, ts, robot)
    x0 = h.solve(np.zeros(2))
    T_d = robot.ee_pose(zeta)
    T_d[:3, 3] += [0.0, 0.2, 0.0]
    ts["EEC"].set_target(T_d, np.zeros(6))
    ts["EEC"].update(robot.core_data)
    x1 = h.solve(np.zeros(2))
    assert not np.allclose(x0, x1)
    np.testing.assert_allclose(robot.jacobian(zeta)[:, robot.actuated_indices] @ x1, ts["EEC"].target_velocity,
                               atol=1e-9)
    with pytest.raises(UnknownNameError, match="FoV"):
        CompoundHierarchy(FOV_MJL, ts, robot)


def test_inequality_behaviors_become_inequality_rows():
    robot = aq.models.load("arcas")
    zeta = np.r_[0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, robot.upper[1] - 0.02, -0.5, 0.0, 0.4, 0.0]
    robot.update(zeta)
    limits = tasks.JointLimits(robot, alpha=0.05, delta=0.1, gain=2.0)
    eec = tasks.EndEffectorConfiguration(robot, "ee", 2.0)
    T_d = robot.ee_pose(zeta)
    T_d[:3, 3] += [0.3, 0.0, -0.3]
    eec.set_target(T_d, np.zeros(6))
    for t in (limits, eec):
        t.update(robot.core_data)
    behavior = CompoundBehavior("JL+EEC", (("JL",), ("EEC",)))
    x = CompoundHierarchy(behavior, {"JL": limits, "EEC": eec}, robot, backend="active_set").solve(np.zeros(2))
    Jq = limits.jacobian[:, robot.actuated_indices] @ x
    assert np.all(Jq >= limits.velocity_lower - 1e-8) and np.all(Jq <= limits.velocity_upper + 1e-8)
