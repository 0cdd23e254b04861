"""Soak and worst-case timing of the GIRONA500 whole-body controller (``make soak``).

A closed kinematic loop at 100 Hz on the seed 002 robot (8 actuated DOF: surge, sway, heave, yaw + the
4-DOF arm; roll and pitch passive, driven by a slow sea-state oscillation that the solver compensates,
seed 000 eq 12): a strict hierarchy of the arm joint limits (inequalities, level 0), the vehicle yaw
(level 1), the 6-D end-effector configuration tracking a moving target (level 2) and an arm posture
(level 3), with arm and vehicle velocity limits as variable bounds. The fastest public path: the C++ tasks
(aeroqp.tasks) update from the C++ kinematics, their rows go into aq.HQP in place, one solve per step.

The target sweeps a circle partly outside the arm's reach, so the end-effector level is often best effort
and the joint limits are active: the inequality machinery works all along.

Checked: no NaN, no growth of the resident memory, joint limits and velocity bounds satisfied with a
violation that does not drift from the first window to the last; reported: the distribution (median,
p99, p99.9, max) of the solve time (wall clock, and the thread's CPU time, which leaves out the preemptions of
a shared machine) and of the whole step, with the target p99.9 <= 3 x median solve time.

    python bench/soak.py --steps 1000000 --json out/soak.json
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import sys
import time
from pathlib import Path

import numpy as np

import aeroqp as aq
from aeroqp import models, tasks

DT = 0.01  # s, 100 Hz control (seed 002 runs its task-priority loop at this order of rate; chosen)
GAINS = {"limits": 1.0, "yaw": 1.0, "ee": 2.0, "posture": 0.2}  # 1/s, chosen
ARM_LIMIT_MARGINS = (0.05, 0.10)  # rad, activation / deactivation margins of seed 002 eq 17-18 (chosen)
VEHICLE_SPEED = (0.5, 0.5, 0.3, 0.3)  # m/s (surge, sway, heave), rad/s (yaw): GIRONA500-like, chosen
SEA_STATE = (0.04, 0.03, 0.8, 0.5)  # roll / pitch amplitude (rad) and angular frequency (rad/s), chosen
TARGET_RADIUS, TARGET_PERIOD, TARGET_HEAVE = 0.6, 6.0, 0.35  # m, s, m: a tilted circle, faster than the
# velocity bounds allow in part of it (0.63 m/s horizontally + heave), chosen
WINDOW = 10_000  # steps per statistics window


class Controller:
    """The hierarchy and the closed loop state; ``step()`` runs one 100 Hz cycle."""

    def __init__(self) -> None:
        self.robot = models.load("girona500")
        r = self.robot
        self.actuated = r.actuated_indices
        self.passive = r.unactuated_indices
        self.zeta = np.zeros(r.n_dof)
        self.zeta[6:] = 0.5 * (r.lower + r.upper)
        r.update(self.zeta)
        self.limits = tasks.JointLimits(r, *ARM_LIMIT_MARGINS, GAINS["limits"])
        self.yaw = tasks.VehicleYaw(r, GAINS["yaw"])
        self.ee = tasks.EndEffectorConfiguration(r, "ee", GAINS["ee"])
        self.posture = tasks.ArmPosture(r, GAINS["posture"])
        self.posture.set_reference(self.zeta[6:].copy())
        self.T_start = r.ee_pose(self.zeta)
        self.task_list = (self.limits, self.yaw, self.ee, self.posture)
        for t in self.task_list:
            t.update(r.core_data)
        n, n_full = len(self.actuated), r.n_dof
        vmax = np.r_[VEHICLE_SPEED, r.velocity_limit]
        self.hqp = aq.HQP(n, n_full=n_full, actuated=list(self.actuated), lower=-vmax, upper=vmax)
        self.rows = [
            aq.Inequality(self.limits.jacobian, self.limits.velocity_lower, self.limits.velocity_upper),
            aq.Equality(self.yaw.jacobian, self.yaw.target_velocity),
            aq.Equality(self.ee.jacobian, self.ee.target_velocity),
            aq.Equality(self.posture.jacobian, self.posture.target_velocity),
        ]
        for row in self.rows:
            self.hqp.add_level([row])
        self.vmax = vmax
        self.t = 0.0

    def target(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """T_world_desired and its twist: the start pose moved on a horizontal circle."""
        w = 2.0 * math.pi / TARGET_PERIOD
        T = self.T_start.copy()
        T[0, 3] += TARGET_RADIUS * (math.cos(w * t) - 1.0)
        T[1, 3] += TARGET_RADIUS * math.sin(w * t)
        T[2, 3] += TARGET_HEAVE * math.sin(w * t)
        s, c = math.sin(w * t), math.cos(w * t)
        twist = w * np.array([-s * TARGET_RADIUS, c * TARGET_RADIUS, c * TARGET_HEAVE, 0.0, 0.0, 0.0])
        return T, twist

    def passive_motion(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(roll, pitch) of the sea state and their rates."""
        a_r, a_p, w_r, w_p = SEA_STATE
        angles = np.array([a_p * math.sin(w_p * t), a_r * math.sin(w_r * t)])  # zeta order: pitch, roll
        rates = np.array([a_p * w_p * math.cos(w_p * t), a_r * w_r * math.cos(w_r * t)])
        return angles, rates

    def step(self) -> tuple[np.ndarray, int, int]:
        """One cycle; returns (x, solve wall time in ns, solve thread CPU time in ns)."""
        r = self.robot
        r.update(self.zeta)
        data = r.core_data
        self.ee.set_target(*self.target(self.t))
        for t in self.task_list:
            t.update(data)
        lim, yaw, ee, post = self.rows
        lim.update(C=self.limits.jacobian, lower=self.limits.velocity_lower, upper=self.limits.velocity_upper)
        yaw.update(A=self.yaw.jacobian, b=self.yaw.target_velocity)
        ee.update(A=self.ee.jacobian, b=self.ee.target_velocity)
        post.update(A=self.posture.jacobian, b=self.posture.target_velocity)
        angles, rates = self.passive_motion(self.t)
        self.hqp.set_unactuated_velocity(rates)
        start, cpu = time.perf_counter_ns(), time.thread_time_ns()
        x = self.hqp.solve()
        solve_ns, solve_cpu_ns = time.perf_counter_ns() - start, time.thread_time_ns() - cpu
        self.zeta[self.actuated] += DT * x
        self.zeta[self.passive] = self.passive_motion(self.t + DT)[0]
        self.t += DT
        return x, solve_ns, solve_cpu_ns


