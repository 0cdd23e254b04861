"""Scenario arcas-fov (seed 000 section VII) on a shortened run, with and without the eq 12 compensation."""

import json

import numpy as np
import pytest

from aeroqp import scenarios
from aeroqp.cli import main

DURATION_S = 40.0  # convergence, the approach, the IV switch and the back-off all happen before 35 s

KEYS = ("min_distance_m", "fov_index_final", "fov_index_min_after_convergence", "ee_pos_err_rms_m",
        "ee_pos_err_max_m", "ee_ori_err_rms_rad", "supervisor_switches", "sim_time_s")


@pytest.fixture(scope="module")
def runs():
    return {comp: scenarios.run("arcas-fov", seed=0, duration=DURATION_S, no_compensation=not comp)
            for comp in (True, False)}


@pytest.mark.parametrize("comp", [True, False])
def test_goals_hold_with_and_without_compensation(runs, comp):
    m = runs[comp].metrics
    assert all(k in m for k in KEYS)
    assert m["compensation"] is comp
    assert m["sim_time_s"] == pytest.approx(DURATION_S)
    assert m["min_distance_m"] >= 5.9  # paper: 5.85 m against its 6 m safety distance
    assert m["fov_index_initial"] < 0.1  # the camera starts roughly orthogonal to UAVM1 (Fig. 4b)
    assert m["fov_index_min_after_convergence"] >= 0.99
    assert m["fov_index_final"] >= 0.99
    assert m["fov_convergence_time_s"] < 5.0
    # UAVM2 switched to IV+FoV+MJL while UAVM1 approached, and backed away
    assert m["supervisor_switches"] >= 1 and m["iv_activation_time_s"] > 8.0
    assert m["uavm2_backoff_m"] > 0.5
    # UAVM1's end-effector errors stay bounded (Fig. 6)
    assert m["ee_pos_err_max_m"] < 0.1 and m["ee_pos_err_rms_m"] < 0.05
    assert m["ee_ori_err_rms_rad"] < 0.05


def test_compensation_reduces_the_orientation_error(runs):
    assert runs[True].metrics["ee_ori_err_rms_rad"] < 0.5 * runs[False].metrics["ee_ori_err_rms_rad"]


def test_metrics_agree_with_independent_recomputation(runs):
    s = runs[True].series
    # distance between the vehicles and the eq 20 index from the logged frames, not from the kernel task
    np.testing.assert_allclose(s["distance"], np.linalg.norm(s["p_v1"] - s["p_v2"], axis=1), atol=1e-12)
    r = s["p_e1"] - s["p_cam2"]
    index = np.einsum("ij,ij->i", s["z_cam2"], r) / np.linalg.norm(r, axis=1)
    np.testing.assert_allclose(s["fov_index"], index, atol=1e-9)
    assert runs[True].metrics["min_distance_m"] == pytest.approx(np.min(s["distance"]))
    # the IV state is active exactly while the supervisor reports it, and only below/near d_IV
    iv = s["state2_iv"]
    assert iv.any() and np.all(s["distance"][iv] < 6.5)
    # the velocity scaling filter (eq 18-19) stayed in (0, 1]
    assert np.all((s["gamma"] > 0.0) & (s["gamma"] <= 1.0))


def test_cli_writes_json_and_figure(tmp_path):
    out, fig = tmp_path / "out.json", tmp_path / "out.png"
    assert main(["scenario", "arcas-fov", "--duration", "1", "--json", str(out), "--plot", str(fig),
                 "--no-compensation"]) == 0
    data = json.loads(out.read_text())
    assert all(k in data for k in KEYS) and data["compensation"] is False
    assert fig.stat().st_size > 10_000
