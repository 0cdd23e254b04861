"""Soak and worst-case timing of the GIRONA500 whole-body controller (``make soak``).

A closed kinematic loop at 100 Hz on the seed 002 robot (8 actuated DOF: surge, sway, heave, yaw + the
4-DOF arm; roll and pitch passive, driven by a slow sea-state oscillation that the solver compensates,
seed 000 eq 12): a strict hierarchy of the arm joint limits (inequalities, level 0), the vehicle yaw
(level 1), the 6-D end-effector configuration tracking a moving target (level 2) and an arm posture
(level 3), with arm and vehicle velocity limits as variable bounds. The fastest public path: one
aq.ControlStep call per cycle (kinematics, the C++ tasks of aeroqp.tasks and the strict HQP solve in C++,
GIL released, allocation-free).

The target sweeps a circle partly outside the arm's reach, so the end-effector level is often best effort
and the joint limits are active: the inequality machinery works all along.

Checked: no NaN, no growth of the resident memory, joint limits and velocity bounds satisfied with a
violation that does not drift from the first window to the last; reported: the distribution (median,
p99, p99.9, max) of the solve time measured inside C++ (``results.solve_time_us``: the hierarchical solve
alone, steady_clock, no Python, argument conversion or GIL in it) and of the whole control-step call timed
from Python (wall clock, and the thread's CPU time), with the target p99.9 <= 3 x median for each. To tell
where the tail comes from, every step also records its active-set iterations, the involuntary context
switches of the thread during the call (getrusage: the OS preempted it), Python garbage collections, and
the time of a fixed-cost reference call made right after it: a second, identical ControlStep solving the
same configuration every cycle (same code, same size, same iterations each time), so the spread of its
time is the machine's, not the solver's.

The solver's own spread is measured in lockstep: more, identical ControlSteps (the replicas) get the
controller's inputs and solve the very same sequence of problems from the very same warm starts (their
commands must equal the controller's bit for bit: a determinism check), each REPLICA_LAGS[i] cycles after
the controller did. The lags are far apart because the machine's slow phases are long: on the 2-core VM
this was written on, a call runs 1.3-2x slower in ~15 % of the cycles, in phases that last ~1 s (a slow
solve is followed by a slow one 1000 cycles later in half the cases, 10000 cycles later no more often than
anywhere). Per step, the shortest of the 1 + len(REPLICA_LAGS) C++ solve times is that problem's solve
time with the machine's interruptions filtered out, and its distribution over the run is the solver's
timing distribution: iterations, active-set changes and cache state, not the host. (The controller's own
call is seldom that shortest one: it comes after the loop's checks of the last cycle, and a dozen small
numpy calls right before a solve make it ~1.8x slower here. A 1.6 MB array sum in their place costs only
1.2x, and cachegrind counts the same L1i misses per solve either way: most likely the branch predictors,
trained on numpy's code then.)
Both that and the unfiltered distributions are reported against the 3 x median target, and the
lockstep-min tail is split by iteration count (each count's steps, its own p99 and its share of the
slowest 0.1 %).

    python bench/soak.py --steps 1000000 --json out/soak.json
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import os
import resource
import sys
import time
from pathlib import Path
from typing import NamedTuple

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
REPLICA_LAGS = (0, 10_000, 20_000, 30_000)  # cycles each lockstep replica trails the controller by (docstring)


class Cycle(NamedTuple):
    """One cycle's inputs of the ControlStep and the command it returned: the end-effector target (4 x 4,
    m) and its twist (6: m/s, rad/s), the configuration before the step (n_dof: m, rad), the passive pitch
    and roll rates (2, rad/s) and the actuated velocities x (n: m/s, rad/s)."""

    T_world_desired: np.ndarray
    twist: np.ndarray
    zeta: np.ndarray
    rates: np.ndarray
    x: np.ndarray


class History:
    """The controller's last ``size`` cycles, for the replicas that trail it; preallocated (and written) at
    construction, so that it does not show as memory growth of the run."""

    def __init__(self, size: int, n_dof: int, n: int) -> None:
        shapes = {"T_world_desired": (4, 4), "twist": (6,), "zeta": (n_dof,), "rates": (2,), "x": (n,)}
        self.arrays = {name: np.full((size, *shape), np.nan) for name, shape in shapes.items()}
        self.size = size

    def put(self, g: int, cycle: Cycle) -> None:
        """Stores cycle g (overwriting cycle g - size)."""
        for name, value in cycle._asdict().items():
            self.arrays[name][g % self.size] = value

    def get(self, g: int) -> Cycle:
        """Cycle g (views into the buffers), if it is one of the last ``size`` stored."""
        return Cycle(**{name: a[g % self.size] for name, a in self.arrays.items()})


class Controller:
    """The hierarchy (an aq.ControlStep) and the closed loop state; ``step()`` runs one 100 Hz cycle."""

    def __init__(self) -> None:
        self.robot = models.load("girona500")
        r = self.robot
        self.actuated = r.actuated_indices
        self.passive = r.unactuated_indices
        self.zeta = np.zeros(r.n_dof)
        self.zeta[6:] = 0.5 * (r.lower + r.upper)
        self.vmax = np.r_[VEHICLE_SPEED, r.velocity_limit]
        self.T_start = r.ee_pose(self.zeta)
        self.limits, self.ee, self.control = self._control_step()
        self.t = 0.0

    def _control_step(self) -> tuple[tasks.JointLimits, tasks.EndEffectorConfiguration, aq.ControlStep]:
        """A fresh ControlStep of the hierarchy (the velocity limits as hard variable bounds)."""
        r = self.robot
        limits = tasks.JointLimits(r, *ARM_LIMIT_MARGINS, GAINS["limits"])
        yaw = tasks.VehicleYaw(r, GAINS["yaw"])
        ee = tasks.EndEffectorConfiguration(r, "ee", GAINS["ee"])
        posture = tasks.ArmPosture(r, GAINS["posture"])
        n = len(self.actuated)
        bounds = aq.Limits(q_min=np.full(n, -np.inf), q_max=np.full(n, np.inf), v_max=self.vmax)
        control = aq.ControlStep(r, [[limits], [yaw], [ee], [posture]], bounds=bounds)
        control.set_reference(posture, self.zeta[6:].copy())
        control.set_pose_target(ee, self.T_start)
        return limits, ee, control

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

    def step(self) -> tuple[Cycle, int, int]:
        """One cycle; returns its inputs and command, the control-step wall time in ns and its thread CPU
        time in ns, both timed from Python around the one ControlStep call."""
        T_world_desired, twist = self.target(self.t)
        self.control.set_pose_target(self.ee, T_world_desired, twist)
        rates = self.passive_motion(self.t)[1]
        zeta = self.zeta.copy()
        start, cpu = time.perf_counter_ns(), time.thread_time_ns()
        x = self.control.step(self.zeta, rates)
        step_ns, step_cpu_ns = time.perf_counter_ns() - start, time.thread_time_ns() - cpu
        self.zeta[self.actuated] += DT * x
        self.zeta[self.passive] = self.passive_motion(self.t + DT)[0]
        self.t += DT
        return Cycle(T_world_desired, twist, zeta, rates, x.copy()), step_ns, step_cpu_ns


class Replica:
    """An identical ControlStep given the controller's cycles ``lag`` cycles after it (set up with it, before
    any step): it holds the same state and solves the same problems from the same warm starts."""

    def __init__(self, controller: Controller, lag: int) -> None:
        _, self.ee, self.control = controller._control_step()
        self.lag = lag

    def solve(self, cycle: Cycle) -> tuple[float, int, bool]:
        """The controller's cycle again: its C++ solve time (ns), the wall time of the call (ns) and whether
        its command differs from the controller's in any bit."""
        self.control.set_pose_target(self.ee, cycle.T_world_desired, cycle.twist)
        start = time.perf_counter_ns()
        x = self.control.step(cycle.zeta, cycle.rates)
        wall_ns = time.perf_counter_ns() - start
        return 1e3 * self.control.results.solve_time_us, wall_ns, not np.array_equal(x, cycle.x)


