"""Second-order low-pass derivative estimator (seed 003 eq 6) against the continuous-time ODE."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from aeroqp.control.filters import SecondOrderLowPass
from aeroqp.errors import BoundsError, ShapeError

TAU, TS = 0.045, 0.0121  # seed 003 eq 6 and Sec. V-C


def test_zoh_discretisation_is_exact_for_held_inputs():
    rng = np.random.default_rng(1)
    u = rng.normal(size=(40, 2))
    f = SecondOrderLowPass(TAU, TS, n=2)
    f.reset([0.0, 0.0])
    out = f.filter(u)
    for ch in range(2):
        s = np.zeros(2)
        for k in range(40):

            def rhs(_t, y, uk=u[k, ch]):
                return [y[1], (uk - y[0] - 2 * TAU * y[1]) / TAU**2]

            s_next = solve_ivp(rhs, (0.0, TS), s, rtol=1e-12, atol=1e-14, method="DOP853").y[:, -1]
            np.testing.assert_allclose(out[k, :, ch], [s[0], s[1], (s_next[1] - s[1]) / TS], atol=1e-8)
            s = s_next


def test_estimates_rates_of_noisy_sampled_positions_with_the_documented_delay():
    t = np.arange(0.0, 6.0, TS)
    w = np.pi
    q = 0.5 * np.sin(w * t)
    noisy = q + np.random.default_rng(2).normal(scale=3e-4, size=t.size)
    est = SecondOrderLowPass(TAU, TS).filter(noisy[:, None])[:, :, 0]
    keep = t > 1.0
    gain = 1.0 / (1.0 + (w * TAU) ** 2)  # |1 / (tau s + 1)^2| at s = j w
    truths = [q, 0.5 * w * np.cos(w * t), -0.5 * w**2 * np.sin(w * t)]
    delays = [2 * TAU + TS / 2, 2 * TAU + TS / 2, 2 * TAU]
    for order, (true, delay) in enumerate(zip(truths, delays, strict=True)):
        true_delayed = np.interp(t - delay, t, true) * gain
        rms_err = np.sqrt(np.mean((est[keep, order] - true_delayed[keep]) ** 2))
        assert rms_err < 0.05 * np.max(np.abs(true)), order


def test_starts_at_rest_on_the_first_sample_and_rejects_bad_input():
    f = SecondOrderLowPass(TAU, TS, n=3)
    out = f.filter(np.tile([1.0, -2.0, 0.5], (5, 1)))
    np.testing.assert_allclose(out[:, 0], np.tile([1.0, -2.0, 0.5], (5, 1)), atol=1e-15)
    np.testing.assert_allclose(out[:, 1:], 0.0, atol=1e-12)
    with pytest.raises(ShapeError, match="u"):
        f.filter(np.zeros((5, 2)))
    with pytest.raises(BoundsError, match="tau"):
        SecondOrderLowPass(-1.0, TS)
