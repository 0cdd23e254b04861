"""Every task's Jacobian against the shared finite-difference checker, on every registered model."""

from __future__ import annotations

import numpy as np
import pytest
from fd_checker import check_external_velocity, check_task_jacobian, pose_tangent, random_zeta

from aeroqp import tasks

N_CONFIGS = 15


def _frames(robot):
    return robot.frame_names[1:]  # every frame except the vehicle itself


def test_end_effector_configuration(robot):
    rng = np.random.default_rng(10)
    for frame in _frames(robot):
        task = tasks.EndEffectorConfiguration(robot, frame)
        for _ in range(3):
            check_task_jacobian(task, robot, random_zeta(robot, rng), tangent=pose_tangent)


@pytest.mark.parametrize(
    "make",
    [
        lambda r: tasks.VehiclePosition(r),
        lambda r: tasks.VehicleYaw(r),
        lambda r: tasks.ArmPosture(r),
        lambda r: tasks.JointLocks(r, [0, 4, r.n_dof - 1]),
        lambda r: tasks.JointLimits(r, alpha=0.02, delta=0.05),
        lambda r: tasks.MechanicalJointLimits(r),
        lambda r: tasks.Manipulability(r),
        lambda r: tasks.Manipulability(r, position_only=True),
    ],
    ids=["vehicle_position", "vehicle_yaw", "arm_posture", "joint_locks", "joint_limits", "mjl", "mom", "mom_pos"],
)
def test_configuration_and_limit_tasks(robot, make):
    task = make(robot)
    rng = np.random.default_rng(11)
    for _ in range(N_CONFIGS):
        # spread 1.3: some joints beyond the soft limits, where the MJL function is not flat
        zeta = random_zeta(robot, rng, spread=1.3)
        robot.update(zeta)
        task.update(robot.core_data)
        if isinstance(task, tasks.Manipulability) and task.value[0] < 1e-6:
            # structurally singular (CARMA's planar arm cannot roll the end effector): m = 0, gradient 0
            np.testing.assert_array_equal(task.jacobian, 0.0)
            continue
        check_task_jacobian(task, robot, zeta)


def test_inter_vehicle_distance(robot):
    rng = np.random.default_rng(12)
    n_other = 12
    task = tasks.InterVehicleDistance(robot, n_other, safety_distance=6.0, kind=tasks.TaskKind.Inequality)
    for _ in range(N_CONFIGS):
        p_other, v_other = rng.normal(size=3) * 4, rng.normal(size=3)
        task.set_other(p_other, v_other)
        zeta = random_zeta(robot, rng)
        check_task_jacobian(task, robot, zeta)
        check_external_velocity(
            task, robot, zeta, lambda s, p=p_other, v=v_other: task.set_other(p + s * v, v), task.drift
        )
        # the other vehicle's Jacobian: the same velocity as its p_dot through J_other
        zeta_dot_other = np.concatenate([v_other, rng.normal(size=n_other - 3)])
        np.testing.assert_allclose(task.jacobian_other @ zeta_dot_other, task.drift, atol=1e-12)
        np.testing.assert_allclose(task.jacobian_other[0, :3], -task.jacobian[0, :3], atol=1e-12)


def test_field_of_view(robot):
    rng = np.random.default_rng(13)
    for frame in _frames(robot):
        task = tasks.FieldOfView(robot, frame)
        for _ in range(3):
            p_t, v_t = rng.normal(size=3) * 3 + 4.0, rng.normal(size=3)
            task.set_target(p_t, v_t)
            zeta = random_zeta(robot, rng)
            check_task_jacobian(task, robot, zeta)
            check_external_velocity(
                task, robot, zeta, lambda s, p=p_t, v=v_t, t=task: t.set_target(p + s * v, v), task.drift
            )


def test_obstacle_sphere(robot):
    rng = np.random.default_rng(14)
    task = tasks.ObstacleSphere(robot, robot.ee_frame, radius=0.5, clearance=0.2)
    for _ in range(N_CONFIGS):
        c, v = rng.normal(size=3) * 3 + 6.0, rng.normal(size=3)
        task.set_obstacle(c, v, 0.5)
        zeta = random_zeta(robot, rng)
        check_task_jacobian(task, robot, zeta)
        check_external_velocity(task, robot, zeta, lambda s, c=c, v=v: task.set_obstacle(c + s * v, v, 0.5), task.drift)
