"""The ``hqp`` target of the fuzz harness: aq.HQP hierarchies of random equality / inequality levels built
from fuzzed arrays (any double, dtype, shape, layout), variable bounds, full-model actuation, every
backend and a few settings; solved, updated in place and solved again. x must never hold NaN or Inf.
"""

from __future__ import annotations

import numpy as np
from oracle import STATS, call, consume_array, rarely

import aeroqp as aq
from aeroqp.hqp import BACKENDS


def _task(fdp, n: int):
    m = fdp.ConsumeIntInRange(0 if rarely(fdp) else 1, 4)
    cols = n if not rarely(fdp) else fdp.ConsumeIntInRange(0, n + 2)
    M = consume_array(fdp, (m, cols))
    if fdp.ConsumeBool():
        weight = consume_array(fdp, (m,)) if rarely(fdp, 4) else None
        return call("hqp", "aq.Equality", aq.Equality, M, consume_array(fdp, (m,)), weight)
    lo, up = consume_array(fdp, (m,)), consume_array(fdp, (m,))
    if not rarely(fdp):  # mostly consistent bounds
        with np.errstate(all="ignore"):
            try:
                lo, up = np.minimum(lo, up) - 0.1, np.maximum(lo, up) + 0.1
            except (TypeError, ValueError):
                pass
    return call("hqp", "aq.Inequality", aq.Inequality, M, lo, up)


def _options(fdp) -> dict:
    options = {}
    if rarely(fdp, 4):
        options["damping"] = fdp.ConsumeFloat() if rarely(fdp) else fdp.ConsumeFloatInRange(0.0, 1.0)
    if rarely(fdp, 6):
        options["damping"] = {"mode": "variable", "lambda_max": fdp.ConsumeFloatInRange(0.0, 1.0),
                              "sigma_threshold": fdp.ConsumeFloatInRange(0.0, 1.0)}  # fmt: skip
    if rarely(fdp, 6):
        options["minimize_norm"] = fdp.ConsumeBool()
    if rarely(fdp, 6):
        options["warm_start"] = fdp.ConsumeBool()
    return options


def hqp_target(fdp) -> None:
    n = fdp.ConsumeIntInRange(1, 8)
    backend = fdp.PickValueInList(list(BACKENDS))
    kwargs = _options(fdp)
    if rarely(fdp, 4):
        kwargs["lower"] = consume_array(fdp, (n,))
        kwargs["upper"] = consume_array(fdp, (n,))
    h = call("hqp", "aq.HQP", lambda: aq.HQP(n, backend=backend, **kwargs))
    if h is None:
        return
    levels = []
    for _ in range(fdp.ConsumeIntInRange(0, 4)):
        tasks = [t for t in (_task(fdp, n) for _ in range(fdp.ConsumeIntInRange(1, 3))) if t is not None]
        if call("hqp", "HQP.add_level", h.add_level, tasks) is not None:
            levels.append(tasks)
    for _ in range(fdp.ConsumeIntInRange(1, 3)):
        x = call("hqp", "HQP.solve", h.solve)
        if x is not None:
            if x.shape != (n,):
                STATS.finding("hqp", "wrong shape", f"HQP.solve returned {x.shape} for n = {n}")
            STATS.calls["HQP.results"] = STATS.calls.get("HQP.results", 0) + 1
            if any(s not in ("satisfied", "best_effort", "infeasible") for s in h.results.level_status):
                STATS.finding("hqp", "bad status", str(h.results.level_status))
        if not levels:
            return
        task = fdp.PickValueInList(fdp.PickValueInList(levels))
        if isinstance(task, aq.Equality):
            A_new, b_new = consume_array(fdp, task.A.shape), consume_array(fdp, (task.rows,))
            call("hqp", "Equality.update", task.update, A_new, b_new)
        else:
            call("hqp", "Inequality.update", task.update, None, consume_array(fdp, (task.rows,)),
                 consume_array(fdp, (task.rows,)))  # fmt: skip
