"""Pipe-inspection paths in cylindrical coordinates (seed 002, section V-B).

A pipe is given by its axis, a centre point on the axis and a vertical axis (from the detected markers).
A point on its surface has cylindrical coordinates (l_p, phi_p): l_p (m) is the translation along the axis
from the centre point and phi_p (rad) the angle between the vertical axis and the radius through the
point, positive as a right-handed rotation about the pipe axis. The user gives a piecewise-linear path in
(l_p, phi_p); the end-effector orientation at each point comes from the surface normal: the tool axis
z_E points into the surface (along the inward normal) and x_E along the pipe axis, optionally turned by a
constant ``tool_roll`` about the tool axis (to match the tool frame of a given arm).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from aeroqp.errors import BoundsError, ShapeError
from aeroqp.force._checks import as_scalar, as_vector, unit_vector


@dataclass(frozen=True)
class Pipe:
    """A straight circular pipe: centre point (3,) m, unit axis (3,), unit vertical axis (3,) normal to the
    axis, radius m and length m (the surface spans l_p in [-length/2, length/2])."""

    center: np.ndarray
    axis: np.ndarray
    vertical: np.ndarray
    radius: float
    length: float = np.inf

    def __post_init__(self) -> None:
        axis = unit_vector("axis", self.axis)
        vertical = unit_vector("vertical", self.vertical)
        vertical = vertical - axis * float(axis @ vertical)  # keep only the part normal to the axis
        if np.linalg.norm(vertical) < 1e-6:
            raise BoundsError("vertical must not be parallel to axis")
        object.__setattr__(self, "center", as_vector("center", self.center, 3))
        object.__setattr__(self, "axis", axis)
        object.__setattr__(self, "vertical", vertical / np.linalg.norm(vertical))
        object.__setattr__(self, "_side", np.cross(axis, self.vertical))
        object.__setattr__(self, "radius", as_scalar("radius", self.radius, low=0.0, strict_low=True))
        object.__setattr__(self, "length", float(self.length))
        if not self.length > 0.0:
            raise BoundsError(f"length must be > 0, got {self.length}")

    @property
    def side(self) -> np.ndarray:
        """Unit vector axis x vertical: the radial direction at phi_p = +90 deg."""
        return self._side.copy()

    def normal(self, phi: float) -> np.ndarray:
        """Outward unit surface normal (3,) at angle ``phi`` (rad)."""
        return np.cos(phi) * self.vertical + np.sin(phi) * self._side

    def surface_point(self, l_p: float, phi: float, radius: float | None = None) -> np.ndarray:
        """World point (3,) at cylindrical coordinates (l_p m, phi rad) on the cylinder of ``radius`` (default
        the pipe's)."""
        r = self.radius if radius is None else radius
        return self.center + l_p * self.axis + r * self.normal(phi)

    def cylindrical(self, p_world: np.ndarray) -> tuple[float, float, float]:
        """(l_p m, phi_p rad, distance from the axis m) of a world point (3,)."""
        return self.cylindrical_unchecked(as_vector("p_world", p_world, 3))

    def cylindrical_unchecked(self, p_world: np.ndarray) -> tuple[float, float, float]:
        """:meth:`cylindrical` without argument checks, for simulation inner loops (p_world: finite (3,))."""
        d = p_world - self.center
        l_p = float(d @ self.axis)
        radial = d - l_p * self.axis
        phi = float(np.arctan2(radial @ self._side, radial @ self.vertical))
        return l_p, phi, float(np.sqrt(radial @ radial))

    def ee_rotation(self, phi: float) -> np.ndarray:
        """End-effector attitude R_world_ee (3, 3) over the surface point at ``phi``: z_E along the inward
        normal, x_E along the pipe axis."""
        z = -self.normal(phi)
        x = self.axis
        return np.column_stack([x, np.cross(z, x), z])


class PipePath:
    """Piecewise-linear path in (l_p, phi_p) on a pipe, traversed at constant surface speed.

    vertices: (k, 2) array of (l_p m, phi_p rad), k >= 2.
    speed: surface speed along the path, m/s (> 0).
    standoff: distance of the end-effector origin outside the pipe surface, m (0: on the surface).
    tool_roll: constant rotation of the end-effector frame about its z axis (the tool axis), rad.
    The arc length of a segment on the cylinder of radius r is sqrt(dl^2 + (r dphi)^2) (a helix).
    """

    def __init__(self, pipe: Pipe, vertices, speed: float, standoff: float = 0.0, tool_roll: float = 0.0) -> None:
        if not isinstance(pipe, Pipe):
            raise BoundsError(f"pipe must be a Pipe, got {type(pipe).__name__}")
        v = np.asarray(vertices, dtype=float)
        if v.ndim != 2 or v.shape[1] != 2 or v.shape[0] < 2:
            raise ShapeError(f"vertices must have shape (k >= 2, 2), got {v.shape}")
        if not np.all(np.isfinite(v)):
            raise BoundsError("vertices must be finite")
        self.pipe = pipe
        self.vertices = v.copy()
        self.speed = as_scalar("speed", speed, low=0.0, strict_low=True)
        self.standoff = as_scalar("standoff", standoff, low=-pipe.radius, strict_low=True)
        self.radius = pipe.radius + self.standoff
        roll = as_scalar("tool_roll", tool_roll)
        c, s = np.cos(roll), np.sin(roll)
        self._R_roll = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
        steps = np.diff(v, axis=0)
        seg = np.hypot(steps[:, 0], self.radius * steps[:, 1])
        if np.any(seg <= 0.0):
            raise BoundsError("consecutive vertices must differ")
        self._cum = np.concatenate([[0.0], np.cumsum(seg)])

    @property
    def length(self) -> float:
        """Total arc length, m."""
        return float(self._cum[-1])

    @property
    def vertex_arc_lengths(self) -> np.ndarray:
        """Arc length (k,) of every vertex from the start, m."""
        return self._cum.copy()

    @property
    def duration(self) -> float:
        """Time to traverse the path at ``speed``, s."""
        return self.length / self.speed

    def coordinates(self, s: float) -> tuple[float, float, float, float]:
        """(l_p, phi_p, dl_p/ds, dphi_p/ds) at arc length ``s`` (clamped to [0, length])."""
        s = min(max(float(s), 0.0), self.length)
        i = int(np.clip(np.searchsorted(self._cum, s, side="right") - 1, 0, len(self._cum) - 2))
        seg = self._cum[i + 1] - self._cum[i]
        u = (s - self._cum[i]) / seg
        a, b = self.vertices[i], self.vertices[i + 1]
        lp, phi = a + u * (b - a)
        dlp, dphi = (b - a) / seg
        return float(lp), float(phi), float(dlp), float(dphi)

    def pose(self, s: float) -> np.ndarray:
        """Stiff desired end-effector pose T_world_ee (4, 4) at arc length ``s``."""
        lp, phi, _, _ = self.coordinates(s)
        T = np.eye(4)
        T[:3, :3] = self.pipe.ee_rotation(phi) @ self._R_roll
        T[:3, 3] = self.pipe.surface_point(lp, phi, self.radius)
        return T

    def twist(self, s: float, s_dot: float) -> np.ndarray:
        """World-aligned end-effector twist [v; w] (6,) at arc length ``s`` moving at ``s_dot`` m/s."""
        lp, phi, dlp, dphi = self.coordinates(s)
        pipe = self.pipe
        dn = -np.sin(phi) * pipe.vertical + np.cos(phi) * pipe._side
        v = s_dot * (dlp * pipe.axis + self.radius * dphi * dn)
        w = s_dot * dphi * pipe.axis
        return np.concatenate([v, w])

    def at_time(self, t: float) -> tuple[np.ndarray, np.ndarray, float]:
        """(T_world_ee (4, 4), twist (6,), s m) at time ``t`` s after the start, holding the end point."""
        s = self.speed * float(t)
        s_dot = self.speed if 0.0 <= s < self.length else 0.0
        return self.pose(s), self.twist(s, s_dot), min(max(s, 0.0), self.length)

    def waypoints(self, resolution: float) -> np.ndarray:
        """Poses (k, 4, 4) every ``resolution`` m of arc length, both ends included."""
        resolution = as_scalar("resolution", resolution, low=0.0, strict_low=True)
        n = max(int(np.ceil(self.length / resolution)), 1)
        return np.stack([self.pose(s) for s in np.linspace(0.0, self.length, n + 1)])


def rectangle_vertices(l_half: float, phi_half: float) -> np.ndarray:
    """Closed rectangle in (l_p, phi_p) (5, 2) centred on the top of the pipe, as in seed 002 Fig. 4:
    around the pipe at l_p = -l_half, along it at phi_p = +phi_half, back around at +l_half, back along at
    -phi_half. Both sweeps around the pipe cross the top (phi_p = 0)."""
    l_half = as_scalar("l_half", l_half, low=0.0, strict_low=True)
    phi_half = as_scalar("phi_half", phi_half, low=0.0, high=np.pi, strict_low=True)
    corners = [(-l_half, -phi_half), (-l_half, phi_half), (l_half, phi_half), (l_half, -phi_half)]
    return np.array([*corners, corners[0]])
