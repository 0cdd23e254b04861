"""PID with back-calculation anti-windup: closed forms, clipping, saturation and recovery."""

import numpy as np
import pytest

from aeroqp.control.pid import PID
from aeroqp.errors import BoundsError, NonFiniteError, ShapeError

# seed 003 Sec. III-B gains and clip values
PAPER = dict(kp=2.38, ki=0.00477, kd=0.477, u_min=-1.0, u_max=1.0)


def test_unsaturated_output_is_the_discretised_parallel_form():
    pid = PID(kp=2.0, ki=3.0, kd=0.5, ts=0.01, u_min=-100, u_max=100, n=2)
    errors = np.array([[0.1, -0.2], [0.3, 0.1], [0.2, 0.0], [-0.1, 0.4]])
    integral = np.zeros(2)
    previous = None
    for e in errors:
        rate = np.zeros(2) if previous is None else (e - previous) / 0.01
        expected = 2.0 * e + integral + 0.5 * rate
        np.testing.assert_allclose(pid.update(e), expected, rtol=1e-14)
        integral += 0.01 * 3.0 * e
        previous = e
    np.testing.assert_allclose(pid.integral, integral, rtol=1e-14)
    # A supplied rate replaces the backward difference.
    pid.reset()
    np.testing.assert_allclose(pid.update([0.1, 0.1], error_rate=[2.0, -2.0]), [1.2, -0.8])


def test_paper_gains_clip_and_default_tracking_time():
    pid = PID(ts=0.0121, n=4, **PAPER)
    u = pid.update([2.0, -2.0, 0.1, 0.0])
    np.testing.assert_allclose(u, [1.0, -1.0, 0.238, 0.0])
    # Astrom-Hagglund tracking time T_t = sqrt(T_i T_d) = sqrt(Kd / Ki).
    np.testing.assert_allclose(pid.kb, 1.0 / np.sqrt(0.477 / 0.00477))


def _integrator_step_response(kb):
    """Position loop around a saturating integrator plant y' = u, reference step 1 -> overshoot and settling."""
    ts = 0.01
    pid = PID(kp=1.0, ki=2.0, kd=0.0, ts=ts, u_min=-0.2, u_max=0.2, kb=kb)
    y, ys, integrals = 0.0, [], []
    for _ in range(3000):
        u = pid.update(1.0 - y)[0]
        y += ts * u
        ys.append(y)
        integrals.append(pid.integral[0])
    ys = np.array(ys)
    settled = np.nonzero(np.abs(ys - 1.0) > 0.02)[0][-1] * ts
    return ys.max() - 1.0, settled, np.max(integrals)


def test_back_calculation_limits_windup_and_speeds_recovery():
    overshoot_aw, settle_aw, i_max_aw = _integrator_step_response(kb=None)
    overshoot_raw, settle_raw, i_max_raw = _integrator_step_response(kb=0.0)
    # Without anti-windup the integral grows during the 5 s saturation and the output overshoots by far.
    assert i_max_raw > 5 * i_max_aw
    assert overshoot_raw > 0.5 and overshoot_aw < 0.25
    assert settle_aw < 0.5 * settle_raw


def test_back_calculation_bounds_the_integral_under_sustained_saturation():
    ts, e = 0.01, 5.0
    pid = PID(kp=1.0, ki=0.5, kd=0.0, ts=ts, kb=4.0)
    for _ in range(5000):
        u = pid.update(e)
    assert u[0] == 1.0
    # Fixed point of I' = Ki e + Kb (u_max - Kp e - I): I = u_max - Kp e + Ki e / Kb.
    assert pid.integral[0] == pytest.approx(1.0 - 5.0 + 0.5 * 5.0 / 4.0, rel=1e-9)
    # Recovery: the output leaves the limit on the first step after the error changes sign.
    assert pid.update(-0.3)[0] < 1.0


def test_bad_arguments_raise():
    with pytest.raises(BoundsError, match="ts"):
        PID(1.0, 0.0, 0.0, ts=0.0)
    with pytest.raises(BoundsError, match="u_min"):
        PID(1.0, 0.0, 0.0, ts=0.01, u_min=1.0, u_max=-1.0)
    with pytest.raises(ShapeError, match="kp"):
        PID([1.0, 2.0, 3.0], 0.0, 0.0, ts=0.01, n=2)
    pid = PID(1.0, 0.0, 0.0, ts=0.01, n=2)
    with pytest.raises(ShapeError, match="error"):
        pid.update([0.0, 0.0, 0.0])
    with pytest.raises(NonFiniteError, match="error"):
        pid.update([np.nan, 0.0])
