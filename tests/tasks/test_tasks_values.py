"""Task values, errors and velocity-level rows against independent formulas (scipy rotations, NumPy), the
eq 18 hysteresis, and typed errors on bad input."""

from __future__ import annotations

import numpy as np
import pytest
from fd_checker import random_zeta
from scipy.spatial.transform import Rotation

from aeroqp import models, tasks
from aeroqp.errors import BoundsError, ModelError, NonFiniteError, ShapeError, UnknownNameError


@pytest.fixture
def arcas():
    return models.load("arcas")


def _update(task, robot, zeta):
    robot.update(zeta)
    task.update(robot.core_data)


def test_end_effector_error_is_the_quaternion_of_Rd_RE_T(arcas):
    rng = np.random.default_rng(20)
    task = tasks.EndEffectorConfiguration(arcas, "ee", gain=2.5)
    for _ in range(50):
        zeta = random_zeta(arcas, rng)
        T_d = np.eye(4)
        T_d[:3, :3] = Rotation.random(random_state=rng).as_matrix()
        T_d[:3, 3] = rng.normal(size=3)
        twist = rng.normal(size=6)
        task.set_target(T_d, twist)
        _update(task, arcas, zeta)
        T = arcas.ee_pose(zeta)
        x, y, z, w = Rotation.from_matrix(T_d[:3, :3] @ T[:3, :3].T).as_quat()
        eps = np.sign(w) * np.array([x, y, z]) if w != 0 else np.array([x, y, z])
        np.testing.assert_allclose(task.error, np.concatenate([T_d[:3, 3] - T[:3, 3], eps]), atol=1e-12)
        qx, qy, qz, qw = Rotation.from_matrix(T[:3, :3]).as_quat()
        q_value = np.array(task.value[3:])
        assert np.isclose(abs(q_value @ [qw, qx, qy, qz]), 1.0)  # same rotation, up to the quaternion sign
        np.testing.assert_allclose(task.target_velocity, twist + 2.5 * task.error, atol=1e-12)
    task.set_target(arcas.ee_pose(zeta))
    _update(task, arcas, zeta)
    np.testing.assert_allclose(task.error, 0.0, atol=1e-12)


def test_vehicle_yaw_error_wraps(arcas):
    task = tasks.VehicleYaw(arcas, gain=1.0)
    task.set_reference([np.pi - 0.1])
    zeta = np.zeros(arcas.n_dof)
    zeta[3] = -np.pi + 0.1
    _update(task, arcas, zeta)
    np.testing.assert_allclose(task.error, [-0.2], atol=1e-12)
    np.testing.assert_array_equal(task.jacobian, np.eye(arcas.n_dof)[[3]])
    assert task.kind == tasks.TaskKind.Equality


def test_selection_tasks(arcas):
    zeta = np.arange(arcas.n_dof) * 0.1
    pos = tasks.VehiclePosition(arcas, gain=3.0)
    pos.set_reference([1.0, 2.0, 3.0])
    pos.set_feedforward([0.1, 0.0, 0.0])
    _update(pos, arcas, zeta)
    np.testing.assert_allclose(pos.error, [1.0, 1.9, 2.8])
    np.testing.assert_allclose(pos.target_velocity, [3.1, 5.7, 8.4])
    locks = tasks.JointLocks(arcas, [6, 9])
    arcas.update(zeta)
    locks.lock(arcas.core_data)
    np.testing.assert_allclose(locks.reference, zeta[[6, 9]])
    _update(locks, arcas, zeta + 0.5)
    np.testing.assert_allclose(locks.error, [-0.5, -0.5])
    posture = tasks.ArmPosture(arcas)
    assert posture.rows == arcas.n_arm and posture.indices == list(range(6, arcas.n_dof))


