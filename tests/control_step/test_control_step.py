"""aq.ControlStep against the same hierarchy built by hand (aq.HQP on NumPy rows), closed-loop convergence,
limits in a limit-active loop, Python-defined tasks, lifetimes and typed errors."""

from __future__ import annotations

import doctest
import gc
import inspect
import re

import numpy as np
import pytest
from control_reference import START, hand_built_hqp, limit_bounds, pose_error, start_zeta
from scipy.spatial.transform import Rotation

import aeroqp as aq
import aeroqp.control_step
from aeroqp import _core, tasks
from aeroqp.errors import BoundsError, EmptyLevelError, ModelError, NonFiniteError, ShapeError, UnknownNameError

GAINS = (5.0, 2.0, 1.0)
ROBOTS = tuple(START)


def build(robot, placement: str = "level", limits: aq.Limits | None = None, gains=GAINS):
    """limits > EE > yaw > posture on ``robot``; returns (step, ee, yaw, posture)."""
    limits = limits or aq.Limits()
    ee = tasks.EndEffectorConfiguration(robot, robot.ee_frame, gains[0])
    yaw = tasks.VehicleYaw(robot, gains[1])
    posture = tasks.ArmPosture(robot, gains[2])
    if placement == "bounds":
        step = aq.ControlStep(robot, [[ee], [yaw], [posture]], bounds=limits)
    else:
        step = aq.ControlStep(robot, [[limits], [ee], [yaw], [posture]])
    return step, ee, yaw, posture


def random_pose(rng, T0: np.ndarray, size: float) -> np.ndarray:
    T = T0.copy()
    T[:3, :3] = Rotation.from_rotvec(rng.uniform(-size, size, 3)).as_matrix() @ T0[:3, :3]
    T[:3, 3] += rng.uniform(-size, size, 3)
    return T


def narrowed(robot, zeta, half_range: float, v_max: float) -> aq.Limits:
    """Arm ranges zeta +- half_range around zeta, every actuated velocity within v_max."""
    q = zeta[robot.actuated_indices]
    arm = robot.actuated_indices >= 6
    q_min = np.where(arm, q - half_range, -np.inf)
    q_max = np.where(arm, q + half_range, np.inf)
    return aq.Limits(position_gain=40.0, q_min=q_min, q_max=q_max, v_max=np.full(robot.n_actuated, v_max))


@pytest.mark.parametrize("placement", ["level", "bounds"])
@pytest.mark.parametrize("name", ROBOTS)
def test_step_equals_hand_built_hqp(name, placement):
    """Random configurations (pitch and roll off zero), targets, twists, passive velocities and references:
    the step's command equals aq.HQP solved on the rows built by hand, to 1e-9."""
    robot = aq.models.load(name)
    rng = np.random.default_rng(7)
    base = start_zeta(robot, name)
    limits = narrowed(robot, base, 0.3, 0.8)
    step, ee, yaw, posture = build(robot, placement, limits)
    step.set_gain_scale(ee, [1.0, 1.0, 1.0, 2.0, 2.0, 2.0])
    q_min, q_max, v_max = (np.array(a) for a in (step.limits.position_lower, step.limits.position_upper,
                                                  step.limits.velocity_limit))
    active = 0
    for _ in range(25):
        zeta = base + rng.uniform(-0.25, 0.25, robot.n_dof)
        zeta_u_dot = rng.uniform(-0.2, 0.2, robot.n_dof - robot.n_actuated)
        T_d = random_pose(rng, robot.ee_pose(zeta), 0.2)
        twist = rng.uniform(-0.1, 0.1, 6)
        yaw_ref = rng.uniform(-np.pi, np.pi)
        posture_ref = zeta[6:] + rng.uniform(-0.3, 0.3, robot.n_arm)
        step.set_pose_target(ee, T_d, twist)
        step.set_reference(yaw, [yaw_ref])
        step.set_reference(posture, posture_ref)
        x = step.step(zeta, zeta_u_dot)
        h = hand_built_hqp(robot, zeta, T_d, GAINS, yaw_ref, posture_ref, (q_min, q_max, v_max, 40.0), placement,
                           rotation_scale=2.0, twist=twist)
        h.set_unactuated_velocity(zeta_u_dot)
        np.testing.assert_allclose(x, h.solve(), atol=1e-9, rtol=0)
        assert step.results.level_status == h.results.level_status
        active += int(np.count_nonzero(step.results.active)) + int(np.count_nonzero(step.results.bound_active))
        zeta_dot = step.zeta_dot
        np.testing.assert_array_equal(zeta_dot[robot.actuated_indices], x)
        np.testing.assert_array_equal(zeta_dot[robot.unactuated_indices], zeta_u_dot)
    assert active > 0  # the limits bind in some of these cases


