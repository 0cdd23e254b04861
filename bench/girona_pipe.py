"""girona-pipe (seed 002) loop costs: admittance step, feed-forward wrench, path pose, plant period,
controller period, whole shortened scenario.

Median and p99 per call after warm-up, in microseconds; the scenario as wall time per simulated second.

usage: python bench/girona_pipe.py (prints the JSON; bench/run_all.py collects it with the other pieces)
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from _common import cli, time_us

from aeroqp import models, scenarios
from aeroqp.force import AdmittanceModel, feedforward_wrench
from aeroqp.plants.underwater import UnderwaterPlant
from aeroqp.scenarios import girona_pipe as gp


def run(build_dir: str | Path = "build/dev") -> dict:
    """Timings of the pieces of the girona-pipe loop (``build_dir`` unused: Python only)."""
    del build_dir
    robot = models.load("girona500")
    geo = gp._geometry(robot, quick=True)
    adm = AdmittanceModel(gp.ADMITTANCE)
    h, h_d = np.array([0.1, -0.2, -7.5, 0.01, 0.0, 0.02]), np.array([0.0, 0.0, -8.0, 0.0, 0.0, 0.0])
    R = robot.ee_pose(geo.zeta0)[:3, :3]
    plant = UnderwaterPlant(models.load("girona500"), geo.real, geo.zeta0, (0.0, 0.0, 9.81), dt=gp.PLANT_STEP_S)
    ctrl = gp.PipeInspectionController(robot, geo.path, geo.standoff)
    nu_ref, qdot = np.array([0.01, 0.0, 0.01, 0.0, 0.0, 0.0]), np.zeros(4)
    h_sensor = np.zeros(6)
    result = {
        "unit": "microseconds per call",
        "admittance_step": time_us(lambda: adm.step(h, h_d, gp.CONTROL_PERIOD_S), 3000, 300),
        "feedforward_wrench": time_us(lambda: feedforward_wrench(R, [0, 0, 8.0], [0.9, 0, 0.4], 0.9), 3000, 300),
        "path_pose": time_us(lambda: geo.path.pose(0.1), 3000, 300),
        "plant_control_period": time_us(lambda: plant.step(nu_ref, qdot, duration=gp.CONTROL_PERIOD_S), 200, 20),
        "controller_step": time_us(lambda: ctrl.step(geo.zeta0, np.zeros(2), h_sensor, True), 500, 50),
    }
    t0 = time.perf_counter()
    res = scenarios.run("girona-pipe", quick=True)
    result["scenario_quick_wall_s_per_sim_s"] = (time.perf_counter() - t0) / res.metrics["sim_time_s"]
    return result


if __name__ == "__main__":
    raise SystemExit(cli(run, __doc__))