class Reference:
    """The fixed-cost reference: an identical ControlStep solving one configuration again every cycle."""

    def __init__(self, controller: Controller) -> None:
        self.zeta = controller.zeta.copy()
        self.rates = controller.passive_motion(0.0)[1]
        self.control = controller._control_step()[2]
        for _ in range(10):  # settle the warm start: the same active set and iterations every call
            self.control.step(self.zeta, self.rates)

    def call(self) -> tuple[int, int, float]:
        """(wall ns, thread CPU ns) of the call timed from Python, and its C++ solve time in us."""
        start, cpu = time.perf_counter_ns(), time.thread_time_ns()
        self.control.step(self.zeta, self.rates)
        return time.perf_counter_ns() - start, time.thread_time_ns() - cpu, self.control.results.solve_time_us


def rss_mb() -> float:
    """Resident set size of this process (MB), from /proc."""
    with open("/proc/self/statm") as fh:
        pages = int(fh.read().split()[1])
    return pages * 4096 / 2**20


def percentiles(ns: np.ndarray) -> dict[str, float]:
    """median, p99, p99.9, max and mean of times given in ns, in us."""
    us = ns / 1e3
    return {
        "median_us": float(np.median(us)),
        "p99_us": float(np.percentile(us, 99)),
        "p99_9_us": float(np.percentile(us, 99.9)),
        "max_us": float(us.max()),
        "mean_us": float(us.mean()),
    }


