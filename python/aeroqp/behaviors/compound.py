"""Compound behaviors: elementary behaviors in a fixed priority order (seed 000 section V-B).

A compound behavior is an ordered tuple of levels, level 0 the highest priority; each level names one or
more elementary behaviors (the C++ tasks of :mod:`aeroqp.tasks`). :class:`CompoundHierarchy` maps one
onto the levels of an :class:`aeroqp.HQP`, whose ``"nsb"`` backend does the null-space-based composition of
seed 000 eq 13 with the eq 12 compensation; the supervisor switches between such hierarchies.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

import aeroqp as aq
from aeroqp.errors import EmptyLevelError, ModelError, UnknownNameError

ELEMENTARY_BEHAVIORS: tuple[str, ...] = ("EEC", "FoV", "IV", "MJL")
"""The elementary behaviors of the seed 000 experiment (section VI-B): end-effector configuration,
relative field of view, inter-vehicle distance and mechanical joint limit avoidance."""


@dataclass(frozen=True)
class CompoundBehavior:
    """An ordered list of elementary behaviors mapped onto hierarchy levels.

    name: the paper's notation, priorities joined by ``+`` from the highest (``"IV+FoV+MJL"``).
    levels: one tuple of elementary behavior names per level, level 0 the highest priority.
    """

    name: str
    levels: tuple[tuple[str, ...], ...]

    def __post_init__(self) -> None:
        if not self.levels:
            raise EmptyLevelError(f"compound behavior {self.name!r}: levels is empty")
        seen: set[str] = set()
        for k, level in enumerate(self.levels):
            if not level:
                raise EmptyLevelError(f"compound behavior {self.name!r}: levels[{k}] names no behavior")
            for behavior in level:
                if behavior in seen:
                    raise ModelError(f"compound behavior {self.name!r}: {behavior!r} appears on two levels")
                seen.add(behavior)

    @classmethod
    def parse(cls, name: str) -> CompoundBehavior:
        """Build the behavior named in the paper's notation: ``"IV+FoV+MJL"`` -> three levels."""
        parts = tuple(part.strip() for part in name.split("+"))
        if any(not part for part in parts):
            raise EmptyLevelError(f"name {name!r}: an empty behavior between '+' signs")
        return cls(name, tuple((part,) for part in parts))

    @property
    def elementary(self) -> tuple[str, ...]:
        """Every elementary behavior of this compound behavior, highest priority first."""
        return tuple(behavior for level in self.levels for behavior in level)

    def priority_of(self, behavior: str) -> int:
        """The level (0 = highest) holding ``behavior``; raises UnknownNameError if it is absent."""
        for k, level in enumerate(self.levels):
            if behavior in level:
                return k
        raise UnknownNameError(f"behavior {behavior!r} is not in {self.name!r}; it holds {self.elementary}")


# seed 000 section VI-B: the four compound behaviors of the experiment.
EEC_MJL = CompoundBehavior.parse("EEC+MJL")
MJL_EEC = CompoundBehavior.parse("MJL+EEC")
FOV_MJL = CompoundBehavior.parse("FoV+MJL")
IV_FOV_MJL = CompoundBehavior.parse("IV+FoV+MJL")

PREDEFINED: dict[str, CompoundBehavior] = {b.name: b for b in (EEC_MJL, MJL_EEC, FOV_MJL, IV_FOV_MJL)}


class CompoundHierarchy:
    """A compound behavior mapped onto the levels of one :class:`aeroqp.HQP`, built once, refreshed per cycle.

    behavior: the compound behavior; its level k becomes HQP level k.
    tasks: elementary behavior name -> kernel task (:mod:`aeroqp.tasks`), updated by the caller each cycle
        (``task.update(robot.core_data)``); equality tasks give ``J zeta_dot = target_velocity``, inequality
        tasks ``velocity_lower <= J zeta_dot <= velocity_upper``, both with full-model Jacobians.
    robot: the :class:`aeroqp.VehicleManipulator` (actuated / non-actuated columns, seed 000 eq 5).
    backend: the HQP backend; ``"nsb"`` is the paper's null-space-based composition (seed 000 eq 13).
    compensate: move J_u zeta_u_dot of the measured non-actuated rates to the right-hand side (seed 000
        eq 12); without it the non-actuated motion is ignored.
    """

    def __init__(self, behavior: CompoundBehavior, tasks: Mapping[str, Any], robot: Any, *,
                 backend: str = "nsb", compensate: bool = True):
        missing = [name for name in behavior.elementary if name not in tasks]
        if missing:
            raise UnknownNameError(f"tasks: no task for {missing} of {behavior.name!r}; given: {sorted(tasks)}")
        self.behavior = behavior
        self.compensate = compensate
        self._n_u = robot.n_dof - robot.n_actuated
        self.hqp = aq.HQP(robot.n_actuated, backend=backend, n_full=robot.n_dof,
                          actuated=[int(i) for i in robot.actuated_indices])
        self._rows: list[tuple[Any, Any]] = []
        for level in behavior.levels:
            rows = []
            for name in level:
                task = tasks[name]
                if task.kind == aq.tasks.TaskKind.Equality:
                    row = aq.Equality(task.jacobian, task.target_velocity, name=name)
                else:
                    row = aq.Inequality(task.jacobian, task.velocity_lower, task.velocity_upper, name=name)
                rows.append(row)
                self._rows.append((task, row))
            self.hqp.add_level(rows)

    def solve(self, zeta_u_dot: np.ndarray) -> np.ndarray:
        """Reference velocity of the controlled variables (n_actuated,) from the tasks' current rows.

        zeta_u_dot: measured non-actuated rates (n_dof - n_actuated,), used only with ``compensate``.
        """
        for task, row in self._rows:
            if isinstance(row, aq.Equality):
                row.update(A=task.jacobian, b=task.target_velocity)
            else:
                row.update(C=task.jacobian, lower=task.velocity_lower, upper=task.velocity_upper)
        self.hqp.set_unactuated_velocity(zeta_u_dot if self.compensate else np.zeros(self._n_u))
        return np.asarray(self.hqp.solve(), dtype=float)
