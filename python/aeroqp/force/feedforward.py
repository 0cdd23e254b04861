"""Feed-forward thrust wrench that holds the end-effector against the surface (seed 002, section III-B)."""

from __future__ import annotations

import numpy as np

from aeroqp.force._checks import as_rotation, as_scalar, as_vector


def feedforward_wrench(
    R_world_body: np.ndarray,
    f_world_ee_desired: np.ndarray,
    r_body_ee: np.ndarray,
    fraction: float = 1.0,
    mask: np.ndarray | None = None,
) -> np.ndarray:
    """Vehicle-frame wrench (6,) [f (N); tau about the body origin (N m)] the thrusters must add.

    The robot is a rigid body touching the environment at the end-effector origin with the desired
    contact force; gravity and buoyancy are left out (non-zero roll and pitch produce no contact force).

    R_world_body: (3, 3) attitude of the body frame {B} (at the centre of gravity) in the world frame {N}.
    f_world_ee_desired: (3,) desired force the end-effector exerts on the environment, world axes, N.
    r_body_ee: (3,) position of the end-effector origin in {B}, m.
    fraction: share of the wrench applied, in [0, 1] (the paper uses only a fraction, to maintain contact).
    mask: (6,) 0/1 selecting the wrench axes the thrusters can generate (default: all).
    """
    R = as_rotation("R_world_body", R_world_body)
    f_world = as_vector("f_world_ee_desired", f_world_ee_desired, 3)
    r_body = as_vector("r_body_ee", r_body_ee, 3)
    fraction = as_scalar("fraction", fraction, low=0.0, high=1.0)
    sel = np.ones(6) if mask is None else as_vector("mask", mask, 6)
    # seed 002 eq 3: h_ff = [R f_d ; r_BE x (R f_d)], with R f_d the desired force in {B}.
    f_body = R.T @ f_world
    h_ff = np.concatenate([f_body, np.cross(r_body, f_body)])
    return fraction * sel * h_ff