def test_joint_limits_bounds_and_hysteresis(arcas):
    alpha, delta, gain = 0.02, 0.1, 2.0
    task = tasks.JointLimits(arcas, alpha=alpha, delta=delta, gain=gain)
    assert task.kind == tasks.TaskKind.Inequality
    np.testing.assert_allclose(task.lower, arcas.lower + delta)
    np.testing.assert_allclose(task.upper, arcas.upper - delta)
    q_max = arcas.upper[0]
    zeta = np.zeros(arcas.n_dof)
    # seed 002 eq 18: inactive until q >= q_max - alpha, then active until q <= q_max - delta
    sequence = [(q_max - 0.05, 0), (q_max - 0.01, 1), (q_max - 0.05, 1), (q_max - 0.11, 0), (q_max - 0.05, 0)]
    for q, expected in sequence:
        zeta[6] = q
        _update(task, arcas, zeta)
        assert task.activation[0] == expected
        # seed 002 eq 17 on the active row
        assert task.error[0] == pytest.approx((q_max - delta - q) if expected else 0.0)
    zeta[7] = arcas.lower[1] + 0.01
    _update(task, arcas, zeta)
    assert task.activation[1] == -1
    task.reset_activation()
    assert not np.any(task.activation)
    q = zeta[6:]
    np.testing.assert_allclose(task.velocity_lower, gain * (arcas.lower + delta - q))
    np.testing.assert_allclose(task.velocity_upper, gain * (arcas.upper - delta - q))


def test_mechanical_joint_limits_value(arcas):
    task = tasks.MechanicalJointLimits(arcas)
    margin = np.deg2rad(5.0)  # seed 000 Sec. VI-B3
    np.testing.assert_allclose(task.soft_lower, arcas.lower + margin)
    rng = np.random.default_rng(21)
    n = arcas.n_arm
    for _ in range(50):
        zeta = random_zeta(arcas, rng, spread=1.2)
        _update(task, arcas, zeta)
        q = zeta[6:]
        lo, hi = arcas.lower + margin, arcas.upper - margin
        expected = np.sum(np.where(q <= lo, (lo - q) ** 2, 0.0) + np.where(q > hi, (hi - q) ** 2, 0.0)) / (2 * n)
        assert task.value[0] == pytest.approx(expected, abs=1e-15)
        assert task.error[0] == pytest.approx(-expected, abs=1e-15)


def test_inter_vehicle_distance_values(arcas):
    eq = tasks.InterVehicleDistance(arcas, 12, safety_distance=6.0)
    ineq = tasks.InterVehicleDistance(arcas, 12, safety_distance=6.0, kind=tasks.TaskKind.Inequality, gain=0.5)
    zeta = np.zeros(arcas.n_dof)
    zeta[:3] = [1.0, 2.0, 3.0]
    for t in (eq, ineq):
        t.set_other([4.0, 6.0, 3.0], [1.0, 0.0, 0.0])
        _update(t, arcas, zeta)
        assert t.value[0] == pytest.approx(25.0)
        np.testing.assert_allclose(t.jacobian[0, :3], 2 * np.array([-3.0, -4.0, 0.0]))
        assert t.drift[0] == pytest.approx(6.0)  # -J_i . v_other
    assert eq.error[0] == pytest.approx(36.0 - 25.0)  # seed 000: desired value d_safe^2
    assert ineq.velocity_lower[0] == pytest.approx(0.5 * (36.0 - 25.0) - 6.0)
    assert ineq.velocity_upper[0] == np.inf


def test_field_of_view_values(arcas):
    rng = np.random.default_rng(22)
    task = tasks.FieldOfView(arcas, "camera")
    for _ in range(30):
        zeta = random_zeta(arcas, rng)
        p_t = rng.normal(size=3) * 3
        task.set_target(p_t)
        _update(task, arcas, zeta)
        T = arcas.frame_pose(zeta, "camera")
        r = T[:3, :3].T @ (p_t - T[:3, 3])
        np.testing.assert_allclose(task.value, np.arcsin(r[:2] / np.linalg.norm(r)), atol=1e-12)
        assert task.index == pytest.approx(r[2] / np.linalg.norm(r))
    # pointing straight at the target: sigma = 0, I_FoV = 1 (seed 000 eq 20)
    T = arcas.frame_pose(zeta, "camera")
    task.set_target(T[:3, 3] + 2.0 * T[:3, 2])
    _update(task, arcas, zeta)
    np.testing.assert_allclose(task.value, 0.0, atol=1e-12)
    assert task.index == pytest.approx(1.0)


