"""write_outputs returns what it wrote; the report shows exactly that (a stale PNG in the
folder stays out), with units, run metadata, and no empty sections."""

import base64
import re
from dataclasses import replace

import numpy as np
import pytest

from bondlift import __version__
from bondlift.io.files import FILE_MODE
from bondlift.reporting.lift_report import RunMetadata, write_lift_report
from bondlift.reporting.outputs import FIGURES, write_outputs
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import LiftRun, pin_force_columns

PNG = bytes.fromhex("89504e470d0a1a0a")


@pytest.fixture
def spec():
    return load_preset("paper-2stage")


def motion(spec, samples: int = 200, warnings=()) -> LiftRun:
    """A smooth 5 -> 6 m move from the closed-form geometry, with a start-up spike."""
    n, length = spec.stages, spec.link.length
    time = np.linspace(0.0, 10.0, samples)
    blend = np.clip(time / 8.0, 0.0, 1.0) ** 2 * (3 - 2 * np.clip(time / 8.0, 0.0, 1.0))
    theta = np.arcsin((5.0 + blend) / (n * length))
    series = {"time": time, "platform_height": n * length * np.sin(theta)}
    series["platform_velocity"] = np.gradient(series["platform_height"], time)
    series["platform_acceleration"] = np.gradient(series["platform_velocity"], time)
    series["link_angle"] = theta
    series["slider_position"] = length * np.cos(theta)
    series["slider_velocity"] = np.gradient(series["slider_position"], time)
    series["slider_acceleration"] = np.gradient(series["slider_velocity"], time)
    series["slider_acceleration"][1] = -50.0  # the start-up spike
    series["motor_speed"] = -2 * np.pi * 10 / 0.01 * series["slider_velocity"]
    series["motor_current"] = 12.0 + 5.0 * np.gradient(blend, time)
    series["motor_voltage"] = 1.3 + 30.0 * np.gradient(blend, time)
    series["motor_torque"] = 0.2 * series["motor_current"]
    series["reference_height"] = np.full(samples, 6.0)
    for column in pin_force_columns(spec.stages, spec.scenario.formulation):
        series[column] = 1e4 * np.cos(theta) + len(column)
    summary = {"status": "complete", "peak_motor_torque": 4.1,
               "time_of_peak_motor_torque": 0.002, "rms_motor_torque": 2.5,
               "warnings": list(warnings),
               "solver": {"solver": "cvodes", "rtol": 1e-6, "atol": 1e-8, "steps": 99,
                          "states": 12, "wall_time": 0.2}}
    return LiftRun(series, summary, result=None)


