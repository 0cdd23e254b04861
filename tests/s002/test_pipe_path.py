"""Pipe-inspection path generation (seed 002 section V-B) against independent geometry."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError
from aeroqp.planning.pipe_path import Pipe, PipePath, rectangle_vertices


def _pipe(radius=0.175):
    # axis along world y, vertical world z (z up), centre 1.5 m ahead of the origin
    return Pipe(center=[1.5, 0.0, -0.5], axis=[0.0, 2.0, 0.0], vertical=[0.1, 0.0, 1.0], radius=radius)


def test_pipe_frame_is_orthonormal_and_vertical_is_orthogonalised():
    pipe = _pipe()
    np.testing.assert_allclose(np.linalg.norm(pipe.axis), 1.0)
    assert abs(pipe.axis @ pipe.vertical) < 1e-15
    np.testing.assert_allclose(pipe.vertical, [0.1, 0.0, 1.0] / np.linalg.norm([0.1, 0.0, 1.0]))


def test_points_lie_on_the_cylinder_and_round_trip():
    pipe = _pipe()
    rng = np.random.default_rng(1)
    for lp, phi in zip(rng.uniform(-1, 1, 20), rng.uniform(-3, 3, 20), strict=True):
        p = pipe.surface_point(lp, phi)
        d = p - pipe.center
        radial = d - (d @ pipe.axis) * pipe.axis
        np.testing.assert_allclose(np.linalg.norm(radial), pipe.radius)
        l2, phi2, r2 = pipe.cylindrical(p)
        np.testing.assert_allclose([l2, phi2, r2], [lp, phi, pipe.radius], atol=1e-12)


def test_phi_is_angle_from_vertical_right_handed_about_axis():
    pipe = _pipe()
    for phi in (0.3, -1.1, 2.0):
        n = pipe.normal(phi)
        np.testing.assert_allclose(np.arccos(n @ pipe.vertical), abs(phi), atol=1e-12)
        # the normal is the vertical rotated by +phi about the pipe axis
        np.testing.assert_allclose(n, Rotation.from_rotvec(phi * pipe.axis).apply(pipe.vertical), atol=1e-12)


def test_orientation_tool_axis_along_inward_normal():
    pipe = _pipe()
    for phi in np.linspace(-1.0, 1.0, 5):
        R = pipe.ee_rotation(phi)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        assert np.linalg.det(R) == pytest.approx(1.0)
        np.testing.assert_allclose(R[:, 2], -pipe.normal(phi), atol=1e-12)
        np.testing.assert_allclose(R[:, 0], pipe.axis, atol=1e-12)
    # on top of the pipe the tool points straight down (against the vertical axis)
    np.testing.assert_allclose(pipe.ee_rotation(0.0)[:, 2], -pipe.vertical)


def test_rectangle_path_length_vertices_and_top_crossing():
    pipe = _pipe()
    verts = rectangle_vertices(0.3, np.deg2rad(40))
    path = PipePath(pipe, verts, speed=0.02, standoff=0.01)
    r = pipe.radius + 0.01
    expected = 2 * 0.6 + 2 * r * np.deg2rad(80)
    np.testing.assert_allclose(path.length, expected)
    np.testing.assert_allclose(path.duration, expected / 0.02)
    # vertices are hit at the cumulative arc lengths, and the first sweep crosses the top at phi = 0
    s_top = r * np.deg2rad(40)
    T_top = path.pose(s_top)
    np.testing.assert_allclose(T_top[:3, 3], pipe.surface_point(-0.3, 0.0, r), atol=1e-12)
    np.testing.assert_allclose(path.pose(path.length), path.pose(0.0), atol=1e-12)  # closed
    lp, phi, _, _ = path.coordinates(r * np.deg2rad(80) + 0.6)
    np.testing.assert_allclose([lp, phi], [0.3, np.deg2rad(40)], atol=1e-12)


def test_tool_roll_turns_the_frame_about_the_tool_axis():
    pipe = _pipe()
    plain = PipePath(pipe, [[0.0, -0.3], [0.2, 0.3]], speed=0.1)
    rolled = PipePath(pipe, [[0.0, -0.3], [0.2, 0.3]], speed=0.1, tool_roll=np.pi / 2)
    for s in (0.0, 0.1, plain.length):
        Rp, Rr = plain.pose(s)[:3, :3], rolled.pose(s)[:3, :3]
        np.testing.assert_allclose(Rr[:, 2], Rp[:, 2], atol=1e-12)  # same tool axis
        np.testing.assert_allclose(Rr[:, 0], Rp[:, 1], atol=1e-12)  # x turned onto the old y
        np.testing.assert_allclose(rolled.pose(s)[:3, 3], plain.pose(s)[:3, 3])
    np.testing.assert_allclose(plain.vertex_arc_lengths, [0.0, plain.length])


def test_twist_matches_finite_difference_of_pose():
    pipe = _pipe()
    path = PipePath(pipe, [[-0.2, -0.5], [0.1, 0.4], [0.3, 0.4]], speed=0.05, tool_roll=0.4)
    eps = 1e-7
    for s in (0.01, 0.2, path.length - 0.05):
        tw = path.twist(s, 0.05)
        T0, T1 = path.pose(s), path.pose(s + 0.05 * eps)
        np.testing.assert_allclose(tw[:3], (T1[:3, 3] - T0[:3, 3]) / eps, atol=1e-6)
        w = Rotation.from_matrix(T1[:3, :3] @ T0[:3, :3].T).as_rotvec() / eps
        np.testing.assert_allclose(tw[3:], w, atol=1e-6)
        np.testing.assert_allclose(np.linalg.norm(tw[:3]), 0.05, rtol=1e-9)  # constant path speed


def test_time_parametrisation_and_waypoints():
    path = PipePath(_pipe(), rectangle_vertices(0.1, 0.5), speed=0.04)
    T, tw, s = path.at_time(1.0)
    np.testing.assert_allclose(s, 0.04)
    np.testing.assert_allclose(T, path.pose(0.04))
    _, tw_end, s_end = path.at_time(path.duration + 5.0)
    assert s_end == path.length and np.all(tw_end == 0.0)
    wps = path.waypoints(0.01)
    assert wps.shape[1:] == (4, 4)
    steps = np.linalg.norm(np.diff(wps[:, :3, 3], axis=0), axis=1)
    assert steps.max() <= 0.01 + 1e-12


def test_bad_input():
    with pytest.raises(BoundsError, match="vertical"):
        Pipe(center=[0, 0, 0], axis=[0, 1, 0], vertical=[0, 2, 0], radius=0.2)
    with pytest.raises(BoundsError, match="radius"):
        Pipe(center=[0, 0, 0], axis=[0, 1, 0], vertical=[0, 0, 1], radius=0.0)
    with pytest.raises(NonFiniteError, match="center"):
        Pipe(center=[0, np.nan, 0], axis=[0, 1, 0], vertical=[0, 0, 1], radius=0.2)
    with pytest.raises(ShapeError, match="vertices"):
        PipePath(_pipe(), [[0.0, 0.0, 1.0]], speed=0.1)
    with pytest.raises(BoundsError, match="differ"):
        PipePath(_pipe(), [[0.0, 0.0], [0.0, 0.0]], speed=0.1)
    with pytest.raises(BoundsError, match="speed"):
        PipePath(_pipe(), [[0.0, 0.0], [0.1, 0.0]], speed=-1.0)
