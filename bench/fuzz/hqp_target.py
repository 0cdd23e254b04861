"""The ``hqp`` target of the fuzz harness: aq.HQP hierarchies decoded from the fuzz bytes.

Sizes (1-10 variables, 1-4 levels, 1-3 tasks of 0-6 rows, sometimes of the wrong width), matrices of
arbitrary doubles, dtypes and layouts or of a chosen scale (1e-12 .. 1e12) and rank, contradictory rows,
bounds with infinite sides, variable bounds, full-model tasks with a passive velocity, in-place updates
between solves, every backend, damping mode and a few settings; after each solve the conflicts are
explained. Besides the common oracle (typed errors only, no NaN returned), a solve must give a finite x
inside the variable bounds, a status per level and finite residuals.
"""

from __future__ import annotations

import numpy as np
from oracle import STATS, call, consume_array, rarely

import aeroqp as aq

BACKENDS = ("active_set", "active_set", "active_set", "cascade", "recursion", "nsb", "activation", "auto")


def _matrix(fdp, m: int, n: int) -> object:
    if rarely(fdp, 4):
        return consume_array(fdp, (m, n))
    scale = 10.0 ** fdp.ConsumeIntInRange(-12, 12)
    rank = fdp.ConsumeIntInRange(0, min(m, n))
    rng = np.random.default_rng(fdp.ConsumeIntInRange(0, 2**31))
    A = scale * (rng.standard_normal((m, rank)) @ rng.standard_normal((rank, n)))
    if m > 1 and rarely(fdp, 3):
        A[-1] = A[0]  # a duplicated row (with another target: a contradiction)
    return A


def _vector(fdp, m: int, *, bound: bool) -> object:
    if rarely(fdp, 4):
        return consume_array(fdp, (m,))
    v = np.array([fdp.ConsumeFloatInRange(-5.0, 5.0) for _ in range(m)])
    if bound:
        v[[fdp.ConsumeBool() for _ in range(m)]] = np.inf if fdp.ConsumeBool() else -np.inf
    return v


def _task(fdp, n: int, n_full: int):
    m = 0 if rarely(fdp, 16) else 1 + fdp.ConsumeIntInRange(0, 5)
    cols = n_full if n_full != n and fdp.ConsumeBool() else n
    if rarely(fdp, 16):
        cols = fdp.ConsumeIntInRange(0, n + 2)
    A = _matrix(fdp, m, cols)
    if fdp.ConsumeBool():
        weight = _vector(fdp, m, bound=False) if rarely(fdp, 3) else None
        if isinstance(weight, np.ndarray) and weight.dtype.kind in "iuf":
            weight = np.abs(weight)
        return aq.Equality(A, _vector(fdp, m, bound=False), weight=weight)
    lower, upper = _vector(fdp, m, bound=True), _vector(fdp, m, bound=True)
    real = all(isinstance(v, np.ndarray) and v.shape == (m,) and v.dtype.kind in "iuf" for v in (lower, upper))
    if not rarely(fdp, 6) and real:  # ordered here only when real: min/max of complex or object data raise
        with np.errstate(all="ignore"):
            lower, upper = np.minimum(lower, upper), np.maximum(lower, upper)
    return aq.Inequality(A, lower, upper)


def _check_solution(h: aq.HQP, x: np.ndarray, bounds) -> None:
    res = h.results
    if x.shape != (h.n,):
        STATS.finding("hqp", "wrong shape", f"HQP.solve returned {x.shape} for n = {h.n}")
    if len(res.level_status) != h.num_levels or not set(res.level_status) <= {"satisfied", "best_effort", "infeasible"}:
        STATS.finding("hqp", "bad results", f"level_status {list(res.level_status)} for {h.num_levels} levels")
    if np.isnan(np.asarray(res.level_residuals)).any():
        STATS.finding("hqp", "non-finite output", f"level_residuals {np.asarray(res.level_residuals)}")
    if bounds is not None and np.isfinite(x).all():
        lo, up = bounds
        slack = 1e-7 * (1.0 + np.abs(x))
        if np.any(x < lo - slack) or np.any(x > up + slack):
            STATS.finding("hqp", "bound violated", f"x {x} outside [{lo}, {up}] ({h.backend})")


def hqp_target(fdp) -> None:
    n = 1 + fdp.ConsumeIntInRange(0, 9)
    n_passive = fdp.ConsumeIntInRange(0, 2) if rarely(fdp, 3) else 0
    n_full = n + n_passive
    backend = BACKENDS[fdp.ConsumeIntInRange(0, len(BACKENDS) - 1)]
    options = {}
    if rarely(fdp, 4):
        damping = (fdp.ConsumeFloat(), fdp.ConsumeFloatInRange(0.0, 1.0), {"mode": "variable"})
        options["damping"] = damping[fdp.ConsumeIntInRange(0, 2)]
    for key in ("minimize_norm", "warm_start"):
        if rarely(fdp, 6):
            options[key] = fdp.ConsumeBool()
    kwargs = {}
    if n_passive:
        kwargs = {"n_full": n_full, "actuated": list(range(n))}
    h = call("hqp", "HQP.<constructor>", lambda: aq.HQP(n, backend=backend, **kwargs, **options))
    if h is None:
        return
    bounds = None
    if rarely(fdp, 3):
        half = np.array([fdp.ConsumeFloatInRange(0.0, 3.0) for _ in range(n)])
        bounds = (-half, half)
        call("hqp", "HQP.set_bounds", h.set_bounds, *bounds)
    if n_passive:
        call("hqp", "HQP.set_unactuated_velocity", h.set_unactuated_velocity, _vector(fdp, n_passive, bound=False))
    tasks = []
    for _ in range(1 + fdp.ConsumeIntInRange(0, 3)):
        level = [
            t
            for t in (
                call("hqp", "Equality/Inequality", _task, fdp, n, n_full)
                for _ in range(1 + fdp.ConsumeIntInRange(0, 2))
            )
            if t is not None
        ]  # noqa: E501
        if call("hqp", "HQP.add_level", h.add_level, level) is not None:
            tasks += level
    for _ in range(1 + fdp.ConsumeIntInRange(0, 2)):
        x = call("hqp", "HQP.solve", h.solve)
        if x is not None:
            _check_solution(h, x, bounds)
            call("hqp", "HQP.conflicts", h.conflicts)
        if tasks and fdp.ConsumeBool():
            t = tasks[fdp.ConsumeIntInRange(0, len(tasks) - 1)]
            matrix = t.A if isinstance(t, aq.Equality) else t.C
            rows, cols = matrix.shape
            new = _matrix(fdp, rows, cols)
            if isinstance(t, aq.Equality):
                call("hqp", "Equality.update", t.update, new, _vector(fdp, rows, bound=False))
            else:
                call("hqp", "Inequality.update", t.update, new, _vector(fdp, rows, bound=True))
