"""The explorer's JSON API through Starlette's TestClient, with its real worker process.

The numbers are checked against the files ``bondlift simulate`` writes for the lift file
the API hands out (its "download lift file"), read back from disk: the same design
compiled afresh from that file and written by the command line's writer is the
reference here.
"""

from __future__ import annotations

import csv
import json
import math

import pytest
from starlette.testclient import TestClient

from bondlift.cli import main
from bondlift.explorer.app import create_app
from bondlift.explorer.session import ExplorerSession
from bondlift.explorer.worker import SimulationWorker
from bondlift.reporting.outputs import simulate_and_write
from bondlift.scissor.presets import load_preset
from bondlift.scissor.spec import load_lift

LABEL = "preset 'paper-2stage'"
DESIGN = {"link.length": "4.3 m", "scenario.duration": "3 s"}  # 3 s keeps the CLI run short


@pytest.fixture(scope="module")
def session():
    base = load_preset("paper-2stage")
    worker = SimulationWorker(base, time_limit=120.0)
    explorer = ExplorerSession(base, LABEL, worker)
    yield explorer
    explorer.close()


@pytest.fixture(scope="module")
def client(session):
    return TestClient(create_app(session), base_url="http://127.0.0.1")


def _csv_columns(path):
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    header, body = rows[0], rows[1:]
    return {name: [None if row[i] == "" else float(row[i]) for row in body]
            for i, name in enumerate(header)}


def _without_wall_time(summary):
    solver = {k: v for k, v in summary["solver"].items() if k != "wall_time"}
    return {**summary, "solver": solver}


def test_simulate_answers_the_numbers_of_bondlift_simulate(client, tmp_path):
    answer = client.post("/api/simulate", json={"overrides": DESIGN})
    assert answer.status_code == 200, answer.text
    body = answer.json()
    lift = client.get("/api/lift")  # the design just simulated, as its lift file
    assert lift.status_code == 200 and "length: 4.3" in lift.text
    path = tmp_path / "design.yaml"
    path.write_text(lift.text)
    out = tmp_path / "out"
    # what 'bondlift simulate design.yaml' does (lift_commands.run_and_write): a fresh
    # compile of the file, the same writer; only the figures and the report are skipped
    simulate_and_write(load_lift(path), out, figures=False)
    files = _csv_columns(out / "timeseries.csv")
    assert list(body["series"]) == list(files)  # same columns, same order
    for column, values in files.items():
        assert body["series"][column] == values, column  # exact: repr round-trips
    written = json.loads((out / "summary.json").read_text())
    assert _without_wall_time(body["summary"]) == _without_wall_time(written)
    assert body["warnings"] == written["warnings"]
    assert body["rows"] == {"total": len(files["time"]), "sent": len(files["time"]),
                            "stride": 1, "extremes": False}


def test_thinned_series_are_rows_of_the_full_one(client):
    full = client.post("/api/simulate", json={"overrides": DESIGN}).json()
    thin = client.post("/api/simulate", json={"overrides": DESIGN, "max_points": 50}).json()
    stride = thin["rows"]["stride"]
    assert thin["rows"]["sent"] <= 51 and stride > 1
    for column, values in thin["series"].items():
        assert values[:-1] == full["series"][column][::stride][:len(values) - 1], column
        assert values[-1] == full["series"][column][-1]


