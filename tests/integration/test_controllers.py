"""compare-controllers end to end: the command writes the table and the figure, and the
feedforward PID tracks an S-curve better than the paper's PID (same gains)."""

from __future__ import annotations

import json

import pytest

from bondlift.cli import main


@pytest.fixture(scope="module")
def comparison(tmp_path_factory):
    out = tmp_path_factory.mktemp("controllers")
    code = main(["compare-controllers", "--preset", "paper-2stage", "--controllers",
                 "pid,feedforward_pid", "--reference", "scurve", "--max-speed", "0.05",
                 "--max-acceleration", "0.05", "--duration", "12", "--out", str(out)])
    assert code == 0
    return out


def test_writes_the_table_the_data_and_the_figure(comparison):
    for name in ("comparison.json", "comparison.csv", "comparison.md", "comparison.png",
                 "comparison_poles.png"):
        assert (comparison / name).stat().st_size > 0
    document = json.loads((comparison / "comparison.json").read_text())
    assert {row["move"] for row in document["rows"]} == {"up", "down", "low up", "high up"}
    assert {row["controller"] for row in document["rows"]} == {"pid", "feedforward_pid"}
    assert all(row["status"] == "complete" for row in document["rows"])


def test_feedforward_tracks_the_s_curve_better(comparison):
    rows = json.loads((comparison / "comparison.json").read_text())["rows"]
    error = {(row["controller"], row["move"]): row["rms_tracking_error"] for row in rows}
    for move in ("up", "down", "low up", "high up"):
        assert error[("feedforward_pid", move)] < 0.5 * error[("pid", move)]


def test_unknown_controller_is_one_line(capsys):
    assert main(["compare-controllers", "--preset", "paper-2stage", "--controllers",
                 "fuzzy"]) == 2
    assert "unknown controller fuzzy" in capsys.readouterr().err


def test_tune_by_poles_places_them_on_the_nonlinear_lift(tmp_path):
    from bondlift.scissor.spec import load_lift

    out = tmp_path / "tune"
    assert main(["tune", "--preset", "paper-2stage", "--method", "poles", "--settling-time",
                 "10", "--damping", "0.9", "--set", "scenario.duration=8", "--quiet",
                 "--out", str(out)]) == 0
    document = json.loads((out / "tuning.json").read_text())
    omega = 4.0 / (0.9 * 10.0)  # the second-order pair settling within 2% in 10 s
    target = complex(-0.9 * omega, omega * (1 - 0.9**2) ** 0.5)
    placed = [complex(p["real"], p["imag"]) for p in document["targets"]]
    assert min(abs(p - target) for p in placed) < 1e-12
    # the tuned lift's own linearisation (exact Jacobians): round-off only
    assert document["placement_error"] < 1e-6
    tuned = load_lift(out / "tuned.yaml")
    assert tuned.controller.kp == pytest.approx(document["gains"]["controller.kp"])
    assert all(row["status"] == "complete" for row in document["rows"])
