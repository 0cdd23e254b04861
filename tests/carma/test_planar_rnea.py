"""aeroqp's planar RNEA (seed 003 eq 1) against Pinocchio's RNEA on the CARMA URDF."""

import numpy as np
import pinocchio as pin
import pytest

from aeroqp.dynamics.planar_rnea import PlanarArm
from aeroqp.errors import NonFiniteError, ShapeError
from aeroqp.models import carma


def _pinocchio_reference(model, data, theta, theta_dot, theta_ddot):
    """Wrench of the arm on the base in the base frame, and torques on absolute angles, from pin.rnea."""
    q, v, a = (carma.q_from_theta(x) for x in (theta, theta_dot, theta_ddot))
    tau_q = pin.rnea(model, data, q, v, a)
    pin.framesForwardKinematics(model, data, q)
    T_world_base = data.oMf[model.getFrameId(carma.BASE_FRAME)]
    # data.f[1]: spatial force the base applies on the subtree of joint 1, in joint 1's frame.
    f_base = T_world_base.actInv(data.oMi[1]).act(data.f[1])
    tau_theta = tau_q - np.r_[tau_q[1:], 0.0]  # D^T tau_q: virtual work with q = D theta
    return -np.r_[f_base.linear, f_base.angular], tau_theta


@pytest.mark.parametrize("gravity_base", [(9.80665, 0.0), (8.1, -3.3)])
def test_matches_pinocchio_rnea_on_random_states(gravity_base):
    model = pin.buildModelFromXML(carma.urdf())
    data = model.createData()
    R_world_base = carma.R_VEHICLE_BASE
    model.gravity.linear = R_world_base @ np.r_[gravity_base, 0.0]
    arm = PlanarArm.carma(gravity_base_m_s2=gravity_base)
    rng = np.random.default_rng(11)
    n = 200
    theta = rng.uniform(-np.pi, np.pi, (n, 4))
    theta_dot = rng.uniform(-8.0, 8.0, (n, 4))
    theta_ddot = rng.uniform(-80.0, 80.0, (n, 4))
    w_base, tau_theta = arm.inverse_dynamics(theta, theta_dot, theta_ddot)
    for k in range(n):
        w_ref, tau_ref = _pinocchio_reference(model, data, theta[k], theta_dot[k], theta_ddot[k])
        np.testing.assert_allclose(w_ref[[2, 3, 4]], 0.0, atol=1e-12)  # no out-of-plane force or moments
        np.testing.assert_allclose(w_base[k], w_ref[[0, 1, 5]], rtol=0.0, atol=1e-9)
        np.testing.assert_allclose(tau_theta[k], tau_ref, rtol=0.0, atol=1e-9)


def test_compact_form_reproduces_the_recursion():
    arm = PlanarArm.carma()
    rng = np.random.default_rng(12)
    theta, theta_dot, theta_ddot = rng.normal(size=(3, 50, 4)) * np.array([1.5, 5.0, 40.0])[:, None, None]
    B, C, g = arm.wrench_terms(theta, theta_dot)
    lhs = np.einsum("kij,kj->ki", B, theta_ddot) + np.einsum("kij,kj->ki", C, theta_dot) + g
    np.testing.assert_allclose(lhs, arm.base_wrench(theta, theta_dot, theta_ddot), atol=1e-12)
    # B is the derivative of the wrench with respect to the accelerations (finite differences).
    eps = 1e-6
    for j in range(4):
        step = np.zeros(4)
        step[j] = eps
        fd = (arm.base_wrench(theta, theta_dot, theta_ddot + step)
              - arm.base_wrench(theta, theta_dot, theta_ddot - step)) / (2 * eps)
        np.testing.assert_allclose(B[..., j], fd, atol=1e-8)


def test_static_wrench_is_the_arm_weight():
    arm = PlanarArm.carma()
    w = arm.base_wrench(np.zeros(4), np.zeros(4), np.zeros(4))
    np.testing.assert_allclose(w, [0.1649 * 9.80665, 0.0, 0.0], atol=1e-12)
    horizontal = arm.base_wrench(np.full(4, np.pi / 2), np.zeros(4), np.zeros(4))
    p = carma.DEFAULT
    lever = np.cumsum(np.r_[0.0, p.link_length_m[:-1]]) + np.array(p.com_x_m)
    # Arm along +y_0 with gravity along +x_0: the weight pulls the base with moment -sum(m_i y_ci) g about z_0.
    assert horizontal[2] == pytest.approx(-np.dot(p.link_mass_kg, lever) * 9.80665)


def test_bad_inputs_raise():
    arm = PlanarArm.carma()
    with pytest.raises(ShapeError, match="theta_dot"):
        arm.base_wrench(np.zeros(4), np.zeros(3), np.zeros(4))
    with pytest.raises(NonFiniteError, match="theta_ddot"):
        arm.base_wrench(np.zeros(4), np.zeros(4), np.full(4, np.nan))
    with pytest.raises(ShapeError, match="gravity_base_m_s2"):
        PlanarArm.carma(gravity_base_m_s2=(0.0, 0.0, -9.8))
