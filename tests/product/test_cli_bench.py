"""``aeroqp bench``: a tiny closed-loop run end to end, its JSON and table, --peers skips, --help, bad options.

No timing assertion: speed is measured by ``aeroqp bench`` / ``make bench-peers``, never asserted here.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

import aeroqp
from aeroqp import cli
from aeroqp.benchmarks import solvers

# The directory holding the aeroqp this suite imports (python/ in a dev tree, site-packages after `make install`).
PACKAGE_PARENT = Path(aeroqp.__file__).resolve().parents[1]


def test_bench_smoke_writes_json_and_summary(tmp_path, capsys):
    out = tmp_path / "bench.json"
    rc = cli.main(["bench", "--steps", "100", "--robots", "girona500,arcas", "--json", str(out)])
    assert rc == 0
    text = capsys.readouterr().out
    assert "girona500 free" in text and "arcas limits" in text and "median / p99" in text
    result = json.loads(out.read_text())
    assert result["meta"]["steps"] == 100 and result["meta"]["warmup_steps"] == 20
    assert len(result["meta"]["load_average_after"]) == 3
    rows = result["results"]
    assert {(r["robot"], r["case"]) for r in rows} == {
        (robot, case) for robot in ("girona500", "arcas") for case in ("free", "limits")
    }
    for row in rows:
        assert row["solver"] == "aeroqp" and row["status"] == "ok"
        assert 0 < row["median_us"] <= row["p99_us"]
        assert row["ratio_to_aeroqp"] == 1.0
        assert row["limit_violations"] == 0 and row["velocity_violations"] == 0
    limits = [r for r in rows if r["case"] == "limits"]
    assert all(r["at_limit_fraction"] > 0.3 for r in limits)  # the limit case really drives joints to bounds


def test_bench_peers_runs_or_skips_every_solver(tmp_path, capsys):
    out = tmp_path / "peers.json"
    rc = cli.main(["bench", "--peers", "--steps", "30", "--robots", "grasp_octocopter", "--cases", "limits",
                   "--json", str(out)])  # fmt: skip
    assert rc == 0
    result = json.loads(out.read_text())
    ran = {r["solver"] for r in result["results"]}
    skipped = {s["solver"]: s["reason"] for s in result["skipped"]}
    assert ran | set(skipped) == set(solvers.SOLVERS) and not ran & set(skipped)
    assert all(skipped.values())
    text = capsys.readouterr().out
    assert all(f"skipped {name}:" in text for name in skipped)
    assert ("pip install 'aeroqp[peers]'" in text) == bool(skipped)


def test_bench_help_lists_the_options():
    # A bare environment (the command needs nothing else), but a sanitizer run's runtime preload is kept.
    env = {"PYTHONPATH": str(PACKAGE_PARENT), "PATH": "/usr/bin:/bin"}
    env |= {k: v for k, v in os.environ.items() if k in ("LD_PRELOAD", "ASAN_OPTIONS", "UBSAN_OPTIONS")}
    proc = subprocess.run(
        [sys.executable, "-m", "aeroqp", "bench", "--help"], capture_output=True, text=True, env=env, check=False
    )
    assert proc.returncode == 0, proc.stderr
    for option in ("--peers", "--json", "--steps", "--repeats", "--robots", "--cases", "--solvers", "--warmup"):
        assert option in proc.stdout


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["bench", "--robots", "girona5000"], "unknown girona5000; known: girona500, arcas, grasp_octocopter"),
        (["bench", "--cases", "free,tight"], "unknown tight; known: free, limits"),
        (["bench", "--solvers", "pinkk"], "unknown pinkk; known: aeroqp"),
        (["bench", "--steps", "0"], "expected a positive integer, got 0"),
        (["bench", "--repeats", "two"], "expected a positive integer, got 'two'"),
        (["bench", "--frobnicate"], "unrecognized arguments: --frobnicate"),
    ],
)
def test_bench_bad_options_are_usage_errors(argv, message, capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(argv)
    assert exc.value.code == 2
    assert message in capsys.readouterr().err


def test_bench_inconsistent_options_name_the_argument(capsys):
    assert cli.main(["bench", "--steps", "20", "--warmup", "20"]) == 2
    assert "warmup: expected 0 <= warmup < steps = 20, got 20" in capsys.readouterr().err
    with pytest.raises(SystemExit, match="either --peers .* or --solvers"):
        cli.main(["bench", "--peers", "--solvers", "aeroqp"])
