"""Every public name of aeroqp has a docstring: modules, functions, classes and their public methods and
properties, the C++ classes the package re-exports included (their pybind11 docstrings), and every class,
property, method (each overload) and function of the compiled module ``aeroqp._core``, re-exported or not;
the type stub ``_core.pyi`` declares every one of them.

Public = importable without a leading underscore in any component, not starting with ``_`` itself, and
defined in that module (re-exports are checked where they are defined). The peer adapters of
``aeroqp.benchmarks.solvers`` import their optional peer library at import time and are skipped when it is
missing here.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import aeroqp
from aeroqp import _core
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


def _documented_binding(doc: str | None, name: str) -> bool:
    """A pybind11 docstring with a text after the signature; for an overloaded function, every overload."""
    if doc and "\nOverloaded function.\n" in doc:
        overloads = re.split(r"\n\d+\. ", doc.split("\nOverloaded function.\n", 1)[1])[1:]
        return bool(overloads) and all(_documented(o, name) for o in overloads)
    return _documented(doc, name)


def _core_classes() -> dict[str, type]:
    return {name: obj for name, obj in vars(_core).items() if not name.startswith("_") and inspect.isclass(obj)}


def _core_functions() -> dict[str, object]:
    return {name: obj for name, obj in vars(_core).items() if not name.startswith("_") and inspect.isbuiltin(obj)}


def _core_undocumented() -> tuple[list[str], set[str]]:
    """(undocumented names, every name walked) of the compiled module: its classes, their members, its
    functions."""
    missing, walked = [], set()
    for name, cls in _core_classes().items():
        walked.add(name)
        if not _documented(inspect.getdoc(cls), name):
            missing.append(name)
        if issubclass(cls, BaseException) or hasattr(cls, "__members__"):
            continue
        for attr, member in vars(cls).items():
            documentable, doc = _member_doc(member)
            if attr.startswith("_") or not documentable:
                continue
            walked.add(f"{name}.{attr}")
            if not _documented_binding(doc, attr):
                missing.append(f"{name}.{attr}")
    for name, fn in _core_functions().items():
        walked.add(name)
        if not _documented_binding(fn.__doc__, name):
            missing.append(name)
    return sorted(missing), walked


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


def test_every_binding_of_the_compiled_module_has_a_docstring():
    missing, walked = _core_undocumented()
    assert not missing, f"{len(missing)} bindings of aeroqp._core without a docstring:\n  " + "\n  ".join(missing)
    # The walk reaches classes that aeroqp does not re-export, their properties, methods, static methods and
    # overloads, and the module's functions.
    assert {"KinematicsModel.n_dof", "KinematicsModel.from_dh", "HqpSettings.damping", "HqpSolver.solve",
            "HqpRowRef.value", "ControlStep.step_actuated", "ControlStep.set_weight",
            "explain_conflicts", "forward_kinematics"} <= walked
    assert _documented_binding("f(*args, **kwargs)\nOverloaded function.\n\n1. f(x: int) -> None\n\nOne.\n\n"
                               "2. f(x: str) -> None\n\nTwo.\n", "f")
    assert not _documented_binding("f(*args, **kwargs)\nOverloaded function.\n\n1. f(x: int) -> None\n\nOne.\n\n"
                                   "2. f(x: str) -> None\n", "f")


def _stub_members(node: ast.ClassDef) -> set[str]:
    names = set()
    for m in node.body:
        if isinstance(m, ast.FunctionDef):
            names.add(m.name)
        elif isinstance(m, ast.AnnAssign) and isinstance(m.target, ast.Name):
            names.add(m.target.id)
        elif isinstance(m, ast.Assign):
            names.update(t.id for t in m.targets if isinstance(t, ast.Name))
    return names


def test_the_stub_declares_every_binding():
    """_core.pyi declares every public class (with every public member, enum values included) and function
    of the compiled module."""
    tree = ast.parse(Path(_core.__file__).with_name("_core.pyi").read_text())
    classes = {n.name: n for n in tree.body if isinstance(n, ast.ClassDef)}
    functions = {n.name for n in tree.body if isinstance(n, ast.FunctionDef)}
    missing = []
    for name, cls in _core_classes().items():
        if name not in classes:
            missing.append(name)
            continue
        public = {k for k in (cls.__members__ if hasattr(cls, "__members__") else vars(cls)) if not k.startswith("_")}
        missing += [f"{name}.{m}" for m in sorted(public - _stub_members(classes[name]))]
    missing += [name for name in _core_functions() if name not in functions]
    assert not missing, "not declared in _core.pyi: " + ", ".join(missing)
