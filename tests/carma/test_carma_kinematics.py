"""CARMA inverse kinematics (seed 003 Sec. III-B) against forward kinematics and Pinocchio."""

import numpy as np
import pinocchio as pin
import pytest

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.models import carma
from aeroqp.models import carma_kinematics as ck


def test_forward_matches_pinocchio_and_joint_positions():
    model = pin.buildModelFromXML(carma.urdf())
    data = model.createData()
    rng = np.random.default_rng(5)
    theta = rng.uniform(-np.pi, np.pi, (50, 4))
    points = ck.joint_positions(theta)
    np.testing.assert_allclose(points[:, -1], ck.forward(theta), atol=1e-15)
    for k in range(50):
        pin.framesForwardKinematics(model, data, carma.q_from_theta(theta[k]))
        T_world_base = data.oMf[model.getFrameId(carma.BASE_FRAME)]
        for i, frame in enumerate([*carma.LINK_NAMES, carma.EE_FRAME]):
            p_base = T_world_base.actInv(data.oMf[model.getFrameId(frame)]).translation
            np.testing.assert_allclose(points[k, i], p_base[:2], atol=1e-14)


def test_both_solutions_reproduce_the_end_effector_position():
    rng = np.random.default_rng(6)
    theta = rng.uniform(-np.pi / 2, np.pi / 2, (500, 4))
    p = ck.forward(theta)
    both = ck.inverse_both(p, theta[:, 2], theta[:, 3])
    for branch in range(2):
        full = np.concatenate([both[:, branch], theta[:, 2:]], axis=-1)
        np.testing.assert_allclose(ck.forward(full), p, atol=1e-12)
    # The original configuration is one of the two solutions.
    err = np.abs(np.angle(np.exp(1j * (both - theta[:, None, :2])))).max(axis=-1)
    assert np.all(err.min(axis=-1) < 1e-9)
    # Branch 0 bends links 1-2 clockwise (theta_2 - theta_1 in [-pi, 0]), branch 1 the other way.
    bend = np.angle(np.exp(1j * (both[..., 1] - both[..., 0])))
    assert np.all(bend[:, 0] <= 1e-12) and np.all(bend[:, 1] >= -1e-12)


def test_chosen_branch_retracts_without_crossing_the_stretched_singularity():
    t = np.linspace(0.0, 2.0, 41)
    ref = np.stack([0.035 * np.cos(np.pi / 2 * np.cos(np.pi * t) + np.pi) + 0.3,
                    0.12 * np.sin(np.pi / 2 * np.cos(np.pi * t) + np.pi) + 0.1], axis=-1)
    theta = ck.inverse(ref, -np.pi / 4 * np.cos(np.pi * t), -np.pi / 8 * np.cos(np.pi * t))
    both = ck.inverse_both(ref, theta[:, 2], theta[:, 3])
    s = np.linspace(0.0, 1.0, 101)[:, None, None]
    for branch, must_retract in ((0, True), (1, False)):
        start = np.concatenate([both[:, branch], theta[:, 2:]], axis=-1)
        path = (1 - s) * start + s * carma.THETA_RETRACTED_RAD
        bend = path[..., 1] - path[..., 0]
        within_limits = np.all((path >= np.array(carma.DEFAULT.theta_min_rad) - 1e-12)
                               & (path <= np.array(carma.DEFAULT.theta_max_rad) + 1e-12))
        crosses_stretched = np.any(bend[:-1] * bend[1:] <= 0.0)
        if must_retract:
            assert within_limits and not crosses_stretched
        else:
            assert crosses_stretched


def test_unreachable_and_malformed_inputs_raise():
    with pytest.raises(BoundsError, match="p_base_ee"):
        ck.inverse([0.5, 0.2], 0.0, 0.0)
    with pytest.raises(ShapeError, match="p_base_ee"):
        ck.inverse([0.3, 0.1, 0.0], 0.0, 0.0)
    with pytest.raises(ShapeError, match="theta"):
        ck.forward(np.zeros(3))
