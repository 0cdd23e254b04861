"""Smoke test of the fuzz campaign (bench/fuzz): a short atheris run over the kinematics, model and
task targets decodes inputs, counts the calls and finds nothing. Skipped without atheris (`fuzz` extra)."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def test_short_campaign(tmp_path):
    pytest.importorskip("atheris")
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in sys.path if p)  # the aeroqp this suite imports
    # The layers whose fuzz findings are all fixed; `make fuzz` runs every target (hqp too) and reports. A fixed
    # mutation seed: the suite repeats one campaign (a regression check); exploring is `make fuzz`'s job.
    env["AEROQP_FUZZ_TARGETS"] = "kinematics,dh,urdf,chain,tasks"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "bench/fuzz/run.py"), "--calls", "5000", "--seed", "1", "--no-hypothesis",
         "--out", str(tmp_path)],  # fmt: skip
        capture_output=True,
        text=True,
        env=env,
        timeout=300,
    )
    report = json.loads((tmp_path / "report.json").read_text())["atheris"]
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert report["calls"] >= 5000 and report["findings"] == []
    assert {"VehicleManipulator.from_dh", "_core.frame_jacobian", "_core.chain_from_string"} <= set(
        report["calls_by_api"]
    )
    assert (tmp_path / "report.md").read_text().startswith("# aeroqp fuzz campaign")
