"""Strict hierarchical quadratic programs: ``aq.HQP``, ``aq.Equality``, ``aq.Inequality``, ``aq.solve_hqp``.

Level 0 is the highest priority. Level k minimises its own violation -- least squares on its equality rows
``A x = b`` (optionally weighted) and on the part of its inequality rows ``lower <= C x <= upper`` outside the
bounds -- among all x that keep every higher level at its optimum; variable bounds hold at every level.
An infeasible or conflicting level is reported in :attr:`HQP.results`, never raised.

>>> import numpy as np, aeroqp as aq
>>> h = aq.HQP(3)
>>> h.add_level([aq.Inequality(np.eye(3), -np.ones(3), np.ones(3))])
0
>>> h.add_level([aq.Equality(np.array([[1.0, 1.0, 0.0]]), np.array([4.0]))])
1
>>> h.solve()
array([1., 1., 0.])

Backends (``backend=``): ``"active_set"`` (default for small problems: the C++ primal active-set method,
warm-started), ``"cascade"`` (reference: one proxsuite proxqp per level), ``"recursion"`` (seed 002
eq 12-14), ``"nsb"`` (seed 000 eq 13) -- these two take equality levels only -- and ``"activation"``
(seed 002 eq 17-18: inequality rows as hysteretic activations inside the recursion).

A task may carry the full-model Jacobian (``n_full`` columns): give ``HQP(n, n_full=..., actuated=...)``
and the non-actuated velocities with :meth:`HQP.set_unactuated_velocity`; the solver keeps the actuated
columns and moves ``J_u zeta_u_dot`` to the right-hand side (seed 000 eq 12).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np

from aeroqp import _core
from aeroqp.errors import EmptyLevelError, ShapeError, UnknownNameError

__all__ = ["HQP", "Equality", "Inequality", "HqpResults", "solve_hqp", "BACKENDS"]

BACKENDS: tuple[str, ...] = ("auto", "active_set", "cascade", "recursion", "nsb", "activation")
HqpResults = _core.HqpResults


def _array(value: Any, what: str, kind: str) -> np.ndarray:
    """``value`` as a float64 array with positive strides (bound by the C++ side without a copy)."""
    try:
        a = np.asarray(value)
    except (TypeError, ValueError) as exc:
        raise ShapeError(f"{what}: expected {kind} of real numbers ({exc})") from None
    if a.dtype.kind not in "iuf":
        raise ShapeError(f"{what}: expected {kind} of real numbers, got dtype {a.dtype}")
    a = a.astype(np.float64, copy=False)
    if any(s < 0 for s in a.strides):  # (a size-1 axis may carry a negative stride even when contiguous)
        a = a.copy()
    return a


def _matrix(value: Any, what: str) -> np.ndarray:
    a = _array(value, what, "a 2-D array")
    if a.ndim != 2:
        raise ShapeError(f"{what}: expected a 2-D array, got {a.ndim} dimension(s) of shape {a.shape}")
    return a


def _task_matrix(value: Any, what: str) -> np.ndarray:
    """A task's matrix: 2-D with at least one row (its own problems are reported before its vectors')."""
    a = _matrix(value, what)
    if a.shape[0] < 1:
        raise EmptyLevelError(f"{what}: a task needs at least one row, got shape {a.shape}")
    return a


def _vector(
    value: Any, what: str, size: int | None = None, fill: float | None = None, rows_of: str = ""
) -> np.ndarray:
    """``value`` as a 1-D float64 array of ``size`` entries (a scalar is broadcast; None gives ``fill``).
    ``rows_of`` names the matrix whose rows set ``size`` (named in the message of a wrong length)."""
    if value is None and fill is not None and size is not None:
        return np.full(size, fill)
    a = _array(value, what, "a 1-D array")
    if a.ndim == 0 and size is not None:
        a = np.full(size, float(a))
    if a.ndim != 1:
        raise ShapeError(f"{what}: expected a 1-D array, got {a.ndim} dimension(s) of shape {a.shape}")
    if size is not None and a.shape[0] != size:
        per_row = f" (one per row of {rows_of})" if rows_of else ""
        raise ShapeError(f"{what}: expected {size} entries{per_row}, got {a.shape[0]}")
    return a


class _Task:
    """Common part of Equality and Inequality: once added to an HQP, updates go to the C++ problem."""

    name: str
    _hqp: HQP | None
    _id: tuple[int, int] | None

    def _attach(self, hqp: HQP, task_id: tuple[int, int]) -> None:
        if self._hqp is not None:
            raise ShapeError(f"task {self.name or ''!s}: already added to a hierarchy (create a new task)")
        self._hqp, self._id = hqp, task_id

    @property
    def level(self) -> int | None:
        """The level the task was added to (None before add_level)."""
        return None if self._id is None else self._id[0]


class Equality(_Task):
    """Equality task ``A x = b``.

    A: (m, n) over the decision variables, or (m, n_full) with the full-model Jacobian.
    b: (m,) target (units of the task velocity). weight: optional (m,) per-row weights >= 0 within the level.
    """

    def __init__(self, A: Any, b: Any, weight: Any = None, name: str = "") -> None:
        self.A = _task_matrix(A, "A")
        self.b = _vector(b, "b", self.A.shape[0], rows_of="A")
        self.weight = None if weight is None else _vector(weight, "weight", self.A.shape[0], rows_of="A")
        self.name = name
        self._hqp, self._id = None, None

    @property
    def rows(self) -> int:
        """Number of equality rows (the rows of A)."""
        return int(self.A.shape[0])

    def update(self, A: Any = None, b: Any = None, weight: Any = None) -> None:
        """Replaces A, b and/or the weights in place (same shapes); no rebuild of the hierarchy."""
        problem = self._hqp._problem if self._hqp is not None else None
        if A is not None:
            A = _matrix(A, "A")
            if problem is not None:
                problem.set_matrix(self._id, A)
            elif A.shape != self.A.shape:
                raise ShapeError(f"A: expected shape {self.A.shape}, got {A.shape}")
            self.A = A
        if b is not None:
            b = _vector(b, "b", self.rows, rows_of="A")
            if problem is not None:
                problem.set_target(self._id, b)
            self.b = b
        if weight is not None:
            weight = _vector(weight, "weight", self.rows, rows_of="A")
            if problem is not None:
                problem.set_weight(self._id, weight)
            self.weight = weight


class Inequality(_Task):
    """Inequality task ``lower <= C x <= upper``.

    C: (m, n) or (m, n_full). lower, upper: (m,) bounds, -inf / +inf where unbounded (None: unbounded side;
    a scalar is broadcast). lower <= upper.
    """

    def __init__(self, C: Any, lower: Any = None, upper: Any = None, name: str = "") -> None:
        self.C = _task_matrix(C, "C")
        m = self.C.shape[0]
        self.lower = _vector(lower, "lower", m, fill=-np.inf, rows_of="C")
        self.upper = _vector(upper, "upper", m, fill=np.inf, rows_of="C")
        self.name = name
        self._hqp, self._id = None, None

    @property
    def rows(self) -> int:
        """Number of inequality rows (the rows of C)."""
        return int(self.C.shape[0])

    def update(self, C: Any = None, lower: Any = None, upper: Any = None) -> None:
        """Replaces C and/or the bounds in place (same shapes); no rebuild of the hierarchy."""
        problem = self._hqp._problem if self._hqp is not None else None
        if C is not None:
            C = _matrix(C, "C")
            if problem is not None:
                problem.set_matrix(self._id, C)
            elif C.shape != self.C.shape:
                raise ShapeError(f"C: expected shape {self.C.shape}, got {C.shape}")
            self.C = C
        if lower is not None or upper is not None:
            lo = self.lower if lower is None else _vector(lower, "lower", self.rows, rows_of="C")
            up = self.upper if upper is None else _vector(upper, "upper", self.rows, rows_of="C")
            if problem is not None:
                problem.set_bounds(self._id, lo, up)
            self.lower, self.upper = lo, up


def _damping(value: Any) -> _core.DampingSettings:
    d = _core.DampingSettings()
    if value is None:
        return d
    if isinstance(value, int | float):
        d.mode = _core.DampingMode.constant
        d.lambda_ = float(value)
        return d
    if isinstance(value, dict):
        unknown = set(value) - {"mode", "lambda_", "lambda_max", "sigma_threshold"}
        if unknown:
            raise UnknownNameError(f"damping: unknown keys {sorted(unknown)}; known: mode, lambda_, lambda_max, "
                                   "sigma_threshold")
        mode = value.get("mode", "variable")
        if mode not in ("none", "constant", "variable"):
            raise UnknownNameError(f"damping.mode: unknown {mode!r}; known: none, constant, variable")
        d.mode = getattr(_core.DampingMode, mode)
        for key in ("lambda_", "lambda_max", "sigma_threshold"):
            if key in value:
                setattr(d, key, float(value[key]))
        return d
    raise ShapeError(f"damping: expected None, a float or a dict, got {type(value).__name__}")


def _set_fields(obj: Any, values: dict[str, Any], what: str) -> None:
    known = [k for k in dir(obj) if not k.startswith("_")]
    for key, v in values.items():
        if key not in known:
            raise UnknownNameError(f"{what}: unknown key {key!r}; known: {', '.join(known)}")
        setattr(obj, key, v)


class HQP:
    """A strict hierarchy over ``n`` decision variables, solved in C++.

    n: number of decision variables (the actuated velocities). n_full / actuated: full model size and the
    indices of the actuated velocities, for tasks given with full-model Jacobians (seed 000 eq 12).
    lower / upper: optional variable bounds (n,), +-inf allowed. backend: one of :data:`BACKENDS`.
    Further keyword options set the solver settings (see :meth:`configure`).
    """

    def __init__(
        self,
        n: int,
        *,
        backend: str = "auto",
        n_full: int | None = None,
        actuated: Sequence[int] | None = None,
        lower: Any = None,
        upper: Any = None,
        **options: Any,
    ) -> None:
        if not isinstance(n, int | np.integer) or n < 1:
            raise ShapeError(f"n: expected a positive integer number of variables, got {n!r}")
        self._problem = _core.HqpProblem(int(n))
        self._solver = _core.HqpSolver()
        self._tasks: list[list[_Task]] = []
        if n_full is not None or actuated is not None:
            if n_full is None or actuated is None:
                raise ShapeError("n_full and actuated: give both for full-model tasks")
            self._problem.set_actuation(int(n_full), [int(i) for i in actuated])
        if lower is not None or upper is not None:
            self.set_bounds(lower, upper)
        self.backend = backend
        self.configure(**options)

    # ---- structure -------------------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of decision variables (the actuated velocities when some columns are passive)."""
        return int(self._problem.n)

    @property
    def n_full(self) -> int:
        """Number of columns of the full task matrices (actuated + passive variables)."""
        return int(self._problem.n_full)

    @property
    def num_levels(self) -> int:
        """Number of priority levels added so far."""
        return int(self._problem.num_levels)

    @property
    def levels(self) -> list[list[_Task]]:
        """The tasks of every level, as added."""
        return [list(level) for level in self._tasks]

    @property
    def problem(self) -> _core.HqpProblem:
        """The underlying C++ problem (aeroqp._core.HqpProblem)."""
        return self._problem

    def add_level(self, tasks: Iterable[Equality | Inequality]) -> int:
        """Appends a level (lowest priority so far) holding ``tasks``; returns its index."""
        tasks = list(tasks)
        if not tasks:
            raise EmptyLevelError(f"level {self.num_levels}: a level needs at least one task")
        for i, t in enumerate(tasks):
            if not isinstance(t, Equality | Inequality):
                raise ShapeError(f"tasks[{i}]: expected aq.Equality or aq.Inequality, got {type(t).__name__}")
            if t._hqp is not None:
                raise ShapeError(f"tasks[{i}]: already added to a hierarchy (create a new task)")
        # The tasks are first added to a scratch problem of the same shape: a task the kernel refuses (NaN,
        # wrong width, lower > upper) raises there and leaves this hierarchy untouched (no empty level).
        probe = _core.HqpProblem(self.n)
        if self.n_full != self.n:
            probe.set_actuation(self.n_full, list(self._problem.actuated))
        for target in (probe, self._problem):
            level = target.add_level()
            ids = [self._add_task(target, level, i, t) for i, t in enumerate(tasks)]
        for t, tid in zip(tasks, ids, strict=True):
            t._attach(self, tid)
        self._tasks.append(tasks)
        return level

    @staticmethod
    def _add_task(problem: _core.HqpProblem, level: int, i: int, t: Equality | Inequality) -> tuple[int, int]:
        name = t.name or f"level {level} task {i}"
        if isinstance(t, Equality):
            return problem.add_equality(level, t.A, t.b, t.weight, name)
        return problem.add_inequality(level, t.C, t.lower, t.upper, name)

    def set_bounds(self, lower: Any = None, upper: Any = None) -> None:
        """Variable bounds lower <= x <= upper (n,), +-inf allowed (None: unbounded side)."""
        lo = _vector(lower, "lower", self.n, fill=-np.inf)
        up = _vector(upper, "upper", self.n, fill=np.inf)
        self._problem.set_variable_bounds(lo, up)

    def clear_bounds(self) -> None:
        """Removes the variable bounds (every variable unbounded again)."""
        self._problem.clear_variable_bounds()

    def set_unactuated_velocity(self, zeta_u_dot: Any) -> None:
        """The non-actuated velocities zeta_u_dot (n_full - n,) of this cycle (seed 000 eq 12)."""
        self._problem.set_unactuated_velocity(_vector(zeta_u_dot, "zeta_u_dot", self.n_full - self.n))

    def set_joint_state(
        self, q: Any, q_lower: Any, q_upper: Any, vehicle: Sequence[bool] | None = None
    ) -> None:
        """Positions and limits of the variables (n,) for seed 002 Algorithm 1 / eq 22; vehicle: n flags
        of the vehicle DOF (never locked)."""
        if vehicle is not None:
            self._problem.set_vehicle_dofs([bool(v) for v in vehicle])
        self._problem.set_joint_state(
            _vector(q, "q", self.n), _vector(q_lower, "q_lower", self.n), _vector(q_upper, "q_upper", self.n)
        )

    # ---- settings --------------------------------------------------------------------------------------
    @property
    def settings(self) -> _core.HqpSettings:
        """The C++ solver settings (aeroqp._core.HqpSettings); changes apply at the next solve."""
        return self._solver.settings

    @property
    def backend(self) -> str:
        """Name of the QP backend that solves inequality levels (settable by name)."""
        return self._solver.settings.backend.name

    @backend.setter
    def backend(self, name: str) -> None:
        s = self._solver.settings
        s.backend = _core.backend_from_string(name)
        self._solver.settings = s

    def configure(self, **options: Any) -> None:
        """Sets solver options: damping (None, a constant lambda, or a dict with mode/lambda_/lambda_max/
        sigma_threshold), metric (n weights > 0), rank_tol, truncation, feasibility_tol, slack_tol,
        satisfied_tol, max_iterations, minimize_norm, warm_start, auto_max_variables, and dicts for
        activation (alpha, delta, gain, dt), redundancy (enabled, epsilon, main_level, lock_gain) and
        cascade (eps_abs, max_iter, max_iter_in)."""
        s = self._solver.settings
        for key, value in options.items():
            if key == "damping":
                s.damping = _damping(value)
            elif key == "metric":
                s.metric = _vector(value, "metric", self.n)
            elif key in ("activation", "redundancy", "cascade"):
                sub = getattr(s, key)
                _set_fields(sub, dict(value), key)
                setattr(s, key, sub)
            elif key in ("rank_tol", "truncation", "feasibility_tol", "slack_tol", "satisfied_tol"):
                setattr(s, key, float(value))
            elif key in ("max_iterations", "auto_max_variables"):
                setattr(s, key, int(value))
            elif key in ("minimize_norm", "warm_start"):
                setattr(s, key, bool(value))
            else:
                raise UnknownNameError(f"option {key!r} is unknown; see HQP.configure")
        self._solver.settings = s

    # ---- solving ---------------------------------------------------------------------------------------
    def solve(self) -> np.ndarray:
        """Solves the hierarchy (the GIL is released meanwhile) and returns x (n,)."""
        return self._solver.solve(self._problem).x

    @property
    def results(self) -> _core.HqpResults:
        """Results of the last solve: x, level_residuals, level_status ("satisfied" / "best_effort" /
        "infeasible"), level_damping, level_iterations, active (per inequality row: -1 at lower, +1 at upper,
        0 inside), bound_active, locked, manipulability, iterations, status, backend."""
        return self._solver.results

    def reset(self) -> None:
        """Forgets warm starts, activation states and locks (the next solve re-sizes)."""
        self._solver.reset()

    def conflicts(self, tol: float = 1e-6) -> list[_core.HqpLevelConflict]:
        """Infeasibility attribution of the last solve: for every unsatisfied level, its violated rows
        (``violated``: level, task, row, violation) and the higher-level rows or variable bounds that hold
        the solution there (``blocking``: level (-1 = bound), task, row, multiplier), or ``internal`` when
        the level's own rows contradict each other. See cpp/include/aeroqp/hqp/conflicts.hpp."""
        return _core.explain_conflicts(self._problem, self._solver.results, tol)


def solve_hqp(
    levels: Sequence[Sequence[Equality | Inequality] | Equality | Inequality],
    n: int | None = None,
    *,
    lower: Any = None,
    upper: Any = None,
    backend: str = "auto",
    **options: Any,
) -> np.ndarray:
    """One-shot solve: ``levels`` lists the levels, highest first, each a task or a list of tasks.

    n defaults to the column count of the first task. Returns x (n,). Options as in :class:`HQP`.
    """
    levels = [[lv] if isinstance(lv, Equality | Inequality) else list(lv) for lv in levels]
    if not levels:
        raise EmptyLevelError("levels: the hierarchy needs at least one level")
    if n is None:
        first = next((t for lv in levels for t in lv), None)
        if first is None:
            raise EmptyLevelError("levels: every level is empty")
        n = (first.A if isinstance(first, Equality) else first.C).shape[1]
    h = HQP(n, backend=backend, lower=lower, upper=upper, **options)
    for lv in levels:
        h.add_level(lv)
    return h.solve()
