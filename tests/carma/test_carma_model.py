"""The CARMA URDF (seed 003 Table I) against closed-form planar kinematics in absolute link angles."""

import numpy as np
import pinocchio as pin
import pytest

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError, UnknownNameError
from aeroqp.models import carma


@pytest.fixture(scope="module")
def model():
    return pin.buildModelFromXML(carma.urdf())


def test_urdf_parses_with_table_one_inertias(model):
    assert model.nq == carma.N_JOINTS
    assert [model.names[i] for i in range(1, model.njoints)] == list(carma.JOINT_NAMES)
    p = carma.DEFAULT
    for i in range(carma.N_JOINTS):
        inertia = model.inertias[i + 1]
        assert inertia.mass == pytest.approx(p.link_mass_kg[i])
        np.testing.assert_allclose(inertia.lever, [p.com_x_m[i], 0.0, 0.0])
        assert inertia.inertia[2, 2] == pytest.approx(p.link_izz_kgm2[i])
    assert pin.computeTotalMass(model) == pytest.approx(0.1649)


def test_mount_rotation_and_ee_position_match_absolute_angle_kinematics(model):
    data = model.createData()
    rng = np.random.default_rng(3)
    lengths = np.array(carma.DEFAULT.link_length_m)
    for _ in range(100):
        theta = rng.uniform(-np.pi, np.pi, 4)
        pin.framesForwardKinematics(model, data, carma.q_from_theta(theta))
        T_world_base = data.oMf[model.getFrameId(carma.BASE_FRAME)]
        np.testing.assert_allclose(T_world_base.rotation, carma.R_VEHICLE_BASE, atol=1e-15)
        np.testing.assert_allclose(T_world_base.translation, [0.0, 0.0, -carma.DEFAULT.mount_offset_m])
        p_base_ee = T_world_base.actInv(data.oMf[model.getFrameId(carma.EE_FRAME)]).translation
        expected = [lengths @ np.cos(theta), lengths @ np.sin(theta), 0.0]
        np.testing.assert_allclose(p_base_ee, expected, atol=1e-14)
        for i, link in enumerate(carma.LINK_NAMES):
            R_base_link = T_world_base.rotation.T @ data.oMf[model.getFrameId(link)].rotation
            assert np.arctan2(R_base_link[1, 0], R_base_link[0, 0]) == pytest.approx(
                np.angle(np.exp(1j * theta[i])), abs=1e-12)


def test_conversions_are_inverse_and_preserve_power():
    rng = np.random.default_rng(4)
    theta = rng.normal(size=(7, 4))
    np.testing.assert_allclose(carma.theta_from_q(carma.q_from_theta(theta)), theta, atol=1e-15)
    tau_theta, theta_dot = rng.normal(size=4), rng.normal(size=4)
    power_q = carma.tau_q_from_tau_theta(tau_theta) @ carma.q_from_theta(theta_dot)
    assert power_q == pytest.approx(tau_theta @ theta_dot)


def test_overrides_and_bad_parameters():
    assert carma.parameters(link_mass_kg=(0.1, 0.1, 0.1, 0.1)).link_mass_kg[0] == 0.1
    m = pin.buildModelFromXML(carma.urdf(link_length_m=(0.2, 0.1, 0.05, 0.01)))
    np.testing.assert_allclose(m.jointPlacements[2].translation, [0.2, 0.0, 0.0])
    with pytest.raises(UnknownNameError, match="link_lenght_m"):
        carma.parameters(link_lenght_m=(1, 1, 1, 1))
    with pytest.raises(ShapeError, match="link_mass_kg"):
        carma.parameters(link_mass_kg=(0.1, 0.1))
    with pytest.raises(BoundsError, match="theta_min_rad"):
        carma.parameters(theta_min_rad=(1.0, 0.0, 0.0, 0.0), theta_max_rad=(0.5, 1.0, 1.0, 1.0))
    with pytest.raises(ShapeError, match="theta"):
        carma.q_from_theta(np.zeros(3))
    with pytest.raises(NonFiniteError, match="q"):
        carma.theta_from_q([0.0, np.nan, 0.0, 0.0])


def test_build_gives_a_vehicle_manipulator_matching_the_planar_kinematics():
    from aeroqp.models import carma_kinematics

    robot = carma.build()
    rng = np.random.default_rng(8)
    for _ in range(20):
        theta = rng.uniform(-np.pi / 2, np.pi / 2, 4)
        zeta = np.r_[np.zeros(6), carma.q_from_theta(theta)]
        p_world_ee = robot.ee_pose(zeta)[:3, 3]
        p_base_ee = np.r_[carma_kinematics.forward(theta), 0.0]
        expected = np.array([0.0, 0.0, -carma.DEFAULT.mount_offset_m]) + carma.R_VEHICLE_BASE @ p_base_ee
        np.testing.assert_allclose(p_world_ee, expected, atol=1e-12)