def test_limits_formula_matches_reference():
    robot = aq.models.load("girona500")
    zeta = start_zeta(robot, "girona500")
    limits = narrowed(robot, zeta, 0.05, 0.4)
    step, *_ = build(robot, "bounds", limits)
    rng = np.random.default_rng(3)
    for _ in range(20):
        z = zeta + rng.uniform(-0.2, 0.2, robot.n_dof)  # also beyond the narrowed ranges
        step.step(z)
        lo, hi = limit_bounds(z[robot.actuated_indices], np.array(step.limits.position_lower),
                              np.array(step.limits.position_upper), np.array(step.limits.velocity_limit), 40.0)
        np.testing.assert_allclose(step.limits.lower, lo, atol=1e-15)
        np.testing.assert_allclose(step.limits.upper, hi, atol=1e-15)
        assert np.all(lo <= hi) and np.all(-0.4 <= lo) and np.all(hi <= 0.4)


@pytest.mark.parametrize("name", ["girona500", "arcas"])
def test_closed_loop_converges(name):
    """A fixed reachable target (the pose at another configuration, same pitch and roll): the EE gets there."""
    robot = aq.models.load(name)
    zeta = start_zeta(robot, name, pitch=0.02, roll=-0.03)
    goal = zeta.copy()
    goal[:4] += (0.3, -0.2, 0.1, 0.3)
    goal[6:] += np.linspace(0.2, -0.2, robot.n_arm)
    T_goal = robot.ee_pose(goal)
    step, ee, yaw, posture = build(robot, "bounds", aq.Limits())
    step.set_pose_target(ee, T_goal)
    step.set_reference(posture, zeta[6:])
    dt = 0.01
    for _ in range(1200):
        step.step(zeta)
        zeta = zeta + dt * step.zeta_dot
    e = pose_error(robot.ee_pose(zeta), T_goal)
    assert np.linalg.norm(e[:3]) < 1e-6
    assert np.linalg.norm(e[3:]) < 1e-6
    assert step.results.level_status[0] == "satisfied"


@pytest.mark.parametrize("placement", ["level", "bounds"])
@pytest.mark.parametrize("name", ["girona500", "arcas"])
def test_limits_hold_in_limit_active_loop(name, placement):
    """Arm ranges +-0.05 rad around the start and a target rotating away: the arm sits on its limits most of
    the time, never beyond them, never faster than v_max; the EE level is best effort, not an error."""
    robot = aq.models.load(name)
    zeta = start_zeta(robot, name)
    limits = narrowed(robot, zeta, 0.05, 0.5)
    step, ee, yaw, posture = build(robot, placement, limits)
    step.set_reference(posture, zeta[6:])
    T0 = robot.ee_pose(zeta)
    q_min, q_max = np.array(step.limits.position_lower), np.array(step.limits.position_upper)
    act, dt = robot.actuated_indices, 0.01
    on_limit, best_effort = 0, 0
    for k in range(600):
        t = k * dt
        T = T0.copy()
        T[:3, :3] = Rotation.from_rotvec([0.4 * np.sin(t), 0.3 * np.sin(0.5 * t), 0.0]).as_matrix() @ T0[:3, :3]
        step.set_pose_target(ee, T)
        v = step.step(zeta)
        assert np.all(np.abs(v) <= 0.5 + 1e-9)
        zeta = zeta + dt * step.zeta_dot
        q = zeta[act]
        assert np.all(q >= q_min - 1e-9) and np.all(q <= q_max + 1e-9)
        gap = np.minimum(q - q_min, q_max - q)[act >= 6]
        on_limit += bool(np.any(gap < 1e-3))
        best_effort += step.results.level_status[1 if placement == "level" else 0] != "satisfied"
    assert on_limit > 300
    assert best_effort > 100


