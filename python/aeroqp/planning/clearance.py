"""Distances between obstacle points and robot links modelled as line segments (seed 001 Sec. 5.2, eq 16).

seed 001 simplifies the obstacles to a point set Q and every link to a segment; d_min,ij is the shortest
distance from obstacle point i to link j. :class:`PlanarLinkClearance` evaluates the smallest such distance
for many arm configurations at once, for an arm whose links all lie in the plane z = 0 of its base frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroqp import _core
from aeroqp.errors import BoundsError, NonFiniteError, ShapeError


def segment_point_distance(A: np.ndarray, B: np.ndarray, P: np.ndarray) -> np.ndarray:
    """Euclidean distance from points P to segments [A, B]; all (..., d) broadcast together. Returns (...)."""
    A, B, P = (np.asarray(x, dtype=float) for x in (A, B, P))
    AB = B - A
    AP = P - A
    len2 = np.sum(AB * AB, axis=-1)
    u = np.clip(np.sum(AP * AB, axis=-1) / np.where(len2 > 0.0, len2, 1.0), 0.0, 1.0)
    r = AP - u[..., None] * AB
    return np.sqrt(np.sum(r * r, axis=-1))


@dataclass(frozen=True)
class PlanarLinkClearance:
    """Smallest obstacle-point-to-link distance of a planar arm, capped at ``cap`` (m).

    The links lie in the plane z = 0 of the arm base frame; the C++ kernel (``aeroqp._core.PlanarClearance``)
    groups the points into ``cell``-metre squares of that plane and skips the cells that cannot be nearer
    than the best distance found so far, so whole populations are evaluated in a fraction of a millisecond.
    """

    points_base: np.ndarray  # (N, 3) obstacle points in the arm base frame
    cap: float
    kernel: _core.PlanarClearance

    @classmethod
    def from_points(cls, points_base: np.ndarray, cap: float = np.inf, cell: float = 0.03) -> PlanarLinkClearance:
        """Obstacle points (N, 3) in the arm base frame; cap > 0 (m) or inf; cell: grouping size (m)."""
        pts = np.asarray(points_base, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] == 0:
            raise ShapeError(f"points_base must have shape (N, 3) with N >= 1, got {pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise NonFiniteError("points_base holds NaN or Inf")
        if not cap > 0.0:
            raise BoundsError(f"cap must be > 0, got {cap}")
        return cls(points_base=pts, cap=float(cap), kernel=_core.PlanarClearance(np.ascontiguousarray(pts), cell))

    def with_cap(self, cap: float) -> PlanarLinkClearance:
        """The same points with another cap (shares the kernel's cells)."""
        if not cap > 0.0:
            raise BoundsError(f"cap must be > 0, got {cap}")
        return PlanarLinkClearance(points_base=self.points_base, cap=float(cap), kernel=self.kernel)

    def link_clearance(self, chain_xy: np.ndarray) -> np.ndarray:
        """min(cap, distance from the obstacle points to the links) for configurations chain_xy (..., n, 2).

        chain_xy holds the in-plane link end points (frame origins); link j is the segment from point j to
        point j + 1. Returns (...) in metres.
        """
        chain_xy = np.asarray(chain_xy, dtype=float)
        if chain_xy.ndim < 2 or chain_xy.shape[-1] != 2 or chain_xy.shape[-2] < 2:
            raise ShapeError(f"chain_xy must have shape (..., n >= 2, 2), got {chain_xy.shape}")
        batch = chain_xy.shape[:-2]
        rows = np.ascontiguousarray(chain_xy.reshape(-1, 2 * chain_xy.shape[-2]))
        out = np.empty(rows.shape[0])
        self.kernel.query(rows, self.cap, out)
        return out.reshape(batch)
