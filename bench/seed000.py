"""Seed 000 loop costs: supervisor step, scaling filter, compound-behavior solve, multirotor plant, arcas-fov.

Median and p99 per call after warm-up, in microseconds; the automaton check once; the scenario as wall time
per simulated second.

usage: python bench/seed000.py [--json out.json]
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from _common import cli, time_us

import aeroqp as aq
from aeroqp import scenarios, tasks
from aeroqp.behaviors import (
    FOV_MJL,
    IV_FOV_MJL,
    CompoundHierarchy,
    RuleMonitor,
    Supervisor,
    VelocityScalingFilter,
    check_automaton,
    paper_automaton,
)
from aeroqp.plants.multirotor import MultirotorPlant, WindGust


def run(build_dir: str | Path = "build/dev") -> dict:
    """Timings of the pieces of the arcas-fov loop (``build_dir`` unused: Python only)."""
    del build_dir
    automaton = paper_automaton(FOV_MJL, inter_vehicle=True)
    t0 = time.perf_counter()
    report = check_automaton(automaton, n_neighbors=2)
    check_s = time.perf_counter() - t0
    sup = Supervisor(automaton, RuleMonitor(6.0, 1.0, approach_tol_mps=0.03))
    clock = iter(np.arange(0.0, 1e6, 0.02))
    p, v, p_o, v_o = np.zeros(3), np.array([0.0, 0.1, 0.0]), np.array([0.0, 5.9, 0.0]), np.zeros(3)
    filt = VelocityScalingFilter(20, 0.02, 2.0, 10.0)
    rng = np.random.default_rng(0)
    nominal = rng.normal(size=20)

    robot = aq.models.load("arcas")
    zeta = np.r_[0.0, 9.0, 1.6, -np.pi / 2, 0.0, 0.0, 0.0, 0.75, 0.75, 0.0, 0.0, 0.0]
    robot.update(zeta)
    ts = {"FoV": tasks.FieldOfView(robot, "camera", 1.5),
          "IV": tasks.InterVehicleDistance(robot, robot.n_dof, 6.0, tasks.TaskKind.Equality, 4.0),
          "MJL": tasks.MechanicalJointLimits(robot, gain=2.0)}
    ts["FoV"].set_target(np.array([0.0, 0.5, 1.3]), np.zeros(3))
    ts["IV"].set_other(np.array([0.0, 3.5, 1.6]), np.array([0.0, 0.15, 0.0]))

    def update_tasks() -> None:
        robot.update(zeta)
        for task in ts.values():
            task.update(robot.core_data)

    update_tasks()
    hierarchy = CompoundHierarchy(IV_FOV_MJL, ts, robot)
    zeta_u_dot = np.array([0.01, -0.02])
    plant = MultirotorPlant(zeta, robot.lower, robot.upper, robot.velocity_limit,
                            wind=WindGust(np.zeros(3), 0.4, 2.0, rng))
    plant.command(np.r_[0.0, 0.1, 0.0, 0.0, np.full(6, 0.05)])
    result = {
        "unit": "microseconds per call",
        "automaton_check_2_neighbors_s": check_s,
        "automaton_check_cases": report.n_cases,
        "supervisor_step": time_us(lambda: sup.step(next(clock), 0.0, p, v, p_o, v_o), 3000, 300),
        "scaling_filter_step_20": time_us(lambda: filt.step(nominal), 3000, 300),
        "tasks_update_fov_iv_mjl": time_us(update_tasks, 3000, 300),
        "hierarchy_solve_iv_fov_mjl_nsb": time_us(lambda: hierarchy.solve(zeta_u_dot), 3000, 300),
        "plant_advance_20ms": time_us(lambda: plant.advance(0.02), 500, 50),
    }
    duration = 10.0
    t0 = time.perf_counter()
    scenarios.run("arcas-fov", duration=duration)
    result["arcas_fov_wall_s_per_sim_s"] = (time.perf_counter() - t0) / duration
    return result


def main(argv: list[str] | None = None) -> int:
    return cli(run, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