def test_python_task_equals_cpp_task():
    """The EE task written as a PythonTask (rows by hand from the step's kinematics) gives the C++ task's
    command; a PythonTask inequality on the arm velocities binds like the limits would."""
    robot = aq.models.load("arcas")
    zeta = start_zeta(robot, "arcas", pitch=0.05)
    T_d = random_pose(np.random.default_rng(5), robot.ee_pose(zeta), 0.15)
    fid = robot.frame_id(robot.ee_frame)

    def ee_rows(data):
        J = np.zeros((6, robot.n_dof), order="F")
        _core.frame_jacobian(robot.core_model, data, fid, J)
        return J, 3.0 * pose_error(data.frame_pose(fid), T_d)

    def arm_speed(data):
        C = np.zeros((robot.n_arm, robot.n_actuated))
        C[:, 4:] = np.eye(robot.n_arm)
        return C, np.full(robot.n_arm, -0.05), np.full(robot.n_arm, 0.05)

    ee = tasks.EndEffectorConfiguration(robot, robot.ee_frame, 3.0)
    ee.set_target(T_d)
    yaw = tasks.VehicleYaw(robot, 1.0)
    reference = aq.ControlStep(robot, [[ee], [yaw]])
    python = aq.ControlStep(robot, [[aq.PythonTask(ee_rows, 6)], [tasks.VehicleYaw(robot, 1.0)]])
    zeta_u_dot = np.array([0.1, -0.05])
    np.testing.assert_allclose(python.step(zeta, zeta_u_dot), reference.step(zeta, zeta_u_dot), atol=1e-10)

    limited = aq.ControlStep(robot, [[aq.PythonTask(arm_speed, robot.n_arm, kind="inequality", full_model=False)],
                                     [aq.PythonTask(ee_rows, 6)]])
    v = limited.step(zeta, zeta_u_dot)
    assert np.all(np.abs(v[4:]) <= 0.05 + 1e-12)
    h = aq.HQP(robot.n_actuated, n_full=robot.n_dof, actuated=robot.actuated_indices)
    C, lo, hi = arm_speed(None)
    robot.update(zeta)
    A, b = ee_rows(robot.core_data)
    h.add_level([aq.Inequality(C, lo, hi)])
    h.add_level([aq.Equality(A, b)])
    h.set_unactuated_velocity(zeta_u_dot)
    np.testing.assert_allclose(v, h.solve(), atol=1e-10)


def test_one_call_per_cycle_and_lifetimes():
    """Without Python tasks, step is the C++ method itself; tasks and the model stay alive with the step."""
    robot = aq.models.load("grasp_octocopter")
    zeta = start_zeta(robot, "grasp_octocopter")
    step = aq.ControlStep(robot, [[tasks.EndEffectorConfiguration(robot, robot.ee_frame, 2.0)],
                                  [tasks.VehicleYaw(robot)]])
    assert step.step.__self__ is step.core
    T = robot.ee_pose(zeta)
    del robot
    gc.collect()
    ee = step.levels[0][0]
    step.set_pose_target(ee, T)
    np.testing.assert_allclose(step.step(zeta), 0.0, atol=1e-12)
    core = step.core
    del step, ee
    gc.collect()
    assert np.all(np.isfinite(core.step(zeta)))


