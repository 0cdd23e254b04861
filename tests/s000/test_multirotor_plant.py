"""Multirotor plant: under-actuation (roll/pitch follow the horizontal acceleration), velocity tracking, arm
joint limits, wind statistics."""

import numpy as np
import pytest

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.plants.multirotor import (
    GRAVITY_MPS2,
    MultirotorParams,
    MultirotorPlant,
    WindGust,
    attitude_from_thrust,
    body_z_axis,
)

N_ARM = 3
LIMITS = (-np.ones(N_ARM), np.ones(N_ARM), 0.5 * np.ones(N_ARM))


def _plant(yaw=0.0, **kw):
    return MultirotorPlant(np.r_[0.0, 0.0, 1.5, yaw, 0.0, 0.0, np.zeros(N_ARM)], *LIMITS, **kw)


def test_attitude_from_thrust_inverts_the_body_z_axis():
    from scipy.spatial.transform import Rotation

    rng = np.random.default_rng(1)
    for _ in range(100):
        yaw, pitch, roll = rng.uniform(-3, 3), rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)
        z = np.array(body_z_axis(yaw, pitch, roll))
        np.testing.assert_allclose(z, Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()[:, 2], atol=1e-12)
        np.testing.assert_allclose(attitude_from_thrust(tuple(3.7 * z), yaw), (pitch, roll), atol=1e-10)


def test_hover_is_an_equilibrium():
    plant = _plant(yaw=0.4)
    zeta0 = plant.zeta.copy()
    plant.command(np.zeros(4 + N_ARM))
    plant.advance(5.0)
    np.testing.assert_allclose(plant.zeta, zeta0, atol=1e-9)


def test_roll_and_pitch_follow_the_commanded_horizontal_acceleration():
    """Roll and pitch are never commanded: the tilt they take is what accelerates the vehicle horizontally."""
    for yaw in (0.0, 0.7):
        plant = _plant(yaw=yaw)
        plant.command(np.r_[0.5, 0.0, 0.0, 0.0, np.zeros(N_ARM)])
        P, dt = plant.params, plant.dt_s
        tilts, rates = [], []
        for _ in range(1000):
            v0 = plant.v.copy()
            plant.advance(dt)
            a = (plant.v - v0) / dt
            z = np.array(body_z_axis(plant.yaw, plant.pitch, plant.roll))
            # the thrust balances gravity, drag and the vertical acceleration; its tilt gives the horizontal part
            drag = P.drag_ns_per_m * v0 / P.mass_kg
            a_xy = (GRAVITY_MPS2 + a[2] + drag[2]) * z[:2] / z[2] - drag[:2]
            np.testing.assert_allclose(a[:2], a_xy, atol=1e-9)
            heading_x = np.array([np.cos(yaw), np.sin(yaw)])
            tilts.append(z[:2] @ heading_x)
            rates.append(np.abs(plant.zeta_u_dot).max())
        assert max(tilts) > 0.02 and tilts[-1] < max(tilts) / 2  # tilt forward to accelerate, then relax
        assert max(rates) > 0.05  # the non-actuated rates are measured
        plant.advance(18.0)
        np.testing.assert_allclose(plant.v, [0.5, 0.0, 0.0], atol=2e-3)
        # steady flight: the tilt balances the drag at 0.5 m/s, tan(tilt) = drag v / (m g)
        tilt = np.arctan(P.drag_ns_per_m * 0.5 / (P.mass_kg * GRAVITY_MPS2))
        z = np.array(body_z_axis(plant.yaw, plant.pitch, plant.roll))
        assert np.arctan2(np.hypot(z[0], z[1]), z[2]) == pytest.approx(tilt, abs=2e-3)


def test_position_reference_is_the_integral_of_the_velocity_command():
    plant = _plant()
    cmd = np.r_[0.2, -0.1, 0.05, 0.1, np.zeros(N_ARM)]
    plant.command(cmd)
    plant.advance(10.0)
    plant.command(np.zeros(4 + N_ARM))
    plant.advance(15.0)
    np.testing.assert_allclose(plant.p, [2.0, -1.0, 2.0], atol=5e-3)
    assert plant.yaw == pytest.approx(1.0, abs=1e-3)


def test_arm_joints_respect_speed_and_mechanical_limits():
    plant = _plant()
    plant.command(np.r_[0.0, 0.0, 0.0, 0.0, 5.0, -0.2, 0.0])
    q_dots = []
    for _ in range(300):
        plant.advance(0.02)
        q_dots.append(plant.q_dot.copy())
    assert np.max(np.abs(q_dots)) <= 0.5 + 1e-12
    assert plant.q[0] == pytest.approx(1.0) and plant.q_dot[0] == 0.0  # on the upper limit
    assert plant.q[1] == pytest.approx(-1.0)
    assert plant.q[2] == 0.0


def test_wind_gust_statistics_and_rejection():
    rng = np.random.default_rng(7)
    wind = WindGust(np.array([1.0, 0.0, 0.0]), sigma_mps=0.8, tau_s=0.5, rng=rng)
    samples = wind.sample(0.01, 40000)
    np.testing.assert_allclose(samples.mean(axis=0), [1.0, 0.0, 0.0], atol=0.08)
    np.testing.assert_allclose(samples.std(axis=0), 0.8, rtol=0.08)
    lag = round(0.5 / 0.01)
    corr = np.corrcoef(samples[:-lag, 1], samples[lag:, 1])[0, 1]
    assert corr == pytest.approx(np.exp(-1.0), abs=0.08)
    plant = _plant(wind=WindGust(np.array([1.0, 0.0, 0.0]), 0.5, 1.0, np.random.default_rng(3)))
    plant.command(np.zeros(4 + N_ARM))
    drift = []
    for _ in range(1000):
        plant.advance(0.02)
        drift.append(np.linalg.norm(plant.p - [0.0, 0.0, 1.5]))
    assert max(drift) < 0.2 and np.mean(drift[-250:]) < 0.08  # the integral removes the mean wind push


def test_bad_input():
    plant = _plant()
    with pytest.raises(ShapeError):
        plant.command(np.zeros(6 + N_ARM))  # roll and pitch cannot be commanded
    with pytest.raises(ShapeError):
        MultirotorPlant(np.zeros(4), *LIMITS)
    with pytest.raises(BoundsError):
        MultirotorPlant(np.r_[np.zeros(6), 2.0, 0.0, 0.0], *LIMITS)
    with pytest.raises(BoundsError):
        MultirotorPlant(np.zeros(6 + N_ARM), np.ones(N_ARM), -np.ones(N_ARM), np.ones(N_ARM))
    with pytest.raises(BoundsError):
        plant.advance(-1.0)
    with pytest.raises(BoundsError):
        WindGust(np.zeros(3), -1.0, 1.0, np.random.default_rng(0))
    assert MultirotorParams().mass_kg == pytest.approx(8.2)


def test_joint_lag_matches_a_fine_integration():
    """The exact first-order lag over one kinematic period equals a fine Euler integration of it."""
    plant = _plant()
    tau = plant.params.joint_tau_s
    cmd = np.array([0.3, -0.45, 0.1])
    plant.command(np.r_[np.zeros(4), cmd])
    plant.advance(0.02)
    q, q_dot = np.zeros(N_ARM), np.zeros(N_ARM)
    h = 1e-6
    for _ in range(int(0.02 / h)):
        q_dot += h / tau * (cmd - q_dot)
        q += h * q_dot
    np.testing.assert_allclose(plant.q_dot, q_dot, atol=1e-5)
    np.testing.assert_allclose(plant.q, q, atol=1e-6)
