"""A small URDF writer for the shipped models: their parameters live as Python constants (one place, with
their sources) and the URDF text is generated from them, so the kernel model and the Pinocchio reference
used by the tests come from the same description."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from aeroqp.errors import ModelError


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


def revolute_arm(
    vehicle_link: str,
    mount_xyz: Sequence[float],
    links: Sequence[str],
    names: Sequence[str],
    origins: Sequence[Sequence[float]],
    axes: Sequence[Sequence[float]],
    lower: Sequence[float],
    upper: Sequence[float],
    velocity: Sequence[float],
    effort: float,
) -> list[UrdfJoint]:
    """A serial revolute arm: the fixed joint ``arm_mount`` places ``links[0]`` at ``mount_xyz`` (m) in
    ``vehicle_link``; joint ``names[i]`` then moves ``links[i + 1]`` about ``axes[i]`` (unit, in its own frame),
    its origin at ``origins[i]`` (m, no rotation) in ``links[i]``, with position limits ``lower[i]`` ..
    ``upper[i]`` (rad), velocity limit ``velocity[i]`` (rad/s) and ``effort`` (N m). ``links`` has one
    more entry than ``names``."""
    if len(links) != len(names) + 1:
        raise ModelError(f"links: expected {len(names) + 1} names (arm base + one per joint), got {len(links)}")
    joints = [UrdfJoint("arm_mount", "fixed", vehicle_link, links[0], xyz=tuple(mount_xyz))]
    for i, name in enumerate(names):
        joints.append(
            UrdfJoint(
                name,
                "revolute",
                links[i],
                links[i + 1],
                xyz=tuple(origins[i]),
                axis=tuple(axes[i]),
                lower=lower[i],
                upper=upper[i],
                velocity=velocity[i],
                effort=effort,
            )
        )
    return joints


def tool_along_x(name: str, parent: str, child: str, offset_m: float) -> UrdfJoint:
    """Fixed joint of a tool frame ``offset_m`` (m) along ``parent``'s x axis, its z axis along that x axis
    (Ry(pi/2) maps z onto x): the tool frame convention of the arms whose last link points along x."""
    return UrdfJoint(name, "fixed", parent, child, xyz=(offset_m, 0.0, 0.0), rpy=(0.0, math.pi / 2, 0.0))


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
                f'    <limit lower="{j.lower!r}" upper="{j.upper!r}" velocity="{j.velocity!r}" effort="{j.effort!r}"/>'
            )
        out.append("  </joint>")
    out.append("</robot>\n")
    return "\n".join(out)
