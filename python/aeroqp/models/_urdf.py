"""A small URDF writer for the shipped models: their parameters live as Python constants (one place, with
their sources) and the URDF text is generated from them, so the kernel model and the Pinocchio reference
used by the tests come from the same description."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass


@dataclass(frozen=True)
class UrdfJoint:
    """One URDF joint: ``origin`` (xyz in m, rpy in rad) places it in the parent link."""

    name: str
    type: str  # "revolute", "prismatic", "continuous" or "fixed"
    parent: str
    child: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    lower: float = 0.0
    upper: float = 0.0
    velocity: float = 0.0
    effort: float = 0.0


def _vec(v: Sequence[float]) -> str:
    return " ".join(repr(float(x)) for x in v)


def chain_urdf(robot: str, root_link: str, joints: Sequence[UrdfJoint]) -> str:
    """URDF text of a tree rooted at ``root_link`` (links are the root plus every joint's child)."""
    links = [root_link, *(j.child for j in joints)]
    out = [f'<?xml version="1.0"?>\n<robot name="{robot}">']
    out += [f'  <link name="{name}"/>' for name in links]
    for j in joints:
        out.append(f'  <joint name="{j.name}" type="{j.type}">')
        out.append(f'    <parent link="{j.parent}"/>\n    <child link="{j.child}"/>')
        out.append(f'    <origin xyz="{_vec(j.xyz)}" rpy="{_vec(j.rpy)}"/>')
        if j.type != "fixed":
            out.append(f'    <axis xyz="{_vec(j.axis)}"/>')
        if j.type in ("revolute", "prismatic"):
            out.append(
                f'    <limit lower="{j.lower!r}" upper="{j.upper!r}" velocity="{j.velocity!r}" '
                f'effort="{j.effort!r}"/>'
            )
        out.append("  </joint>")
    out.append("</robot>\n")
    return "\n".join(out)
