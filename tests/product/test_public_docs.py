"""Every public name of aeroqp has a docstring: modules, functions, classes and their public methods and
properties, the C++ classes the package re-exports included (their pybind11 docstrings).

Public = importable without a leading underscore in any component, not starting with ``_`` itself, and
defined in that module (re-exports are checked where they are defined). The peer adapters of
``aeroqp.benchmarks.solvers`` import their optional peer library at import time and are skipped when it is
missing here.
"""

from __future__ import annotations

import importlib
import inspect
import pkgutil
import re

import aeroqp
from aeroqp.benchmarks.harness import SolverUnavailable

OPTIONAL_PREFIX = "aeroqp.benchmarks.solvers."


def _modules() -> list:
    names = ["aeroqp"] + [
        m.name
        for m in pkgutil.walk_packages(aeroqp.__path__, "aeroqp.")
        if not any(part.startswith("_") for part in m.name.split(".")[1:])
    ]
    modules = []
    for name in names:
        try:
            modules.append(importlib.import_module(name))
        except (ImportError, SolverUnavailable):
            if not name.startswith(OPTIONAL_PREFIX):
                raise
    return modules


def _documented(doc: str | None, name: str) -> bool:
    if not doc or not doc.strip():
        return False
    text = doc.strip()
    # pybind11 puts the signature first ("name(self: ..., x: ...) -> T", a property getter's without the
    # name); a documented binding adds a text after it.
    signature = re.match(rf"^({re.escape(name)})?\(.*?\)( -> [^\n]*)?(\n|$)", text)
    if signature is not None:
        return bool(text[signature.end() :].strip())
    return True


def _dataclass_autodoc(cls) -> bool:
    return (cls.__doc__ or "").startswith(f"{cls.__name__}(")


def _member_doc(member) -> tuple[bool, str | None]:
    """(is a documentable member, its docstring)."""
    if isinstance(member, staticmethod | classmethod):
        member = member.__func__
    if isinstance(member, property):
        return True, member.__doc__ or (member.fget.__doc__ if member.fget else None)
    if type(member).__name__ == "cached_property":
        return True, member.__doc__
    if inspect.isfunction(member) or type(member).__name__ in ("instancemethod", "builtin_function_or_method"):
        return True, member.__doc__
    if type(member).__name__ == "property":  # pybind11 def_property
        return True, member.__doc__
    return False, None


def _undocumented() -> list[str]:
    missing = []
    seen_core: set[int] = set()
    for module in _modules():
        if not _documented(module.__doc__, module.__name__):
            missing.append(f"{module.__name__} (module)")
        names = getattr(module, "__all__", None) or [n for n in vars(module) if not n.startswith("_")]
        for name in names:
            obj = getattr(module, name)
            if not (inspect.isclass(obj) or inspect.isfunction(obj) or inspect.isbuiltin(obj)):
                continue
            defined_here = getattr(obj, "__module__", None) == module.__name__
            reexported_core = (getattr(obj, "__module__", None) or "").startswith("aeroqp._core")
            if reexported_core:
                if id(obj) in seen_core:
                    continue
                seen_core.add(id(obj))
            elif not defined_here:
                continue
            qual = f"{module.__name__}.{name}"
            if not _documented(inspect.getdoc(obj), name) or (inspect.isclass(obj) and _dataclass_autodoc(obj)):
                missing.append(qual)
            # Exceptions and enums (pybind11 enums carry __members__) have only inherited machinery as members.
            if inspect.isclass(obj) and not issubclass(obj, BaseException) and not hasattr(obj, "__members__"):
                for attr, member in vars(obj).items():
                    if attr.startswith("_"):
                        continue
                    documentable, doc = _member_doc(member)
                    if documentable and not _documented(doc, attr):
                        missing.append(f"{qual}.{attr}")
    return sorted(set(missing))


def test_every_public_name_has_a_docstring():
    missing = _undocumented()
    assert not missing, f"{len(missing)} public names without a docstring:\n  " + "\n  ".join(missing)


def test_the_walk_sees_the_api():
    """The walk really reaches the package: its main classes, methods and the C++ re-exports."""
    modules = {m.__name__ for m in _modules()}
    assert {"aeroqp.hqp", "aeroqp.control_step", "aeroqp.robot", "aeroqp.cli", "aeroqp.benchmarks.run"} <= modules
    assert _documented("solve(self: x) -> None\n\nSolves.", "solve")
    assert not _documented("solve(self: x) -> None\n", "solve")
    assert not _documented("(self: aeroqp._core.Task) -> float\n", "gain")
