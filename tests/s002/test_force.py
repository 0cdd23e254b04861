"""Admittance (seed 002 eq 1-2) and feed-forward wrench (eq 3) against closed forms, scipy and Pinocchio."""

import numpy as np
import pinocchio as pin
import pytest
from scipy.integrate import solve_ivp
from scipy.spatial.transform import Rotation

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError
from aeroqp.force import AdmittanceModel, AdmittanceParams, feedforward_wrench


def _params(**kw):
    base = dict(
        mass=[2.0, 2.0, 3.0, 0.5, 0.5, 0.4],
        damping=[10.0, 12.0, 20.0, 2.0, 1.5, 3.0],
        stiffness=[100.0, 80.0, 150.0, 10.0, 8.0, 12.0],
    )
    base.update(kw)
    return AdmittanceParams(**base)


def test_step_response_matches_closed_form_underdamped():
    p = _params()
    adm = AdmittanceModel(p)
    h = np.array([3.0, -2.0, 5.0, 0.4, -0.3, 0.2])
    dt, n = 0.02, 150
    for _ in range(n):
        adm.step(h, np.zeros(6), dt)
    t = n * dt
    # closed-form step response of m x'' + d x' + k x = h from rest, underdamped axes
    wn = np.sqrt(p.stiffness / p.mass)
    zeta = p.damping / (2.0 * np.sqrt(p.stiffness * p.mass))
    assert np.all(zeta < 1.0)
    wd = wn * np.sqrt(1.0 - zeta**2)
    x_ss = h / p.stiffness
    osc = np.cos(wd * t) + zeta / np.sqrt(1.0 - zeta**2) * np.sin(wd * t)
    x = x_ss * (1.0 - np.exp(-zeta * wn * t) * osc)
    np.testing.assert_allclose(adm.offset, x, rtol=1e-9, atol=1e-12)


def test_piecewise_constant_wrench_matches_scipy_ode():
    # under-, critically and over-damped axes
    p = _params(damping=[10.0, 2.0 * np.sqrt(160.0), 60.0, 0.0, 1.5, 30.0])
    adm = AdmittanceModel(p)
    rng = np.random.default_rng(3)
    dt, n = 0.05, 60
    inputs = rng.normal(size=(n, 6))
    for h in inputs:
        adm.step(h, np.zeros(6), dt)

    def rhs(t, y):
        h = inputs[min(int(t / dt), n - 1)]
        x, v = y[:6], y[6:]
        return np.concatenate([v, (h - p.damping * v - p.stiffness * x) / p.mass])

    y = np.zeros(12)
    for k in range(n):  # integrate interval by interval so the solver never straddles an input jump
        y = solve_ivp(rhs, (k * dt, (k + 1) * dt), y, rtol=1e-11, atol=1e-13).y[:, -1]
    np.testing.assert_allclose(adm.offset, y[:6], atol=1e-9)
    np.testing.assert_allclose(adm.rate, y[6:], atol=1e-8)


def test_adaptive_stiffness_reaches_desired_force_like_the_ode():
    """Admittance pushing on a spring wall: eq 2 drives the contact force to the desired value."""
    k_env, depth, h_des = 3000.0, 0.02, 8.0  # wall 2 cm beyond the stiff frame, along +z of {E_d}
    gain = np.zeros(6)
    gain[2] = 40.0
    p = _params(stiffness_gain=gain)
    adm = AdmittanceModel(p)
    h_d = np.zeros(6)
    h_d[2] = -h_des  # the wall pushes the end-effector back along -z

    # with z of {E_d} pointing into the wall, the stiff frame is 'depth' inside it; the compliant frame
    # yields backwards (negative offset); penetration = depth + offset_z
    def force(offset_z):
        return -k_env * max(depth + offset_z, 0.0)

    dt, n = 0.001, 20000
    fz = []
    for _ in range(n):
        h = np.zeros(6)
        h[2] = force(adm.offset[2])
        fz.append(h[2])
        adm.step(h, h_d, dt)

    def rhs(t, y):
        x, v, k = y
        f = force(x)
        return [v, (f - p.damping[2] * v - k * x) / p.mass[2], gain[2] * (-1.0) * (h_d[2] - f)]

    sol = solve_ivp(rhs, (0.0, n * dt), [0.0, 0.0, p.stiffness[2]], rtol=1e-9, atol=1e-11, max_step=1e-3)
    assert abs(fz[-1] + h_des) < 0.05  # converged on the desired 8 N
    np.testing.assert_allclose(adm.stiffness[2], sol.y[2, -1], rtol=2e-2)
    np.testing.assert_allclose(adm.offset[2], sol.y[0, -1], rtol=2e-2)
    # the other axes never adapt (zero gain) and stay at rest
    np.testing.assert_array_equal(adm.stiffness[[0, 1, 3, 4, 5]], p.stiffness[[0, 1, 3, 4, 5]])


