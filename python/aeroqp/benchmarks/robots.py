"""The benchmark robots, taken from aeroqp's models (``aeroqp.models.load``), and their start postures."""

from __future__ import annotations

import numpy as np

from aeroqp import models
from aeroqp.errors import ModelError, UnknownNameError

from .problem import ArmChain, ArmJoint, Problem, make_problem

ROBOTS: dict[str, tuple[float, ...]] = {
    # seed 002's 8-DOF I-AUV: elbow bent down, tool tilted ~80 deg from the surge axis (chosen, away from the
    # shoulder + elbow = -pi/2 wrist singularity and inside every joint range).
    "girona500": (0.0, 0.6, -0.8, 0.0),
    # seed 000's 10-DOF octocopter: arm folded forward-down, wrist pitched (chosen, full-rank arm Jacobian).
    "arcas": (0.0, 0.5, -1.0, 0.0, 0.5, 0.0),
    # seed 001's 8-DOF octocopter: planar arm bent ahead and below (chosen, full-rank arm Jacobian).
    "grasp_octocopter": (0.3, 0.8, -0.5, 0.0),
}
"""Robot (``aeroqp.models.load`` name) -> start arm posture q_arm0 (rad). The vehicle starts at the origin
with yaw = pitch = roll = 0."""


def chain_from_aeroqp(name: str, robot) -> ArmChain:
    """The :class:`ArmChain` of an ``aeroqp.VehicleManipulator``: its own joint placements, axes and limits.

    The end-effector frame must be fixed to the last arm joint (true of every aeroqp model).
    """
    core = robot.core_model
    joints = []
    for i in range(core.n_joints):
        j = core.joint(i)
        joints.append(
            ArmJoint(
                name=j.name,
                prismatic=j.type.name == "Prismatic",
                T_parent_joint=np.array(j.T_parent_joint, dtype=float),
                axis=np.array(j.axis, dtype=float),
                lower=float(j.lower),
                upper=float(j.upper),
                velocity=float(j.velocity_limit),
            )
        )
    ee = core.frame_id(robot.ee_frame)
    if core.frame_joint(ee) != core.n_joints - 1:
        raise ModelError(f"{name}: the end-effector frame {robot.ee_frame!r} is not fixed to the last arm joint")
    return ArmChain(name, core.vehicle_frame, tuple(joints), np.array(core.frame_placement(ee), dtype=float))


def problem(name: str, case: str, steps: int) -> Problem:
    """The benchmark problem of robot ``name`` in ``case`` (see :func:`aeroqp.benchmarks.problem.make_problem`)."""
    if name not in ROBOTS:
        raise UnknownNameError(f"robot: unknown robot {name!r}; known: {', '.join(ROBOTS)}")
    chain = chain_from_aeroqp(name, models.load(name))
    return make_problem(chain, np.array(ROBOTS[name]), case, steps)
