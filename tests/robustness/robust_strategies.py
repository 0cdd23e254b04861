"""Hypothesis profiles, argument strategies and the oracle of the robustness tests.

Profiles: ``ci`` (the default: few, derandomised examples so the area stays well under a minute) and
``fuzz`` (many random examples; ``make fuzz`` runs this directory with ``AEROQP_HYPOTHESIS_PROFILE=fuzz``).
Every property test takes its settings from :data:`PROFILE`.

An :class:`Arg` is one generated argument together with what a correct API must do with it: ``problem`` is
None when the value is valid, else ``"dtype"`` / ``"shape"`` (ShapeError expected), ``"nonfinite"``
(NonFiniteError expected) or ``"bounds"`` (BoundsError: set by a test, e.g. for lower > upper).
``reference`` is the plain float64 C-ordered copy of a valid value, to check that
the memory layout or integer dtype of an argument never changes a result.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from aeroqp.errors import AeroqpError, BoundsError, EmptyLevelError, NonFiniteError, ShapeError

_QUIET = [HealthCheck.too_slow, HealthCheck.data_too_large, HealthCheck.filter_too_much]
settings.register_profile(
    "ci", max_examples=25, deadline=None, derandomize=True, database=None, suppress_health_check=_QUIET
)
settings.register_profile(
    "fuzz",
    max_examples=int(os.environ.get("AEROQP_FUZZ_EXAMPLES", "3000")),
    deadline=None,
    database=None,
    suppress_health_check=_QUIET,
)
PROFILE = settings.get_profile(os.environ.get("AEROQP_HYPOTHESIS_PROFILE", "ci"))

EXPECTED_ERROR: dict[str, type[AeroqpError]] = {
    "dtype": ShapeError,
    "shape": ShapeError,
    "nonfinite": NonFiniteError,
    "bounds": BoundsError,
    "empty": EmptyLevelError,
}

SPECIAL_FLOATS = (0.0, -0.0, 1.0, -1.0, 5e-324, 1e-300, -1e-12, 1e-12, 1e12, -1e150, 1e150, 1e300, -1e300)
"""Finite values at the edges of double precision (denormal, tiny, huge)."""

NON_FINITE = (np.nan, np.inf, -np.inf)

REAL_DTYPES = (np.float64, np.float64, np.float64, np.float32, np.float16, np.int64, np.int32, np.uint8)
BAD_DTYPES = (np.complex128, np.bool_, object, "U3")
NON_ARRAYS = (None, "abc", {"a": 1}, 1.5)


@dataclass
class Arg:
    """A generated argument (see the module docstring)."""

    value: object
    problem: str | None
    reference: np.ndarray | None

    def __repr__(self) -> str:  # hypothesis prints falsifying examples with this
        return f"Arg(problem={self.problem!r}, value={self.value!r})"


def classify(value: object, shape: tuple[int, ...], *, allow_inf: bool = False) -> tuple[str | None, np.ndarray | None]:
    """(problem, float64 reference) of ``value`` for an argument of ``shape`` (see :class:`Arg`)."""
    try:
        arr = np.asarray(value)
    except (ValueError, TypeError):
        return "dtype", None
    if arr.dtype.kind not in "iuf":
        return "dtype", None
    if arr.shape != shape:
        return "shape", None
    ref = np.array(arr, dtype=np.float64, order="C")
    if np.isnan(ref).any() or (not allow_inf and np.isinf(ref).any()):
        return "nonfinite", None
    return None, ref


def finite_floats(magnitude: float = 1e6) -> st.SearchStrategy[float]:
    """Finite doubles within +-magnitude, edge values included."""
    specials = [v for v in SPECIAL_FLOATS if abs(v) <= magnitude]
    return st.one_of(st.sampled_from(specials), st.floats(-magnitude, magnitude, allow_nan=False, allow_infinity=False))


def _layout(draw, arr: np.ndarray) -> object:
    """``arr`` handed over in a random memory layout or container (the values stay the same)."""
    kind = draw(st.sampled_from(("C", "C", "F", "strided", "reversed", "readonly", "list")))
    if kind == "F":
        return np.asfortranarray(arr)
    if kind == "strided" and arr.ndim >= 1:
        wide = np.zeros((2 * arr.shape[0], *arr.shape[1:]), dtype=arr.dtype)
        wide[::2] = arr
        return wide[::2]
    if kind == "reversed" and arr.ndim >= 1:
        return arr[::-1].copy()[::-1]
    if kind == "readonly":
        out = arr.copy()
        out.setflags(write=False)
        return out
    if kind == "list":
        return arr.tolist()
    return np.ascontiguousarray(arr)


@st.composite
def array_arg(
    draw, shape: tuple[int, ...], *, magnitude: float = 1e6, allow_inf: bool = False, valid_weight: int = 3
) -> Arg:
    """An argument meant to be a float array of ``shape``: valid ones (any real dtype, any layout) and every
    kind of invalid one (wrong shape, NaN / Inf, complex / bool / object / string dtypes, non-arrays)."""
    variant = draw(st.sampled_from(("valid",) * valid_weight + ("shape", "nonfinite", "dtype", "other")))
    if variant == "other":
        value = draw(st.sampled_from(NON_ARRAYS))
        return Arg(value, *classify(value, shape, allow_inf=allow_inf))
    drawn_shape = shape
    if variant == "shape":
        ndim = draw(st.integers(0, 3))
        drawn_shape = tuple(draw(st.lists(st.integers(0, 7), min_size=ndim, max_size=ndim)))
    size = int(np.prod(drawn_shape))
    values = draw(st.lists(finite_floats(magnitude), min_size=size, max_size=size))
    arr = np.array(values, dtype=np.float64).reshape(drawn_shape)
    if variant == "nonfinite" and arr.size:
        arr.flat[draw(st.integers(0, arr.size - 1))] = draw(st.sampled_from(NON_FINITE))
    if variant == "dtype":
        arr = arr.astype(draw(st.sampled_from(BAD_DTYPES)))
    else:
        dtype = draw(st.sampled_from(REAL_DTYPES))
        if np.issubdtype(dtype, np.integer):
            info = np.iinfo(dtype)
            arr = np.clip(np.nan_to_num(arr), info.min // 2, info.max // 2).astype(dtype)
        else:
            with np.errstate(over="ignore"):
                arr = arr.astype(dtype)
    value = _layout(draw, arr)
    return Arg(value, *classify(value, shape, allow_inf=allow_inf))


@st.composite
def output_arg(draw, shape: tuple[int, int]) -> tuple[np.ndarray, bool]:
    """(array, valid) for an output matrix: valid = float64, Fortran-ordered, writable, of ``shape``."""
    rows, cols = shape
    if draw(st.booleans()):
        rows, cols = draw(st.integers(0, 8)), draw(st.integers(0, 14))
    dtype = draw(st.sampled_from((np.float64, np.float64, np.float32, np.int64, np.complex128)))
    order = draw(st.sampled_from(("F", "F", "C", "strided", "readonly", "1d")))
    if order == "1d":
        out = np.zeros(rows * cols, dtype=dtype)
    elif order == "strided":
        out = np.zeros((rows, 2 * cols), dtype=dtype, order="F")[:, ::2]
    else:
        out = np.zeros((rows, cols), dtype=dtype, order="C" if order == "C" else "F")
        if order == "readonly":
            out.setflags(write=False)
    valid = (
        out.dtype == np.float64
        and out.ndim == 2
        and out.shape == shape
        and out.flags.f_contiguous
        and out.flags.writeable
    )
    return out, valid


def check_call(call: Callable[[], object], args: dict[str, Arg]) -> object | None:
    """The oracle: ``call()`` succeeds when every argument is valid, else raises the expected typed error
    whose message names one of the invalid arguments. Returns the result (None when it raised)."""
    bad = {name: a.problem for name, a in args.items() if a.problem is not None}
    if not bad:
        return call()
    with pytest.raises(AeroqpError) as info:
        call()
    message = str(info.value)
    named = [name for name in bad if name in message]
    assert named, f"{type(info.value).__name__}({message!r}) names none of the bad arguments {sorted(bad)}"
    assert isinstance(info.value, EXPECTED_ERROR[bad[named[0]]]) or len(bad) > 1, (
        f"{named[0]} ({bad[named[0]]}): expected {EXPECTED_ERROR[bad[named[0]]].__name__}, "
        f"got {type(info.value).__name__}({message!r})"
    )
    return None


def assert_finite(*arrays: np.ndarray) -> None:
    """No NaN or Inf in any returned array."""
    for a in arrays:
        assert np.isfinite(np.asarray(a)).all(), f"returned array holds NaN/Inf: {a}"