@pytest.mark.parametrize("python_task", [False, True])
def test_step_actuated_track_and_out_equal_step(python_task):
    """step_actuated(q, zeta_u, zeta_u_dot) and track(ee, T_d, q, zeta_u, zeta_u_dot) give step's command at
    the zeta that q and zeta_u make (pitch and roll off zero); out receives the command and is returned
    itself, for step, solve, step_actuated and track, through the C++ step and the Python-task path."""
    robot = aq.models.load("arcas")
    rng = np.random.default_rng(11)
    base = start_zeta(robot, "arcas")
    act, unact = robot.actuated_indices, robot.unactuated_indices

    def arm_rows(data):  # a low-priority arm posture computed in Python
        A = np.zeros((robot.n_arm, robot.n_dof))
        A[:, 6:] = np.eye(robot.n_arm)
        return A, 0.5 * (base[6:] - data.zeta[6:])

    def make():
        ee = tasks.EndEffectorConfiguration(robot, robot.ee_frame, 3.0)
        levels = [[ee], [tasks.VehicleYaw(robot)]] + ([[aq.PythonTask(arm_rows, robot.n_arm)]] if python_task else [])
        return aq.ControlStep(robot, levels, bounds=aq.Limits()), ee

    (by_zeta, ee_z), (by_q, ee_q), (by_track, ee_t) = make(), make(), make()
    for step in (by_q, by_track):
        assert (step.step_actuated.__self__ is step.core) is not python_task
        assert (step.track.__self__ is step.core) is not python_task
    out, out_t = np.full(robot.n_actuated, np.nan), np.full(robot.n_actuated, np.nan)
    for _ in range(10):
        zeta = base + rng.uniform(-0.2, 0.2, robot.n_dof)
        zeta_u_dot = rng.uniform(-0.1, 0.1, unact.size)
        T_d = random_pose(rng, robot.ee_pose(zeta), 0.1)
        by_zeta.set_pose_target(ee_z, T_d)
        by_q.set_pose_target(ee_q, T_d)
        expected = by_zeta.step(zeta, zeta_u_dot)
        assert by_q.step_actuated(zeta[act], zeta[unact], zeta_u_dot, out=out) is out
        np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
        assert by_track.track(ee_t, T_d, zeta[act], zeta[unact], zeta_u_dot, out_t) is out_t
        np.testing.assert_allclose(out_t, expected, rtol=0, atol=1e-12)
        for step in (by_q, by_track):
            np.testing.assert_array_equal(step.data.zeta, zeta)
            np.testing.assert_array_equal(step.zeta_dot[unact], zeta_u_dot)
        assert by_zeta.step(zeta, zeta_u_dot, out) is out
        np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
    zeta = base.copy()
    zeta[unact] = 0.0
    expected = by_zeta.step(zeta)
    np.testing.assert_allclose(by_q.step_actuated(zeta[act]), expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(by_track.track(ee_t, T_d, zeta[act]), expected, rtol=0, atol=1e-12)
    for step in (by_q, by_track):
        np.testing.assert_array_equal(step.zeta_dot[unact], 0.0)
    by_zeta.core.update(zeta)
    assert by_zeta.core.solve(None, out) is out
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)


