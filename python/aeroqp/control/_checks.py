"""Argument checks shared by the control blocks (typed errors naming the argument)."""

from __future__ import annotations

import numpy as np

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError


def channel_array(value: object, name: str, n: int) -> np.ndarray:
    """``value`` as a finite float array of shape (n,); a scalar is broadcast to every channel."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ShapeError(f"{name}: expected a scalar or shape ({n},), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name}: values must be finite, got {arr}")
    return arr


def positive(value: object, name: str) -> float:
    """``value`` as a finite float > 0."""
    x = float(value)
    if not np.isfinite(x):
        raise NonFiniteError(f"{name}: must be finite, got {value!r}")
    if x <= 0.0:
        raise BoundsError(f"{name}: must be > 0, got {value!r}")
    return x
