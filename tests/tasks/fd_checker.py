"""The shared finite-difference checker of every task's Jacobian (and of its drift and other-vehicle
Jacobian), plus random configurations. Imported by name (conftest.py puts this directory on sys.path)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

Tangent = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


def random_zeta(robot, rng: np.random.Generator, spread: float = 1.0) -> np.ndarray:
    """Random configuration: position in a 10 m box, any yaw, |pitch|, |roll| < 0.8 rad, arm joints uniform
    in their limits (clipped to +-pi); ``spread`` > 1 lets the arm go that many times past mid-range."""
    lo = np.maximum(robot.lower, -np.pi)
    hi = np.minimum(robot.upper, np.pi)
    mid, half = (lo + hi) / 2, (hi - lo) / 2
    return np.concatenate(
        [
            rng.uniform(-5.0, 5.0, 3),
            [rng.uniform(-np.pi, np.pi)],
            rng.uniform(-0.8, 0.8, 2),
            rng.uniform(mid - spread * half, mid + spread * half),
        ]
    )


def linear_tangent(v_plus: np.ndarray, v_minus: np.ndarray, h: float) -> np.ndarray:
    """Central difference of a vector-valued task function."""
    return (v_plus - v_minus) / (2 * h)


def pose_tangent(v_plus: np.ndarray, v_minus: np.ndarray, h: float) -> np.ndarray:
    """Central difference of [p, qw, qx, qy, qz]: [p_dot; omega (world)]."""

    def rot(v):
        w, x, y, z = v[3:7]
        return pin.Quaternion(w, x, y, z).toRotationMatrix()

    omega = pin.log3(rot(v_plus) @ rot(v_minus).T) / (2 * h)
    return np.concatenate([(v_plus[:3] - v_minus[:3]) / (2 * h), omega])


def _value_at(task, robot, zeta: np.ndarray) -> np.ndarray:
    robot.update(zeta)
    task.update(robot.core_data)
    return np.array(task.value)


def fd_task_jacobian(task, robot, zeta: np.ndarray, tangent: Tangent = linear_tangent, h: float = 1e-6):
    """Central finite differences of task.value w.r.t. zeta (rows x n_dof)."""
    J = np.zeros((task.rows, robot.n_dof))
    for k in range(robot.n_dof):
        dz = np.zeros(robot.n_dof)
        dz[k] = h
        J[:, k] = tangent(_value_at(task, robot, zeta + dz), _value_at(task, robot, zeta - dz), h)
    return J


def check_task_jacobian(task, robot, zeta: np.ndarray, tangent: Tangent = linear_tangent, atol: float = 1e-7):
    """Asserts task.jacobian at zeta equals its finite differences (relative to the Jacobian's scale)."""
    robot.update(zeta)
    task.update(robot.core_data)
    J = np.array(task.jacobian)
    assert J.shape == (task.rows, robot.n_dof)
    J_fd = fd_task_jacobian(task, robot, zeta, tangent)
    scale = max(1.0, np.abs(J_fd).max())
    np.testing.assert_allclose(J, J_fd, atol=atol * scale, err_msg=task.name)


def check_external_velocity(
    task,
    robot,
    zeta: np.ndarray,
    move: Callable[[float], None],
    expected: np.ndarray,
    h: float = 1e-6,
    atol: float = 1e-7,
) -> None:
    """Asserts that the task velocity caused by an external motion equals ``expected``: ``move(s)`` places the
    external object at time s (s = 0 restores it)."""
    values = []
    for s in (h, -h):
        move(s)
        values.append(_value_at(task, robot, zeta))
    move(0.0)
    robot.update(zeta)
    task.update(robot.core_data)
    np.testing.assert_allclose(expected, (values[0] - values[1]) / (2 * h), atol=atol, err_msg=task.name)
