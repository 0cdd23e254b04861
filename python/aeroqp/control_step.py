"""The control step: kinematics + tasks + strict hierarchy + solver workspace, one call per control cycle.

>>> import numpy as np, aeroqp as aq
>>> robot = aq.models.load("girona500")
>>> ee = aq.tasks.EndEffectorConfiguration(robot, robot.ee_frame, gain=20.0)
>>> yaw = aq.tasks.VehicleYaw(robot, gain=20.0)
>>> step = aq.ControlStep(robot, [[aq.Limits()], [ee], [yaw]])
>>> zeta = np.zeros(robot.n_dof); zeta[6:] = (0.0, 0.6, -0.8, 0.0)
>>> T = robot.ee_pose(zeta); T[0, 3] += 0.05
>>> step.set_pose_target(ee, T)
>>> v = step.step(zeta)              # zeta_c_dot, the actuated velocities (robot.actuated_indices order)
>>> v.shape
(8,)

``step(zeta, zeta_u_dot=None)`` runs in C++ with the GIL released: forward kinematics at ``zeta`` (n_dof,),
every task updated from it, their full-model Jacobians and velocity-level targets / bounds written into the
hierarchy in place, the non-actuated velocities ``zeta_u_dot`` (n_dof - n,; None: zero) moved to the
right-hand side by the solver (seed 000 eq 12), and the strict HQP solved. It allocates nothing once sized.

The form for a fast loop (e.g. 1 kHz) takes what the robot measures and writes into a buffer of its own::

    v = np.empty(step.n)                  # the command buffer, reused every cycle
    while running:
        step.track(ee, T_world_target, q, zeta_u, None, v)  # q: actuated coordinates (n,); zeta_u: pitch, roll
        send(v)                          # v holds this cycle's command until the next step writes it

``step_actuated(q, zeta_u=None, zeta_u_dot=None, out=None)`` is ``step`` at the zeta made of the actuated
coordinates q (``robot.actuated_indices`` order) and the non-actuated ones zeta_u (None: zero), without
assembling zeta in Python; ``track(task, T_world_desired, q, zeta_u=None, zeta_u_dot=None, out=None)`` sets
an end-effector target first, in the same call; ``out`` (``step``, ``step_actuated``, ``track``, ``solve``) is
a writable contiguous float64 (n,) array that receives the command and is returned itself, so a cycle
allocates no array. ``track`` is a plain CPython fast call (no pybind11 dispatch: its arguments are read
as given, keywords by name compare); for ``step``, ``step_actuated`` and ``solve`` pass the arguments
positionally in a fast loop: pybind11 looks a keyword up by interning its name, ~0.1-0.2 us per argument.

A level is a sequence of:

- tasks of :mod:`aeroqp.tasks` (C++, the fast path) built on the same robot;
- :class:`Limits`: the joint position and velocity limits of the actuated DOF as inequality rows of that
  level (or give them as ``bounds=Limits(...)``: hard variable bounds above every level);
- :class:`PythonTask`: rows computed in Python every cycle from the step's kinematics (the slower path:
  ``step`` then makes three calls into C++ instead of one).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from aeroqp import _core
from aeroqp.errors import BoundsError, EmptyLevelError, ShapeError, UnknownNameError
from aeroqp.hqp import HQP
from aeroqp.robot import VehicleManipulator, as_float_array

__all__ = ["ControlStep", "Limits", "PythonTask"]


@dataclass(frozen=True)
class Limits:
    """Joint position and velocity limits of the actuated DOF, as bounds on the actuated velocities.

    ``clamp(gain (q_min - q), -v_max, v_max) <= zeta_c_dot <= max(lower, min(v_max, gain (q_max - q)))``:
    one explicit-Euler step of period dt covers at most ``gain * dt`` of the distance left to a limit.

    position_gain: gain (1/s), > 0; the default 50 covers half the distance per 100 Hz step (not from the
    papers). q_min, q_max: position limits (n_actuated,; rad or m, +-inf allowed), default the model's arm
    limits and none on the vehicle. v_max: velocity limits (n_actuated,; rad/s or m/s, > 0, +inf allowed),
    default the model's arm velocity limits and none on the vehicle. Vectors are in the order of
    ``robot.actuated_indices``.
    """

    position_gain: float = _core.ActuationLimits.DEFAULT_POSITION_GAIN
    q_min: Any = None
    q_max: Any = None
    v_max: Any = None


class PythonTask:
    """A task whose rows are computed in Python every cycle (the slower path).

    ``fn(data)`` is called by :meth:`ControlStep.step` after the kinematics update, with ``data`` the step's
    :class:`aeroqp._core.KinematicsData` at this cycle's zeta (``data.zeta``, ``data.frame_pose(f)``,
    ``_core.frame_jacobian(step.model, data, f, J)``). An equality returns ``(A, b)``, an inequality
    ``(C, lower, upper)``: A / C of shape (rows, n_dof) with ``full_model`` (the Jacobian over zeta_dot; the
    solver keeps the actuated columns and moves J_u zeta_u_dot to the right-hand side) or (rows, n) over the
    actuated velocities; b, lower, upper (rows,). weight: optional per-row weights of an equality.
    """

    def __init__(
        self,
        fn: Callable[[_core.KinematicsData], tuple[np.ndarray, ...]],
        rows: int,
        *,
        kind: str = "equality",
        full_model: bool = True,
        weight: Any = None,
        name: str = "python_task",
    ) -> None:
        if not callable(fn):
            raise ShapeError(f"fn: expected a callable, got {type(fn).__name__}")
        if not isinstance(rows, int | np.integer) or rows < 1:
            raise ShapeError(f"rows: expected a positive integer, got {rows!r}")
        if kind not in ("equality", "inequality"):
            raise UnknownNameError(f"kind: unknown task kind {kind!r}; known: equality, inequality")
        if weight is not None and kind != "equality":
            raise ShapeError("weight: only an equality task has row weights")
        self.fn = fn
        self.rows = int(rows)
        self.kind = kind
        self.full_model = bool(full_model)
        self.weight = None if weight is None else as_float_array(weight, "weight", (self.rows,))
        self.name = name
        self.id: tuple[int, int] | None = None

    def _attach(self, core: _core.ControlStep, level: int) -> None:
        if self.id is not None:
            raise ShapeError(f"task {self.name!r}: already added to a control step (create a new PythonTask)")
        cols = core.n_dof if self.full_model else core.n
        zeros = np.zeros((self.rows, cols), order="F")
        if self.kind == "equality":
            self.id = core.add_equality(level, zeros, np.zeros(self.rows), self.weight, self.name)
        else:
            inf = np.full(self.rows, np.inf)
            self.id = core.add_inequality(level, zeros, -inf, inf, self.name)

    def _write(self, core: _core.ControlStep) -> None:
        out = self.fn(core.data)
        expected = 2 if self.kind == "equality" else 3
        if not isinstance(out, tuple) or len(out) != expected:
            what = "(A, b)" if self.kind == "equality" else "(C, lower, upper)"
            raise ShapeError(f"task {self.name!r}: fn must return a tuple {what}, got {type(out).__name__}")
        core.set_matrix(self.id, out[0])
        if self.kind == "equality":
            core.set_target(self.id, out[1])
        else:
            core.set_bounds(self.id, out[1], out[2])


class ControlStep:
    """Kinematics + tasks + strict hierarchy + solver workspace of one robot (see the module docstring).

    robot: the :class:`aeroqp.VehicleManipulator` (or its ``core_model``) the tasks are built on.
    levels: the hierarchy, highest priority first; each level a sequence of tasks (:mod:`aeroqp.tasks`),
    :class:`Limits` and :class:`PythonTask`. bounds: optional :class:`Limits` as hard variable bounds
    (at most one Limits in total). backend and further options: the solver settings, as for
    :class:`aeroqp.HQP` (damping, metric, tolerances, activation, redundancy, ...).

    The step keeps every task it holds alive; targets are set per cycle with :meth:`set_pose_target`,
    :meth:`set_reference` (or the tasks' own setters, which cost more through the bindings).
    """

    def __init__(
        self,
        robot: VehicleManipulator | _core.KinematicsModel,
        levels: Iterable[Sequence[Any]] = (),
        *,
        bounds: Limits | None = None,
        backend: str = "auto",
        **options: Any,
    ) -> None:
        model = robot.core_model if isinstance(robot, VehicleManipulator) else robot
        if not isinstance(model, _core.KinematicsModel):
            raise ShapeError(f"robot: expected an aeroqp.VehicleManipulator, got {type(robot).__name__}")
        self.robot = robot
        self._core = _core.ControlStep(model, HQP(model.n_actuated, backend=backend, **options).settings)
        self._python_tasks: list[PythonTask] = []
        self._levels: list[list[Any]] = []
        if bounds is not None:
            if not isinstance(bounds, Limits):
                raise ShapeError(f"bounds: expected an aeroqp.Limits, got {type(bounds).__name__}")
            self._configure_limits(bounds)
            self._core.limits_as_bounds()
        for level in levels:
            self.add_level(level)

    # ---- structure -------------------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of decision variables: the actuated velocities."""
        return self._core.n

    @property
    def n_dof(self) -> int:
        """Length of zeta: the model's generalized coordinates (6 vehicle + n_arm)."""
        return self._core.n_dof

    @property
    def num_levels(self) -> int:
        """Number of priority levels of the hierarchy (the limits level included when placed as one)."""
        return self._core.num_levels

    @property
    def levels(self) -> list[list[Any]]:
        """The items of every level, as added."""
        return [list(level) for level in self._levels]

    @property
    def model(self) -> _core.KinematicsModel:
        """The C++ kinematics model the step runs on."""
        return self._core.model

    @property
    def core(self) -> _core.ControlStep:
        """The C++ step (aeroqp._core.ControlStep)."""
        return self._core

    def add_level(self, items: Sequence[Any] | Any) -> int:
        """Appends a level (lowest priority so far) holding ``items`` (a sequence, or one item); returns its
        index."""
        items = [items] if isinstance(items, _core.Task | Limits | PythonTask) else list(items)
        if not items:
            raise EmptyLevelError(f"level {self.num_levels}: a level needs at least one task")
        # Everything that can fail is checked before the level exists: a failed add_level changes nothing.
        seen: set[int] = set()
        limits = [item for item in items if isinstance(item, Limits)]
        for i, item in enumerate(items):
            where = f"levels[{self.num_levels}][{i}]"
            if not isinstance(item, _core.Task | Limits | PythonTask):
                raise ShapeError(
                    f"{where}: expected an aeroqp.tasks task, aeroqp.Limits or aeroqp.PythonTask, "
                    f"got {type(item).__name__}"
                )
            if isinstance(item, _core.Task | PythonTask) and id(item) in seen:
                raise ShapeError(f"{where}: the same task appears twice in the level")
            seen.add(id(item))
            if isinstance(item, _core.Task):
                self._core.check_task(item)
            elif isinstance(item, PythonTask) and item.id is not None:
                raise ShapeError(f"{where}: PythonTask {item.name!r} already belongs to a control step")
        if limits and (len(limits) > 1 or self._core.limit_placement != _core.LimitPlacement.none):
            raise BoundsError("limits: the actuation limits are already placed (one Limits per step)")
        if limits:
            self._configure_limits(limits[0])
        level = self._core.add_level()
        for item in items:
            if isinstance(item, _core.Task):
                self._core.add_task(level, item)
            elif isinstance(item, Limits):
                self._core.add_limits(level)
            else:
                item._attach(self._core, level)
                self._python_tasks.append(item)
        self._levels.append(items)
        if self._python_tasks:
            self.step = self._step_with_python_tasks  # type: ignore[method-assign]
            self.step_actuated = self._step_actuated_with_python_tasks  # type: ignore[method-assign]
            self.track = self._track_with_python_tasks  # type: ignore[method-assign]
        else:
            # One call per cycle: the instance attributes are the C++ methods themselves (no Python frame).
            self.step = self._core.step  # type: ignore[method-assign]
            self.step_actuated = self._core.step_actuated  # type: ignore[method-assign]
            self.track = self._core.track  # type: ignore[method-assign]
        return level

    def _configure_limits(self, limits: Limits) -> None:
        """Validates every field of ``limits``, then sets them on the step's actuation limits."""
        core = self._core.limits
        n = self.n
        gain = float(limits.position_gain)
        if not (np.isfinite(gain) and gain > 0.0):
            raise BoundsError(f"position_gain: expected a finite gain > 0 (1/s), got {limits.position_gain!r}")
        q_min = as_float_array(core.position_lower if limits.q_min is None else limits.q_min, "q_min", (n,),
                               allow_inf=True)
        q_max = as_float_array(core.position_upper if limits.q_max is None else limits.q_max, "q_max", (n,),
                               allow_inf=True)
        v_max = as_float_array(core.velocity_limit if limits.v_max is None else limits.v_max, "v_max", (n,),
                               allow_inf=True)
        if np.any(q_min > q_max) or np.any(q_min == np.inf) or np.any(q_max == -np.inf):
            raise BoundsError("q_min / q_max: every entry needs q_min <= q_max, q_min < +inf and q_max > -inf")
        if np.any(v_max <= 0.0):
            raise BoundsError("v_max: every velocity limit must be > 0 (+inf: unlimited)")
        core.position_gain = gain
        core.set_position_limits(q_min, q_max)
        core.set_velocity_limits(v_max)

    @property
    def limits(self) -> _core.ActuationLimits:
        """The live actuation limits (position gain, position and velocity limits; changes apply next step)."""
        return self._core.limits

    def set_weight(self, task: _core.Task, weight: Any) -> None:
        """Per-row weights (rows,) >= 0 of an equality task within its level."""
        self._core.set_weight(task, weight)

    def set_gain_scale(self, task: _core.Task, scale: Any) -> None:
        """Per-row multipliers (rows,) of an equality task's gain on its error: row i of its target becomes
        ``feedforward_i + scale_i * gain * error_i - drift_i`` (e.g. 2 on the rotational rows of an
        end-effector task gives the quaternion error sin(theta / 2) the small-angle gain of theta)."""
        self._core.set_gain_scale(task, scale)

    # ---- targets ---------------------------------------------------------------------------------------
    def set_pose_target(self, task: _core.EndEffectorConfiguration, T_world_desired: Any, twist: Any = None) -> None:
        """Target pose T_world_desired (4, 4) and twist [v; w] (6,; world, m/s and rad/s; None: zero)."""
        self._core.set_pose_target(task, T_world_desired, twist)

    def set_reference(self, task: _core.SelectionTask, reference: Any, rate: Any = None) -> None:
        """Reference (rows,) of a selection task (yaw, position, posture) and optionally its rate (rows,)."""
        self._core.set_reference(task, reference, rate)

    # ---- every cycle -----------------------------------------------------------------------------------
    def step(self, zeta: Any, zeta_u_dot: Any = None, out: np.ndarray | None = None) -> np.ndarray:
        """One control cycle at configuration zeta (n_dof,; m, rad) with the non-actuated velocities
        zeta_u_dot (n_dof - n,; m/s, rad/s; None: zero): returns the actuated velocity command zeta_c_dot
        (n,; m/s, rad/s).

        out: optional writable, contiguous float64 array (n,) that receives the command and is returned
        itself (nothing allocated: the 1 kHz form); it holds this cycle's command until the next call that
        writes it. Without it every call returns a new array."""
        return self._core.step(zeta, zeta_u_dot, out)

    def step_actuated(
        self, q: Any, zeta_u: Any = None, zeta_u_dot: Any = None, out: np.ndarray | None = None
    ) -> np.ndarray:
        """One control cycle from the actuated coordinates q (n,; m, rad, ``robot.actuated_indices`` order:
        x, y, z, yaw, then the arm joints) and the non-actuated ones zeta_u (n_dof - n,; rad, e.g. the
        measured pitch and roll; None: zero), as :meth:`step` at the zeta they make, without assembling it.
        zeta_u_dot and out as for :meth:`step`."""
        return self._core.step_actuated(q, zeta_u, zeta_u_dot, out)

    def track(
        self,
        task: _core.EndEffectorConfiguration,
        T_world_desired: Any,
        q: Any,
        zeta_u: Any = None,
        zeta_u_dot: Any = None,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        """One end-effector tracking cycle in one call: :meth:`set_pose_target` (task, T_world_desired (4, 4);
        zero twist) then :meth:`step_actuated` (q, zeta_u, zeta_u_dot, out). With a twist feed-forward, call
        the two."""
        return self._core.track(task, T_world_desired, q, zeta_u, zeta_u_dot, out)

    def _step_with_python_tasks(self, zeta: Any, zeta_u_dot: Any = None, out: np.ndarray | None = None) -> np.ndarray:
        core = self._core
        core.update(zeta)
        return self._solve_with_python_tasks(zeta_u_dot, out)

    def _step_actuated_with_python_tasks(
        self, q: Any, zeta_u: Any = None, zeta_u_dot: Any = None, out: np.ndarray | None = None
    ) -> np.ndarray:
        self._core.update_actuated(q, zeta_u)
        return self._solve_with_python_tasks(zeta_u_dot, out)

    def _track_with_python_tasks(
        self,
        task: _core.EndEffectorConfiguration,
        T_world_desired: Any,
        q: Any,
        zeta_u: Any = None,
        zeta_u_dot: Any = None,
        out: np.ndarray | None = None,
    ) -> np.ndarray:
        self._core.set_pose_target(task, T_world_desired)
        return self._step_actuated_with_python_tasks(q, zeta_u, zeta_u_dot, out)

    def _solve_with_python_tasks(self, zeta_u_dot: Any, out: np.ndarray | None) -> np.ndarray:
        core = self._core
        for task in self._python_tasks:
            task._write(core)
        return core.solve(zeta_u_dot, out)

    @property
    def results(self) -> _core.HqpResults:
        """Results of the last solve (x, level_residuals, level_status, active, bound_active, ...)."""
        return self._core.results

    @property
    def command(self) -> np.ndarray:
        """The actuated velocity command zeta_c_dot (n,) of the last step."""
        return self._core.command

    @property
    def zeta_dot(self) -> np.ndarray:
        """zeta_dot (n_dof,) of the last step: the command and the given zeta_u_dot."""
        return self._core.zeta_dot

    @property
    def data(self) -> _core.KinematicsData:
        """The step's kinematics at the zeta of the last step."""
        return self._core.data

    @property
    def settings(self) -> _core.HqpSettings:
        """The C++ solver settings (changes apply at the next step)."""
        return self._core.settings

    def reset(self) -> None:
        """Forgets the solver's warm starts, activation states and locks."""
        self._core.reset()