def test_step_forms_reject_bad_arguments():
    robot = aq.models.load("girona500")
    zeta = start_zeta(robot, "girona500")
    step, ee, *_ = build(robot)
    q = zeta[robot.actuated_indices]
    before = step.step(zeta)
    for bad in (np.zeros(5), np.zeros(8, dtype=np.float32), np.zeros((2, 8))[:, 0], np.zeros(16)[::2],
                np.zeros((1, 8)), [0.0] * 8):
        with pytest.raises(ShapeError, match="out"):
            step.step(zeta, None, bad)
        with pytest.raises(ShapeError, match="out"):
            step.step_actuated(q, out=bad)
    frozen = np.zeros(8)
    frozen.flags.writeable = False
    with pytest.raises(ShapeError, match="out"):
        step.step(zeta, out=frozen)
    with pytest.raises(ShapeError, match="q"):
        step.step_actuated(zeta)
    with pytest.raises(ShapeError, match="zeta_u"):
        step.step_actuated(q, np.zeros(3))
    with pytest.raises(ShapeError, match="zeta_u_dot"):
        step.step_actuated(q, None, np.zeros(3))
    with pytest.raises(NonFiniteError, match="q"):
        step.step_actuated(np.full(8, np.nan))
    with pytest.raises(NonFiniteError, match="zeta_u"):
        step.step_actuated(q, [0.0, np.inf])
    with pytest.raises(ShapeError, match="q"):
        step.step_actuated(q.astype(complex))
    with pytest.raises(ShapeError, match="T_world_desired"):
        step.track(ee, np.eye(3), q)
    with pytest.raises(ShapeError, match="out"):
        step.track(ee, np.eye(4), q, None, None, np.zeros(3))
    with pytest.raises(UnknownNameError):
        step.track(tasks.EndEffectorConfiguration(robot, robot.ee_frame), np.eye(4), q)
    np.testing.assert_allclose(step.step_actuated(q.tolist()), before, rtol=0, atol=1e-12)  # lists convert


def test_track_parses_its_arguments_like_a_binding():
    """track is a CPython fast call (no pybind11 dispatcher): keywords, defaults, the unbound form and
    TypeErrors naming the argument behave as they would for a pybind11 binding."""
    robot = aq.models.load("girona500")
    zeta = start_zeta(robot, "girona500")
    step, ee, *_ = build(robot)
    core, q = step.core, zeta[robot.actuated_indices]
    T_d = random_pose(np.random.default_rng(4), robot.ee_pose(zeta), 0.1)
    expected = core.track(ee, T_d, q).copy()
    out = np.full(robot.n_actuated, np.nan)
    assert core.track(out=out, q=q, T_world_desired=T_d, task=ee) is out
    np.testing.assert_allclose(out, expected, rtol=0, atol=1e-12)
    np.testing.assert_allclose(type(core).track(core, ee, T_d, q, zeta_u=None), expected, rtol=0, atol=1e-12)
    assert list(inspect.signature(core.track).parameters) == [
        "task", "T_world_desired", "q", "zeta_u", "zeta_u_dot", "out"]
    for call, named in [
        (lambda: core.track(ee, T_d), "missing argument 'q'"),
        (lambda: core.track(ee, T_d, q, q=q), "multiple values for argument 'q'"),
        (lambda: core.track(ee, T_d, q, speed=1.0), "unexpected keyword argument 'speed'"),
        (lambda: core.track(ee, T_d, q, None, None, out, None), "takes at most 6 arguments"),
        (lambda: core.track(None, T_d, q), "task: expected EndEffectorConfiguration, got NoneType"),
        (lambda: core.track(tasks.VehicleYaw(robot), T_d, q), "task: expected EndEffectorConfiguration"),
        (lambda: type(core).track(ee, ee, T_d, q), "self: expected ControlStep"),
    ]:
        with pytest.raises(TypeError, match=f"incompatible function arguments: {re.escape(named)}"):
            call()
    with pytest.raises(ShapeError, match="zeta_u"):
        core.track(ee, T_d, q, zeta_u=np.zeros(5))


