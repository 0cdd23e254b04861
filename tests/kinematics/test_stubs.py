"""python/aeroqp/_core.pyi declares only names the compiled module has, and the kinematics and task bindings
are all declared."""

from __future__ import annotations

import ast
from pathlib import Path

from aeroqp import _core

STUB = Path(_core.__file__).with_name("_core.pyi")
KINEMATICS = {
    "JointType", "DHConvention", "JointSpec", "FrameSpec", "KinematicsModel", "KinematicsData",
    "forward_kinematics", "frame_jacobian", "frame_jacobian_body_twist", "split_columns", "jacobian_derivative",
}  # fmt: skip
TASKS = {
    "TaskKind", "Task", "EndEffectorConfiguration", "SelectionTask", "VehiclePosition", "VehicleYaw",
    "JointLocks", "ArmPosture", "JointLimits", "MechanicalJointLimits", "InterVehicleDistance", "FieldOfView",
    "ObstacleSphere", "Manipulability",
}  # fmt: skip


def _declared() -> dict[str, ast.AST]:
    tree = ast.parse(STUB.read_text())
    return {n.name: n for n in tree.body if isinstance(n, ast.ClassDef | ast.FunctionDef)}


def test_stub_names_exist_in_module():
    declared = _declared()
    assert KINEMATICS | TASKS <= set(declared)
    for name, node in declared.items():
        assert hasattr(_core, name), name
        if isinstance(node, ast.ClassDef):
            for member in node.body:
                if isinstance(member, ast.FunctionDef) and not member.name.startswith("__"):
                    assert hasattr(getattr(_core, name), member.name), f"{name}.{member.name}"
