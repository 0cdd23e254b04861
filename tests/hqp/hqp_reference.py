"""Independent lexicographic reference for the hierarchical solvers.

Level by level, in the null space of everything frozen above (numpy SVD), each level is one convex QP
solved with qpsolvers through Clarabel (an interior-point solver, nothing shared with aeroqp):

    min 1/2 |E_k x - f_k|^2 + 1/2 |v|^2
    s.t. x = x_prev + N u  (N: null space of the frozen rows), variable bounds,
         higher inequality rows inside their bounds, l_k <= C_k x - v <= u_k.

After level k its equality rows and the inequality rows left violated (slack > slack_tol) are frozen at
their values; the other inequality rows become hard constraints below.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass, field

import numpy as np
import qpsolvers
import scipy.sparse


@dataclass
class Level:
    """One priority level: equality rows (E, f, weights) and inequality rows (C, lower, upper)."""

    E: np.ndarray
    f: np.ndarray
    C: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    weight: np.ndarray | None = None


@dataclass
class Reference:
    x: np.ndarray
    values: list[float] = field(default_factory=list)  # per level: |w^1/2 (E x - f)|^2 + |viol|^2


def violation(v: np.ndarray, lo: np.ndarray, up: np.ndarray) -> np.ndarray:
    return np.where(v > up, v - up, np.where(v < lo, v - lo, 0.0))


def level_value(level: Level, x: np.ndarray) -> float:
    r = level.E @ x - level.f
    if level.weight is not None:
        r = r * np.sqrt(level.weight)
    viol = violation(level.C @ x, level.lower, level.upper)
    return float(r @ r + viol @ viol)


class _Constraints:
    """Collects lo <= rows z <= up as G z <= h (infinite sides dropped) and A z = b (lo == up)."""

    def __init__(self) -> None:
        self.G: list[np.ndarray] = []
        self.h: list[np.ndarray] = []
        self.A: list[np.ndarray] = []
        self.b: list[np.ndarray] = []

    def add(self, rows: np.ndarray, lo: np.ndarray, up: np.ndarray) -> None:
        pinned = lo == up
        if pinned.any():
            self.A.append(rows[pinned])
            self.b.append(up[pinned])
        for sign, bound in ((1.0, up), (-1.0, -lo)):
            keep = np.isfinite(bound) & ~pinned
            if keep.any():
                self.G.append(sign * rows[keep])
                self.h.append(bound[keep])

    def matrices(self):
        def stack(m, v):
            return (np.vstack(m), np.concatenate(v)) if m else (None, None)

        return (*stack(self.G, self.h), *stack(self.A, self.b))


def _qp(P, q, G, h, A, b) -> np.ndarray:
    """min 1/2 z^T P z + q^T z s.t. G z <= h, A z = b, with Clarabel (least squares when unconstrained)."""
    if G is None and A is None:
        return -np.linalg.lstsq(P, q, rcond=1e-13)[0]
    sparse = scipy.sparse.csc_matrix
    problem = qpsolvers.Problem(
        sparse(P), q, G=None if G is None else sparse(G), h=h, A=None if A is None else sparse(A), b=b
    )
    kwargs = dict(tol_gap_abs=1e-10, tol_gap_rel=1e-10, tol_feas=1e-10, max_iter=500)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        solution = qpsolvers.solve_problem(problem, solver="clarabel", **kwargs)
        status = str(solution.extras.get("status", ""))
        if (solution.x is None or not solution.found) and G is not None:
            # Hard rows active at the current point carry rounding noise in h (~1e-16) that can make the
            # feasible set look empty to the interior point method: retry with h relaxed by 1e-10 (the
            # polish below restores the active rows exactly).
            problem.h = h + 1e-10 * (1.0 + np.abs(h))
            solution = qpsolvers.solve_problem(problem, solver="clarabel", **kwargs)
            status = str(solution.extras.get("status", ""))
    if solution.x is None or not (solution.found or "AlmostSolved" in status):
        raise RuntimeError(f"reference QP failed: {status}")
    return _polish(P, q, G, h, A, b, solution.x)


def _polish(P, q, G, h, A, b, z: np.ndarray) -> np.ndarray:
    """Interior-point solutions sit ~1e-6 inside degenerate constraint sets: take the constraints Clarabel
    found (nearly) active as equalities and solve that equality-constrained QP exactly (KKT system by
    least squares, as a minimum-norm step from Clarabel's point), for a few activity thresholds; keep the
    best feasible point no worse than Clarabel's."""

    def cost(v: np.ndarray) -> float:
        return float(0.5 * v @ P @ v + q @ v)

    def feasible(v: np.ndarray) -> bool:
        ok_g = G is None or bool(np.all(G @ v <= h + 1e-10 * (1.0 + np.abs(h))))
        return ok_g and (A is None or bool(np.allclose(A @ v, b, atol=1e-10)))

    best, best_cost = z, cost(z) + 1e-12 * (1.0 + abs(cost(z)))
    for threshold in (1e-7, 1e-6, 1e-5, 1e-4):
        rows = [A] if A is not None else []
        rhs = [b] if A is not None else []
        if G is not None:
            near = h - G @ z <= threshold * (1.0 + np.abs(h))
            rows.append(G[near])
            rhs.append(h[near])
        K_rows = np.vstack(rows) if rows else np.zeros((0, z.size))
        m = K_rows.shape[0]
        K = np.block([[P, K_rows.T], [K_rows, np.zeros((m, m))]])
        # Minimum-norm step from z (P may be singular: stay near Clarabel's point along flat directions).
        residual = np.concatenate([-(P @ z + q), *(r - R @ z for R, r in zip(rows, rhs, strict=True))])
        zp = z + np.linalg.lstsq(K, residual, rcond=1e-12)[0][: z.size]
        if feasible(zp) and cost(zp) <= best_cost:
            best, best_cost = zp, cost(zp)
    return best


def _truncated(M: np.ndarray, tol: float) -> np.ndarray:
    """M with its singular values <= tol set to 0: rows that lie in the span of higher levels (E N ~ 1e-16)
    must not move x, and a pseudo-inverse of their rounding noise would (by ~1e16 along N)."""
    if M.size == 0:
        return M
    U, s, Vt = np.linalg.svd(M, full_matrices=False)
    return (U * np.where(s > tol, s, 0.0)) @ Vt


def lexicographic(
    n: int,
    levels: list[Level],
    lb: np.ndarray | None = None,
    ub: np.ndarray | None = None,
    slack_tol: float = 1e-7,
    rank_tol: float = 1e-9,
    minimize_norm: bool = True,
) -> Reference:
    """Solves the hierarchy level by level; values[k] = |w^1/2 (E_k x - f_k)|^2 + |viol_k|^2 at the end."""
    x = np.zeros(n) if lb is None else np.clip(np.zeros(n), lb, ub)
    N = np.eye(n)
    hard_C, hard_lo, hard_up = np.zeros((0, n)), np.zeros(0), np.zeros(0)
    values = []
    stages = [*levels]
    if minimize_norm:
        stages.append(Level(np.eye(n), np.zeros(n), np.zeros((0, n)), np.zeros(0), np.zeros(0)))
    for k, level in enumerate(stages):
        E = level.E if level.weight is None else level.E * np.sqrt(level.weight)[:, None]
        f = level.f if level.weight is None else level.f * np.sqrt(level.weight)
        C, lo, up = level.C, level.lower, level.upper
        r, mi = N.shape[1], C.shape[0]
        if r > 0:
            # Variables (u, v): x = x + N u, v the slacks of this level's inequality rows.
            EN = _truncated(E @ N, rank_tol * max(np.linalg.norm(E, axis=1).max(initial=0.0), 1e-300))
            P = np.zeros((r + mi, r + mi))
            P[:r, :r] = EN.T @ EN
            P[r:, r:] = np.eye(mi)
            q = np.concatenate([EN.T @ (E @ x - f), np.zeros(mi)])
            cons = _Constraints()
            if lb is not None:
                cons.add(np.hstack([N, np.zeros((n, mi))]), lb - x, ub - x)
            if hard_C.shape[0]:
                Hx = hard_C @ x
                cons.add(np.hstack([hard_C @ N, np.zeros((hard_C.shape[0], mi))]), hard_lo - Hx, hard_up - Hx)
            if mi:
                Cx = C @ x
                cons.add(np.hstack([C @ N, -np.eye(mi)]), lo - Cx, up - Cx)
            G, h, A, b = cons.matrices()
            z = _qp(P, q, G, h, A, b)
            x = x + N @ z[:r]
        if k < len(levels):
            values.append(level_value(level, x))
        # Freeze: equality rows and violated inequality rows; the others become hard constraints.
        viol = violation(C @ x, lo, up)
        bound = np.where(C @ x > up, up, lo) if mi else np.zeros(0)
        frozen = np.abs(viol) > slack_tol * (1.0 + np.abs(bound))
        F = np.vstack([E, C[frozen]])
        hard_C = np.vstack([hard_C, C[~frozen]])
        hard_lo = np.concatenate([hard_lo, lo[~frozen]])
        hard_up = np.concatenate([hard_up, up[~frozen]])
        if F.shape[0] and N.shape[1]:
            FN = F @ N
            scale = max(np.linalg.norm(F, axis=1).max(), 1e-300)
            s = np.linalg.svd(FN, compute_uv=False)
            rank = int(np.sum(s > rank_tol * scale))
            _, _, vt = np.linalg.svd(FN)
            N = N @ vt[rank:].T
    return Reference(x=x, values=values)