def test_extremes_rows_and_fewer_columns_are_the_full_series_values(client):
    full = client.post("/api/simulate", json={"overrides": DESIGN}).json()
    thin = client.post("/api/simulate", json={"overrides": DESIGN, "max_points": 60,
                                              "extremes": True}).json()
    assert thin["rows"]["extremes"] is True and thin["rows"]["sent"] <= 60
    times = full["series"]["time"]
    rows = [times.index(t) for t in thin["series"]["time"]]
    assert rows == sorted(set(rows)) and rows[0] == 0 and rows[-1] == len(times) - 1
    for column, values in thin["series"].items():
        assert values == [full["series"][column][k] for k in rows], column  # unchanged
        finite = [v for v in full["series"][column] if v is not None]
        if finite:  # the extremes of the whole move are among the rows sent
            assert max(finite) in values and min(finite) in values, column
    few = client.post("/api/simulate", json={"overrides": DESIGN, "max_points": 60,
                                             "extremes": True, "columns": ["motor_current"]})
    body = few.json()  # the columns asked for (and time), their rows' values as before
    assert list(body["series"]) == ["time", "motor_current"] == list(body["columns"])
    rows = [times.index(t) for t in body["series"]["time"]]
    assert body["series"]["motor_current"] == [full["series"]["motor_current"][k]
                                               for k in rows]
    assert body["summary"] == thin["summary"]
    unknown = client.post("/api/simulate", json={"overrides": DESIGN, "columns": ["torque"]})
    assert unknown.status_code == 400 and unknown.json()["error"].startswith(
        "columns: no column 'torque' in this lift's series; its columns are time, ")
    bad = client.post("/api/simulate", json={"overrides": DESIGN, "extremes": "yes"})
    assert bad.status_code == 400 and bad.json()["error"] == \
        "extremes: must be true or false, got 'yes'"


def test_bad_value_is_400_with_the_command_lines_message_then_serving_goes_on(
        client, capsys):
    bad = client.post("/api/simulate", json={"overrides": {**DESIGN, "link.length": "-4 m"}})
    assert bad.status_code == 400
    # the command line's message for the same value (a study's --set)
    code = main(["sweep", "--preset", "paper-2stage", "--set", "link.length=-4 m", "--grid",
                 "platform.mass=500,600", "--quiet"])
    line = capsys.readouterr().err.strip()
    assert code == 2 and line == f"bondlift: error: {bad.json()['error']}"
    unknown = client.post("/api/simulate", json={"overrides": {"link.lenth": "4 m"}})
    assert unknown.status_code == 400
    assert "did you mean 'link.length'" in unknown.json()["error"]
    for body in (b"not json", b"[1, 2]", json.dumps({"overrides": [1]}).encode(),
                 json.dumps({"max_points": 1}).encode()):
        assert client.post("/api/simulate", content=body).status_code == 400
    assert client.post("/api/simulate", content=b" " * 70000).status_code == 413
    good = client.post("/api/simulate", json={"overrides": DESIGN, "max_points": 100})
    assert good.status_code == 200 and good.json()["summary"]["status"] == "complete"


def test_no_request_reaches_files_or_other_hosts(client, session):
    # the only routes: no path parameter names a file
    paths = sorted(route.path for route in client.app.routes)
    assert all("{" not in path for path in paths), paths
    assert client.get("/static/../pyproject.toml").status_code == 404
    assert client.get("/static/plotly.min.js").content.startswith(b"/**")
    other = TestClient(create_app(session), base_url="http://evil.example")
    assert other.get("/api/lift").status_code == 400  # TrustedHost: DNS rebinding refused


def test_controls_and_page_are_served(client):
    controls = client.get("/api/controls").json()
    assert controls["lift"] == "paper-2stage"
    assert any(c["key"] == "link.length" for c in controls["controls"])
    page = client.get("/")
    assert page.status_code == 200 and b"/static/plotly.min.js" in page.content
    assert b"https://" not in page.content  # nothing from the internet


def test_sizing_curve_peak_torque_against_link_length(client):
    answer = client.post("/api/sizing", json={"overrides": DESIGN, "lengths": [3.5, 4.3]})
    assert answer.status_code == 200, answer.text
    rows = answer.json()["rows"]
    assert [r["link_length"] for r in rows] == [3.5, 4.3]
    assert all(r["status"] in ("ok",) or r["status"].startswith("inadequate") for r in rows)
    single = client.post("/api/simulate", json={"overrides": DESIGN}).json()["summary"]
    # the sizing run of the design's own length is the design's run
    assert rows[1]["peak_motor_torque"] == pytest.approx(single["peak_motor_torque"],
                                                         rel=1e-9)
    # closed form: the torque that holds the lift still at either end of the move is a
    # lower bound of the peak of any move that starts and ends at rest there
    assert all(r["peak_motor_torque"] >= r["static_holding_torque"] for r in rows)
    assert client.post("/api/sizing", json={"lengths": [-1]}).status_code == 400