def _tail(ns: np.ndarray, median: float) -> np.ndarray:
    """Mask of the tail steps: slower than 3 x the median (the target's bound)."""
    return ns > 3.0 * median


def run(steps: int, warmup: int = 2000) -> dict:
    """Runs the soak; returns the report (see the module docstring)."""
    c = Controller()
    replicas = tuple(Replica(c, lag) for lag in REPLICA_LAGS)
    history = History(max(REPLICA_LAGS) + 1, c.robot.n_dof, len(c.actuated))
    # per measured step and replica: C++ solve time (ns), wall time of the call (ns), command mismatch
    replica_solver_ns = np.full((len(replicas), steps), np.inf)
    replica_ns = np.full((len(replicas), steps), np.iinfo(np.int64).max, dtype=np.int64)
    replica_mismatch = np.full((len(replicas), steps), False)

    def replay(g: int) -> None:
        """Cycle g of the controller is stored: each replica solves cycle g - its lag (the times of the measured
        steps are kept)."""
        for i, replica in enumerate(replicas):
            if g >= replica.lag:
                cycle = g - replica.lag
                times = replica.solve(history.get(cycle))
                if 0 <= cycle - warmup < steps:
                    k = cycle - warmup
                    replica_solver_ns[i, k], replica_ns[i, k], replica_mismatch[i, k] = times

    for g in range(warmup):
        history.put(g, c.step()[0])
        replay(g)
    ref = Reference(c)
    gc.collect()
    collections = [0]
    gc.callbacks.append(lambda phase, info: collections.__setitem__(0, collections[0] + (phase == "start")))
    # Filled now (np.empty / np.zeros pages become resident only when first written, which would show as
    # RSS growth of the controller over the run).
    step_ns, step_cpu_ns, ref_ns, ref_cpu_ns = (np.full(steps, -1, dtype=np.int64) for _ in range(4))
    solver_ns, ref_solver_ns = (np.full(steps, -1.0) for _ in range(2))  # C++ solve_time_us x 1e3
    iterations, preempted, ref_preempted, gc_steps = (np.full(steps, -1, dtype=np.int32) for _ in range(4))
    windows = []
    window = {"limit_violation": 0.0, "bound_violation": 0.0, "ee_error": 0.0, "best_effort": 0, "active": 0}
    nan_steps = 0
    rss = [rss_mb()]
    lo, up = c.robot.lower, c.robot.upper
    thread = resource.RUSAGE_THREAD
    start_all = time.perf_counter()
    for k in range(steps):
        gc_before, switches = collections[0], resource.getrusage(thread).ru_nivcsw
        cycle, step_ns[k], step_cpu_ns[k] = c.step()
        switches_mid = resource.getrusage(thread).ru_nivcsw
        x = cycle.x
        results = c.control.results
        solver_ns[k] = 1e3 * results.solve_time_us
        iterations[k] = results.iterations
        ref_ns[k], ref_cpu_ns[k], ref_solver_us = ref.call()
        ref_solver_ns[k] = 1e3 * ref_solver_us
        ref_preempted[k] = resource.getrusage(thread).ru_nivcsw - switches_mid
        preempted[k] = switches_mid - switches
        history.put(warmup + k, cycle)
        replay(warmup + k)
        if not np.isfinite(x).all() or not np.isfinite(c.zeta).all():
            nan_steps += 1
            break
        q = c.zeta[6:]
        window["limit_violation"] = max(window["limit_violation"], float(np.max(np.r_[lo - q, q - up])))
        window["bound_violation"] = max(window["bound_violation"], float(np.max(np.abs(x) - c.vmax)))
        window["ee_error"] = max(window["ee_error"], float(np.linalg.norm(c.ee.error[:3])))
        window["best_effort"] += results.level_status[2] != "satisfied"
        window["active"] += bool(np.any(results.active) or np.any(results.bound_active))
        gc_steps[k] = collections[0] - gc_before
        if (k + 1) % WINDOW == 0 or k + 1 == steps:
            windows.append(window)
            window = {"limit_violation": 0.0, "bound_violation": 0.0, "ee_error": 0.0, "best_effort": 0, "active": 0}
            rss.append(rss_mb())
    wall = time.perf_counter() - start_all
    done = len(windows) * WINDOW if nan_steps == 0 else k
    if nan_steps == 0:  # the replicas catch up on the last cycles, with the loop going on as it did
        for g in range(warmup + steps, warmup + steps + max(REPLICA_LAGS)):
            history.put(g, c.step()[0])
            ref.call()
            replay(g)
    # the shortest C++ solve of each step's problem by the controller and its replicas, and the same for the
    # wall time of the call from Python
    lockstep_solver_ns = np.minimum(solver_ns, replica_solver_ns.min(axis=0))
    lockstep_ns = np.minimum(step_ns, replica_ns.min(axis=0))
    mismatch_steps = int(replica_mismatch[:, :done].any(axis=0).sum())
    unsolved = int(np.isinf(replica_solver_ns[:, :done]).sum())  # replica solves missing (none expected)
    timed = (step_ns, step_cpu_ns, ref_ns, ref_cpu_ns, solver_ns, ref_solver_ns, lockstep_solver_ns, lockstep_ns)
    step_ns, step_cpu_ns, ref_ns, ref_cpu_ns, solver_ns, ref_solver_ns, lockstep_solver_ns, lockstep_ns = (
        a[:done] for a in timed
    )
    counts = (iterations, preempted, ref_preempted, gc_steps)
    iterations, preempted, ref_preempted, gc_steps = (a[:done] for a in counts)
    solve = percentiles(step_ns)
    reference = percentiles(ref_ns)
    solver = percentiles(solver_ns)
    ref_solver = percentiles(ref_solver_ns)
    lockstep_solver = percentiles(lockstep_solver_ns)
    lockstep = percentiles(lockstep_ns)
    quiet = preempted == 0
    tail = _tail(step_ns, solve["median_us"] * 1e3)
    ref_tail = _tail(ref_ns, reference["median_us"] * 1e3)
    solver_tail = _tail(solver_ns, solver["median_us"] * 1e3)
    typical_iterations = int(np.median(iterations))
    first, last = windows[0], windows[-1]
    second_half = rss[len(rss) // 2 :]
    report = {
        "steps": done,
        "warmup_steps": warmup,
        "wall_seconds": round(wall, 1),
        "load_average": list(os.getloadavg()),
        "nan_steps": nan_steps,
        "solver_cpp": solver,
        "solve": solve,
        "solve_thread_cpu": percentiles(step_cpu_ns),
        "solve_not_preempted": percentiles(step_ns[quiet]) if quiet.any() else {},
        "solver_cpp_lockstep_min": lockstep_solver,
        "solve_lockstep_min": lockstep,
        "lockstep": {
            "replicas": len(REPLICA_LAGS),
            "replica_lags_cycles": list(REPLICA_LAGS),
            "definition": "per step, the shortest of the controller's and its identical replicas' times on "
            "the same problem from the same warm start, solved at other times (the replicas trail the "
            "controller by replica_lags_cycles cycles): the machine's interruptions filtered out",
            "mismatch_steps": mismatch_steps,
            "unsolved_replica_steps": unsolved,
        },
        "reference_fixed_cost": reference,
        "reference_fixed_cost_solver_cpp": ref_solver,
        "reference_fixed_cost_thread_cpu": percentiles(ref_cpu_ns),
        "timing_target": {
            "limit": 3.0,
            "solver_cpp_p99_9_over_median": solver["p99_9_us"] / solver["median_us"],
            "p99_9_over_median": solve["p99_9_us"] / solve["median_us"],
            "reference_solver_cpp_p99_9_over_median": ref_solver["p99_9_us"] / ref_solver["median_us"],
            "solver_cpp_lockstep_min_p99_9_over_median": lockstep_solver["p99_9_us"] / lockstep_solver["median_us"],
            "lockstep_min_p99_9_over_median": lockstep["p99_9_us"] / lockstep["median_us"],
        },
        "tail": {
            "definition": "steps slower than 3 x the median step time",
            "steps": int(tail.sum()),
            "fraction": float(tail.mean()),
            "preempted_fraction_of_tail": float((preempted[tail] > 0).mean()) if tail.any() else 0.0,
            "preempted_fraction_all_steps": float((preempted > 0).mean()),
            "more_iterations_than_median_fraction_of_tail": (
                float((iterations[tail] > typical_iterations).mean()) if tail.any() else 0.0
            ),
            "gc_fraction_of_tail": float((gc_steps[tail] > 0).mean()) if tail.any() else 0.0,
            "reference_tail_fraction": float(ref_tail.mean()),
            "reference_preempted_fraction_of_its_tail": (
                float((ref_preempted[ref_tail] > 0).mean()) if ref_tail.any() else 0.0
            ),
            "reference_p99_9_over_median": reference["p99_9_us"] / reference["median_us"],
            "solver_cpp_tail_fraction": float(solver_tail.mean()),
            "solver_cpp_more_iterations_than_median_fraction_of_tail": (
                float((iterations[solver_tail] > typical_iterations).mean()) if solver_tail.any() else 0.0
            ),
        },
        "iterations": {
            "median": typical_iterations,
            "p99": float(np.percentile(iterations, 99)),
            "p99_9": float(np.percentile(iterations, 99.9)),
            "max": int(iterations.max()),
            "step_time_median_us_by_iterations": {
                int(i): float(np.median(step_ns[iterations == i]) / 1e3) for i in np.unique(iterations)
            },
            "solver_cpp_median_us_by_iterations": {
                int(i): float(np.median(solver_ns[iterations == i]) / 1e3) for i in np.unique(iterations)
            },
            "solver_cpp_lockstep_min_median_us_by_iterations": {
                int(i): float(np.median(lockstep_solver_ns[iterations == i]) / 1e3) for i in np.unique(iterations)
            },
            # What the lockstep-min p99.9 is made of: each iteration count's share of the steps, its own p99
            # (the machine's spread on that class) and its steps among the slowest 0.1 %.
            "steps_by_iterations": {int(i): int((iterations == i).sum()) for i in np.unique(iterations)},
            "solver_cpp_lockstep_min_p99_us_by_iterations": {
                int(i): float(np.percentile(lockstep_solver_ns[iterations == i], 99) / 1e3)
                for i in np.unique(iterations)
            },
            "solver_cpp_lockstep_min_top_0_1_percent_by_iterations": {
                int(i): int(c)
                for i, c in zip(
                    *np.unique(
                        iterations[lockstep_solver_ns >= np.percentile(lockstep_solver_ns, 99.9)], return_counts=True
                    ),
                    strict=True,
                )
            },
        },
        "gc_collections": int(gc_steps.sum()),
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
    if quiet.any():
        q = report["solve_not_preempted"]
        report["timing_target"]["p99_9_over_median_not_preempted"] = q["p99_9_us"] / q["median_us"]
    target = report["timing_target"]
    target["solver_cpp_met"] = target["solver_cpp_p99_9_over_median"] <= 3.0
    target["met"] = target["p99_9_over_median"] <= 3.0
    target["solver_cpp_lockstep_min_met"] = target["solver_cpp_lockstep_min_p99_9_over_median"] <= 3.0
    report["passed"] = bool(
        nan_steps == 0
        and mismatch_steps == 0
        and unsolved == 0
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
