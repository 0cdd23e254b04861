"""The robots of the papers, loadable by name: ``aeroqp.models.load("girona500")``.

Each model is a module ``aeroqp.models.<name>`` exposing ``build(**overrides) -> VehicleManipulator`` and
its parameters as module constants, each with its source in a comment.
"""

from __future__ import annotations

import importlib
import inspect
from types import ModuleType

from aeroqp.errors import UnknownNameError
from aeroqp.robot import VehicleManipulator

_MODULES: dict[str, str] = {
    "girona500": "GIRONA500 I-AUV with the ECA 5E Micro 4-DOF arm (seed 002), NED world, 8 actuated DOF",
    "arcas": "ARCAS octocopter with a 6-DOF arm (seed 000), z-up world, 10 DOF",
    "carma": "CARMA compact aerial manipulator, planar 4-DOF arm (seed 003, Table I)",
    "grasp_octocopter": "octocopter with the lightweight 4-DOF arm of seed 001 (DH Table 1)",
}


def available() -> dict[str, str]:
    """Registered model names with one-line descriptions."""
    return dict(_MODULES)


def module(name: str) -> ModuleType:
    """The module of model ``name`` (its parameters are module constants)."""
    if name not in _MODULES:
        raise UnknownNameError(f"model: unknown model {name!r}; known: {', '.join(_MODULES)}")
    return importlib.import_module(f"aeroqp.models.{name}")


def load(name: str, /, **overrides) -> VehicleManipulator:
    """Builds model ``name``; ``overrides`` go to its ``build`` (unknown ones raise UnknownNameError)."""
    mod = module(name)
    accepted = inspect.signature(mod.build).parameters
    if any(p.kind is inspect.Parameter.VAR_KEYWORD for p in accepted.values()):
        return mod.build(**overrides)  # the module validates its own overrides
    for key in overrides:
        if key not in accepted:
            raise UnknownNameError(
                f"overrides: model {name!r} has no parameter {key!r}; known: {', '.join(accepted)}"
            )
    return mod.build(**overrides)