def _images(text: str) -> list[bytes]:
    return [base64.b64decode(data) for data in
            re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', text)]


def test_a_stale_png_in_the_folder_stays_out_of_the_report(spec, tmp_path):
    stale = PNG + b"stale figure of an earlier run"
    (tmp_path / "motor.png").write_bytes(stale)  # overwritten: a figure of this run
    (tmp_path / "old_plot.png").write_bytes(stale)  # left over: must not be shown
    (tmp_path / "up_height.png").write_bytes(stale)
    artifacts = write_outputs(motion(spec), spec, tmp_path, animation=False)
    # a synthetic motor run has no structural summary and no cylinder: every other figure
    assert set(artifacts.figures) == set(FIGURES) - {"link_loads", "hydraulics"}
    assert artifacts.figures["motor"] == tmp_path / "motor.png"
    report = write_lift_report(tmp_path / "report.html", spec, {"run": artifacts},
                               metadata=RunMetadata("9.9", "2026-01-01T00:00:00+00:00",
                                                    "bondlift simulate x.yaml"))
    images = _images(report.read_text(encoding="utf-8"))
    assert stale not in images
    assert images == [path.read_bytes() for path in artifacts.figures.values()]


def test_figures_are_listed_in_report_order_whatever_order_they_are_drawn_in(spec, tmp_path):
    from bondlift.reporting.outputs import DRAWING_ORDER, LIFT_FIGURES

    assert sorted(DRAWING_ORDER) == sorted(set(FIGURES) - set(LIFT_FIGURES))
    artifacts = write_outputs(motion(spec), spec, tmp_path, animation=False)
    assert list(artifacts.figures) == [role for role in FIGURES if role in artifacts.figures]


def test_every_output_file_is_written_with_normal_permissions(spec, tmp_path):
    artifacts = write_outputs(motion(spec, samples=40), spec, tmp_path, name="up",
                              formats=("png", "svg"))
    assert artifacts.animation == tmp_path / "up_animation.gif"
    for path in artifacts.paths:
        assert path.exists() and path.stat().st_mode & 0o777 == FILE_MODE, path
    for png in artifacts.figures.values():
        assert png.with_suffix(".svg").stat().st_mode & 0o777 == FILE_MODE
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporaries


def test_report_has_units_metadata_and_no_empty_sections(spec, tmp_path):
    artifacts = write_outputs(motion(spec), spec, tmp_path, animation=False)
    metadata = RunMetadata.now(["/usr/bin/bondlift", "simulate", "--preset", "paper-2stage"])
    text = write_lift_report(tmp_path / "report.html", spec, {"run": artifacts},
                             metadata=metadata).read_text(encoding="utf-8")
    assert metadata.version == __version__ and __version__ in text
    assert "bondlift simulate --preset paper-2stage" in text
    assert re.search(r'link\.length</td><td class="num">4</td><td>m</td>', text)
    assert re.search(r'platform\.mass</td><td class="num">550</td><td>kg</td>', text)
    assert re.search(r"gravity</td><td class=\"num\">9\.80665</td><td>m/s²</td>", text)
    assert "cvodes" in text and "1e-06" in text and "1e-08" in text
    assert spec.scenario.formulation in text
    assert "No warnings" not in text and 'class="warnings"' not in text
    assert not re.search(r"<table><tr>(<th>[^<]*</th>)*</tr></table>", text)  # no empty
    assert not re.search(r"<h[23]>[^<]*</h[23]>\s*<h[23]>", text)  # no empty section
    assert "t = 0.002 s" in text  # the metrics table keeps the time of each peak
    assert "Pin-force envelope" in text and "top_pin" in text


def test_warnings_are_shown_when_there_are_some(spec, tmp_path):
    lifted = motion(spec, warnings=["platform speed <too> high"])
    artifacts = write_outputs(lifted, spec, tmp_path, animation=False)
    text = write_lift_report(tmp_path / "r.html", spec, {"run": artifacts},
                             metadata=RunMetadata.now([])).read_text(encoding="utf-8")
    assert 'class="warnings"' in text and "platform speed &lt;too&gt; high" in text


def test_a_force_drive_has_no_motor_figures(spec, tmp_path):
    run = motion(spec)
    for name in ("motor_speed", "motor_current", "motor_voltage", "motor_torque"):
        run.series[name] = np.full_like(run.series["time"], np.nan)
    forced = replace(spec, drive=replace(spec.drive, type="force", force="0", motor=None))
    artifacts = write_outputs(run, forced, tmp_path, animation=False)
    assert {"motor", "torque_speed", "energy"}.isdisjoint(artifacts.figures)
    assert {"paper", "speed_limits", "pin_envelope"} <= set(artifacts.figures)


def test_importing_bondlift_reporting_leaves_the_pyplot_backend_alone():
    import subprocess
    import sys

    code = ("import matplotlib; before = matplotlib.get_backend(); "
            "import bondlift.reporting.outputs, bondlift.reporting.demo, "
            "bondlift.reporting.animation; "
            "assert matplotlib.rcParams._get_backend_or_none() in (None, before), "
            "matplotlib.rcParams._get_backend_or_none(); print('ok')")
    completed = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                               env={"MPLBACKEND": "svg", "PATH": ""}, timeout=120)
    assert completed.stdout.strip() == "ok", completed.stderr


def test_structural_loads_of_the_summary_get_their_own_tables(spec, tmp_path):
    run = motion(spec)
    run.summary["structure"] = {
        "pin_forces": {"fixed": {"max_force": 1.2e5, "time": 0.002, "platform_height": 5.0}},
        "links": {"A1": {"link": "A1", "max_bending_moment": {
            "magnitude": 1e5, "value": -1e5, "time": 0.002, "position": 0.0}}}}
    artifacts = write_outputs(run, spec, tmp_path, animation=False)
    text = write_lift_report(tmp_path / "r.html", spec, {"run": artifacts},
                             metadata=RunMetadata.now([])).read_text(encoding="utf-8")
    assert "Link loads" in text and "<td>A1</td>" in text and "-100" in text
    assert "structure.links" not in text  # not flattened into the metrics table
    assert "Pin-force envelope" not in text  # the continuous peaks replace the samples'
