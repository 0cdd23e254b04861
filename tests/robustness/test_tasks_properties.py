"""Property-based tests of the task layer (aeroqp.tasks): for every elementary behavior at random
configurations, gains, feed-forwards and targets, the outputs are finite and the velocity-level rows are
what the task contract says (seed 002 eq 16); bad parameters and overflowing inputs raise typed errors."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from robust_strategies import PROFILE, assert_finite

from aeroqp import models, tasks
from aeroqp.errors import BoundsError, NonFiniteError, UnknownNameError

ROBOT = models.load("girona500")


def _tasks(robot) -> list[tasks.Task]:
    """One task of every kind on ``robot``."""
    fov = tasks.FieldOfView(robot, "ee", 0.5)
    fov.set_target(np.array([3.0, 1.0, 2.0]))
    obstacle = tasks.ObstacleSphere(robot, "ee", 0.3, 0.1, 1.0)
    obstacle.set_obstacle(np.array([2.0, -1.0, 1.0]), radius=0.4)
    other = tasks.InterVehicleDistance(robot, 10, 2.0)
    other.set_other(np.array([4.0, 4.0, 0.0]))
    return [
        tasks.EndEffectorConfiguration(robot, "ee", 1.5),
        tasks.VehiclePosition(robot, 1.0),
        tasks.VehicleYaw(robot, 2.0),
        tasks.JointLocks(robot, [6, 8], 1.0),
        tasks.ArmPosture(robot, 0.5),
        tasks.JointLimits(robot, 0.05, 0.1, 1.0),
        tasks.MechanicalJointLimits(robot, 0.08, 1.0),
        other,
        fov,
        obstacle,
        tasks.Manipulability(robot, "ee", 0.01, False, 1.0),
    ]


@PROFILE
@given(
    zeta=st.lists(st.floats(-1.0, 1.0), min_size=10, max_size=10),
    gain=st.floats(0.0, 100.0),
    feedforward=st.floats(-1e6, 1e6),
)
def test_task_rows(zeta, gain, feedforward):
    """Every task's outputs are finite after an update; equality rows are feedforward + gain * error -
    drift, inequality rows gain * (bound - value) - drift with infinite bounds kept infinite."""
    ROBOT.update(np.asarray(zeta))
    for task in _tasks(ROBOT):
        task.gain = gain
        ff = np.full(task.rows, feedforward)
        task.set_feedforward(ff)
        task.update(ROBOT.core_data)
        assert_finite(task.value, task.jacobian, task.drift)
        assert task.jacobian.shape == (task.rows, ROBOT.n_dof)
        if task.kind == tasks.TaskKind.Equality:
            assert_finite(task.error, task.target_velocity)
            np.testing.assert_allclose(task.target_velocity, ff + gain * task.error - task.drift, rtol=1e-12, atol=1e-9)
        else:
            for bound, velocity in ((task.lower, task.velocity_lower), (task.upper, task.velocity_upper)):
                with np.errstate(invalid="ignore"):  # np.where evaluates gain * inf on the infinite rows too
                    expected = np.where(np.isinf(bound), bound, gain * (bound - task.value[: task.rows]) - task.drift)
                np.testing.assert_allclose(velocity, expected, rtol=1e-12, atol=1e-9)
            assert not (np.isnan(task.velocity_lower).any() or np.isnan(task.velocity_upper).any())


@pytest.mark.parametrize("frame", [None, 1.5, 2**40, -1, 99, "nope"])
def test_task_frame_arguments(frame):
    """Regression (fuzz finding): a frame that is neither a name nor an int raised pybind11's untyped
    RuntimeError ("Unable to cast"), a huge int likewise; UnknownNameError naming ``frame`` now."""
    with pytest.raises(UnknownNameError, match="frame"):
        tasks.FieldOfView(ROBOT, frame, 1.0)
    with pytest.raises(UnknownNameError, match="frame"):
        tasks.EndEffectorConfiguration(ROBOT, frame, 1.0)


def test_task_overflow_is_refused():
    """Regression (fuzz findings): finite but huge feed-forwards, references, targets and radii overflowed
    to Inf / NaN in value, Jacobian or velocity rows; update() now raises NonFiniteError naming ``data``."""
    ROBOT.update(np.zeros(10))
    position = tasks.VehiclePosition(ROBOT, 3.0)
    position.set_feedforward(np.full(3, 1.7e308))
    position.set_reference(np.full(3, 1.7e308))
    posture = tasks.ArmPosture(ROBOT, 3.0)
    posture.set_reference(np.full(4, 1.7e308))
    fov = tasks.FieldOfView(ROBOT, "vehicle", 0.5)
    fov.set_target(np.array([8.8e307, 1.1e296, 0.0]))
    sphere = tasks.ObstacleSphere(ROBOT, 1, 1e308, 1e308, 1.0)
    for task in (position, posture, fov, sphere):
        with pytest.raises(NonFiniteError, match="data: task .* is not finite"):
            task.update(ROBOT.core_data)
    position.set_feedforward(np.ones(3))
    position.set_reference(np.full(3, 0.5))
    position.update(ROBOT.core_data)  # usable again with sane inputs
    np.testing.assert_allclose(position.target_velocity, 1.0 + 3.0 * position.error - position.drift)


def test_task_bounds_with_no_feasible_value():
    """set_bounds: lower = +inf or upper = -inf passed lower <= upper; BoundsError now."""
    limits = tasks.JointLimits(ROBOT, 0.05, 0.1, 1.0)
    inf = np.full(limits.rows, np.inf)
    with pytest.raises(BoundsError, match="lower = \\+inf or upper = -inf"):
        limits.set_bounds(inf, inf)
    with pytest.raises(BoundsError, match="lower = \\+inf or upper = -inf"):
        limits.set_bounds(-inf, -inf)
    limits.set_bounds(-inf, inf)


def test_inequality_error_without_lower_bound():
    """An inequality row with lower = -inf (only an upper bound, or none) has error 0, not -inf: the fuzz
    campaign found Manipulability.error = -inf after set_bounds(-inf, ...). With a finite lower bound the
    error is the margin lower - value."""
    ROBOT.update(np.array([0.3, -0.2, 0.5, 0.4, 0.0, 0.0, 0.1, 0.6, -0.8, 0.2]))
    other = tasks.InterVehicleDistance(ROBOT, 10, 2.0, tasks.TaskKind.Inequality)
    other.set_other(np.array([4.0, 4.0, 0.0]))
    obstacle = tasks.ObstacleSphere(ROBOT, "ee", 0.3, 0.1, 1.0)
    obstacle.set_obstacle(np.array([2.0, -1.0, 1.0]), radius=0.4)
    for task in (other, obstacle, tasks.Manipulability(ROBOT, "ee", 0.01, False, 1.0)):
        assert task.kind == tasks.TaskKind.Inequality
        task.update(ROBOT.core_data)
        assert np.all(task.error != 0.0)
        np.testing.assert_allclose(task.error, task.lower - task.value[: task.rows], rtol=0, atol=1e-15)
        for upper in (np.inf, 5.0):
            task.set_bounds(np.full(task.rows, -np.inf), np.full(task.rows, upper))
            task.update(ROBOT.core_data)
            np.testing.assert_array_equal(task.error, np.zeros(task.rows))
            assert np.all(task.velocity_lower == -np.inf)
