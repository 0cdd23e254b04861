"""CARMA plant: ABA-based dynamics with rotor inertia against a CRBA solve, motors, friction, sensors."""

import numpy as np
import pinocchio as pin
import pytest

from aeroqp.dynamics.planar_rnea import PlanarArm
from aeroqp.errors import BoundsError, ShapeError
from aeroqp.models import carma
from aeroqp.plants.carma import CarmaPlant, CarmaPlantParameters

TS = 0.0121


def test_accelerations_match_a_crba_solve_in_absolute_coordinates():
    plant = CarmaPlant(TS)
    model, data = plant.model, plant.model.createData()
    d = carma.Q_FROM_THETA
    j_r = plant.params.rotor_inertia_kgm2
    rng = np.random.default_rng(21)
    for _ in range(50):
        theta, theta_dot, tau = rng.uniform(-1.5, 1.5, 4), rng.normal(size=4) * 3, rng.normal(size=4) * 0.3
        q, v = d @ theta, d @ theta_dot
        M_q = pin.crba(model, data, q)
        M_q = np.triu(M_q) + np.triu(M_q, 1).T
        h_q = pin.nonLinearEffects(model, data, q, v)
        M_theta = d.T @ M_q @ d + j_r * np.eye(4)
        expected = np.linalg.solve(M_theta, tau - d.T @ h_q)
        acc, g_inv = plant.accelerations(theta, theta_dot, tau)
        np.testing.assert_allclose(acc, expected, rtol=1e-10, atol=1e-10)
        np.testing.assert_allclose(g_inv, np.linalg.inv(M_theta), rtol=1e-10, atol=1e-8)


def test_motor_torque_line_between_stall_and_no_load():
    plant = CarmaPlant(TS)
    p = plant.params
    np.testing.assert_allclose(plant.motor_torque(np.ones(4), np.zeros(4)), p.stall_torque_nm)
    np.testing.assert_allclose(plant.motor_torque(np.ones(4), np.full(4, p.no_load_speed_rad_s)), 0.0,
                               atol=1e-15)


def test_static_friction_holds_below_breakaway_and_releases_above():
    params = CarmaPlantParameters(gravity_m_s2=0.0)
    theta0 = np.array([0.4, -0.2, 0.3, 0.1])
    below = params.static_friction_nm / params.stall_torque_nm * 0.95
    plant = CarmaPlant(TS, params=params, theta0=theta0)
    for _ in range(20):
        plant.step(np.full(4, below))
    np.testing.assert_array_equal(plant.theta, theta0)  # exactly at rest
    np.testing.assert_array_equal(plant.theta_dot, 0.0)
    above = params.static_friction_nm / params.stall_torque_nm * 1.5
    plant.step(np.array([above, 0.0, 0.0, 0.0]))
    assert plant.theta[0] > theta0[0] and plant.theta_dot[0] > 0.0
    # The others are pulled by the coupling but friction keeps them stuck.
    np.testing.assert_array_equal(plant.theta[1:], theta0[1:])


def test_frictionless_arm_released_under_gravity_swings_down_and_log_is_consistent():
    params = CarmaPlantParameters(static_friction_nm=0.0, coulomb_friction_nm=0.0, viscous_friction_nms=0.0)
    plant = CarmaPlant(TS, substeps=11, params=params, theta0=np.full(4, 0.5))
    log = np.empty((11, 3, 4))
    plant.step(np.zeros(4), log=log)
    # Gravity along +x_0 pulls every link towards theta = 0 (hanging down).
    assert np.all(log[0, 2] < 0.0)
    # Semi-implicit Euler: theta_dot(i+1) = theta_dot(i) + dt theta_ddot(i), theta(i+1) = theta(i) + dt theta_dot(i+1)
    np.testing.assert_allclose(log[1:, 1], log[:-1, 1] + plant.dt * log[:-1, 2], atol=1e-14)
    np.testing.assert_allclose(log[1:, 0], log[:-1, 0] + plant.dt * log[1:, 1], atol=1e-14)


def test_true_wrench_equals_the_planar_recursion_and_sensors_quantise():
    plant = CarmaPlant(TS, seed=4, theta0=np.array([0.1, 0.2, -0.3, 0.4]))
    x = np.random.default_rng(3).normal(size=(3, 6, 4))
    np.testing.assert_allclose(plant.base_wrench(*x), PlanarArm.carma().base_wrench(*x), atol=1e-12)
    readings = np.array([plant.read_potentiometers() for _ in range(4000)])
    lsb = plant.params.pot_range_rad / (plant.params.adc_counts - 1)
    np.testing.assert_allclose(readings / lsb, np.round(readings / lsb), atol=1e-9)
    assert np.std(readings - plant.theta, axis=0) == pytest.approx(
        np.full(4, np.hypot(plant.params.pot_noise_rad, lsb / np.sqrt(12))), rel=0.1)


def test_bad_plant_arguments_raise():
    with pytest.raises(BoundsError, match="coulomb_friction_nm"):
        CarmaPlantParameters(static_friction_nm=0.01, coulomb_friction_nm=0.02)
    with pytest.raises(BoundsError, match="substeps"):
        CarmaPlant(TS, substeps=0)
    plant = CarmaPlant(TS)
    with pytest.raises(ShapeError, match="u"):
        plant.step(np.zeros(3))
    with pytest.raises(ShapeError, match="log"):
        plant.step(np.zeros(4), log=np.empty((2, 3, 4)))
