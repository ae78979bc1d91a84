"""The lift command line end to end: simulate, kinematics, presets, export, demo, bad input."""

import csv
import json
import subprocess
import sys

import numpy as np
import pytest
from lift_cases import motor_lift_text

from bondlift.cli import main
from bondlift.scissor.simulation import SERIES_COLUMNS

LIFT = motor_lift_text("test-2stage", "6 s")


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bondlift", *args], capture_output=True,
                          text=True, timeout=300)


def read_csv(path):
    with open(path) as handle:
        rows = list(csv.reader(handle))
    return rows[0], rows[1:]


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    folder = tmp_path_factory.mktemp("lift")
    lift = folder / "lift.yaml"
    lift.write_text(LIFT)
    out = folder / "out"
    assert main(["simulate", str(lift), "--out", str(out), "--quiet"]) == 0
    return lift, out


def test_simulate_writes_the_documented_columns_and_summary(simulated):
    _, out = simulated
    header, rows = read_csv(out / "timeseries.csv")
    pins = [c for c in header if c.startswith("pin_force_")]
    assert header == list(SERIES_COLUMNS) + pins
    assert "pin_force_fixed_x" in pins and "pin_force_roller_y" in pins
    assert len(rows) == 601
    summary = json.loads((out / "summary.json").read_text())
    for key in ("peak_motor_torque", "rms_motor_torque", "peak_motor_current",
                "peak_electrical_power", "peak_platform_speed", "overshoot",
                "settling_time_2pct", "final_error", "energy_drawn", "warnings"):
        assert key in summary
    assert summary["status"] == "complete"
    assert summary["peak_motor_torque"] > 0
    for name in ("paper", "speed_limits", "motor", "torque_speed", "energy", "pin_envelope",
                 "pin_forces"):  # the figures by role (bondlift.reporting.outputs.FIGURES)
        assert (out / f"{name}.png").stat().st_size > 2000
        assert not (out / f"{name}.svg").exists()  # SVG on request (--svg)
    columns = json.loads((out / "columns.json").read_text())
    assert list(columns) == header
    assert (out / "animation.gif").stat().st_size > 2000
    report = (out / "report.html").read_text()
    assert "data:image/png;base64," in report and "data:image/gif;base64," in report


def test_motor_starts_at_the_holding_current_at_rest(simulated):
    _, out = simulated
    header, rows = read_csv(out / "timeseries.csv")
    first = dict(zip(header, rows[0], strict=True))
    assert float(first["platform_velocity"]) == 0.0
    assert float(first["motor_speed"]) == pytest.approx(0.0, abs=1e-9)
    # static holding torque from the closed form: F (l_s / 2 pi N_g), F = n (W + W_a/2) cot
    theta = np.arcsin(5.0 / 8.0)
    force = 2 * (550 * 9.81 + 4 * 45 * 9.81 / 2) / np.tan(theta)
    assert float(first["motor_torque"]) == pytest.approx(force * 0.01 / (2 * np.pi * 10),
                                                         rel=1e-6)


def test_kinematics_table_columns_and_values(tmp_path, simulated, capsys):
    lift, _ = simulated
    table = tmp_path / "k.csv"
    assert main(["kinematics", str(lift), "--heights", "4:6:21", "--out", str(table)]) == 0
    header, rows = read_csv(table)
    assert header == ["platform_height", "link_angle", "slider_position", "dH_ds",
                      "static_slider_force", "static_motor_torque"]
    assert len(rows) == 21
    h, theta, s, dhds, force, torque = (float(v) for v in rows[10])
    assert h == pytest.approx(5.0)
    assert theta == pytest.approx(np.arcsin(5 / 8))
    assert s == pytest.approx(4 * np.cos(theta))
    assert dhds == pytest.approx(-2 / np.tan(theta))
    assert force == pytest.approx(-2 * (550 + 90) * 9.81 / np.tan(theta))
    assert torque == pytest.approx(-force * 0.01 / (2 * np.pi * 10)) and torque > 0
    assert "platform_height (m)" in capsys.readouterr().out


def test_presets_list_and_preset_option(tmp_path, capsys):
    assert main(["presets"]) == 0
    listing = capsys.readouterr().out
    for name in ("paper-2stage", "simscape-3stage", "en1570-table"):
        assert name in listing
    assert main(["kinematics", "--preset", "simscape-3stage", "--heights", "3:6:4"]) == 0


