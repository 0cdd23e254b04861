"""The aeroqp-chain text format round-trips every shipped model exactly and rejects malformed files."""

import numpy as np
import pytest

import aeroqp as aq
from aeroqp.errors import BoundsError, ModelError


@pytest.mark.parametrize("name", sorted(aq.models.available()))
def test_round_trip_is_exact(name, tmp_path):
    robot = aq.models.load(name)
    path = tmp_path / f"{name}.chain"
    robot.save_chain(path)
    again = aq.VehicleManipulator.from_chain(path, ee_frame=robot.ee_frame)
    assert again.frame_names == robot.frame_names
    assert again.joint_names == robot.joint_names
    np.testing.assert_array_equal(again.actuated_indices, robot.actuated_indices)
    np.testing.assert_array_equal(again.lower, robot.lower)
    np.testing.assert_array_equal(again.upper, robot.upper)
    np.testing.assert_array_equal(again.velocity_limit, robot.velocity_limit)
    rng = np.random.default_rng(7)
    for _ in range(20):
        zeta = rng.uniform(-1.0, 1.0, robot.n_dof)
        for frame in robot.frame_names:
            np.testing.assert_array_equal(again.frame_pose(zeta, frame), robot.frame_pose(zeta, frame))
        np.testing.assert_array_equal(again.jacobian(zeta), robot.jacobian(zeta))


def _chain_text(robot) -> str:
    return aq._core.chain_to_string(robot.core_model)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t: t.replace("aeroqp-chain 1", "aeroqp-chain 7"), "format version"),
        (lambda t: "hello\n" + t, "not an aeroqp chain"),
        (lambda t: t + "link nothing\n", "unknown record"),
        (lambda t: t.replace(" revolute ", " spherical ", 1), "unknown joint type"),
        (lambda t: t + "frame extra -1 1 0 0\n", "missing T_joint_frame"),
        (lambda t: t + "frame extra 99" + " 0" * 16 + "\n", "attached to joint 99"),
        (lambda t: t.replace("actuated 1 1 1 1 0 0", "actuated 1 1 2 1 0 0"), "0 or 1"),
        (lambda t: t + "frame extra -1" + " 1" * 16 + " 5\n", "trailing"),
        (lambda t: "", "empty input"),
    ],
)
def test_malformed_chain_raises_model_error(edit, message):
    text = edit(_chain_text(aq.models.load("girona500")))
    with pytest.raises(ModelError, match=message):
        aq._core.chain_from_string(text)


def test_bad_limits_in_chain_raise_bounds_error():
    text = _chain_text(aq.models.load("girona500"))
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith("joint ") and " revolute " in line)
    words = lines[i].split()
    words[-3], words[-2] = "1", "-1"
    lines[i] = " ".join(words)
    with pytest.raises(BoundsError, match="lower must be <= upper"):
        aq._core.chain_from_string("\n".join(lines))


def test_missing_file_raises_model_error(tmp_path):
    with pytest.raises(ModelError, match="cannot read"):
        aq.VehicleManipulator.from_chain(tmp_path / "nope.chain")