def rss_mb() -> float:
    """Resident set size of this process (MB), from /proc."""
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    return pages * 4096 / 2**20


def percentiles(ns: np.ndarray) -> dict[str, float]:
    us = ns / 1e3
    return {
        "median_us": float(np.median(us)),
        "p99_us": float(np.percentile(us, 99)),
        "p99_9_us": float(np.percentile(us, 99.9)),
        "max_us": float(us.max()),
        "mean_us": float(us.mean()),
    }


def run(steps: int, warmup: int = 2000) -> dict:
    """Runs the soak; returns the report (see the module docstring)."""
    c = Controller()
    for _ in range(warmup):
        c.step()
    gc.collect()
    # Filled now (np.empty / np.zeros pages become resident only when first written, which would show as
    # RSS growth of the controller over the run).
    solve_ns, solve_cpu_ns, step_ns = (np.full(steps, -1, dtype=np.int64) for _ in range(3))
    windows = []
    window = {"limit_violation": 0.0, "bound_violation": 0.0, "ee_error": 0.0, "best_effort": 0, "active": 0}
    nan_steps = 0
    rss = [rss_mb()]
    lo, up = c.robot.lower, c.robot.upper
    start_all = time.perf_counter()
    for k in range(steps):
        t0 = time.perf_counter_ns()
        x, solve_ns[k], solve_cpu_ns[k] = c.step()
        step_ns[k] = time.perf_counter_ns() - t0
        if not np.isfinite(x).all() or not np.isfinite(c.zeta).all():
            nan_steps += 1
            break
        q = c.zeta[6:]
        window["limit_violation"] = max(window["limit_violation"], float(np.max(np.r_[lo - q, q - up])))
        window["bound_violation"] = max(window["bound_violation"], float(np.max(np.abs(x) - c.vmax)))
        window["ee_error"] = max(window["ee_error"], float(np.linalg.norm(c.ee.error[:3])))
        results = c.hqp.results
        window["best_effort"] += results.level_status[2] != "satisfied"
        window["active"] += bool(np.any(results.active) or np.any(results.bound_active))
        if (k + 1) % WINDOW == 0 or k + 1 == steps:
            windows.append(window)
            window = {"limit_violation": 0.0, "bound_violation": 0.0, "ee_error": 0.0, "best_effort": 0, "active": 0}
            rss.append(rss_mb())
    wall = time.perf_counter() - start_all
    done = len(windows) * WINDOW if nan_steps == 0 else k
    solve = percentiles(solve_ns[:done])
    first, last = windows[0], windows[-1]
    second_half = rss[len(rss) // 2 :]
    report = {
        "steps": done,
        "warmup_steps": warmup,
        "wall_seconds": round(wall, 1),
        "nan_steps": nan_steps,
        "solve": solve,
        "solve_thread_cpu": percentiles(solve_cpu_ns[:done]),
        "step": percentiles(step_ns[:done]),
        "timing_target": {"p99_9_over_median": solve["p99_9_us"] / solve["median_us"], "limit": 3.0},
        "rss_mb": {
            "start": rss[0],
            "end": rss[-1],
            "max": max(rss),
            "growth_second_half": second_half[-1] - second_half[0],
        },
        "constraints": {
            "joint_limit_violation_first_window": first["limit_violation"],
            "joint_limit_violation_last_window": last["limit_violation"],
            "joint_limit_violation_max": max(w["limit_violation"] for w in windows),
            "velocity_bound_violation_max": max(w["bound_violation"] for w in windows),
        },
        "tracking": {
            "ee_position_error_max_first_window_m": first["ee_error"],
            "ee_position_error_max_last_window_m": last["ee_error"],
            "ee_best_effort_fraction": sum(w["best_effort"] for w in windows) / max(done, 1),
            "inequality_or_bound_active_fraction": sum(w["active"] for w in windows) / max(done, 1),
        },
        "windows": len(windows),
        "window_steps": WINDOW,
    }
    cpu = report["solve_thread_cpu"]
    report["timing_target"]["p99_9_over_median_thread_cpu"] = cpu["p99_9_us"] / cpu["median_us"]
    report["timing_target"]["met"] = report["timing_target"]["p99_9_over_median"] <= 3.0
    report["passed"] = bool(
        nan_steps == 0
        and report["constraints"]["joint_limit_violation_max"] <= 1e-3
        and report["constraints"]["velocity_bound_violation_max"] <= 1e-9
        and report["constraints"]["joint_limit_violation_last_window"]
        <= report["constraints"]["joint_limit_violation_first_window"] + 1e-6
        and report["rss_mb"]["growth_second_half"] <= 2.0
    )
    return report


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--json", default="out/soak.json")
    args = parser.parse_args(argv)
    report = run(args.steps)
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    Path(args.json).write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    return 0 if report["passed"] else 1


if __name__ == "__main__":
    sys.exit(main())
