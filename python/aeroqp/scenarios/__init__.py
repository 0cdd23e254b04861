"""Closed-loop scenarios reproducing the papers' experiments, registered by name.

A scenario module defines a function ``run(seed=0, duration=None, **options) -> ScenarioResult`` and
registers it with :func:`register`. The command line (``aeroqp scenario NAME``) and the batch runner find
scenarios here; importing this package imports every scenario module listed in ``_MODULES``.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from aeroqp.errors import UnknownNameError


@dataclass
class ScenarioResult:
    """Outcome of one scenario run.

    metrics: JSON-serialisable numbers and flags (units in the key names: ``_m``, ``_s``, ``_rad``, ``_n``).
    series: time series for the figure (numpy arrays keyed by name, ``t`` in seconds).
    plot: callable that writes the scenario's figure to a PNG path.
    """

    name: str
    metrics: dict[str, Any]
    series: dict[str, Any] = field(default_factory=dict)
    plot: Callable[[str], None] | None = None


@dataclass(frozen=True)
class ScenarioSpec:
    """A registered scenario: its name, one-line description, ``run`` function and boolean options."""

    name: str
    description: str
    run: Callable[..., ScenarioResult]
    options: dict[str, str] = field(default_factory=dict)
    """Boolean flags the scenario accepts (``--no-compensation`` ...): flag name -> help text."""
    success_metric: str | None = None
    """Boolean metric that says whether a trial succeeded; a batch reports its rate as ``success_rate``."""


_REGISTRY: dict[str, ScenarioSpec] = {}
_MODULES: tuple[str, ...] = ("carma_track", "carma_workspace", "grasp", "girona_pipe", "arcas_fov")
HEADLINE: str | None = "girona-pipe"
"""What ``aeroqp demo`` / ``make demo`` runs: the most complete reproduction (seed 002: plant, F/T sensor,
adaptive admittance, strict hierarchy with joint limits and Algorithm 1, Figs. 4-8; ~25-35 s)."""


def register(name: str, description: str, options: dict[str, str] | None = None, success_metric: str | None = None):
    """Decorator registering ``run`` under ``name`` with a one-line description (see :class:`ScenarioSpec`)."""

    def deco(fn: Callable[..., ScenarioResult]) -> Callable[..., ScenarioResult]:
        _REGISTRY[name] = ScenarioSpec(name, description, fn, dict(options or {}), success_metric)
        return fn

    return deco


def _load_all() -> None:
    for mod in _MODULES:
        importlib.import_module(f"aeroqp.scenarios.{mod}")


def available() -> dict[str, ScenarioSpec]:
    """All registered scenarios, by name."""
    _load_all()
    return dict(sorted(_REGISTRY.items()))


def get(name: str) -> ScenarioSpec:
    """The scenario called ``name``; raises :class:`UnknownNameError` listing the known names."""
    specs = available()
    if name not in specs:
        raise UnknownNameError(f"unknown scenario {name!r}; known scenarios: {', '.join(specs) or '(none)'}")
    return specs[name]


def run(name: str, seed: int = 0, duration: float | None = None, **options: Any) -> ScenarioResult:
    """Run scenario ``name`` and return its :class:`ScenarioResult`."""
    return get(name).run(seed=seed, duration=duration, **options)
