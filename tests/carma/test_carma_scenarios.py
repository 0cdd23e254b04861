"""carma-track and carma-workspace: the seed 003 goals on a shortened run, figures, JSON, CLI."""

import json

import numpy as np
import pytest

from aeroqp import cli, scenarios
from aeroqp.errors import BoundsError
from aeroqp.models import carma
from aeroqp.scenarios import carma_track

SHORT_S = 6.0  # three periods of the eq 2-5 reference


@pytest.fixture(scope="module")
def track():
    return scenarios.run("carma-track", seed=1, duration=SHORT_S)


def test_tracking_with_friction_meets_the_hardware_rmse(track):
    m = track.metrics
    assert m["friction"] is True
    assert m["sim_time_s"] == pytest.approx(SHORT_S, abs=carma_track.TS_S)
    assert m["rmse_x_m"] <= carma_track.PAPER_RMSE_X_M  # 12.1 mm
    assert m["rmse_y_m"] <= carma_track.PAPER_RMSE_Y_M  # 9.6 mm
    assert m["u_max_abs"] <= 1.0
    # The reference is the one of eq 2-5, through the inverse kinematics.
    s = track.series
    p_ref, th3, th4 = carma_track.reference(s["t"])
    np.testing.assert_allclose(s["p_ref"], p_ref)
    np.testing.assert_allclose(s["theta_ref"][:, 2:], np.stack([th3, th4], axis=-1))


def test_wrench_estimate_follows_the_truth_with_a_filter_sized_delay(track):
    m = track.metrics
    # Critically damped eq 6 filter: about 2 tau = 90 ms at low frequency (paper: 83.2 ms on hardware).
    assert 0.05 <= m["wrench_est_delay_s"] <= 0.12
    for name in ("Fx_N", "Fy_N", "Mz_Nm"):
        raw = m["wrench_est_rms_err"][name]
        compensated = m["wrench_est_rms_err_delay_compensated"][name]
        assert compensated < raw
        assert compensated < 0.5 * m["wrench_true_dynamic_rms"][name]
    # The static part is the arm's weight on the base.
    assert np.mean(track.series["w_est"][:, 0]) == pytest.approx(0.1649 * 9.80665, rel=0.05)


def test_delay_fit_recovers_a_known_shift():
    t = np.arange(0.0, 4.0, 0.01)
    t_true = np.arange(-1.0, 4.0, 0.001)
    truth = np.stack([np.sin(3 * t_true), np.cos(5 * t_true) + 0.1 * np.sin(17 * t_true)], axis=-1)
    estimate = np.stack([np.sin(3 * (t - 0.0832)), np.cos(5 * (t - 0.0832)) + 0.1 * np.sin(17 * (t - 0.0832))],
                        axis=-1)
    assert carma_track.fit_delay(t, estimate, t_true, truth, 0.25) == pytest.approx(0.0832, abs=5e-4)
    with pytest.raises(BoundsError, match="max_delay_s"):
        carma_track.fit_delay(t, estimate, t_true, truth, 10.0)


def test_friction_ablation_tracks_better():
    frictionless = scenarios.run("carma-track", seed=1, duration=3.0, no_friction=True).metrics
    with_friction = scenarios.run("carma-track", seed=1, duration=3.0).metrics
    assert frictionless["friction"] is False
    assert np.hypot(frictionless["rmse_x_m"], frictionless["rmse_y_m"]) < np.hypot(
        with_friction["rmse_x_m"], with_friction["rmse_y_m"])


def test_workspace_sweep_at_ten_degrees():
    m = scenarios.run("carma-workspace").metrics
    assert m["n_configurations"] == 19**4  # -90 .. 90 deg in 10 deg steps, four joints
    assert m["max_reach_m"] == pytest.approx(sum(carma.DEFAULT.link_length_m))
    assert m["retracted_fits_envelope"] is True
    # Every point of the pick-and-place path lies inside the swept area.
    p_ref = carma_track.reference(np.linspace(0, 2, 50))[0]
    assert np.all(np.linalg.norm(p_ref, axis=1) < m["max_reach_m"])


def test_workspace_and_track_cli_write_figure_and_json(tmp_path):
    assert scenarios.HEADLINE == "girona-pipe"  # the demo is seed 002's full stack (tests/product/test_cli_demo.py)
    assert cli.main(["scenario", "carma-workspace", "--plot", str(tmp_path / "ws.png"),
                     "--json", str(tmp_path / "ws.json")]) == 0
    assert (tmp_path / "ws.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "ws.json").read_text())["n_configurations"] == 19**4
    assert cli.main(["scenario", "carma-track", "--duration", "1.5", "--plot", str(tmp_path / "track.png"),
                     "--json", str(tmp_path / "track.json")]) == 0
    metrics = json.loads((tmp_path / "track.json").read_text())
    assert {"rmse_x_m", "rmse_y_m", "wrench_est_rms_err", "wrench_est_delay_s", "sim_time_s"} <= set(metrics)
    assert set(metrics["wrench_est_rms_err"]) == {"Fx_N", "Fy_N", "Mz_Nm"}
    assert (tmp_path / "track.png").stat().st_size > 10_000


def test_bad_duration_raises():
    with pytest.raises(BoundsError, match="duration"):
        scenarios.run("carma-track", duration=0.2)