def test_a_runaway_run_is_stopped_by_the_time_limit_and_the_next_one_runs():
    base = load_preset("paper-2stage")
    worker = SimulationWorker(base, time_limit=120.0)
    explorer = ExplorerSession(base, LABEL, worker)
    try:
        client = TestClient(create_app(explorer), base_url="http://127.0.0.1")
        worker.time_limit = 1e-4  # no run of the lift finishes in 0.1 ms
        # a structure new to the worker: compiling it (and its first functions, by a
        # short move) is not counted, the run itself is (regression: every first design
        # of a new structure was stopped under load, the restart losing the cache)
        new = {"stages": 3, "scenario.duration": "1 s"}
        stopped = client.post("/api/simulate", json={"overrides": new})
        assert stopped.status_code == 408
        assert "explorer: the run took longer than the explorer's limit" in \
            stopped.json()["error"]
        assert worker.restarts == 1
        worker.time_limit = 120.0
        again = client.post("/api/simulate", json={"overrides": {"scenario.duration": "2 s"}})
        assert again.status_code == 200
        assert math.isclose(again.json()["series"]["time"][-1], 2.0)
    finally:
        explorer.close()


def test_a_drag_run_leaves_out_only_the_structural_envelopes(client):
    full = client.post("/api/simulate", json={"overrides": {**DESIGN, "link.mass": "47 kg"}})
    quick = client.post("/api/simulate", json={"overrides": {**DESIGN, "link.mass": "48 kg"},
                                               "structure": False})
    again = client.post("/api/simulate", json={"overrides": {**DESIGN, "link.mass": "48 kg"}})
    assert full.status_code == quick.status_code == again.status_code == 200
    quick_body, again_body = quick.json(), again.json()
    assert "structure" not in quick_body["summary"] and "structure" in again_body["summary"]
    assert quick_body["series"] == again_body["series"]
    # the complete run refines the drive quantities together with the pin resultants, so
    # its dense solution has more nodes: the same continuous-solution numbers to far
    # inside the dense tolerance (1e-4 relative), the same texts and flags exactly
    solver = ("solver",)  # wall times differ
    _assert_close({k: v for k, v in quick_body["summary"].items() if k not in solver},
                  {k: v for k, v in again_body["summary"].items()
                   if k not in (*solver, "structure")}, "summary")
    assert client.post("/api/simulate", json={"structure": "no"}).status_code == 400


def _assert_close(quick, complete, where: str, rel: float = 1e-7) -> None:
    """The same structure, texts and flags; numbers within ``rel`` of each other, the times
    of extremes within a microsecond."""
    if isinstance(complete, dict):
        assert isinstance(quick, dict) and quick.keys() == complete.keys(), where
        for key in complete:
            _assert_close(quick[key], complete[key], f"{where}.{key}", rel)
    elif isinstance(complete, list):
        assert isinstance(quick, list) and len(quick) == len(complete), where
        for i, (a, b) in enumerate(zip(quick, complete, strict=True)):
            _assert_close(a, b, f"{where}[{i}]", rel)
    elif isinstance(complete, float) and "time" in where.rsplit(".", 1)[-1]:
        # the time of a flat extreme is ill-conditioned: a microsecond (the grid: 10 ms)
        assert quick == pytest.approx(complete, abs=1e-6), where
    elif isinstance(complete, float):
        assert quick == pytest.approx(complete, rel=rel, abs=1e-12), where
    else:
        assert quick == complete, where


def test_explore_command_refuses_bad_arguments_in_one_line(capsys):
    assert main(["explore", "--preset", "paper2", "--no-browser"]) == 2
    assert "did you mean 'paper-2stage'" in capsys.readouterr().err
    assert main(["explore", "--preset", "paper-2stage", "--port", "70000",
                 "--no-browser"]) == 2
    assert capsys.readouterr().err.strip() == ("bondlift: error: --port: must be a TCP port "
                                               "from 1 to 65535, got 70000")
    assert main(["explore", "--preset", "paper-2stage", "--time-limit", "0",
                 "--no-browser"]) == 2
    assert "--time-limit" in capsys.readouterr().err
