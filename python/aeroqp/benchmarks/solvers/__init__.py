"""Solver adapters by name. Each module imports its library at import time and raises
:class:`aeroqp.benchmarks.harness.SolverUnavailable` when it cannot; :func:`load` turns any import failure into that."""

from __future__ import annotations

import importlib
from collections.abc import Callable
from functools import partial

from aeroqp.errors import UnknownNameError

from ..harness import Solver, SolverUnavailable
from ..problem import Problem

SOLVERS: dict[str, tuple[str, dict[str, str]]] = {
    "aeroqp": ("aeroqp_ik", {}),
    "daqp-hier": ("daqp_hier", {}),
    "embodik": ("embodik_ik", {}),
    "placo": ("placo_ik", {}),
    "pink-daqp": ("pink_ik", {"qp": "daqp"}),
    "pink-quadprog": ("pink_ik", {"qp": "quadprog"}),
    "pink-proxqp": ("pink_ik", {"qp": "proxqp"}),
    "mink-daqp": ("mink_ik", {"qp": "daqp"}),
}
"""Benchmark name -> (adapter module, keyword options of its ``make``). aeroqp first: the ratios refer to it."""

STRICT: frozenset[str] = frozenset({"aeroqp", "daqp-hier", "embodik"})
"""Strict-priority solvers (4 levels); the others are weighted (costs + hard limits)."""


def load(name: str) -> Callable[[Problem], Solver]:
    """The factory ``problem -> solver`` of benchmark solver ``name``; SolverUnavailable if it cannot load."""
    if name not in SOLVERS:
        raise UnknownNameError(f"solver: unknown solver {name!r}; known: {', '.join(SOLVERS)}")
    module_name, options = SOLVERS[name]
    try:
        module = importlib.import_module(f"{__name__}.{module_name}")
    except SolverUnavailable:
        raise
    except Exception as exc:  # a broken wheel fails in many ways (ImportError, OSError, AttributeError)
        raise SolverUnavailable(f"{module_name} failed to import: {type(exc).__name__}: {exc}") from exc
    return partial(module.make, **options)
