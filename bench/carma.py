"""CARMA (seed 003) loop costs: plant step, PID, derivative filter, planar RNEA, whole scenario.

Median and p99 per call after warm-up, in microseconds; the scenario as wall time per simulated second.

usage: python bench/carma.py [--json out.json]
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
from _common import cli, time_us

from aeroqp import scenarios
from aeroqp.control.filters import SecondOrderLowPass
from aeroqp.control.pid import PID
from aeroqp.dynamics.planar_rnea import PlanarArm
from aeroqp.plants.carma import CarmaPlant
from aeroqp.scenarios import carma_track


def run(build_dir: str | Path = "build/dev") -> dict:
    """Timings of the pieces of the carma-track loop (``build_dir`` unused: Python only)."""
    del build_dir
    ts = carma_track.TS_S
    plant = CarmaPlant(ts, substeps=carma_track.PLANT_SUBSTEPS, theta0=np.array([0.7, -0.6, 0.0, 0.0]))
    u = np.array([0.2, -0.1, 0.05, 0.0])
    pid = PID(carma_track.KP, carma_track.KI_PER_SAMPLE / ts, carma_track.KD_PER_SAMPLE * ts, ts, n=4)
    filt = SecondOrderLowPass(carma_track.FILTER_TAU_S, ts, n=4)
    arm = PlanarArm.carma()
    rng = np.random.default_rng(0)
    x1 = rng.normal(size=(3, 4))
    x1000 = rng.normal(size=(3, 1000, 4))
    result = {
        "unit": "microseconds per call",
        "plant_step_per_control_period": time_us(lambda: plant.step(u), 300, 30),
        "pid_update": time_us(lambda: pid.update(u), 3000, 300),
        "filter_update": time_us(lambda: filt.update(u), 3000, 300),
        "planar_rnea_single": time_us(lambda: arm.base_wrench(*x1), 3000, 300),
        "planar_rnea_batch_1000": time_us(lambda: arm.base_wrench(*x1000), 200, 20),
    }
    duration = 4.0
    t0 = time.perf_counter()
    scenarios.run("carma-track", duration=duration)
    result["carma_track_wall_s_per_sim_s"] = (time.perf_counter() - t0) / (duration + carma_track.SETTLE_S)
    return result


def main(argv: list[str] | None = None) -> int:
    return cli(run, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