def test_obstacle_and_manipulability_values(arcas):
    zeta = np.linspace(0.1, 0.6, arcas.n_dof)
    obstacle = tasks.ObstacleSphere(arcas, "ee", radius=0.5, clearance=0.3)
    obstacle.set_obstacle([3.0, 0.0, 0.0], radius=0.5)
    _update(obstacle, arcas, zeta)
    p = arcas.ee_pose(zeta)[:3, 3]
    assert obstacle.value[0] == pytest.approx(np.linalg.norm(p - [3, 0, 0]) - 0.5)
    assert obstacle.lower[0] == 0.3 and obstacle.kind == tasks.TaskKind.Inequality
    mom = tasks.Manipulability(arcas, "ee", minimum=0.1)
    _update(mom, arcas, zeta)
    J_c, _ = arcas.jacobian_split(zeta)
    assert mom.value[0] == pytest.approx(np.sqrt(np.linalg.det(J_c @ J_c.T)))  # seed 002 eq 21
    mom3 = tasks.Manipulability(arcas, "ee", position_only=True)
    _update(mom3, arcas, zeta)
    assert mom3.value[0] == pytest.approx(np.sqrt(np.linalg.det(J_c[:3] @ J_c[:3].T)))


def test_jacobian_derivative_matches_finite_differences(arcas):
    from aeroqp import _core

    rng = np.random.default_rng(23)
    for _ in range(10):
        zeta = random_zeta(arcas, rng)
        J = arcas.jacobian(zeta)
        for k in range(arcas.n_dof):
            dz = np.zeros(arcas.n_dof)
            dz[k] = 1e-6
            fd = (arcas.jacobian(zeta + dz) - arcas.jacobian(zeta - dz)) / 2e-6
            np.testing.assert_allclose(_core.jacobian_derivative(J, k), fd, atol=1e-7)


def test_views_are_read_only_and_track_updates(arcas):
    task = tasks.VehiclePosition(arcas)
    view = task.value
    with pytest.raises(ValueError):
        view[0] = 1.0
    _update(task, arcas, np.full(arcas.n_dof, 0.25))
    np.testing.assert_allclose(view, 0.25)


def test_bad_inputs(arcas):
    with pytest.raises(UnknownNameError, match="nope"):
        tasks.EndEffectorConfiguration(arcas, "nope")
    with pytest.raises(UnknownNameError, match="frame"):
        tasks.FieldOfView(arcas, 99)
    with pytest.raises(BoundsError, match="gain"):
        tasks.VehiclePosition(arcas, gain=-1.0)
    task = tasks.VehiclePosition(arcas)
    with pytest.raises(BoundsError, match="gain"):
        task.gain = float("nan")
    with pytest.raises(ShapeError, match="reference"):
        task.set_reference([1.0, 2.0])
    with pytest.raises(NonFiniteError, match="reference"):
        task.set_reference([1.0, np.nan, 2.0])
    with pytest.raises(ShapeError, match="sigma_d_dot"):
        task.set_feedforward(np.zeros(4))
    with pytest.raises(BoundsError, match="lower > upper"):
        task.set_bounds([0, 0, 1], [0, 0, 0])
    with pytest.raises(ShapeError, match="indices"):
        tasks.JointLocks(arcas, [arcas.n_dof])
    with pytest.raises(BoundsError, match="alpha"):
        tasks.JointLimits(arcas, alpha=0.1, delta=0.05)
    with pytest.raises(BoundsError, match="safety_distance"):
        tasks.InterVehicleDistance(arcas, 12, safety_distance=0.0)
    with pytest.raises(ShapeError, match="n_dof_other"):
        tasks.InterVehicleDistance(arcas, 3, safety_distance=1.0)
    with pytest.raises(BoundsError, match="radius"):
        tasks.ObstacleSphere(arcas, "ee", radius=-1.0, clearance=0.1)
    ee = tasks.EndEffectorConfiguration(arcas)
    with pytest.raises(ModelError, match="T_world_desired"):
        ee.set_target(np.diag([2.0, 1.0, 1.0, 1.0]))
    fov = tasks.FieldOfView(arcas, "camera")
    zeta = np.zeros(arcas.n_dof)
    fov.set_target(arcas.frame_pose(zeta, "camera")[:3, 3])
    with pytest.raises(BoundsError, match="target"):
        fov.update(arcas.core_data)
    other = models.load("girona500")
    with pytest.raises(ShapeError, match="data"):
        task.update(other.core_data)
    with pytest.raises(ModelError, match="model"):
        tasks.VehiclePosition(object())