def test_export_then_simulate_gives_the_same_results(tmp_path, simulated):
    lift, out = simulated
    netlist = tmp_path / "lift-netlist.yaml"
    assert main(["export", str(lift), "-o", str(netlist)]) == 0
    again = tmp_path / "again"
    assert main(["simulate", str(netlist), "--out", str(again), "--quiet"]) == 0
    header, rows = read_csv(out / "timeseries.csv")
    header2, rows2 = read_csv(again / "timeseries.csv")
    original = {c: np.array([float(r[i]) for r in rows]) for i, c in enumerate(header)}
    exported = {c: np.array([float(r[i]) for r in rows2]) for i, c in enumerate(header2)}
    for column in ("platform_height", "motor_current", "pin_force_cross1_x"):
        scale = np.abs(original[column]).max() + 1e-12
        # the lift run and the netlist run integrate the same equations from the same state
        assert np.abs(original[column] - exported[column]).max() <= 1e-5 * scale, column


BAD = {
    "unreachable target": (LIFT.replace("target_height: 5.3 m", "target_height: 9 m"),
                           "scenario.target_height: must lie in 0 m < H < n L"),
    "no stages": (LIFT.replace("stages: 2", "stages: 0"), "stages"),
    "negative mass": (LIFT.replace("mass: 550 kg", "mass: -550 kg"), "platform.mass"),
    "length in kg": (LIFT.replace("length: 4 m", "length: 4 kg"), "link.length"),
    "misspelt key": (LIFT.replace("length: 4 m", "lenght: 4 m"), "did you mean 'length'"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_lift_input_is_one_line_and_exit_2(tmp_path, case):
    text, fragment = BAD[case]
    lift = tmp_path / "bad.yaml"
    lift.write_text(text)
    completed = run("simulate", str(lift), "--out", str(tmp_path / "out"), "--quiet")
    assert completed.returncode == 2, completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in completed.stderr, completed.stderr
    assert fragment in lines[0]
    assert not (tmp_path / "out" / "timeseries.csv").exists()


def test_unknown_preset_suggests_the_closest():
    completed = run("simulate", "--preset", "paper-2stgae", "--quiet")
    assert completed.returncode == 2
    assert "paper-2stage" in completed.stderr and len(completed.stderr.strip().splitlines()) == 1


def test_demo_runs_both_paper_experiments(tmp_path):
    out = tmp_path / "demo"
    assert main(["demo", "--out", str(out), "--quiet"]) == 0
    for move in ("up", "down"):
        assert (out / f"{move}_timeseries.csv").exists()
        assert (out / f"{move}_columns.json").exists()
        assert (out / f"{move}_animation.gif").exists()
        assert (out / f"{move}_parasitic_timeseries.csv").exists()  # the paper's model
        assert json.loads((out / f"{move}_summary.json").read_text())["formulation"] == "exact"
        parasitic = json.loads((out / f"{move}_parasitic_summary.json").read_text())
        assert parasitic["formulation"] == "parasitic"
    summary = json.loads((out / "up_summary.json").read_text())
    assert summary["overshoot"] < 2.0  # the preset's gains settle without windup overshoot
    report = (out / "report.html").read_text()
    # both formulations side by side, and why they differ
    assert "Exact and parasitic pins" in report and "pin ringing" in report
    assert "<th>up exact</th><th>down exact</th><th>up parasitic</th>" in report
    assert "Lagrange multipliers" in report
    # the paper's main result: peak and RMS torque against link length
    assert "Motor torque against link length" in report
    sizing = report[report.index("Motor torque against link length"):]
    assert "<th>link length L (m)</th><th>peak torque (N·m)</th>" in sizing
    for length in ("3.5", "4.1", "5"):
        assert f'<td class="num">{length}</td>' in sizing
    assert "No warnings" not in report


def test_collapse_to_flat_stops_with_a_clear_message_and_a_partial_file(tmp_path):
    # no holding force after t = 0: the lift falls flat under gravity; the run must stop
    # near theta = 0 with a message, keep what it computed, and exit non-zero
    text = LIFT.replace("""  drive:
    type: motor
    motor: {resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
            rotor_inertia: 5e-5 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}
    gear_ratio: 10
    screw_lead: 10 mm
""", """  drive: {type: force, force: "0"}
""").replace("target_height: 5.3 m", "target_height: 1 m").replace(
        "formulation: parasitic", "formulation: exact")
    lift = tmp_path / "falling.yaml"
    lift.write_text(text)
    out = tmp_path / "out"
    completed = run("simulate", str(lift), "--out", str(out), "--quiet", "--no-animation")
    assert completed.returncode == 1, completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1 and "singular flat" in lines[0], completed.stderr
    assert not (out / "timeseries.csv").exists()
    header, rows = read_csv(out / "timeseries.partial.csv")
    angle = [float(r[header.index("link_angle")]) for r in rows]
    assert angle[-1] == pytest.approx(np.radians(2.0), abs=1e-6)
    assert json.loads((out / "summary.json").read_text())["partial"] is True
