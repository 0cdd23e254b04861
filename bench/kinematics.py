"""Kinematics microbenchmark: forward kinematics + end-effector Jacobian update per registered model.

C++: ``bench_kinematics`` (bench/cpp) on each model's chain, exported to a text file from the Python model
(the parameters stay in python/aeroqp/models). Python: the same update through the bindings with
preallocated buffers (the hot path), and the convenience call ``robot.jacobian(zeta)``. Median and p99 per
call after warm-up, in nanoseconds.

usage: python bench/kinematics.py [--build-dir build/dev] [--json out.json]
"""

from __future__ import annotations

import json
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np
from _common import cli, stats

from aeroqp import _core, models

TYPES = {_core.JointType.Revolute: "R", _core.JointType.Prismatic: "P", _core.JointType.Fixed: "F"}


def export_model(robot, path: Path) -> None:
    """Writes the model file read by bench_kinematics (format documented in bench/cpp/bench_kinematics.cpp)."""
    core = robot.core_model
    flags = [int(i in set(core.actuated_indices.tolist())) for i in range(6)]
    lines = [f"actuated {' '.join(map(str, flags))}", f"vehicle {core.vehicle_frame}", f"ee {robot.ee_frame}"]
    for i in range(core.n_joints):
        j = core.joint(i)
        T = " ".join(repr(float(v)) for v in np.asarray(j.T_parent_joint).ravel())
        ax = " ".join(repr(float(v)) for v in j.axis)
        lines.append(f"joint {j.name} {TYPES[j.type]} {ax} {j.lower!r} {j.upper!r} {j.velocity_limit!r} {T}")
    for f in range(1, core.n_frames):
        T = " ".join(repr(float(v)) for v in core.frame_placement(f).ravel())
        lines.append(f"frame {core.frame_names[f]} {core.frame_joint(f)} {T}")
    path.write_text("\n".join(lines) + "\n")



def bench_python(robot, batches: int = 400, batch_size: int = 50) -> dict[str, dict[str, float]]:
    """Per-call times of the binding hot path and of the convenience API."""
    core, data = robot.core_model, robot.core_data
    ee = robot.frame_id(robot.ee_frame)
    zeta = np.linspace(0.1, 0.6, robot.n_dof)
    J = np.zeros((6, robot.n_dof), order="F")
    J_c = np.zeros((6, robot.n_actuated), order="F")
    J_u = np.zeros((6, robot.n_dof - robot.n_actuated), order="F")

    def hot() -> None:
        _core.forward_kinematics(core, data, zeta)
        _core.frame_jacobian(core, data, ee, J)
        _core.split_columns(core, J, J_c, J_u)

    def convenience() -> None:
        robot.jacobian(zeta)

    out = {}
    for name, fn in (("python_bindings", hot), ("python_jacobian", convenience)):
        samples = []
        for b in range(batches + batches // 10):
            t0 = time.perf_counter_ns()
            for _ in range(batch_size):
                fn()
            if b >= batches // 10:
                samples.append((time.perf_counter_ns() - t0) / batch_size)
        out[name] = stats(samples, "_ns")
    return out


def run(build_dir: str | Path = "build/dev") -> dict:
    """Results for every registered model: {"cpp": [...], "python": {model: {...}}}."""
    robots = {name: models.load(name) for name in models.available()}
    result: dict = {"unit": "ns per call", "python": {}}
    exe = Path(build_dir) / "bench_kinematics"
    if exe.exists():
        with tempfile.TemporaryDirectory() as tmp:
            files = []
            for name, robot in robots.items():
                path = Path(tmp) / f"{name}.model"
                export_model(robot, path)
                files.append(str(path))
            proc = subprocess.run([str(exe), *files], check=True, capture_output=True, text=True)
        result["cpp"] = json.loads(proc.stdout)
    else:
        result["cpp"] = f"not built: {exe} (configure with -DAEROQP_BUILD_BENCH=ON)"
    for name, robot in robots.items():
        result["python"][name] = {"n_dof": robot.n_dof, **bench_python(robot)}
    return result


def main(argv: list[str] | None = None) -> int:
    return cli(run, __doc__, argv)


if __name__ == "__main__":
    raise SystemExit(main())
