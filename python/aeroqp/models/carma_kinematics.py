"""Planar kinematics of CARMA in absolute link angles: forward kinematics and the inverse kinematics of
seed 003 Sec. III-B (end-effector position E with theta_3, theta_4 gives theta_1, theta_2).

Positions are in the (x_0, y_0) plane of the arm base frame (x_0 down, y_0 forward, see models.carma).
Every function broadcasts over leading batch dimensions.
"""

from __future__ import annotations

import numpy as np

from aeroqp.errors import BoundsError, NonFiniteError, ShapeError
from aeroqp.models import carma


def _array(value: object, name: str, last: int | None) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if last is not None and arr.shape[-1:] != (last,):
        raise ShapeError(f"{name}: expected shape (..., {last}), got {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise NonFiniteError(f"{name}: values must be finite")
    return arr


def _lengths(params: carma.CarmaParameters | None) -> np.ndarray:
    return np.asarray((params or carma.DEFAULT).link_length_m, dtype=float)


def joint_positions(theta: object, params: carma.CarmaParameters | None = None) -> np.ndarray:
    """Points O_1 .. O_4 and E, shape (..., 5, 2) [m] in the base frame, of absolute link angles (..., 4)."""
    th = _array(theta, "theta", carma.N_JOINTS)
    steps = _lengths(params)[:, None] * np.stack([np.cos(th), np.sin(th)], axis=-1)
    points = np.cumsum(steps, axis=-2)
    return np.concatenate([np.zeros(points.shape[:-2] + (1, 2)), points], axis=-2)


def forward(theta: object, params: carma.CarmaParameters | None = None) -> np.ndarray:
    """End-effector position p_base_ee (..., 2) [m] = sum_i l_i (cos theta_i, sin theta_i) (seed 003 Fig. 4)."""
    th = _array(theta, "theta", carma.N_JOINTS)
    lengths = _lengths(params)
    return np.stack([np.cos(th) @ lengths, np.sin(th) @ lengths], axis=-1)


def _wrap(angle: np.ndarray) -> np.ndarray:
    return np.arctan2(np.sin(angle), np.cos(angle))


def inverse_both(p_base_ee: object, theta3: object, theta4: object,
                 params: carma.CarmaParameters | None = None) -> np.ndarray:
    """Both solutions (theta_1, theta_2) of seed 003 Sec. III-B, shape (..., 2, 2) = [branch, joint] [rad].

    The wrist O_3 = E - l_3 u(theta_3) - l_4 u(theta_4) follows from the known orientations of links 3 and 4;
    links 1 and 2 then form a two-link chain from O_1 to O_3, solved by the law of cosines. Branch 0 bends the
    chain with theta_2 - theta_1 in [-pi, 0], the branch that can retract (see :func:`inverse`); branch 1 is
    the mirror configuration. Raises BoundsError when a wrist point is out of the links 1-2 annulus.
    """
    p = _array(p_base_ee, "p_base_ee", 2)
    th3 = _array(theta3, "theta3", None)
    th4 = _array(theta4, "theta4", None)
    l1, l2, l3, l4 = _lengths(params)
    wx = p[..., 0] - l3 * np.cos(th3) - l4 * np.cos(th4)
    wy = p[..., 1] - l3 * np.sin(th3) - l4 * np.sin(th4)
    r = np.hypot(wx, wy)
    cos_alpha = (l1**2 + r**2 - l2**2) / (2.0 * l1 * np.maximum(r, np.finfo(float).tiny))
    tol = 1e-12
    bad = (np.abs(cos_alpha) > 1.0 + tol) | (r == 0.0)
    if np.any(bad):
        raise BoundsError(f"p_base_ee: {int(np.count_nonzero(bad))} position(s) out of reach for the given "
                          f"theta3/theta4 (wrist distance must lie in [{abs(l1 - l2):.4g}, {l1 + l2:.4g}] m)")
    alpha = np.arccos(np.clip(cos_alpha, -1.0, 1.0))
    phi = np.arctan2(wy, wx)
    theta1 = _wrap(np.stack([phi + alpha, phi - alpha], axis=-1))
    theta2 = np.arctan2(wy[..., None] - l1 * np.sin(theta1), wx[..., None] - l1 * np.cos(theta1))
    return np.stack([theta1, theta2], axis=-1)


def inverse(p_base_ee: object, theta3: object, theta4: object,
            params: carma.CarmaParameters | None = None) -> np.ndarray:
    """Full absolute joint vector (..., 4) [rad] on the branch that allows retraction (seed 003 Sec. III-B).

    In the retracted state (models.carma.THETA_RETRACTED_RAD) link 1 lies at its upper limit and link 2 at its
    lower one, folded back (theta_2 - theta_1 = -pi). Unfolding within the joint limits can only increase
    theta_2 - theta_1 from -pi, so the configurations reachable from the retracted state without crossing the
    stretched singularity (theta_2 = theta_1) are those with theta_2 - theta_1 in [-pi, 0]: branch 0.
    """
    both = inverse_both(p_base_ee, theta3, theta4, params)
    th3, th4 = np.broadcast_arrays(np.asarray(theta3, dtype=float), np.asarray(theta4, dtype=float))
    first_two = both[..., 0, :]
    th3 = np.broadcast_to(th3, first_two.shape[:-1])
    th4 = np.broadcast_to(th4, first_two.shape[:-1])
    return np.concatenate([first_two, th3[..., None], th4[..., None]], axis=-1)
