"""The shared argument checks used by the grasp modules: typed errors naming the argument."""

import numpy as np
import pytest

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError
from aeroqp.force._checks import as_array, instance_of, within


def test_as_array_accepts_any_batch_with_the_trailing_shape():
    T = np.broadcast_to(np.eye(4), (2, 3, 4, 4))
    assert as_array("T", T, (4, 4)).shape == (2, 3, 4, 4)
    assert as_array("x", 1.5).shape == ()
    with pytest.raises(ShapeError, match=r"T_pose must have shape \(\.\.\., 4, 4\)"):
        as_array("T_pose", np.eye(3), (4, 4))
    with pytest.raises(ShapeError, match="p"):
        as_array("p", [1.0, 2.0], (3,))
    with pytest.raises(NonFiniteError, match="q_start"):
        as_array("q_start", [0.0, np.inf, 1.0], (3,))


def test_within_and_instance_of_name_the_argument():
    q = np.array([0.1, -0.2])
    assert within("q", q, -1.0, [1.0, 0.0]) is q
    with pytest.raises(BoundsError, match="q_goal .* outside the joint limits"):
        within("q_goal", q, -1.0, [1.0, -0.5], "the joint limits")
    assert instance_of("n", 3, int) == 3
    with pytest.raises(BoundsError, match="pipe must be a dict, got list"):
        instance_of("pipe", [], dict)


def test_scalar_field_coerces_a_frozen_dataclass_field():
    from dataclasses import dataclass

    from aeroqp.force._checks import scalar_field

    @dataclass(frozen=True)
    class Params:
        gain: float = 2

        def __post_init__(self) -> None:
            scalar_field(self, "gain", low=0.0, strict_low=True)

    assert Params().gain == 2.0 and isinstance(Params().gain, float)
    with pytest.raises(BoundsError, match="gain"):
        Params(gain=0.0)
