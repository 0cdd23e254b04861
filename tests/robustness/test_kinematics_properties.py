"""Property-based tests of the kinematics API (VehicleManipulator and the _core hot path) on every registered
model: any argument of any dtype, shape, layout or value either works, giving finite results that do not
depend on the argument's layout, or raises the typed error naming the argument."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from robust_strategies import PROFILE, Arg, array_arg, assert_finite, check_call, output_arg

from aeroqp import _core, models
from aeroqp.errors import NonFiniteError, ShapeError, UnknownNameError

ROBOTS = {name: models.load(name) for name in sorted(models.available())}
ROBOT_NAMES = sorted(ROBOTS)
MAGNITUDES = st.sampled_from((1.0, 10.0, 1e6, 1e150, 1e300))


def _zeta_arg(robot):
    return MAGNITUDES.flatmap(lambda m: array_arg((robot.n_dof,), magnitude=m))


@pytest.mark.parametrize("name", ROBOT_NAMES)
@PROFILE
@given(data=st.data())
def test_zeta_argument(name, data):
    """Every kinematics method on a generated zeta: finite outputs equal to those of the plain float64
    copy, or the typed error naming ``zeta``."""
    robot = ROBOTS[name]
    zeta = data.draw(_zeta_arg(robot), label="zeta")
    frame = data.draw(st.sampled_from(robot.frame_names), label="frame")
    calls = {
        "ee_pose": lambda z: robot.ee_pose(z),
        "frame_pose": lambda z: robot.frame_pose(z, frame),
        "jacobian": lambda z: robot.jacobian(z, frame),
        "jacobian_body_twist": lambda z: robot.jacobian_body_twist(z, frame),
        "jacobian_split": lambda z: np.hstack(robot.jacobian_split(z, frame)),
    }
    for call in calls.values():
        out = check_call(lambda call=call: call(zeta.value), {"zeta": zeta})
        if out is not None:
            assert_finite(out)
            np.testing.assert_array_equal(out, call(zeta.reference))


@PROFILE
@given(name=st.sampled_from(ROBOT_NAMES), frame=st.text(max_size=12))
def test_unknown_frame_names(name, frame):
    """A frame name the model does not have: UnknownNameError naming it and listing the known frames."""
    robot = ROBOTS[name]
    if frame in robot.frame_names:
        robot.frame_pose(np.zeros(robot.n_dof), frame)
        return
    for call in (robot.frame_pose, robot.jacobian, robot.jacobian_body_twist, robot.jacobian_split):
        with pytest.raises(UnknownNameError, match="frame") as info:
            call(np.zeros(robot.n_dof), frame)
        assert repr(frame) in str(info.value) and robot.ee_frame in str(info.value)


@PROFILE
@given(name=st.sampled_from(ROBOT_NAMES), data=st.data())
def test_core_output_arrays(name, data):
    """_core.frame_jacobian / frame_jacobian_body_twist write only into float64 Fortran-ordered writable
    arrays of the right shape (ShapeError naming ``J`` otherwise, never a silent copy)."""
    robot = ROBOTS[name]
    m, d = robot.core_model, robot.core_data
    _core.forward_kinematics(m, d, np.linspace(-1.0, 1.0, robot.n_dof))
    J, valid = data.draw(output_arg((6, robot.n_dof)), label="J")
    for fn in (_core.frame_jacobian, _core.frame_jacobian_body_twist):
        if valid:
            fn(m, d, 1, J)
            assert_finite(J)
        else:
            with pytest.raises(ShapeError, match="J"):
                fn(m, d, 1, J)


@PROFILE
@given(name=st.sampled_from(ROBOT_NAMES), data=st.data())
def test_core_split_columns(name, data):
    """_core.split_columns: any J input (layout, dtype) gives the actuated / passive columns of its float64
    copy; bad inputs and outputs raise the typed error naming them."""
    robot = ROBOTS[name]
    rows = data.draw(st.integers(0, 7), label="rows")
    J = data.draw(array_arg((rows, robot.n_dof), allow_inf=True), label="J")
    n_c, n_u = robot.n_actuated, robot.n_dof - robot.n_actuated
    J_c, c_valid = data.draw(output_arg((rows, n_c)), label="J_c")
    J_u, u_valid = data.draw(output_arg((rows, n_u)), label="J_u")
    if J.problem == "nonfinite":  # split_columns only copies columns: NaN passes through unchanged
        J = Arg(J.value, None, np.array(J.value, dtype=np.float64))
    args = {
        "J": J,
        "J_c": Arg(J_c, None if c_valid else "shape", None),
        "J_u": Arg(J_u, None if u_valid else "shape", None),
    }
    check_call(lambda: _core.split_columns(robot.core_model, J.value, J_c, J_u), args)
    if all(a.problem is None for a in args.values()):
        np.testing.assert_array_equal(J_c, J.reference[:, robot.actuated_indices])
        np.testing.assert_array_equal(J_u, J.reference[:, robot.unactuated_indices])


@PROFILE
@given(name=st.sampled_from(ROBOT_NAMES), frame=st.integers(-(2**31), 2**31 - 1))
def test_core_frame_index(name, frame):
    """A frame index outside [0, n_frames): UnknownNameError naming ``frame``."""
    robot = ROBOTS[name]
    m, d = robot.core_model, robot.core_data
    _core.forward_kinematics(m, d, np.zeros(robot.n_dof))
    J = np.zeros((6, robot.n_dof), order="F")
    if 0 <= frame < m.n_frames:
        _core.frame_jacobian(m, d, frame, J)
        assert_finite(J, d.frame_pose(frame))
    else:
        for call in (
            lambda: _core.frame_jacobian(m, d, frame, J),
            lambda: _core.frame_jacobian_body_twist(m, d, frame, J),
            lambda: d.frame_pose(frame),
        ):
            with pytest.raises(UnknownNameError, match="frame"):
                call()


def test_finite_zeta_that_overflows_is_refused():
    """Regression (fuzz findings): a finite zeta whose forward kinematics overflows (prismatic travel near
    DBL_MAX) returned Inf poses and NaN Jacobians, and a DH table with lengths near DBL_MAX gave finite
    poses but Inf Jacobian entries; both now raise NonFiniteError (positions beyond 1e300 m)."""
    from aeroqp import VehicleManipulator

    robot = VehicleManipulator.from_dh(np.zeros((2, 4)), joint_types=["P", "P"])
    zeta = np.array([0.0, 0.0, 1.7e308, 0.0, 0.0, 0.0, 1.7e308, 1.7e308])
    huge_arm = VehicleManipulator.from_dh(np.array([[1.7e308, 0.0, 0.0, 0.0], [1.7e308, 0.0, 0.0, 0.0]]))
    for call in (robot.ee_pose, robot.jacobian, robot.jacobian_body_twist, huge_arm.jacobian):
        with pytest.raises(NonFiniteError, match="zeta: forward kinematics out of range"):
            call(zeta)
    assert_finite(robot.jacobian(np.r_[0.0, 0.0, 1e299, zeta[3:6], 1e299, 1e299]))


@pytest.mark.parametrize("bad", [np.zeros(10, dtype=complex), np.ones(10, dtype=bool), np.zeros(10, dtype=object)])
def test_core_rejects_non_real_inputs(bad):
    """Regression (fuzz finding): _core.forward_kinematics used to cast complex zeta silently (dropping the
    imaginary part) and bool / object arrays to float; it now raises ShapeError naming zeta."""
    robot = ROBOTS["girona500"]
    with pytest.raises(ShapeError, match="zeta: expected a float64 array of real numbers"):
        _core.forward_kinematics(robot.core_model, robot.core_data, bad)
    with pytest.raises(ShapeError, match="J: expected a float64 array of real numbers"):
        _core.split_columns(
            robot.core_model, np.zeros((6, 10), dtype=complex), np.zeros((6, 8), order="F"), np.zeros((6, 2), order="F")
        )


def test_ragged_sequences_are_shape_errors():
    """Regression (fuzz finding): a ragged nested list as zeta or as a DH table raised NumPy's untyped
    ValueError ("inhomogeneous shape"); ShapeError naming the argument now."""
    from aeroqp import VehicleManipulator

    robot = ROBOTS["girona500"]
    with pytest.raises(ShapeError, match="zeta"):
        robot.jacobian([1.0, [2.0]])
    with pytest.raises(ShapeError, match="zeta"):
        _core.forward_kinematics(robot.core_model, robot.core_data, [1.0, [2.0]])
    with pytest.raises(ShapeError, match="dh"):
        VehicleManipulator.from_dh([[0.1, 0.0, 0.0, 0.0], [0.2]])
