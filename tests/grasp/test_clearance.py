"""Obstacle points against links as segments (seed 001 eq 16): the C++ kernel against brute force."""

import numpy as np
import pytest

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.planning.clearance import PlanarLinkClearance, segment_point_distance


def _brute(chain, pts):
    P3 = np.concatenate([chain, np.zeros(chain.shape[:-1] + (1,))], axis=-1)
    d = segment_point_distance(P3[..., :-1, None, :], P3[..., 1:, None, :], pts)
    return d.min(axis=(-1, -2))


def test_segment_point_distance_cases():
    A, B = np.array([0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(segment_point_distance(A, B, [0.5, 2.0, 0.0]), 2.0)
    np.testing.assert_allclose(segment_point_distance(A, B, [-3.0, 4.0, 0.0]), 5.0)  # beyond A
    np.testing.assert_allclose(segment_point_distance(A, B, [4.0, 0.0, 4.0]), 5.0)  # beyond B
    np.testing.assert_allclose(segment_point_distance(A, A, [0.0, 3.0, 4.0]), 5.0)  # degenerate segment


@pytest.mark.parametrize("cap", [0.03, 0.1, np.inf])
def test_kernel_equals_brute_force(cap):
    rng = np.random.default_rng(0)
    pts = np.vstack([rng.uniform(-0.3, 0.3, (80, 3)), rng.uniform(-0.3, 0.3, (40, 3)) * [1, 1, 0]])
    chain = rng.uniform(-0.3, 0.3, (7, 11, 5, 2))
    got = PlanarLinkClearance.from_points(pts, cap=cap, cell=0.04).link_clearance(chain)
    assert got.shape == (7, 11)
    np.testing.assert_allclose(got, np.minimum(_brute(chain, pts), cap), atol=1e-14)


def test_bad_inputs_raise():
    with pytest.raises(ShapeError, match="points_base"):
        PlanarLinkClearance.from_points(np.zeros((3, 2)))
    with pytest.raises(BoundsError, match="cap"):
        PlanarLinkClearance.from_points(np.zeros((3, 3)), cap=0.0)
    with pytest.raises(ShapeError, match="chain_xy"):
        PlanarLinkClearance.from_points(np.zeros((3, 3))).link_clearance(np.zeros((4, 1, 2)))
    with pytest.raises(BoundsError, match="cell"):
        PlanarLinkClearance.from_points(np.zeros((3, 3)), cell=-1.0)
