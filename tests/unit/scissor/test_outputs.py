"""The data files of a lift run: columns.json documents every column of timeseries.csv,
a failed run leaves no complete-looking file, files are readable by others."""

import csv
import json

import numpy as np
import pytest

from bondlift.io.files import FILE_MODE
from bondlift.scissor.model import joint_connections, joint_names
from bondlift.scissor.outputs import (
    UNDOCUMENTED,
    column_descriptions,
    write_partial_run,
    write_run_data,
)
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import SERIES_COLUMNS, LiftRun, pin_force_columns


@pytest.fixture(params=["exact", "parasitic"])
def spec(request):
    from dataclasses import replace

    preset = load_preset("paper-2stage")
    return replace(preset, scenario=replace(preset.scenario, formulation=request.param))


def fake_run(spec, samples: int = 5) -> LiftRun:
    """A run with every column a lift's time series has (values do not matter here)."""
    columns = [*SERIES_COLUMNS, *pin_force_columns(spec.stages, spec.scenario.formulation)]
    series = {name: np.linspace(0.0, 1.0, samples) for name in columns}
    series["motor_current"][2] = np.nan  # written empty
    summary = {"status": "complete", "peak_motor_torque": np.float64(3.5),
               "final_error": float("nan"), "warnings": [], "solver": {"steps": 7}}
    return LiftRun(series, summary, result=None)


def test_columns_json_covers_every_csv_column(spec, tmp_path):
    artifacts = write_run_data(fake_run(spec), spec, tmp_path)
    with open(artifacts.timeseries, newline="") as handle:
        header = next(csv.reader(handle))
    columns = json.loads(artifacts.columns.read_text())
    assert list(columns) == header
    for name, entry in columns.items():
        assert entry["meaning"] != UNDOCUMENTED, name
        assert entry["unit"], name


def test_pin_columns_name_the_bodies_from_the_model(spec):
    # generated from joint_connections()/pin_force_columns(), not from a list of our own
    columns = pin_force_columns(spec.stages, spec.scenario.formulation)
    entries = column_descriptions(spec, columns)
    bodies = {name: (first, second) for name, first, second in joint_connections(spec.stages)}
    assert {entry["joint"] for entry in entries.values()} == set(joint_names(spec.stages))
    for entry in entries.values():
        first, second = bodies[entry["joint"]]
        assert (entry["by"], entry["on"], entry["unit"]) == (first, second, "N")
        assert "y up" in entry["frame"]
    slide = entries["pin_force_slide_x"]
    assert "on slider, by link B1, bottom end" in slide["meaning"]
    assert "horizontal (x)" in slide["meaning"]
    assert set(entries) == set(columns)


def test_an_unknown_column_is_marked_not_dropped(spec):
    entries = column_descriptions(spec, ["time", "something_new"])
    assert entries["something_new"]["meaning"] == UNDOCUMENTED


def test_summary_json_is_plain_json(spec, tmp_path):
    artifacts = write_run_data(fake_run(spec), spec, tmp_path, name="up")
    assert artifacts.summary.name == "up_summary.json"
    summary = artifacts.read_summary()
    assert summary["peak_motor_torque"] == 3.5 and summary["final_error"] is None
    assert summary["lift"] == "paper-2stage"
    assert summary["formulation"] == spec.scenario.formulation
    assert artifacts.figures == {} and artifacts.animation is None


def test_a_failed_run_removes_a_stale_complete_file(spec, tmp_path):
    write_run_data(fake_run(spec), spec, tmp_path)
    assert (tmp_path / "timeseries.csv").exists()
    artifacts = write_partial_run(fake_run(spec, 3), spec, tmp_path)
    assert not (tmp_path / "timeseries.csv").exists()
    assert artifacts.timeseries == tmp_path / "timeseries.partial.csv"
    summary = artifacts.read_summary()
    assert summary["status"] == "failed" and summary["partial"] is True
    nothing = write_partial_run(None, spec, tmp_path)
    assert nothing.timeseries is None and not (tmp_path / "timeseries.partial.csv").exists()


def test_data_files_are_readable_by_others(spec, tmp_path):
    artifacts = write_run_data(fake_run(spec), spec, tmp_path)
    for path in artifacts.paths:
        assert path.stat().st_mode & 0o777 == FILE_MODE, path
