"""Underwater plant (vehicle, arm, pipe contact, F/T sensor) against scipy ODEs, closed forms and Pinocchio."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp

from aeroqp import models
from aeroqp.errors import BoundsError, ShapeError, UnknownNameError
from aeroqp.force import feedforward_wrench
from aeroqp.planning.pipe_path import Pipe
from aeroqp.plants.underwater import (
    ArmParams,
    ContactParams,
    UnderwaterPlant,
    VehicleParams,
    body_rates,
    euler_rates,
    rotation_zyx,
)

GRAVITY = (0.0, 0.0, 9.81)  # NED
Q_TOOL_DOWN = np.array([0.0, -0.1, -1.47, 0.0])  # tool pointing (almost) straight down


@pytest.fixture(scope="module")
def robot():
    return models.load("girona500")


def _zeta(q=Q_TOOL_DOWN, roll=0.0):
    z = np.zeros(10)
    z[5] = roll
    z[6:] = q
    return z


def _far_pipe():
    return Pipe(center=[50.0, 0.0, 0.0], axis=[0, 1, 0], vertical=[0, 0, -1], radius=0.25, length=2.0)


def _pipe_under_tip(robot, zeta, depth):
    """Real pipe (axis along y) whose top lies ``depth`` above the tool tip."""
    tip = robot.ee_pose(zeta)[:3, 3]
    return Pipe(center=tip + [0.0, 0.0, 0.25 - depth], axis=[0, 1, 0], vertical=[0, 0, -1], radius=0.25, length=2.0)


def test_attitude_kinematics_match_rotation_derivative():
    rng = np.random.default_rng(2)
    for _ in range(5):
        yaw, pitch, roll = rng.uniform(-1.2, 1.2, 3)
        omega_body = rng.normal(size=3)
        rates = euler_rates(pitch, roll, omega_body)
        eps = 1e-7
        R0 = rotation_zyx(yaw, pitch, roll)
        R1 = rotation_zyx(yaw + eps * rates[0], pitch + eps * rates[1], roll + eps * rates[2])
        S = R0.T @ (R1 - R0) / eps  # skew(omega_body) for R_dot = R skew(omega_body)
        np.testing.assert_allclose([S[2, 1], S[0, 2], S[1, 0]], omega_body, atol=1e-5)
        np.testing.assert_allclose(body_rates(pitch, roll, rates), omega_body, atol=1e-12)
        np.testing.assert_allclose(R0, pin.rpy.rpyToMatrix(roll, pitch, yaw), atol=1e-12)


def test_passive_roll_is_stable_and_matches_the_ode(robot):
    vp = VehicleParams()
    plant = UnderwaterPlant(robot, _far_pipe(), _zeta(roll=0.15), GRAVITY, dt=0.002)
    times, rolls = [], []
    for _ in range(10):
        plant.step(np.zeros(6), np.zeros(4), duration=1.0)
        times.append(plant.time)
        rolls.append(plant.zeta[5])
    k_res = vp.weight * vp.metacentric_height

    def rhs(t, y):
        phi, p = y
        return [p, (-(vp.linear_damping[3] + vp.quadratic_damping[3] * abs(p)) * p - k_res * np.sin(phi)) / vp.mass[3]]

    ref = solve_ivp(rhs, (0.0, times[-1]), [0.15, 0.0], t_eval=times, rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(rolls, ref.y[0], atol=3e-3)
    assert abs(rolls[-1]) < 0.5 * 0.15  # decays
    np.testing.assert_allclose(plant.zeta[4], 0.0, atol=1e-9)  # no pitch coupling without pitch motion


def _surge_reference(vp, axis, u_ref, t_end):
    """Continuous closed loop of one velocity-controlled axis: PI + drag feed-forward, lagged thrust."""

    def drag(u):
        return (vp.linear_damping[axis] + vp.quadratic_damping[axis] * abs(u)) * u

    def rhs(t, y):
        u, integral, thrust = y
        cmd = vp.velocity_gain[axis] * (u_ref - u) + vp.velocity_integral_gain[axis] * integral + drag(u_ref)
        return [(thrust - drag(u)) / vp.mass[axis], u_ref - u, (cmd - thrust) / vp.thruster_time_constant[axis]]

    return solve_ivp(rhs, (0.0, t_end), [0.0, 0.0, 0.0], dense_output=True, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("axis", [0, 2])
def test_velocity_loop_matches_the_ode(robot, axis):
    vp = VehicleParams()
    plant = UnderwaterPlant(robot, _far_pipe(), _zeta(), GRAVITY, dt=0.002)
    ref = _surge_reference(vp, axis, 0.1, 8.0)
    nu_ref = np.zeros(6)
    nu_ref[axis] = 0.1
    for t in np.arange(0.5, 8.01, 0.5):
        plant.step(nu_ref, np.zeros(4), duration=0.5)
        np.testing.assert_allclose(plant.nu[axis], ref.sol(t)[0], atol=1e-3)


def test_heave_is_slower_than_surge(robot):
    vp = VehicleParams()

    def rise_time(axis):
        ref = _surge_reference(vp, axis, 0.1, 20.0)
        t = np.linspace(0.0, 20.0, 20001)
        return t[np.argmax(ref.sol(t)[0] >= 0.063)]

    assert rise_time(2) > 1.5 * rise_time(0)


def test_thrust_saturation_bounds_the_speed(robot):
    vp = VehicleParams()
    plant = UnderwaterPlant(robot, _far_pipe(), _zeta(), GRAVITY)
    plant.step(np.array([2.0, 0, 0, 0, 0, 0]), np.zeros(4), duration=60.0)
    d_l, d_q, f_max = vp.linear_damping[0], vp.quadratic_damping[0], vp.thrust_limit[0]
    u_max = (-d_l + np.sqrt(d_l**2 + 4 * d_q * f_max)) / (2 * d_q)  # d_l u + d_q u^2 = F_max
    np.testing.assert_allclose(plant.nu[0], u_max, rtol=1e-3)


def test_roll_and_pitch_commands_are_ignored(robot):
    plant = UnderwaterPlant(robot, _far_pipe(), _zeta(), GRAVITY)
    plant.step(np.array([0, 0, 0, 0.5, 0.5, 0]), np.zeros(4), duration=2.0)
    np.testing.assert_allclose(plant.zeta[:6], 0.0, atol=1e-12)


def test_arm_dead_band_speed_limit_and_stops(robot):
    arm = ArmParams(dead_band=0.02, time_constant=0.1, stop_margin=0.05)
    plant = UnderwaterPlant(robot, _far_pipe(), _zeta(q=np.zeros(4)), GRAVITY, arm=arm)
    plant.step(np.zeros(6), np.array([0.019, -0.019, 0.0, 0.0]), duration=2.0)
    np.testing.assert_array_equal(plant.zeta[6:], 0.0)  # inside the friction dead-band: no motion
    plant.step(np.zeros(6), np.array([0.05, 0.0, 0.0, 5.0]), duration=2.0)
    # first-order response from rest: q(t) = v (t - tau (1 - exp(-t / tau)))
    expected = 0.05 * (2.0 - 0.1 * (1 - np.exp(-20.0)))
    np.testing.assert_allclose(plant.zeta[6], expected, rtol=2e-3)
    np.testing.assert_allclose(plant.qdot[3], robot.velocity_limit[3], rtol=1e-6)  # speed limit
    plant.step(np.zeros(6), np.array([0.3, 0.0, 0.0, 0.0]), duration=10.0)
    np.testing.assert_allclose(plant.zeta[6], robot.upper[0] + 0.05)  # mechanical stop
    assert plant.qdot[0] == 0.0


def test_contact_force_and_sensor_wrench(robot):
    zeta = _zeta()
    contact = ContactParams(stiffness=2000.0, force_noise=0.0, torque_noise=0.0)
    pipe = _pipe_under_tip(robot, zeta, depth=0.004)
    plant = UnderwaterPlant(robot, pipe, zeta, GRAVITY, contact=contact, dt=1e-4)
    plant.step(np.zeros(6), np.zeros(4))
    np.testing.assert_allclose(plant.penetration, 0.004, rtol=1e-9)
    f_world = plant.contact_wrench_world[:3]
    np.testing.assert_allclose(f_world, [0.0, 0.0, -8.0], atol=1e-9)  # up, i.e. along the outward normal
    # reference: the tip force moved to the wrist sensor frame with Pinocchio
    T_ws = robot.frame_pose(plant.zeta, "wrist")
    T_we = robot.ee_pose(plant.zeta)
    f_tip = pin.Force(T_we[:3, :3].T @ f_world, np.zeros(3))
    ref = pin.SE3(np.linalg.inv(T_ws) @ T_we).act(f_tip)
    h = plant.sensor_reading()
    np.testing.assert_allclose(h[:3], ref.linear, atol=1e-9)
    np.testing.assert_allclose(h[3:], ref.angular, atol=1e-9)


def test_sensor_noise_statistics(robot):
    zeta = _zeta()
    plant = UnderwaterPlant(robot, _far_pipe(), zeta, GRAVITY, contact=ContactParams(force_noise=0.2), seed=4)
    samples = np.array([plant.sensor_reading() for _ in range(4000)])
    np.testing.assert_allclose(samples[:, :3].std(axis=0), 0.2, rtol=0.08)
    np.testing.assert_allclose(samples.mean(axis=0), 0.0, atol=0.02)


def test_feedforward_wrench_holds_static_contact(robot):
    """With eq 3's wrench on the thrusters the vehicle settles pressing 8 N, penetration = F / k."""
    zeta = _zeta()
    contact = ContactParams(force_noise=0.0, torque_noise=0.0)
    plant = UnderwaterPlant(robot, _pipe_under_tip(robot, zeta, depth=0.0), zeta, GRAVITY, contact=contact)
    mask = np.array([1, 1, 1, 0, 1, 1.0])  # no roll torque on GIRONA500
    for _ in range(600):
        R_wb = rotation_zyx(*plant.zeta[3:6])
        r_b = R_wb.T @ (robot.ee_pose(plant.zeta)[:3, 3] - plant.zeta[:3])
        ff = feedforward_wrench(R_wb, [0.0, 0.0, 8.0], r_b, mask=mask)
        plant.step(np.zeros(6), np.zeros(4), ff, duration=0.05)
    np.testing.assert_allclose(plant.penetration, 8.0 / contact.stiffness, rtol=0.03)
    np.testing.assert_allclose(-plant.contact_wrench_world[2], 8.0, rtol=0.03)
    assert abs(plant.zeta[4]) < 0.01  # the pitch torque of eq 3 cancels the contact moment


def test_bad_input(robot):
    with pytest.raises(UnknownNameError, match="sensor"):
        UnderwaterPlant(robot, _far_pipe(), _zeta(), GRAVITY, sensor_frame="sensor")
    with pytest.raises(ShapeError, match="zeta0"):
        UnderwaterPlant(robot, _far_pipe(), np.zeros(7), GRAVITY)
    with pytest.raises(BoundsError, match="stops"):
        UnderwaterPlant(robot, _far_pipe(), _zeta(q=[0, 0, 0, 4.0]), GRAVITY)
    with pytest.raises(BoundsError, match="mass"):
        VehicleParams(mass=np.zeros(6))
    plant = UnderwaterPlant(robot, _far_pipe(), _zeta(), GRAVITY)
    with pytest.raises(ShapeError, match="qdot_ref"):
        plant.step(np.zeros(6), np.zeros(3))
