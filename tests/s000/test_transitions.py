"""Smooth transitions: the velocity scaling filter of seed 000 eq 18-19 and the activation blend."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aeroqp.behaviors import ActivationBlend, VelocityScalingFilter, quintic_activation
from aeroqp.errors import BoundsError, NonFiniteError, ShapeError


def test_unsaturated_filter_reproduces_the_nominal_profile():
    dt = 0.02
    f = VelocityScalingFilter(2, dt, accel_limit=10.0, gain_av=5.0)
    t = np.arange(0.0, 5.0, dt)
    nominal = np.stack([0.3 * np.sin(0.8 * t), 0.1 * t], axis=1)
    f.reset(nominal[0])
    out = np.array([f.step(v) for v in nominal])
    assert np.max(np.abs(out - nominal)) < 1e-12
    assert f.gamma == pytest.approx(1.0)


def test_step_response_matches_the_closed_form_of_the_discrete_saturated_law():
    """gamma frozen (alpha_gamma tiny): ramp at the limit, then geometric convergence at rate (1 - A_v dt)."""
    dt, a_max, gain, V = 0.01, 1.0, 4.0, 0.8
    f = VelocityScalingFilter(1, dt, accel_limit=a_max, gain_av=gain, alpha_gamma=1e-12)
    f.reset(np.zeros(1))
    f.step(np.zeros(1))
    out = [float(f.step(np.array([V]))[0])]  # the jump: nominal acceleration V / dt saturates
    out += [float(f.step(np.array([V]))[0]) for _ in range(300)]
    expected, v = [], 0.0
    for k in range(len(out)):
        raw = (V / dt if k == 0 else 0.0) + gain * ((0.0 if k == 0 else V) - v)
        v += dt * float(np.clip(raw, -a_max, a_max))
        expected.append(v)
    np.testing.assert_allclose(out, expected, atol=1e-9)
    # the closed form: a ramp at a_max until the linear zone, then (1 - A_v dt)^k decay of the error
    k_lin = next(k for k in range(1, len(out)) if gain * (V - out[k - 1]) < a_max)
    assert out[k_lin - 1] == pytest.approx(k_lin * a_max * dt, abs=1e-12)
    err = V - out[k_lin - 1]
    for j in range(20):
        assert V - out[k_lin + j] == pytest.approx(err * (1.0 - gain * dt) ** (j + 1), abs=1e-12)


def test_adaptive_gamma_slows_the_nominal_profile_then_recovers():
    dt = 0.02
    limit = np.array([0.5, 0.5])
    f = VelocityScalingFilter(2, dt, accel_limit=limit, gain_av=3.0, alpha_gamma=1.0, alpha_f=2.0)
    f.reset(np.zeros(2))
    gammas, accels, vels = [], [], [np.zeros(2)]
    for k in range(800):
        nominal = np.array([1.0, -0.6]) if 10 <= k < 400 else np.zeros(2)
        vels.append(f.step(nominal))
        gammas.append(f.gamma)
        accels.append(f.acceleration.copy())
    gammas, accels, vels = np.array(gammas), np.array(accels), np.array(vels)
    assert np.all(np.abs(accels) <= limit + 1e-12)
    assert np.all(np.abs(np.diff(vels, axis=0)) <= limit * dt + 1e-12)  # continuous velocity
    assert np.all((gammas > 0.0) & (gammas <= 1.0))
    assert gammas[10:120].min() < 0.9  # slowed down while the acceleration saturates
    assert gammas[399] > 0.999  # recovered on the steady nominal profile
    np.testing.assert_allclose(vels[400], gammas[399] * np.array([1.0, -0.6]), atol=2e-3)


def test_filter_matches_a_fine_ode_integration():
    """The discrete filter converges to the continuous law eq 18-19 integrated by scipy."""
    a_max, gain, ag, af, omega, amp = 0.4, 3.0, 0.7, 1.5, 1.2, 0.6

    def nominal(t):
        return amp * np.sin(omega * t), amp * omega * np.cos(omega * t)

    def rhs(t, y):
        v, x_f = y
        gamma = 1.0 + ag * x_f
        nv, na = nominal(t)
        acc = np.clip(gamma * na + gain * (gamma * nv - v), -a_max, a_max)
        if gamma * abs(nv) >= abs(v):
            dx = (-af * x_f + 1.0) * abs(v) - gamma * abs(nv)
        else:
            dx = -af * x_f * abs(v)
        return [acc, dx]

    T = 4.0
    ref = solve_ivp(rhs, (0.0, T), [0.0, 0.0], max_step=5e-4, rtol=1e-9, atol=1e-12, dense_output=True)
    dt = 1e-3
    f = VelocityScalingFilter(1, dt, a_max, gain, alpha_gamma=ag, alpha_f=af)
    f.reset(np.zeros(1))
    ts = np.arange(0.0, T, dt)
    errs = []
    for t in ts:
        v = f.step(np.array([nominal(t)[0]]))
        errs.append(abs(v[0] - ref.sol(t + dt)[0]))
    assert max(errs) < 5e-3
    gamma_ref = 1.0 + ag * ref.sol(ts)[1]
    assert gamma_ref.min() < 0.9  # the saturation and the adaptive law were exercised
    assert abs(f.gamma - (1.0 + ag * ref.sol(T)[1])) < 5e-3


def test_quintic_activation_and_blend():
    for s in np.linspace(0.01, 0.99, 25):
        h, dh, ddh = quintic_activation(s)
        eps = 1e-6
        assert dh == pytest.approx((quintic_activation(s + eps)[0] - quintic_activation(s - eps)[0]) / (2 * eps),
                                   abs=1e-7)
        assert ddh == pytest.approx((quintic_activation(s + eps)[1] - quintic_activation(s - eps)[1]) / (2 * eps),
                                    abs=1e-5)
    assert quintic_activation(0.0) == (0.0, 0.0, 0.0) and quintic_activation(1.0) == (1.0, 0.0, 0.0)
    assert quintic_activation(0.5)[0] == pytest.approx(0.5)
    blend = ActivationBlend(0.5)
    assert not blend.active(0.0)
    blend.start(2.0, "FoV+MJL")
    old, new = np.array([1.0, 0.0]), np.array([0.0, 2.0])
    np.testing.assert_allclose(blend.blend(2.0, old, new), old)
    np.testing.assert_allclose(blend.blend(2.25, old, new), 0.5 * (old + new))
    np.testing.assert_allclose(blend.blend(2.5, old, new), new)
    assert blend.active(2.3) and not blend.active(2.5)
    ts = np.linspace(1.9, 2.6, 701)
    out = np.array([blend.blend(t, old, new) for t in ts])
    assert np.max(np.abs(np.diff(out, axis=0))) < 0.01  # continuous: no jump at either end


def test_bad_input():
    with pytest.raises(BoundsError):
        VelocityScalingFilter(2, 0.0, 1.0, 1.0)
    with pytest.raises(BoundsError):
        VelocityScalingFilter(2, 0.02, [1.0, -1.0], 1.0)
    with pytest.raises(ShapeError):
        VelocityScalingFilter(2, 0.02, [1.0, 1.0, 1.0], 1.0)
    f = VelocityScalingFilter(2, 0.02, 1.0, 1.0)
    with pytest.raises(ShapeError):
        f.step(np.zeros(3))
    with pytest.raises(NonFiniteError):
        f.step(np.array([np.nan, 0.0]))
    with pytest.raises(BoundsError):
        ActivationBlend(0.0)
    with pytest.raises(ShapeError):
        ActivationBlend(1.0).blend(0.0, np.zeros(2), np.zeros(3))
