"""Argument checks shared across aeroqp (force, pipe path, plants, vision, grasp planning); typed errors name
the argument."""

from __future__ import annotations

import numpy as np

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError


def as_vector(name: str, value, size: int | None = None) -> np.ndarray:
    """``value`` as a finite float64 vector (of length ``size`` when given), else ShapeError / NonFiniteError.

    A scalar is broadcast to ``size`` entries when ``size`` is given.
    """
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0 and size is not None:
        arr = np.full(size, float(arr))
    if arr.ndim != 1 or (size is not None and arr.shape[0] != size):
        want = f"({size},)" if size is not None else "(n,)"
        raise ShapeError(f"{name} must have shape {want}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name} holds non-finite values: {arr}")
    return arr.copy()


def as_matrix(name: str, value, shape: tuple[int, int]) -> np.ndarray:
    """``value`` as a finite float64 matrix of ``shape``, else ShapeError / NonFiniteError."""
    arr = np.asarray(value, dtype=float)
    if arr.shape != shape:
        raise ShapeError(f"{name} must have shape {shape}, got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name} holds non-finite values")
    return arr.copy()


def as_scalar(
    name: str, value, *, low: float = -np.inf, high: float = np.inf, strict_low: bool = False
) -> float:
    """``value`` as a finite float in [low, high] (or (low, high] with ``strict_low``), else a typed error."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 0:
        raise ShapeError(f"{name} must be a scalar, got shape {arr.shape}")
    x = float(arr)
    if not np.isfinite(x):
        raise NonFiniteError(f"{name} must be finite, got {x}")
    if x < low or x > high or (strict_low and x <= low):
        lo = "(" if strict_low else "["
        raise BoundsError(f"{name} must lie in {lo}{low}, {high}], got {x}")
    return x


def unit_vector(name: str, value) -> np.ndarray:
    """``value`` (3,) normalised to unit length; BoundsError when it is (numerically) zero."""
    v = as_vector(name, value, 3)
    norm = float(np.linalg.norm(v))
    if norm < 1e-12:
        raise BoundsError(f"{name} must be a non-zero vector, got {v}")
    return v / norm


def as_rotation(name: str, value) -> np.ndarray:
    """``value`` as a 3x3 rotation matrix (orthonormal, det +1 within 1e-6), else a typed error."""
    R = as_matrix(name, value, (3, 3))
    if not np.allclose(R.T @ R, np.eye(3), atol=1e-6) or np.linalg.det(R) < 0.0:
        raise BoundsError(f"{name} must be a rotation matrix (orthonormal, det +1)")
    return R


def as_transform(name: str, value) -> np.ndarray:
    """``value`` as a 4x4 homogeneous transform with a rotation block, else a typed error."""
    T = as_matrix(name, value, (4, 4))
    as_rotation(f"{name}[:3, :3]", T[:3, :3])
    if not np.allclose(T[3], [0.0, 0.0, 0.0, 1.0]):
        raise BoundsError(f"{name} must have last row [0, 0, 0, 1], got {T[3]}")
    return T


def as_array(name: str, value, tail: tuple[int, ...] = ()) -> np.ndarray:
    """``value`` as a finite float64 array of shape (..., *tail) (any leading batch dimensions), else
    ShapeError / NonFiniteError. Not a copy when ``value`` already is such an array."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim < len(tail) or arr.shape[arr.ndim - len(tail) :] != tuple(tail):
        want = ", ".join(["..."] + [str(n) for n in tail])
        raise ShapeError(f"{name} must have shape ({want}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name} holds NaN or Inf")
    return arr


def within(name: str, value: np.ndarray, low, high, what: str = "its limits") -> np.ndarray:
    """``value`` unchanged when low <= value <= high everywhere (bounds broadcast), else BoundsError naming it
    and ``what`` the bounds are."""
    if np.any(value < low) or np.any(value > high):
        raise BoundsError(f"{name} = {value} is outside {what}")
    return value


def instance_of(name: str, value, cls: type):
    """``value`` unchanged when it is a ``cls``, else BoundsError naming the argument and the type it has."""
    if not isinstance(value, cls):
        raise BoundsError(f"{name} must be a {cls.__name__}, got {type(value).__name__}")
    return value


def scalar_field(obj, name: str, **bounds) -> None:
    """Replace field ``name`` of a (frozen) dataclass ``obj`` by :func:`as_scalar` of it (``bounds``: low, high,
    strict_low); for ``__post_init__``."""
    object.__setattr__(obj, name, as_scalar(name, getattr(obj, name), **bounds))