def test_stiffness_stays_within_bounds():
    gain = np.full(6, 1e4)
    p = _params(stiffness_gain=gain, stiffness_min=np.full(6, 5.0), stiffness_max=np.full(6, 200.0))
    adm = AdmittanceModel(p)
    for _ in range(100):
        adm.step(np.full(6, 50.0), np.zeros(6), 0.01)  # more force than desired: the spring softens
    np.testing.assert_array_equal(adm.stiffness, 5.0)
    for _ in range(100):
        adm.step(np.zeros(6), np.full(6, 50.0), 0.01)  # less force than desired: the spring stiffens
    np.testing.assert_array_equal(adm.stiffness, 200.0)
    adm.step(np.zeros(6), np.full(6, -50.0), 0.01, adapt=False)  # held
    np.testing.assert_array_equal(adm.stiffness, 200.0)


def test_compliant_pose_and_twist():
    adm = AdmittanceModel(_params())
    adm.offset = np.array([0.01, -0.02, 0.03, 0.1, -0.05, 0.2])
    adm.rate = np.array([0.1, 0.2, -0.1, 0.0, 0.0, 0.0])
    T = np.eye(4)
    T[:3, :3] = Rotation.from_euler("z", 0.7).as_matrix()
    T[:3, 3] = [1.0, 2.0, 3.0]
    Tc = adm.compliant_pose(T)
    np.testing.assert_allclose(Tc[:3, 3], T[:3, 3] + T[:3, :3] @ adm.offset[:3])
    R_rel = T[:3, :3].T @ Tc[:3, :3]
    rpy = Rotation.from_matrix(R_rel).as_euler("xyz", degrees=False)  # extrinsic xyz == intrinsic ZYX
    np.testing.assert_allclose(rpy, adm.offset[3:], atol=1e-12)
    # twist: finite difference of the compliant position with the stiff frame moving and rotating
    v, w = np.array([0.1, 0.0, 0.05]), np.array([0.0, 0.0, 0.3])
    tw = adm.compliant_twist(T[:3, :3], np.concatenate([v, w]))
    eps = 1e-6
    T2 = np.eye(4)
    T2[:3, :3] = Rotation.from_rotvec(w * eps).as_matrix() @ T[:3, :3]
    T2[:3, 3] = T[:3, 3] + v * eps
    p2 = T2[:3, 3] + T2[:3, :3] @ (adm.offset[:3] + adm.rate[:3] * eps)
    np.testing.assert_allclose(tw[:3], (p2 - Tc[:3, 3]) / eps, atol=1e-6)


def test_bad_input_raises_typed_errors():
    with pytest.raises(BoundsError, match="mass"):
        _params(mass=[0.0, 1, 1, 1, 1, 1])
    with pytest.raises(ShapeError, match="damping"):
        _params(damping=[1.0, 2.0])
    with pytest.raises(BoundsError, match="stiffness"):
        _params(stiffness=[-1.0, 1, 1, 1, 1, 1])
    adm = AdmittanceModel(_params())
    with pytest.raises(NonFiniteError, match="h_ee"):
        adm.step([np.nan, 0, 0, 0, 0, 0], np.zeros(6), 0.01)
    with pytest.raises(BoundsError, match="dt"):
        adm.step(np.zeros(6), np.zeros(6), 0.0)
    with pytest.raises(BoundsError, match="T_world_ed"):
        adm.compliant_pose(np.diag([2.0, 1.0, 1.0, 1.0]))


def test_feedforward_matches_pinocchio_force_transport():
    rng = np.random.default_rng(7)
    for _ in range(5):
        R = Rotation.random(random_state=rng).as_matrix()
        f_world = rng.normal(size=3) * 8.0
        r_body = rng.normal(size=3)
        h = feedforward_wrench(R, f_world, r_body)
        # reference: the force acting at the end-effector, expressed in {B} and moved to the body origin
        f_body = pin.Force(R.T @ f_world, np.zeros(3))
        ref = pin.SE3(np.eye(3), r_body).act(f_body)
        np.testing.assert_allclose(h[:3], ref.linear, atol=1e-12)
        np.testing.assert_allclose(h[3:], ref.angular, atol=1e-12)


def test_feedforward_fraction_and_mask():
    R = Rotation.from_euler("ZYX", [0.3, 0.1, -0.1]).as_matrix()
    full = feedforward_wrench(R, [0.0, 0.0, -8.0], [0.9, 0.0, 0.3])
    mask = np.array([1, 1, 1, 0, 1, 1.0])
    part = feedforward_wrench(R, [0.0, 0.0, -8.0], [0.9, 0.0, 0.3], fraction=0.4, mask=mask)
    np.testing.assert_allclose(part, 0.4 * mask * full)
    assert part[3] == 0.0 and full[3] != 0.0
    with pytest.raises(BoundsError, match="fraction"):
        feedforward_wrench(R, [0, 0, 1.0], [0, 0, 0], fraction=1.5)
    with pytest.raises(BoundsError, match="R_world_body"):
        feedforward_wrench(np.eye(3) * 2.0, [0, 0, 1.0], [0, 0, 0])
