"""Vehicle-manipulator models: a 6-DOF floating vehicle (position + ZYX yaw-pitch-roll) carrying a serial arm.

The configuration is ``zeta = [x, y, z, yaw, pitch, roll, q_1 .. q_n_arm]`` (seed 000 eq 4), the attitude
``R_world_vehicle = Rz(yaw) Ry(pitch) Rx(roll)`` (seed 000 eq 1). Which of the six vehicle DOF are actuated is
part of the model (default x, y, z, yaw: roll and pitch are passive, as on a multirotor or the GIRONA500);
arm joints are always actuated.

All kinematics run in the C++ kernel (:mod:`aeroqp._core`); this module parses URDF files with Pinocchio
(the URDF's root link is the vehicle body, aeroqp adds the six vehicle DOF itself), validates arguments and
exposes a NumPy API. For the hot path use :attr:`VehicleManipulator.core_model` and
:attr:`VehicleManipulator.core_data` with ``_core.forward_kinematics`` / ``_core.frame_jacobian`` directly.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from os import PathLike
from pathlib import Path

import numpy as np

from aeroqp import _core
from aeroqp.errors import ModelError, NonFiniteError, ShapeError, UnknownNameError

VEHICLE_DOF_NAMES: tuple[str, ...] = ("x", "y", "z", "yaw", "pitch", "roll")
"""Names of the six vehicle coordinates of zeta, in order."""

DEFAULT_ACTUATED: tuple[str, ...] = ("x", "y", "z", "yaw")

ExtraFrames = Mapping[str, tuple[str, np.ndarray]]
"""Extra named frames: ``{name: (parent_frame_name, T_parent_frame (4 x 4))}``."""


def _asarray(value, name: str) -> np.ndarray:
    """np.asarray(value); ShapeError naming ``name`` for what NumPy cannot make an array of (ragged lists)."""
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise ShapeError(f"{name}: expected a real numeric array ({exc})") from exc


def as_float_array(value, name: str, shape: tuple[int, ...], *, allow_inf: bool = False) -> np.ndarray:
    """``value`` as a float64 array of ``shape``; ShapeError / NonFiniteError naming ``name``.

    NaN always raises; +-Inf raises unless ``allow_inf`` (limits may be infinite).
    """
    arr = _asarray(value, name)
    if arr.dtype == object or not (
        np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
    ):
        raise ShapeError(f"{name}: expected a real numeric array, got dtype {arr.dtype}")
    if arr.shape != shape:
        raise ShapeError(f"{name}: expected shape {shape}, got {arr.shape}")
    arr = np.ascontiguousarray(arr, dtype=np.float64)
    bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
    if np.any(bad):
        raise NonFiniteError(f"{name} holds NaN" + ("" if allow_inf else " or Inf"))
    return arr


def _actuated_flags(actuated: Iterable[str]) -> list[bool]:
    if isinstance(actuated, str):
        raise ShapeError("actuated: expected a sequence of vehicle DOF names, got a single string")
    names = list(actuated)
    for n in names:
        if n not in VEHICLE_DOF_NAMES:
            raise UnknownNameError(
                f"actuated: unknown vehicle DOF {n!r}; known: {', '.join(VEHICLE_DOF_NAMES)} "
                "(arm joints are always actuated)"
            )
    return [n in names for n in VEHICLE_DOF_NAMES]


def _with_extra_frames(
    core: _core.KinematicsModel, extra_frames: ExtraFrames | None
) -> _core.KinematicsModel:
    """A copy of ``core`` with extra frames fixed to existing ones (no-op without extra frames)."""
    if not extra_frames:
        return core
    joints = [core.joint(i) for i in range(core.n_joints)]
    frames = [
        _core.FrameSpec(core.frame_names[f], core.frame_joint(f), core.frame_placement(f))
        for f in range(1, core.n_frames)
    ]
    known = {name: (core.frame_joint(f), core.frame_placement(f)) for f, name in enumerate(core.frame_names)}
    for name, (parent, T_parent_frame) in extra_frames.items():
        if parent not in known:
            raise UnknownNameError(
                f"extra_frames[{name!r}]: unknown parent frame {parent!r}; known frames: {', '.join(known)}"
            )
        joint, T_joint_parent = known[parent]
        T_joint_frame = T_joint_parent @ as_float_array(T_parent_frame, f"extra_frames[{name!r}]", (4, 4))
        frames.append(_core.FrameSpec(name, joint, T_joint_frame))
        known[name] = (joint, T_joint_frame)
    flags = [i in set(core.actuated_indices.tolist()) for i in range(len(VEHICLE_DOF_NAMES))]
    return _core.KinematicsModel(joints, frames, flags, core.vehicle_frame)


def _joint_spec_from_pinocchio(model, j: int) -> _core.JointSpec:
    """The JointSpec of Pinocchio joint ``j`` (revolute, continuous or prismatic, any axis)."""
    joint = model.joints[j]
    kind = joint.shortname().removeprefix("JointModel")
    axes = {"X": (1.0, 0.0, 0.0), "Y": (0.0, 1.0, 0.0), "Z": (0.0, 0.0, 1.0)}
    if kind in ("RX", "RY", "RZ", "PX", "PY", "PZ", "RUBX", "RUBY", "RUBZ"):
        axis = np.array(axes[kind[-1]])
    elif kind in ("RevoluteUnaligned", "PrismaticUnaligned", "RevoluteUnboundedUnaligned"):
        # The motion subspace [v; w] is [axis; 0] (prismatic) or [0; axis] (revolute); Pinocchio's Python
        # bindings expose no ``axis`` for RevoluteUnboundedUnaligned (a continuous joint off the x/y/z axes).
        import pinocchio as pin

        joint_data = joint.createData()
        joint.calc(joint_data, pin.neutral(model))
        S = np.asarray(joint_data.S, dtype=float).ravel()
        axis = S[:3] if kind.startswith("P") else S[3:]
    else:
        raise ModelError(
            f"urdf: joint {model.names[j]!r} has unsupported type {kind}; "
            "a serial arm of revolute, continuous, prismatic and fixed joints is required"
        )
    jtype = _core.JointType.Prismatic if kind.startswith("P") else _core.JointType.Revolute
    iq, iv = joint.idx_q, joint.idx_v
    if kind.startswith("RUB"):  # continuous joint: no position limit
        lower, upper = -np.inf, np.inf
    else:
        lower, upper = float(model.lowerPositionLimit[iq]), float(model.upperPositionLimit[iq])
    velocity = float(model.velocityLimit[iv])
    velocity = np.inf if velocity <= 0.0 or not np.isfinite(velocity) else velocity
    return _core.JointSpec(
        model.names[j], jtype, model.jointPlacements[j].homogeneous, axis, lower, upper, velocity
    )


def _check_urdf_structure(xml: str, model, what: str) -> None:
    """ModelError naming ``what`` for what Pinocchio accepts silently but the serial-arm model cannot hold:
    mimic joints (Pinocchio would make them independent joints) and links not connected to the root link
    (Pinocchio drops them, e.g. the links of a joint cycle)."""
    import xml.etree.ElementTree as ET

    import pinocchio as pin

    try:
        robot = ET.fromstring(xml)
    except ET.ParseError as exc:
        raise ModelError(f"{what}: the URDF is not well-formed XML: {exc}") from exc
    for joint in robot.iter("joint"):
        mimic = joint.find("mimic")
        if mimic is not None:
            raise ModelError(
                f"{what}: joint {joint.get('name')!r} mimics joint {mimic.get('joint')!r}; mimic joints are "
                "not supported (a serial arm of independent joints is required)"
            )
    bodies = [f.name for f in model.frames if f.type == pin.FrameType.BODY]
    detached = [name for link in robot.findall("link") if (name := link.get("name")) not in bodies]
    if detached:
        raise ModelError(
            f"{what}: links {', '.join(map(repr, detached))} are not connected to the root link {bodies[0]!r} "
            "(a joint cycle or a missing joint)"
        )


def _core_from_pinocchio(model, actuated: Iterable[str]) -> _core.KinematicsModel:
    """Extracts the serial chain of a fixed-base Pinocchio model (root link = vehicle body)."""
    import pinocchio as pin

    for j in range(1, model.njoints):
        if model.parents[j] != j - 1:
            raise ModelError(
                f"urdf: joint {model.names[j]!r} branches off joint {model.names[model.parents[j]]!r}; "
                "aeroqp needs a serial arm (one chain from the root link)"
            )
    joints = [_joint_spec_from_pinocchio(model, j) for j in range(1, model.njoints)]
    kept = (pin.FrameType.BODY, pin.FrameType.OP_FRAME, pin.FrameType.SENSOR)
    frames = [f for f in model.frames if f.type in kept]
    if not frames or frames[0].parentJoint != 0:
        raise ModelError("urdf: no root link found")
    root, others = frames[0], frames[1:]
    specs = [_core.FrameSpec(f.name, f.parentJoint - 1, f.placement.homogeneous) for f in others]
    if root.name in {f.name for f in others}:
        raise ModelError(f"urdf: duplicate frame name {root.name!r}")
    return _core.KinematicsModel(joints, specs, _actuated_flags(actuated), root.name)


class VehicleManipulator:
    """A floating vehicle with a serial arm; kinematics and Jacobians from the C++ kernel.

    Jacobians are world-aligned ``[v; w]`` (linear velocity of the frame origin, angular velocity, world
    coordinates), 6 x n_dof. ``jacobian`` maps ``zeta_dot = [p_V_dot, yaw_dot, pitch_dot, roll_dot, q_dot]``
    (seed 000 eq 7); ``jacobian_body_twist`` maps ``[nu_linear, nu_angular (vehicle frame), q_dot]``
    (seed 002 eq 4).
    """

    def __init__(self, core_model: _core.KinematicsModel, ee_frame: str = "ee") -> None:
        if not core_model.has_frame(ee_frame):
            raise UnknownNameError(
                f"ee_frame: unknown frame {ee_frame!r}; known frames: {', '.join(core_model.frame_names)}"
            )
        self._model = core_model
        self._data = _core.KinematicsData(core_model)
        self._ee_frame = ee_frame
        self._ee_id = core_model.frame_id(ee_frame)

    # ---- construction ---------------------------------------------------------------------------------
    @classmethod
    def from_urdf(
        cls,
        path: str | PathLike,
        ee_frame: str = "ee",
        actuated: Sequence[str] = DEFAULT_ACTUATED,
        extra_frames: ExtraFrames | None = None,
    ) -> VehicleManipulator:
        """Model from a URDF file whose root link is the vehicle body (frames: every link + extra_frames)."""
        import pinocchio as pin

        try:
            model = pin.buildModelFromUrdf(str(path))
            xml = Path(path).read_text()
        except (RuntimeError, ValueError, OSError) as exc:
            raise ModelError(f"path: cannot build a model from {str(path)!r}: {exc}") from exc
        _check_urdf_structure(xml, model, "path")
        return cls(_with_extra_frames(_core_from_pinocchio(model, actuated), extra_frames), ee_frame)

    @classmethod
    def from_urdf_string(
        cls,
        xml: str,
        ee_frame: str = "ee",
        actuated: Sequence[str] = DEFAULT_ACTUATED,
        extra_frames: ExtraFrames | None = None,
    ) -> VehicleManipulator:
        """Model from URDF text (see :meth:`from_urdf`)."""
        import pinocchio as pin

        if not isinstance(xml, str):
            raise ModelError(f"xml: expected URDF text (str), got {type(xml).__name__}")
        try:
            model = pin.buildModelFromXML(xml)
        except (RuntimeError, ValueError) as exc:
            raise ModelError(f"xml: cannot build a model from the URDF text: {exc}") from exc
        _check_urdf_structure(xml, model, "xml")
        return cls(_with_extra_frames(_core_from_pinocchio(model, actuated), extra_frames), ee_frame)

    @classmethod
    def from_dh(
        cls,
        dh,
        *,
        convention: str = "standard",
        joint_types: Sequence[str] | None = None,
        ee_frame: str = "ee",
        actuated: Sequence[str] = DEFAULT_ACTUATED,
        T_vehicle_base=None,
        T_flange_ee=None,
        lower=None,
        upper=None,
        velocity_limit=None,
        joint_names: Sequence[str] | None = None,
        extra_frames: ExtraFrames | None = None,
    ) -> VehicleManipulator:
        """Model from a Denavit-Hartenberg table, rows ``[a (m), alpha (rad), d (m), theta_offset (rad)]``.

        standard: ``Rz(theta + q) Tz(d) Tx(a) Rx(alpha)``; modified: ``Rx(alpha) Tx(a) Rz(theta + q) Tz(d)``;
        a prismatic row ("P" in ``joint_types``) adds q to d. Frames: ``vehicle``, ``base`` (DH frame 0 =
        ``T_vehicle_base``), ``link1`` .. ``linkN`` and ``ee_frame`` = ``linkN @ T_flange_ee``.
        ``lower``, ``upper`` (rad or m) and ``velocity_limit`` (rad/s or m/s) have one value per row.
        """
        dh = _asarray(dh, "dh")
        if dh.ndim != 2 or dh.shape[1] != 4:
            raise ShapeError(f"dh: expected shape (n, 4), got {dh.shape}")
        n = dh.shape[0]
        dh = as_float_array(dh, "dh", (n, 4))
        conventions = {"standard": _core.DHConvention.Standard, "modified": _core.DHConvention.Modified}
        if convention not in conventions:
            raise UnknownNameError(
                f"convention: unknown DH convention {convention!r}; known: standard, modified"
            )
        types = []
        if joint_types is not None:
            if len(joint_types) != n:
                raise ShapeError(f"joint_types: expected {n} entries, got {len(joint_types)}")
            kinds = {"R": _core.JointType.Revolute, "P": _core.JointType.Prismatic}
            for t in joint_types:
                if t not in kinds:
                    raise UnknownNameError(f"joint_types: unknown joint type {t!r}; known: R, P")
                types.append(kinds[t])
        eye = np.eye(4)
        T_vb = eye if T_vehicle_base is None else as_float_array(T_vehicle_base, "T_vehicle_base", (4, 4))
        T_fe = eye if T_flange_ee is None else as_float_array(T_flange_ee, "T_flange_ee", (4, 4))

        def per_row(v, name):
            return np.empty(0) if v is None else as_float_array(v, name, (n,), allow_inf=True)

        names = [] if joint_names is None else list(joint_names)
        if joint_names is not None and len(names) != n:
            raise ShapeError(f"joint_names: expected {n} names, got {len(names)}")
        core = _core.KinematicsModel.from_dh(
            dh,
            conventions[convention],
            types,
            T_vb,
            T_fe,
            per_row(lower, "lower"),
            per_row(upper, "upper"),
            per_row(velocity_limit, "velocity_limit"),
            names,
            ee_frame,
            "vehicle",
            _actuated_flags(actuated),
        )
        return cls(_with_extra_frames(core, extra_frames), ee_frame)

    @classmethod
    def from_chain(cls, path: str | PathLike, ee_frame: str = "ee") -> VehicleManipulator:
        """Model from an aeroqp-chain file written by :meth:`save_chain` (also readable from C++ with
        ``aeroqp::kinematics::load_chain``)."""
        try:
            text = Path(path).read_text()
        except OSError as exc:
            raise ModelError(f"path: cannot read {str(path)!r}: {exc}") from exc
        return cls(_core.chain_from_string(text), ee_frame)

    def save_chain(self, path: str | PathLike) -> None:
        """Writes the kinematic model as an aeroqp-chain text file, for C++ programs that embed the kernel
        (``aeroqp::kinematics::load_chain(path)``); the round trip is exact."""
        Path(path).write_text(_core.chain_to_string(self._model))

    # ---- description ----------------------------------------------------------------------------------
    @property
    def core_model(self) -> _core.KinematicsModel:
        """The C++ model (for tasks and control steps built on the kernel)."""
        return self._model

    @property
    def core_data(self) -> _core.KinematicsData:
        """The C++ workspace this object updates (valid after the last pose/Jacobian call)."""
        return self._data

    @property
    def n_dof(self) -> int:
        """6 + n_arm."""
        return self._model.n_dof

    @property
    def n_arm(self) -> int:
        """Number of arm joints (zeta has 6 vehicle coordinates + n_arm)."""
        return self._model.n_arm

    @property
    def n_actuated(self) -> int:
        """Number of actuated coordinates of zeta (the length of the control command)."""
        return self._model.n_actuated

    @property
    def actuated_indices(self) -> np.ndarray:
        """Indices into zeta of the actuated DOF (zeta_c, seed 000 eq 5)."""
        return np.asarray(self._model.actuated_indices, dtype=np.int64)

    @property
    def unactuated_indices(self) -> np.ndarray:
        """Indices into zeta of the passive DOF (zeta_u, seed 000 eq 5)."""
        return np.asarray(self._model.unactuated_indices, dtype=np.int64)

    @property
    def joint_names(self) -> list[str]:
        """Names of the movable arm joints, in zeta order."""
        return list(self._model.arm_joint_names)

    @property
    def dof_names(self) -> list[str]:
        """Names of every entry of zeta: x, y, z, yaw, pitch, roll, then the arm joints."""
        return [*VEHICLE_DOF_NAMES, *self.joint_names]

    @property
    def frame_names(self) -> list[str]:
        """Names of every frame of the model (links, joints, tool and sensor frames)."""
        return list(self._model.frame_names)

    @property
    def vehicle_frame(self) -> str:
        """Name of the vehicle body frame (the root of the arm)."""
        return self._model.vehicle_frame

    @property
    def lower(self) -> np.ndarray:
        """Lower position limits of the arm joints (n_arm,), rad or m."""
        return np.array(self._model.lower)

    @property
    def upper(self) -> np.ndarray:
        """Upper position limits of the arm joints (n_arm,), rad or m."""
        return np.array(self._model.upper)

    @property
    def velocity_limit(self) -> np.ndarray:
        """Velocity limits of the arm joints (n_arm,), rad/s or m/s."""
        return np.array(self._model.velocity_limit)

    @property
    def ee_frame(self) -> str:
        """Name of the end-effector frame the ee_* methods use."""
        return self._ee_frame

    def frame_id(self, name: str) -> int:
        """Index of frame ``name`` in the C++ model; UnknownNameError lists the known frames."""
        if not isinstance(name, str) or not self._model.has_frame(name):
            raise UnknownNameError(
                f"frame: unknown frame {name!r}; known frames: {', '.join(self.frame_names)}"
            )
        return self._model.frame_id(name)

    # ---- kinematics -----------------------------------------------------------------------------------
    def update(self, zeta) -> None:
        """Forward kinematics of every frame at ``zeta`` (n_dof,) into :attr:`core_data`."""
        _core.forward_kinematics(self._model, self._data, as_float_array(zeta, "zeta", (self.n_dof,)))

    def _frame(self, frame: str | None) -> int:
        return self._ee_id if frame is None else self.frame_id(frame)

    def frame_pose(self, zeta, name: str) -> np.ndarray:
        """T_world_frame (4 x 4) of frame ``name`` at ``zeta``."""
        f = self.frame_id(name)
        self.update(zeta)
        return self._data.frame_pose(f)

    def ee_pose(self, zeta) -> np.ndarray:
        """T_world_ee (4 x 4) at ``zeta``."""
        self.update(zeta)
        return self._data.frame_pose(self._ee_id)

    def jacobian(self, zeta, frame: str | None = None) -> np.ndarray:
        """J_world_frame (6 x n_dof) w.r.t. zeta_dot, seed 000 eq 7 (frame None = the end effector)."""
        f = self._frame(frame)
        self.update(zeta)
        J = np.zeros((6, self.n_dof), order="F")
        _core.frame_jacobian(self._model, self._data, f, J)
        return J

    def jacobian_body_twist(self, zeta, frame: str | None = None) -> np.ndarray:
        """J_world_frame (6 x n_dof) w.r.t. the body twist [nu_linear, nu_angular, q_dot] (seed 002 eq 4)."""
        f = self._frame(frame)
        self.update(zeta)
        J = np.zeros((6, self.n_dof), order="F")
        _core.frame_jacobian_body_twist(self._model, self._data, f, J)
        return J

    def jacobian_split(self, zeta, frame: str | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(J_c (6 x n_actuated), J_u (6 x n_dof - n_actuated)): actuated / passive columns, seed 000 eq 6."""
        J = self.jacobian(zeta, frame)
        J_c = np.zeros((6, self.n_actuated), order="F")
        J_u = np.zeros((6, self.n_dof - self.n_actuated), order="F")
        _core.split_columns(self._model, J, J_c, J_u)
        return J_c, J_u

    def __repr__(self) -> str:
        actuated = [self.dof_names[i] for i in self.actuated_indices]
        return (
            f"VehicleManipulator(n_dof={self.n_dof}, n_arm={self.n_arm}, ee_frame={self.ee_frame!r}, "
            f"actuated={actuated})"
        )
