"""Malformed robot models: broken URDF text and files, branches and unsupported joints, unknown frames,
inconsistent DH tables. Each gives a typed aeroqp error naming the argument (or the joint); every model
that is accepted is right (checked against Pinocchio or an independent NumPy DH product)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given
from hypothesis import strategies as st
from robust_strategies import PROFILE, assert_finite

import aeroqp as aq
from aeroqp import VehicleManipulator, models
from aeroqp.errors import (
    AeroqpError,
    BoundsError,
    ModelError,
    NonFiniteError,
    ShapeError,
    UnknownNameError,
)
from aeroqp.models import girona500


def _expect_error(call, expected: dict[str, type[AeroqpError]]):
    """``call()`` raises a typed error whose message contains one of ``expected``'s keys; with a single
    expected problem the class must be the one given."""
    with pytest.raises(AeroqpError) as info:
        call()
    message = str(info.value)
    named = [key for key in expected if key in message]
    assert named, f"{type(info.value).__name__}({message!r}) names none of {sorted(expected)}"
    if len(expected) == 1:
        assert isinstance(info.value, expected[named[0]]), f"{type(info.value).__name__}({message!r})"


# ---- DH tables -----------------------------------------------------------------------------------------
def _dh_matrix(a: float, alpha: float, d: float, theta: float) -> np.ndarray:
    """Standard DH: Rz(theta) Tz(d) Tx(a) Rx(alpha) (independent NumPy product)."""
    ct, st_, ca, sa = np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha)
    return np.array(
        [[ct, -st_ * ca, st_ * sa, a * ct], [st_, ct * ca, -ct * sa, a * st_], [0, sa, ca, d], [0, 0, 0, 1]]
    )


@dataclass
class DHCase:
    """Arguments of VehicleManipulator.from_dh and the problems planted in them (key -> expected error)."""

    dh: np.ndarray
    kwargs: dict = field(default_factory=dict)
    problems: dict[str, type[AeroqpError]] = field(default_factory=dict)


@st.composite
def dh_cases(draw) -> DHCase:
    n = draw(st.integers(0, 6))
    cols = draw(st.sampled_from((4, 4, 4, 4, 3, 5)))
    entry = st.floats(-3.0, 3.0, allow_nan=False)
    dh = np.array(draw(st.lists(entry, min_size=n * cols, max_size=n * cols)), dtype=float).reshape(n, cols)
    case = DHCase(dh)
    if cols != 4:
        case.problems["dh"] = ShapeError
    elif n == 0:
        case.problems["dh"] = ModelError
    elif draw(st.integers(0, 5)) == 0:
        dh.flat[draw(st.integers(0, dh.size - 1))] = draw(st.sampled_from((np.nan, np.inf, -np.inf)))
        case.problems["dh"] = NonFiniteError
    rows = max(n, 1)
    if draw(st.booleans()):
        kinds = draw(st.lists(st.sampled_from("RRRPPX"), min_size=rows - 1, max_size=rows + 1))
        case.kwargs["joint_types"] = kinds
        if len(kinds) != n:
            case.problems["joint_types"] = ShapeError
        elif "X" in kinds:
            case.problems["joint_types"] = UnknownNameError
    limit = st.one_of(st.floats(-4.0, 4.0), st.sampled_from((-np.inf, np.inf, np.nan)))
    for name in ("lower", "upper", "velocity_limit"):
        if draw(st.booleans()):
            case.kwargs[name] = draw(st.lists(limit, min_size=rows - 1, max_size=rows + 1))
    lo = np.asarray(case.kwargs.get("lower", [-np.inf] * n), dtype=float)
    hi = np.asarray(case.kwargs.get("upper", [np.inf] * n), dtype=float)
    vel = np.asarray(case.kwargs.get("velocity_limit", [np.inf] * n), dtype=float)
    for name, values in (("lower", lo), ("upper", hi), ("velocity_limit", vel)):
        if values.shape != (n,):
            case.problems[name] = ShapeError
        elif np.isnan(values).any():
            case.problems[name] = NonFiniteError
    if lo.shape == hi.shape == (n,) and not (np.isnan(lo).any() or np.isnan(hi).any()):
        if ((lo > hi) | (lo == np.inf) | (hi == -np.inf)).any():
            case.problems["lower"] = BoundsError
    if vel.shape == (n,) and not np.isnan(vel).any() and (vel <= 0).any():
        case.problems["velocity_limit"] = BoundsError
    if draw(st.integers(0, 4)) == 0:
        case.kwargs["T_vehicle_base"] = np.diag([1.0, 1.0, draw(st.sampled_from((-1.0, 2.0, 0.0))), 1.0])
        case.problems["T_vehicle_base"] = ModelError
    return case


@PROFILE
@given(case=dh_cases(), seed=st.integers(0, 2**32 - 1))
def test_dh_tables(case, seed):
    """from_dh: every inconsistent table or option raises the typed error naming it; every accepted
    table gives the pose of the NumPy product of its DH matrices."""
    call = lambda: VehicleManipulator.from_dh(case.dh, **case.kwargs)  # noqa: E731
    if case.problems:
        _expect_error(call, case.problems)
        return
    robot = call()
    n = case.dh.shape[0]
    assert robot.n_arm == n and robot.frame_names[-1] == "ee"
    q = np.random.default_rng(seed).uniform(-2.0, 2.0, n)
    T = np.eye(4)
    for i, (a, alpha, d, theta) in enumerate(case.dh):
        prismatic = case.kwargs.get("joint_types", ["R"] * n)[i] == "P"
        T = T @ _dh_matrix(a, alpha, d + (q[i] if prismatic else 0.0), theta + (0.0 if prismatic else q[i]))
    np.testing.assert_allclose(robot.ee_pose(np.r_[np.zeros(6), q]), T, atol=1e-12)
    for name in ("lower", "upper", "velocity_limit"):
        if name in case.kwargs:
            np.testing.assert_array_equal(getattr(robot, name), case.kwargs[name])


# ---- URDF trees ----------------------------------------------------------------------------------------
MOVABLE = ("revolute", "continuous", "prismatic")


@dataclass
class UrdfCase:
    xml: str
    ee_frame: str
    problems: dict[str, type[AeroqpError]]
    links: list[str]


@st.composite
def urdf_cases(draw) -> UrdfCase:
    """A random tree of links (root "v") with planted defects, and the errors they must cause."""
    k = draw(st.integers(0, 5))
    links = ["v"] + [f"l{i}" for i in range(k)]
    problems: dict[str, type[AeroqpError]] = {}
    parents, kinds, body = [], [], []
    for i in range(k):
        serial = draw(st.integers(0, 5)) > 0
        parent = links[i] if serial else draw(st.sampled_from(links[: i + 1] + ["ghost"]))
        kind = draw(st.sampled_from(MOVABLE * 3 + ("fixed", "fixed", "floating", "planar", "spherical")))
        name = f"j{i}"
        origin = draw(st.sampled_from(("0.1 0 0.2", "0 0.3 0", "0.05 -0.1 0", "nan 0 0", "1 2", "abc 0 0")))
        rpy = draw(st.sampled_from(("0 0 0", "0.3 -0.2 1.0", "1.5707963 0 0")))
        axis = draw(st.sampled_from(("0 0 1", "0 1 0", "1 0 0", "0.6 0 0.8", "0 0 0")))
        lo, hi = draw(st.sampled_from(((-1.0, 1.0), (-0.5, 2.0), (1.0, -1.0))))
        limit = draw(
            st.sampled_from(
                (f'<limit lower="{lo}" upper="{hi}" velocity="1.5" effort="1"/>',) * 4
                + ('<limit lower="-1" upper="1" velocity="-1" effort="1"/>', "")
            )
        )
        mimic = '<mimic joint="j0"/>' if i > 0 and draw(st.integers(0, 9)) == 0 else ""
        body.append(
            f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{links[i + 1]}"/>'
            f'<origin xyz="{origin}" rpy="{rpy}"/><axis xyz="{axis}"/>{limit}{mimic}</joint>'
        )
        parents.append(parent)
        kinds.append(kind)
        if parent == "ghost" or origin in ("nan 0 0", "1 2", "abc 0 0") or kind == "spherical":
            problems["xml"] = ModelError
        if (kind in ("revolute", "prismatic") and limit == "") or (kind in MOVABLE and 'velocity="-1"' in limit):
            problems["xml"] = ModelError  # urdfdom needs limits; Pinocchio refuses negative velocity limits
        if mimic:
            problems["xml"] = ModelError
        if kind in ("floating", "planar"):
            problems["unsupported"] = ModelError
        if kind in MOVABLE and axis == "0 0 0":
            problems[f"'{name}' axis"] = ModelError
        if kind in ("revolute", "prismatic") and limit.startswith(f'<limit lower="{lo}"') and lo > hi:
            problems[f"'{name}' limits"] = BoundsError
    # Movable joints must form one chain: each one's nearest movable ancestor is the previous movable joint.
    moving = [i for i in range(k) if kinds[i] in MOVABLE + ("floating", "planar")]

    def movable_ancestor(i: int) -> int:
        p = parents[i]
        while p not in ("v", "ghost"):
            i = links.index(p) - 1
            if kinds[i] in MOVABLE + ("floating", "planar"):
                return i
            p = parents[i]
        return -1

    if "xml" not in problems and sorted(movable_ancestor(i) for i in moving) != [-1, *moving][: len(moving)]:
        problems["serial"] = ModelError
    ee_frame = draw(st.sampled_from((links[-1], links[-1], "v", "nope")))
    if ee_frame == "nope":
        problems["ee_frame"] = UnknownNameError
    xml = '<robot name="r">' + "".join(f'<link name="{n}"/>' for n in links) + "".join(body) + "</robot>"
    return UrdfCase(xml, ee_frame, problems, links)


def _pinocchio_poses(xml: str, zeta: np.ndarray, robot: VehicleManipulator) -> dict[str, np.ndarray]:
    """T_world_link of every link from Pinocchio (fixed-base model of the same URDF, vehicle pose applied)."""
    model = pin.buildModelFromXML(xml)
    data = model.createData()
    q = np.zeros(model.nq)
    for j in range(1, model.njoints):
        angle = zeta[6 + model.joints[j].idx_v]
        if model.joints[j].nq == 2:  # continuous joint: (cos, sin)
            q[model.joints[j].idx_q : model.joints[j].idx_q + 2] = np.cos(angle), np.sin(angle)
        else:
            q[model.joints[j].idx_q] = angle
    pin.framesForwardKinematics(model, data, q)
    T_world_vehicle = np.eye(4)
    T_world_vehicle[:3, :3] = pin.rpy.rpyToMatrix(zeta[5], zeta[4], zeta[3])
    T_world_vehicle[:3, 3] = zeta[:3]
    return {f.name: T_world_vehicle @ data.oMf[i].homogeneous for i, f in enumerate(model.frames)}


@PROFILE
@given(case=urdf_cases(), seed=st.integers(0, 2**32 - 1))
def test_urdf_trees(case, seed):
    """from_urdf_string on random trees: defects raise the typed error naming the URDF (``xml``), the
    joint, the branch or ``ee_frame``; accepted models match Pinocchio on every link."""
    call = lambda: VehicleManipulator.from_urdf_string(case.xml, ee_frame=case.ee_frame)  # noqa: E731
    if case.problems:
        _expect_error(call, case.problems)
        return
    robot = call()
    zeta = np.random.default_rng(seed).uniform(-1.0, 1.0, robot.n_dof)
    reference = _pinocchio_poses(case.xml, zeta, robot)
    for link in case.links:
        np.testing.assert_allclose(robot.frame_pose(zeta, link), reference[link], atol=1e-10)
    assert_finite(robot.jacobian(zeta))


def _mutations():
    base = girona500.urdf()
    tokens = ("nan", "inf", "1e400", "-1", "", "abc", "0 0", '"', "<", "</joint>", "<link name='x'/>")
    return st.tuples(
        st.sampled_from(("delete", "insert", "truncate", "duplicate")),
        st.integers(0, len(base) - 1),
        st.integers(1, 80),
        st.sampled_from(tokens),
    )


@PROFILE
@given(mutations=st.lists(_mutations(), min_size=1, max_size=4))
def test_urdf_text_mutations(mutations):
    """Random edits of a valid URDF: a model, or a typed aeroqp error; never another exception."""
    xml = girona500.urdf()
    for op, at, length, token in mutations:
        at = min(at, len(xml))
        if op == "delete":
            xml = xml[:at] + xml[at + length :]
        elif op == "insert":
            xml = xml[:at] + token + xml[at:]
        elif op == "truncate":
            xml = xml[:at]
        else:
            xml = xml[:at] + xml[at : at + length] + xml[at:]
    try:
        robot = VehicleManipulator.from_urdf_string(xml, ee_frame="ee")
    except AeroqpError:
        return
    assert_finite(robot.jacobian(np.linspace(-1.0, 1.0, robot.n_dof)))


# ---- the catalogue of named defects --------------------------------------------------------------------
def _chain(joint: str = "", extra_links: str = "") -> str:
    ok = '<limit lower="-1" upper="1" velocity="1" effort="1"/>'
    first = joint or (
        f'<joint name="j1" type="revolute"><parent link="v"/><child link="a"/><axis xyz="0 0 1"/>{ok}</joint>'
    )
    tip = '<joint name="tip" type="fixed"><parent link="a"/><child link="ee"/></joint>'
    return f'<robot name="r"><link name="v"/><link name="a"/><link name="ee"/>{extra_links}{first}{tip}</robot>'


def _joint(kind: str = "revolute", axis: str = "0 0 1", limit: str = 'lower="-1" upper="1"', extra: str = "") -> str:
    return (
        f'<joint name="j1" type="{kind}"><parent link="v"/><child link="a"/><axis xyz="{axis}"/>'
        f'<limit {limit} velocity="1" effort="1"/>{extra}</joint>'
    )


CATALOGUE = {
    "not XML": ("<robot", ModelError, "xml: cannot build"),
    "empty text": ("", ModelError, "xml: cannot build"),
    "no robot element": ("<foo/>", ModelError, "xml: cannot build"),
    "no links": ('<robot name="r"/>', ModelError, "xml: cannot build"),
    "unknown parent link": (_chain(_joint().replace('link="v"', 'link="ghost"')), ModelError, "xml: cannot build"),
    "unknown joint type": (_chain(_joint("spherical")), ModelError, "xml: cannot build"),
    "NaN limit": (_chain(_joint(limit='lower="nan" upper="1"')), ModelError, "xml: cannot build"),
    "text in a number": (_chain(_joint(limit='lower="abc" upper="1"')), ModelError, "xml: cannot build"),
    "missing limit": (
        _chain(_joint().replace('<limit lower="-1" upper="1" velocity="1" effort="1"/>', "")),
        ModelError,
        "xml: cannot build",
    ),
    "lower > upper": (_chain(_joint(limit='lower="1" upper="-1"')), BoundsError, "'j1' limits"),
    "zero axis": (_chain(_joint(axis="0 0 0")), ModelError, "'j1' axis must be non-zero"),
    "floating joint": (_chain(_joint("floating")), ModelError, "unsupported type FreeFlyer"),
    "planar joint": (_chain(_joint("planar")), ModelError, "unsupported type Planar"),
    "mimic joint": (_chain(_joint(extra='<mimic joint="j1"/>')), ModelError, "mimic joints are not supported"),
    "branching arm": (
        _chain(extra_links='<link name="b"/>')[: -len("</robot>")]
        + '<joint name="j2" type="revolute"><parent link="v"/><child link="b"/><axis xyz="0 0 1"/>'
        '<limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>',
        ModelError,
        "branches off",
    ),
    "joint cycle": (
        '<robot name="r"><link name="v"/><link name="a"/><link name="b"/>'
        '<joint name="ja" type="fixed"><parent link="a"/><child link="b"/></joint>'
        '<joint name="jb" type="fixed"><parent link="b"/><child link="a"/></joint></robot>',
        ModelError,
        "not connected to the root link 'v'",
    ),
}


@pytest.mark.parametrize("defect", sorted(CATALOGUE))
def test_urdf_defect_catalogue(defect):
    """Each named URDF defect: its typed error and a message that says what is wrong."""
    xml, error, match = CATALOGUE[defect]
    with pytest.raises(error, match=match):
        VehicleManipulator.from_urdf_string(xml, ee_frame="a")


def test_urdf_files(tmp_path):
    """from_urdf on missing, empty, binary and directory paths: ModelError naming ``path``; a mimic joint in
    a file is refused like in text."""
    (tmp_path / "empty.urdf").write_text("")
    (tmp_path / "binary.urdf").write_bytes(bytes(range(256)))
    (tmp_path / "mimic.urdf").write_text(CATALOGUE["mimic joint"][0])
    (tmp_path / "good.urdf").write_text(girona500.urdf())
    for name in ("missing.urdf", "empty.urdf", "binary.urdf", "mimic.urdf", "."):
        with pytest.raises(ModelError, match="path"):
            VehicleManipulator.from_urdf(tmp_path / name)
    robot = VehicleManipulator.from_urdf(tmp_path / "good.urdf")
    np.testing.assert_allclose(robot.ee_pose(np.zeros(10)), models.load("girona500").ee_pose(np.zeros(10)))


@PROFILE
@given(name=st.text(max_size=10), key=st.text(min_size=1, max_size=10))
def test_model_registry_names(name, key):
    """models.load: an unknown model or override raises UnknownNameError listing the known ones."""
    if name not in models.available():
        with pytest.raises(UnknownNameError, match="model"):
            models.load(name)
    if key not in ("ee_frame", "actuated"):
        with pytest.raises(UnknownNameError, match="overrides: model 'girona500' has no parameter"):
            models.load("girona500", **{key: 1})


@pytest.mark.parametrize("kind", ["continuous", "revolute", "prismatic"])
def test_urdf_unaligned_axes(kind):
    """Regression (found by test_urdf_trees): a continuous joint about an axis off x/y/z raised
    AttributeError (Pinocchio exposes no axis for RevoluteUnboundedUnaligned); every unaligned joint now
    matches Pinocchio."""
    xml = _chain(_joint(kind, axis="0.6 0 0.8"))
    robot = VehicleManipulator.from_urdf_string(xml, ee_frame="ee")
    zeta = np.array([0.1, -0.2, 0.3, 0.4, -0.1, 0.2, 0.7])
    reference = _pinocchio_poses(xml, zeta, robot)
    for link in ("v", "a", "ee"):
        np.testing.assert_allclose(robot.frame_pose(zeta, link), reference[link], atol=1e-12)


def test_dh_limits_that_leave_no_position():
    """Regression (found by test_dh_tables): lower = upper = +inf (or -inf) passed the lower <= upper check
    although no joint position lies inside; BoundsError naming the joint's limits now."""
    dh = np.zeros((2, 4))
    with pytest.raises(BoundsError, match="'joint1' limits"):
        VehicleManipulator.from_dh(dh, lower=[np.inf, 0.0], upper=[np.inf, 1.0])
    with pytest.raises(BoundsError, match="'joint2' limits"):
        VehicleManipulator.from_dh(dh, lower=[0.0, -np.inf], upper=[1.0, -np.inf])
    robot = VehicleManipulator.from_dh(dh, lower=[-np.inf, 0.5], upper=[np.inf, 0.5])  # unbounded; locked
    np.testing.assert_array_equal(robot.lower, [-np.inf, 0.5])


def test_task_of_another_model_is_refused():
    """A task built on another robot model than the control step's: ModelError naming the task (its Jacobian
    columns would silently refer to another model's DOF)."""
    robot, other = models.load("girona500"), models.load("girona500")
    with pytest.raises(ModelError, match="vehicle_yaw.*another kinematics model"):
        aq.ControlStep(robot, [[aq.tasks.VehicleYaw(other, 1.0)]])
