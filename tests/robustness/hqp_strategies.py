"""Hypothesis strategy of random hierarchies for the HQP robustness tests (test_hqp_*.py)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from hypothesis import strategies as st

import aeroqp as aq


@dataclass
class TaskSpec:
    """One task: equality (A, b) when lower is None, else inequality lower <= A x <= upper."""

    A: np.ndarray
    b: np.ndarray | None = None
    lower: np.ndarray | None = None
    upper: np.ndarray | None = None

    def make(self, scale: float = 1.0):
        if self.lower is None:
            return aq.Equality(scale * self.A, scale * self.b)
        return aq.Inequality(scale * self.A, scale * self.lower, scale * self.upper)


@dataclass
class Hierarchy:
    n: int
    levels: list[list[TaskSpec]]
    bounds: tuple[np.ndarray, np.ndarray] | None

    def build(self, levels=None, backend: str = "active_set", scales=None) -> aq.HQP:
        levels = self.levels if levels is None else levels
        h = aq.HQP(self.n, backend=backend)
        if self.bounds is not None:
            h.set_bounds(*self.bounds)
        for k, level in enumerate(levels):
            h.add_level([t.make(1.0 if scales is None else scales[k]) for t in level])
        return h


@st.composite
def hierarchies(draw, max_n: int = 12, decades: int = 4) -> Hierarchy:
    """Random hierarchies with rank-deficient, contradictory and infeasible levels, of a scale within
    10^-decades .. 10^decades."""
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    n = draw(st.integers(1, max_n))
    scale = 10.0 ** draw(st.integers(-decades, decades))
    levels = []
    for _ in range(draw(st.integers(1, 4))):
        level = []
        for _ in range(draw(st.integers(1, 2))):
            m = draw(st.integers(1, n + 2))
            rank = draw(st.integers(0, min(m, n)))
            A = scale * (rng.standard_normal((m, rank)) @ rng.standard_normal((rank, n)))
            x_ref = rng.uniform(-1.0, 1.0, n)
            flavour = draw(st.sampled_from(("consistent", "noisy", "contradictory", "box", "one_sided", "infeasible")))
            if flavour in ("consistent", "noisy", "contradictory"):
                b = A @ x_ref + (scale * rng.standard_normal(m) if flavour == "noisy" else 0.0)
                if flavour == "contradictory":
                    A, b = np.vstack([A, A[:1]]), np.r_[b, b[0] + scale]
                level.append(TaskSpec(A, b=b))
            else:
                center = A @ x_ref
                width = scale * rng.uniform(0.0, 1.0, m)
                lower, upper = center - width, center + width
                if flavour == "one_sided":
                    lower[rng.random(m) < 0.5] = -np.inf
                    upper[np.isfinite(lower)] = np.inf
                if flavour == "infeasible":  # the same row twice with disjoint intervals
                    A = np.vstack([A, A[:1]])
                    lower, upper = np.r_[lower, upper[0] + scale], np.r_[upper, np.inf]
                level.append(TaskSpec(A, lower=lower, upper=upper))
        levels.append(level)
    bounds = None
    if draw(st.booleans()):
        half = rng.uniform(0.5, 2.0, n)
        bounds = (-half, half)
    return Hierarchy(n, levels, bounds)
