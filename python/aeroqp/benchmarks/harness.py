"""Closed-loop harness: runs one solver on one problem and measures step time, tracking and limits.

Every solver is driven the same way: at step k the harness hands it the configuration q_k (peer order, n)
and the target T_world_target(t_k); the solver returns the actuated velocities v_k (n,), and the harness
integrates q_(k+1) = q_k + dt v_k. Only the solver's ``step`` call is timed: it must do its own kinematics,
task errors and Jacobians, and solve. Tracking errors and limit checks use the harness's reference
Pinocchio model and are never timed.
"""

from __future__ import annotations

import gc
import time
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import pinocchio as pin

from .problem import AT_LIMIT_TOL, VIOLATION_TOL, Problem

WARMUP_STEPS = 100
"""Steps at the start of every run left out of the timing statistics (caches, allocators, warm starts)."""


class Solver(Protocol):
    """What an adapter gives the harness: one call per control step."""

    def step(self, q: np.ndarray, T_world_target: np.ndarray) -> np.ndarray:
        """Actuated velocities (n,) for configuration ``q`` (n,) and target pose (4 x 4)."""
        ...


class SolverUnavailable(RuntimeError):
    """The solver's package is missing or broken in this environment: the solver is skipped."""


@dataclass(frozen=True)
class Trace:
    """Per-step records of one closed-loop run (arrays of length ``steps``)."""

    step_ns: np.ndarray
    pos_err_m: np.ndarray
    rot_err_rad: np.ndarray
    limit_excess: np.ndarray
    velocity_excess: np.ndarray
    at_limit: np.ndarray


def run_closed_loop(problem: Problem, solver: Solver, q_start: np.ndarray | None = None) -> Trace:
    """Runs ``problem.steps`` control steps of ``solver`` from ``q_start`` (n,; default ``problem.q0``).

    Raises what the solver raises. The garbage collector is paused during the loop so that no solver pays
    for another's garbage.
    """
    steps, dt = problem.steps, problem.dt
    model = problem.reference
    data = model.createData()
    fid = model.getFrameId("ee")
    q = (problem.q0 if q_start is None else np.asarray(q_start, dtype=float)).copy()
    step_ns = np.empty(steps)
    pos_err = np.empty(steps)
    rot_err = np.empty(steps)
    limit_excess = np.empty(steps)
    velocity_excess = np.empty(steps)
    at_limit = np.empty(steps, dtype=bool)
    arm = problem.arm_slice
    gc_was_enabled = gc.isenabled()
    gc.disable()
    try:
        for k in range(steps):
            T_target = problem.target(k * dt)
            pin.framesForwardKinematics(model, data, q)
            T_ee = data.oMf[fid]
            pos_err[k] = np.linalg.norm(T_target[:3, 3] - T_ee.translation)
            rot_err[k] = np.linalg.norm(pin.log3(T_target[:3, :3] @ T_ee.rotation.T))
            t0 = time.perf_counter_ns()
            v = solver.step(q, T_target)
            step_ns[k] = time.perf_counter_ns() - t0
            v = np.asarray(v, dtype=float)
            if v.shape != (problem.n,) or not np.all(np.isfinite(v)):
                raise FloatingPointError(f"step {k}: solver returned {v!r}, expected {problem.n} finite values")
            velocity_excess[k] = np.max(np.abs(v) - problem.vmax)
            q = q + dt * v
            limit_excess[k] = max(np.max(problem.lower - q), np.max(q - problem.upper))
            gap = np.minimum(q[arm] - problem.lower[arm], problem.upper[arm] - q[arm])
            at_limit[k] = bool(np.any(gap < AT_LIMIT_TOL))
    finally:
        if gc_was_enabled:
            gc.enable()
    return Trace(step_ns, pos_err, rot_err, limit_excess, velocity_excess, at_limit)


def summarize(trace: Trace, warmup: int = WARMUP_STEPS) -> dict[str, float | int]:
    """Timing (us, after ``warmup`` steps), tracking (RMS/max over every step), violations, limit activity."""
    t_us = trace.step_ns[warmup:] / 1e3
    lim = trace.limit_excess
    vel = trace.velocity_excess
    return {
        "median_us": float(np.median(t_us)),
        "p99_us": float(np.percentile(t_us, 99)),
        "mean_us": float(np.mean(t_us)),
        "ee_pos_rms_m": float(np.sqrt(np.mean(trace.pos_err_m**2))),
        "ee_pos_max_m": float(np.max(trace.pos_err_m)),
        "ee_rot_rms_rad": float(np.sqrt(np.mean(trace.rot_err_rad**2))),
        "ee_rot_max_rad": float(np.max(trace.rot_err_rad)),
        "limit_violations": int(np.count_nonzero(lim > VIOLATION_TOL)),
        "limit_violation_max": float(max(0.0, np.max(lim))),
        "velocity_violations": int(np.count_nonzero(vel > VIOLATION_TOL)),
        "velocity_violation_max": float(max(0.0, np.max(vel))),
        "at_limit_fraction": float(np.mean(trace.at_limit)),
    }
