"""``aeroqp demo`` runs the headline scenario (girona-pipe) and writes its figure, JSON and summary; progress
bars show on a terminal only and never inside batch workers; drawing a figure shows one too."""

from __future__ import annotations

import io
import json
import threading
import time

import pytest

from aeroqp import cli, progress, scenarios


def test_headline_is_the_most_complete_scenario():
    assert scenarios.HEADLINE == "girona-pipe"
    assert scenarios.HEADLINE in scenarios.available()


def test_demo_writes_figure_json_and_summary(tmp_path, capsys):
    png, out = tmp_path / "demo.png", tmp_path / "demo.json"
    # A short run of the shortened mission: the flags after the subcommand go to the headline scenario.
    assert cli.main(["demo", "--quick", "--duration", "8", "--plot", str(png), "--json", str(out)]) == 0
    assert png.stat().st_size > 50_000
    metrics = json.loads(out.read_text())
    assert metrics["quick"] is True and metrics["sim_time_s"] == pytest.approx(8.0, abs=0.05)
    assert metrics["joint_limit_violations"] == 0
    text = capsys.readouterr().out
    assert text.startswith("scenario girona-pipe") and "force_rms_err_n" in text and "figure written" in text


def test_demo_rejects_an_unknown_scenario_flag(capsys):
    with pytest.raises(SystemExit, match="scenario 'girona-pipe' has no option '--fast'.*--quick"):
        cli.main(["demo", "--fast"])


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bars_show_on_a_terminal_only(monkeypatch):
    assert progress.bar(3, "x").disable  # pytest captures stderr: not a terminal
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    assert list(progress.steps(4, "shown")) == [0, 1, 2, 3]
    assert "shown" in terminal.getvalue()
    for k in progress.steps(100, "left early"):
        if k == 2:
            break
    assert "left early" in terminal.getvalue()
    quiet = _Terminal()
    monkeypatch.setattr("sys.stderr", quiet)
    with progress.silenced():
        assert list(progress.steps(3, "hidden")) == [0, 1, 2]
        assert progress.bar(None, "hidden").disable
    assert quiet.getvalue() == ""
    assert not progress.bar(2, "again").disable


def test_working_bar_shows_elapsed_time_and_stops(monkeypatch):
    """progress.working redraws its bar from a thread while the block runs and stops it at the end; it starts
    no thread when the bar is hidden."""
    def tickers() -> list[str]:
        return [t.name for t in threading.enumerate() if t.name.startswith("progress: ")]

    with progress.working("hidden"):
        assert tickers() == []
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    monkeypatch.setattr(progress, "REFRESH_S", 0.01)
    with progress.working("drawing"):
        assert tickers() == ["progress: drawing"]
        time.sleep(0.1)
    assert tickers() == []
    assert terminal.getvalue().count("drawing: 00:00") >= 3  # the first draw and the thread's redraws


def test_scenario_figure_shows_a_bar(tmp_path, monkeypatch, capsys):
    """``aeroqp scenario NAME --plot`` shows a bar while the figure is drawn (carma-workspace: the fastest)."""
    terminal = _Terminal()
    monkeypatch.setattr("sys.stderr", terminal)
    png = tmp_path / "workspace.png"
    assert cli.main(["scenario", "carma-workspace", "--plot", str(png)]) == 0
    assert png.stat().st_size > 10_000
    assert "carma-workspace figure" in terminal.getvalue()
    assert "figure written" in capsys.readouterr().out