def test_redundancy_reduction_runs_in_the_step():
    """Seed 002 Algorithm 1 through the step: the joint state comes from zeta and the limits; locks engage."""
    robot = aq.models.load("girona500")
    zeta = start_zeta(robot, "girona500")
    ee = tasks.EndEffectorConfiguration(robot, robot.ee_frame, 2.0)
    step = aq.ControlStep(robot, [[aq.Limits()], [ee]], redundancy={"enabled": True, "main_level": 1})
    step.set_pose_target(ee, random_pose(np.random.default_rng(2), robot.ee_pose(zeta), 0.1))
    locked = 0
    for _ in range(50):
        step.step(zeta)
        locked += len(step.results.locked)
        zeta = zeta + 0.01 * step.zeta_dot
    assert locked > 0
    assert all(i >= 4 for i in step.results.locked)  # never a vehicle DOF (eq 22)


def test_typed_errors():
    robot = aq.models.load("girona500")
    other = aq.models.load("girona500")
    zeta = start_zeta(robot, "girona500")
    step, ee, yaw, posture = build(robot)
    with pytest.raises(ShapeError, match="zeta"):
        step.step(np.zeros(3))
    with pytest.raises(NonFiniteError):
        step.step(np.full(robot.n_dof, np.nan))
    with pytest.raises(ShapeError, match="zeta_u_dot"):
        step.step(zeta, np.zeros(5))
    with pytest.raises(ShapeError, match="zeta"):
        step.step(np.zeros(robot.n_dof, dtype=complex))
    with pytest.raises(ShapeError, match="T_world_desired"):
        step.set_pose_target(ee, np.eye(3))
    with pytest.raises(ShapeError, match="twist"):
        step.set_pose_target(ee, np.eye(4), np.zeros(5))
    with pytest.raises(UnknownNameError):
        step.set_pose_target(tasks.EndEffectorConfiguration(robot, robot.ee_frame), np.eye(4))
    with pytest.raises(ShapeError, match="reference"):
        step.set_reference(yaw, [0.0, 1.0])
    with pytest.raises(ShapeError, match="scale"):
        step.set_gain_scale(ee, np.ones(3))
    with pytest.raises(ModelError):
        aq.ControlStep(robot, [[tasks.VehicleYaw(other)]])
    with pytest.raises(ShapeError, match="already added"):
        step.add_level([yaw])
    with pytest.raises(EmptyLevelError):
        step.add_level([])
    with pytest.raises(ShapeError, match="levels"):
        step.add_level([aq.Equality(np.eye(8), np.zeros(8))])
    with pytest.raises(BoundsError, match="already placed"):
        step.add_level([aq.Limits()])
    with pytest.raises(BoundsError, match="position_gain"):
        aq.ControlStep(robot, [[aq.Limits(position_gain=0.0)]])
    with pytest.raises(BoundsError, match="v_max"):
        aq.ControlStep(robot, bounds=aq.Limits(v_max=np.zeros(8)))
    with pytest.raises(ShapeError, match="q_min"):
        aq.ControlStep(robot, bounds=aq.Limits(q_min=np.zeros(3)))
    with pytest.raises(UnknownNameError):
        aq.ControlStep(robot, [[yaw]], no_such_option=1)
    with pytest.raises(ShapeError, match="robot"):
        aq.ControlStep("girona500")
    assert step.num_levels == 4  # the failed add_level calls above added nothing
    np.testing.assert_allclose(step.step(zeta), step.command)
    bad = aq.ControlStep(robot, [[aq.PythonTask(lambda data: (np.zeros((6, 9)), np.zeros(6)), 6)]])
    with pytest.raises(ShapeError):
        bad.step(zeta)
    wrong = aq.ControlStep(robot, [[aq.PythonTask(lambda data: np.zeros(6), 6)]])
    with pytest.raises(ShapeError, match="tuple"):
        wrong.step(zeta)
    with pytest.raises(UnknownNameError, match="kind"):
        aq.PythonTask(lambda data: (), 2, kind="soft")
    with pytest.raises(ShapeError, match="rows"):
        aq.PythonTask(lambda data: (), 0)


def test_module_doctest():
    assert doctest.testmod(aeroqp.control_step).failed == 0

