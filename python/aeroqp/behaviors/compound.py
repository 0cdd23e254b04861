"""Compound behaviors: elementary behaviors in a fixed priority order (seed 000 section V-B).

A compound behavior is an ordered tuple of levels, level 0 the highest priority; each level names one or
more elementary behaviors (the C++ tasks of :mod:`aeroqp.tasks`). The NSB composition of seed 000 eq 13
is the hierarchical solver's job (:class:`aeroqp.HQP`); this module only fixes *which* behaviors sit on
*which* level, so that the supervisor can switch between the allowed combinations.
"""

from __future__ import annotations

from dataclasses import dataclass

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
