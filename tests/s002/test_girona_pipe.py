"""Scenario girona-pipe (seed 002 Sec. V), shortened run: the paper's goals and what the flags change."""

import json

import numpy as np
import pytest

from aeroqp import scenarios
from aeroqp.cli import _to_jsonable
from aeroqp.errors import BoundsError
from aeroqp.scenarios import girona_pipe

EPSILON_TILT_RAD = np.arccos(0.95)
"""Tool tilt from the vertical below which the wrist roll axis is within Algorithm 1's epsilon of the
vertical, where the yaw and slew axes stay (18.2 deg); the vehicle's passive pitch and roll add a little."""
MARGIN_RAD = np.deg2rad(2.0)


@pytest.fixture(scope="module")
def nominal():
    return scenarios.run("girona-pipe", quick=True)


@pytest.fixture(scope="module")
def without_locking():
    return scenarios.run("girona-pipe", quick=True, no_locking=True)


@pytest.fixture(scope="module")
def without_feedforward():
    return scenarios.run("girona-pipe", quick=True, no_feedforward=True)


def test_registered_with_its_flags():
    spec = scenarios.get("girona-pipe")
    assert set(spec.options) == {"no-locking", "no-feedforward", "quick"}


def test_paper_goals_on_the_shortened_run(nominal):
    m = nominal.metrics
    assert m["path_completed"] is True
    assert m["contact_fraction"] == 1.0  # contact kept after the first touch
    assert m["force_rms_err_n"] <= 0.5  # about the desired 8 N, scored along the whole path
    assert m["joint_limit_violations"] == 0
    assert 0.0 < m["max_penetration_m"] < 0.01
    assert m["locking_events"] >= 1 and m["max_locked_dof"] >= 2
    assert m["stuck_time_s"] == 0.0
    assert m["sim_time_s"] < 200.0


def test_locking_engages_over_the_pipe_top(nominal):
    s = nominal.series
    two = s["n_locked"] >= 2  # slew is always aligned with yaw; the wrist roll joins it over the top
    path = s["following"]
    assert (two & path).any() and (~two & path).any()
    assert np.all(s["tool_tilt_rad"][two] < EPSILON_TILT_RAD + MARGIN_RAD)
    assert np.all(s["tool_tilt_rad"][~two] > EPSILON_TILT_RAD - MARGIN_RAD)
    # the path crosses the top in both directions; the singular region shows in the manipulability
    assert s["phi_rad"][path].min() < 0.0 < s["phi_rad"][path].max()
    assert nominal.metrics["min_manipulability"] < 0.1 * s["manipulability"][0]


def test_force_measurement_agrees_with_the_plant(nominal):
    s = nominal.series
    touching = s["penetration_m"] > 0.0
    diff = s["force_measured_n"][touching] - s["force_n"][touching]
    assert abs(diff.mean()) < 0.05  # sensor wrench moved to the tip in the controller == plant contact force
    assert 0.1 < diff.std() < 0.3  # the sensor noise (0.15 N per axis)
    # stiffness adapted by eq 2 settles where the admittance offset balances 8 N
    assert np.all(s["stiffness"] > 0.0)


def test_what_locking_buys(nominal, without_locking):
    # without Algorithm 1 the aligned slew and wrist roll counter-rotate near the top
    assert without_locking.metrics["locking_events"] == 0
    assert without_locking.metrics["aligned_joint_travel_rad"] > 0.05
    assert nominal.metrics["aligned_joint_travel_rad"] < 0.01
    assert without_locking.metrics["path_completed"] is True


def test_what_feedforward_buys(nominal, without_feedforward):
    # without the eq 3 wrench the contact force relies on the slow heave/surge velocity loops
    assert without_feedforward.metrics["force_rms_err_n"] > 2.0 * nominal.metrics["force_rms_err_n"]
    assert without_feedforward.metrics["force_max_abs_err_n"] > 2.0 * nominal.metrics["force_max_abs_err_n"]


def test_metrics_json_and_figure(nominal, tmp_path):
    text = json.dumps(_to_jsonable(nominal.metrics))
    keys = json.loads(text)
    for key in ("force_rms_err_n", "contact_fraction", "max_penetration_m", "joint_limit_violations",
                "locking_events", "min_manipulability", "path_completed", "sim_time_s"):
        assert key in keys
    out = tmp_path / "girona.png"
    nominal.plot(str(out))
    assert out.stat().st_size > 20_000


def test_bad_duration():
    with pytest.raises(BoundsError, match="duration"):
        girona_pipe.run(duration=-1.0)
