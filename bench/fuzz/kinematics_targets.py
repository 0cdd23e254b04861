"""Targets of the fuzz harness over the kinematics layer: the pose / Jacobian API and the _core hot path
(``kinematics``), from_dh (``dh``), from_urdf_string on edited URDF text (``urdf``) and the C++
aeroqp-chain parser (``chain``)."""

from __future__ import annotations

import atheris
import numpy as np
from oracle import ROBOTS, STATS, call, consume_array, consume_text_edits, rarely
from robust_strategies import classify

from aeroqp import VehicleManipulator, _core, models

URDF_TEXTS = [models.module(name).urdf() for name in ("girona500", "arcas", "carma")]
CHAIN_TEXTS = [_core.chain_to_string(r.core_model) for r in ROBOTS]


def kinematics_target(fdp: atheris.FuzzedDataProvider) -> None:
    robot = fdp.PickValueInList(ROBOTS)
    zeta = consume_array(fdp, (robot.n_dof,))
    problem, _ = classify(zeta, (robot.n_dof,))
    bad = {} if problem is None else {"zeta": problem}
    frame = fdp.ConsumeUnicodeNoSurrogates(8) if rarely(fdp) else fdp.PickValueInList(robot.frame_names)
    frame_ok = frame in robot.frame_names
    t = "kinematics"
    call(t, "VehicleManipulator.ee_pose", robot.ee_pose, zeta, bad=bad)
    frame_bad = bad if frame_ok else None
    call(t, "VehicleManipulator.frame_pose", robot.frame_pose, zeta, frame, bad=frame_bad)
    call(t, "VehicleManipulator.jacobian", robot.jacobian, zeta, frame, bad=frame_bad)
    call(t, "VehicleManipulator.jacobian_body_twist", robot.jacobian_body_twist, zeta, frame, bad=frame_bad)
    call(t, "VehicleManipulator.jacobian_split", robot.jacobian_split, zeta, frame, bad=frame_bad)
    m, d = robot.core_model, robot.core_data
    call(t, "_core.forward_kinematics", _core.forward_kinematics, m, d, zeta, bad=bad, core=True)
    index = fdp.ConsumeInt(8) if rarely(fdp) else fdp.ConsumeIntInRange(0, m.n_frames) - int(rarely(fdp))
    J = np.zeros((6, robot.n_dof), order="F")
    if rarely(fdp):
        J = fdp.PickValueInList(
            [
                np.zeros((6, robot.n_dof)),
                np.zeros((5, robot.n_dof), order="F"),
                np.zeros((6, robot.n_dof), dtype=np.float32, order="F"),
                np.zeros(6 * robot.n_dof),
            ]
        )
    call(t, "_core.frame_jacobian", _core.frame_jacobian, m, d, index, J, core=True)
    call(t, "_core.frame_jacobian_body_twist", _core.frame_jacobian_body_twist, m, d, index, J, core=True)
    rows = fdp.ConsumeIntInRange(0, 7)
    Jin = consume_array(fdp, (rows, robot.n_dof))
    J_c = np.zeros((rows, robot.n_actuated), order="F")
    J_u = np.zeros((rows, robot.n_dof - robot.n_actuated), order="F")
    out = call(t, "_core.split_columns", _core.split_columns, m, Jin, J_c, J_u, core=True)
    problem, ref = classify(Jin, (rows, robot.n_dof), allow_inf=True)
    if out is None and problem is None and not np.array_equal(J_c, ref[:, robot.actuated_indices], equal_nan=True):
        STATS.finding(t, "wrong result", "_core.split_columns: J_c differs from the columns of J")


def dh_target(fdp: atheris.FuzzedDataProvider) -> None:
    n = 0 if rarely(fdp, 20) else 1 + fdp.ConsumeIntInRange(0, 6)
    cols = fdp.ConsumeIntInRange(0, 6) if rarely(fdp) else 4
    dh = consume_array(fdp, (n, cols))
    kwargs = {}
    if rarely(fdp, 2):
        kinds = ["R", "P", "R", "P", "X", "", "r"]
        kwargs["joint_types"] = [fdp.PickValueInList(kinds) for _ in range(n - int(rarely(fdp)) + int(rarely(fdp)))]
    for name in ("lower", "upper", "velocity_limit"):
        if rarely(fdp, 2):
            kwargs[name] = consume_array(fdp, (n,))
    if rarely(fdp, 4):
        kwargs["T_vehicle_base"] = consume_array(fdp, (4, 4))
    if rarely(fdp, 4):
        kwargs["convention"] = fdp.PickValueInList(["standard", "modified", "craig"])
    robot = call("dh", "VehicleManipulator.from_dh", lambda: VehicleManipulator.from_dh(dh, **kwargs))
    if robot is not None:
        call("dh", "VehicleManipulator.jacobian", robot.jacobian, np.zeros(robot.n_dof), bad={})


def urdf_target(fdp: atheris.FuzzedDataProvider) -> None:
    text = consume_text_edits(fdp, fdp.PickValueInList(URDF_TEXTS).encode())
    xml = text.decode("utf-8", errors="replace")
    robot = call(
        "urdf",
        "VehicleManipulator.from_urdf_string",
        lambda: VehicleManipulator.from_urdf_string(xml, ee_frame="ee"),
    )
    if robot is not None:
        call("urdf", "VehicleManipulator.jacobian", robot.jacobian, np.linspace(-1, 1, robot.n_dof), bad={})


def chain_target(fdp: atheris.FuzzedDataProvider) -> None:
    text = consume_text_edits(fdp, fdp.PickValueInList(CHAIN_TEXTS).encode())
    chain = text.decode("utf-8", errors="replace")
    model = call("chain", "_core.chain_from_string", _core.chain_from_string, chain, core=True)
    if model is None:
        return
    again = call("chain", "_core.chain_to_string", _core.chain_to_string, model, core=True)
    if again is not None and _core.chain_to_string(_core.chain_from_string(again)) != again:
        STATS.finding("chain", "round trip", "chain_to_string(chain_from_string(text)) is not a fixed point")
    data = _core.KinematicsData(model)
    call("chain", "_core.forward_kinematics", _core.forward_kinematics, model, data, np.zeros(model.n_dof), bad={})
