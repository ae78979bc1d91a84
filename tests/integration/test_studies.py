"""Design studies end to end: sizing against single runs and the statics, resume after
kill -9, the local pool against a real Dask LocalCluster, tuning on the paper scenario."""

import csv
import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pyarrow.parquet as pq
import pytest
from lift_cases import motor_lift_text

from bondlift.cli import main
from bondlift.scissor.geometry import angle_at_height, static_slider_force
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import design_of, motor_drive_of
from bondlift.scissor.spec import load_lift, save_lift, with_overrides
from bondlift.scissor.studies import LocalPool, throughput, tune
from bondlift.scissor.studies.study import SWEEP_METRICS

LIFT = motor_lift_text("study-2stage", "12 s")
SIZE_HEADER = ["link_length", "platform.mass", "peak_motor_torque", "rms_motor_torque",
               "peak_motor_current", "peak_power", "time_to_target", "peak_platform_speed",
               "status"]


def read_csv(path):
    with open(path) as handle:
        return list(csv.DictReader(handle))


@pytest.fixture(scope="module")
def lift_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("study") / "lift.yaml"
    path.write_text(LIFT)
    return path


@pytest.fixture(scope="module")
def sized(lift_file, tmp_path_factory):
    out = tmp_path_factory.mktemp("size") / "out"
    assert main(["size", str(lift_file), "--vary", "link_length=2.6,3.5,4.5",
                 "--vary", "platform.mass=400,700", "--rated-torque", "3", "--out", str(out),
                 "--workers", "2", "--quiet"]) == 0
    return out


def test_size_writes_one_row_per_design_with_the_documented_columns(sized):
    with open(sized / "designs.csv") as handle:
        assert next(csv.reader(handle)) == SIZE_HEADER
    rows = read_csv(sized / "designs.csv")
    assert len(rows) == 6
    statuses = {(float(r["link_length"]), float(r["platform.mass"])): r["status"] for r in rows}
    # 2 x 2.6 m cannot reach 5.3 m: recorded with the reason, and the study went on
    assert statuses[(2.6, 400.0)].startswith("failed: ") and "5.2 m" in statuses[(2.6, 400.0)]
    assert statuses[(4.5, 400.0)] == "ok"
    assert statuses[(4.5, 700.0)].startswith("inadequate: RMS torque")
    table = pq.read_table(sized / "designs.parquet").to_pydict()
    assert list(table) == SIZE_HEADER
    assert [r["status"] for r in rows] == table["status"]
    assert table["peak_motor_torque"][5] == float(rows[5]["peak_motor_torque"])
    assert (sized / "torque_vs_link_length.png").stat().st_size > 5000
    assert (sized / "torque_vs_link_length.svg").exists()
    lines = (sized / "results.jsonl").read_text().splitlines()
    assert len(lines) == 6 and len({json.loads(line)["key"] for line in lines}) == 6


def test_sizing_numbers_are_those_of_single_simulate_runs(sized, lift_file, tmp_path):
    rows = read_csv(sized / "designs.csv")
    names = {"peak_motor_torque": "peak_motor_torque", "rms_motor_torque": "rms_motor_torque",
             "peak_motor_current": "peak_motor_current", "peak_power": "peak_electrical_power",
             "time_to_target": "settling_time_2pct",
             "peak_platform_speed": "peak_platform_speed"}
    for row in (rows[3], rows[4]):  # 3.5 m / 700 kg and 4.5 m / 400 kg
        spec = with_overrides(load_lift(lift_file), {"link_length": row["link_length"],
                                                     "platform.mass": row["platform.mass"]})
        single = tmp_path / f"{row['link_length']}-{row['platform.mass']}"
        save_lift(spec, single.with_suffix(".yaml"))
        assert main(["simulate", str(single.with_suffix(".yaml")), "--out", str(single),
                     "--quiet", "--no-animation"]) == 0
        summary = json.loads((single / "summary.json").read_text())
        for column, key in names.items():
            # a study keeps the summary only, so its dense solution refines the drive
            # quantities alone; simulate's refines them with the pin resultants (more
            # nodes): the same continuous-solution numbers inside a tenth of the dense
            # tolerance (1e-4; the RMS torque differs most, 2.1e-6), a time to target
            # within a microsecond
            expected = summary[key]
            if expected is None:
                assert row[column] == ""
            elif column == "time_to_target":
                assert float(row[column]) == pytest.approx(expected, abs=1e-6)
            else:
                assert float(row[column]) == pytest.approx(expected, rel=1e-5), column


def test_peak_torque_is_at_least_the_static_holding_torque(sized):
    for row in read_csv(sized / "designs.csv"):
        if row["status"].startswith("failed"):
            continue
        spec = with_overrides(load_lift_text(), {"link_length": row["link_length"],
                                                 "platform.mass": row["platform.mass"]})
        design, drive = design_of(spec), motor_drive_of(spec)
        for height in (5.0, 5.3):
            theta = angle_at_height(height, 2, design.length)
            force = static_slider_force(theta, 2, design.platform_weight, design.links_weight)
            holding = abs(drive.holding_torque(force))
            assert float(row["peak_motor_torque"]) >= holding
            assert float(row["rms_motor_torque"]) >= 0.5 * holding


def load_lift_text():
    from bondlift.scissor.spec import parse_lift

    return parse_lift(LIFT)


SWEEP = ["sweep", "--grid", "platform.mass=350:750:{n}", "--workers", "1", "--quiet",
         "--metrics", "peak_motor_torque,rms_motor_torque,time_to_target"]


def sweep_command(lift_file, out, count):
    arguments = [a.format(n=count) for a in SWEEP]
    return [sys.executable, "-m", "bondlift", arguments[0], str(lift_file), *arguments[1:],
            "--out", str(out)]


def test_a_killed_study_resumes_without_losing_or_repeating_designs(lift_file, tmp_path):
    out, count = tmp_path / "out", 40
    results = out / "results.jsonl"
    process = subprocess.Popen(sweep_command(lift_file, out, count), start_new_session=True,
                               stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    try:
        while time.monotonic() < deadline and process.poll() is None:
            if results.exists() and results.read_bytes().count(b"\n") >= 4:
                break
            time.sleep(0.01)
        assert process.poll() is None, "the study finished before it could be killed"
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # kill -9 the study and its workers
        process.wait()
    before = results.read_bytes()
    finished = before[:before.rfind(b"\n") + 1].splitlines()
    assert 4 <= len(finished) < count
    again = subprocess.run(sweep_command(lift_file, out, count), capture_output=True,
                           text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert f"{count - len(finished)} computed, {len(finished)} from an earlier run" in \
        again.stdout
    lines = results.read_bytes().splitlines()
    assert lines[:len(finished)] == finished  # finished designs were not recomputed
    keys = [json.loads(line)["key"] for line in lines]
    assert len(keys) == len(set(keys)) == count
    rows = read_csv(out / "designs.csv")
    assert len(rows) == count and all(r["status"] == "ok" for r in rows)


def test_a_worker_killed_mid_study_is_replaced_and_no_design_is_lost(lift_file, tmp_path):
    import psutil

    out, count = tmp_path / "out", 30
    command = sweep_command(lift_file, out, count)
    command[command.index("--workers") + 1] = "2"
    process = subprocess.Popen(command, start_new_session=True, stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True)
    results = out / "results.jsonl"
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and process.poll() is None:
            if results.exists() and results.read_bytes().count(b"\n") >= 2:
                break
            time.sleep(0.01)
        workers = [c for c in psutil.Process(process.pid).children()
                   if "spawn_main" in " ".join(c.cmdline())]
        assert workers and process.poll() is None
        workers[0].kill()  # kill -9 one worker process mid-study
        stdout, stderr = process.communicate(timeout=300)
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)
    assert process.returncode == 0, stderr
    assert f"{count} computed" in stdout
    keys = [json.loads(line)["key"] for line in results.read_text().splitlines()]
    assert len(keys) == len(set(keys)) == count
    assert all(r["status"] == "ok" for r in read_csv(out / "designs.csv"))


def test_the_local_pool_and_a_dask_local_cluster_give_identical_results(lift_file,
                                                                        tmp_path):
    from distributed import Client, LocalCluster

    arguments = ["sweep", str(lift_file), "--samples", "4", "--vary", "link_length=3.8:4.6",
                 "--vary", "platform.mass=400:700", "--quiet"]
    assert main([*arguments, "--out", str(tmp_path / "pool"), "--workers", "2"]) == 0
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None, host="127.0.0.1") as cluster, \
            Client(cluster) as client:
        assert main([*arguments, "--out", str(tmp_path / "dask"), "--scheduler",
                     cluster.scheduler_address]) == 0
        from bondlift.scissor.studies.evaluate import compiled_structures

        workers = list(client.scheduler_info()["workers"])
        counts = [client.submit(compiled_structures, workers=[w], pure=False).result()
                  for w in workers]
        assert all(c <= 1 for c in counts) and sum(counts) >= 1  # compiled once per worker
        assert throughput(load_lift(lift_file), 2, scheduler=client) > 0
    pool = (tmp_path / "pool" / "designs.csv").read_text()
    assert pool == (tmp_path / "dask" / "designs.csv").read_text()
    header = pool.splitlines()[0].split(",")
    assert header == ["link_length", "platform.mass", *SWEEP_METRICS, "status"]


def test_tuning_improves_on_the_preset_gains_on_the_paper_scenario(tmp_path):
    spec = load_preset("paper-2stage")
    with LocalPool(2) as pool:
        outcome = tune(spec, pool, {"max_overshoot": 2.0}, samples=2, iterations=12,
                       folder=tmp_path / "tune")
    assert outcome.preset_gains == {"controller.kp": 400.0, "controller.ti": 5.0,
                                    "controller.td": 0.1}
    assert np.isfinite(outcome.preset_objective)
    assert outcome.tuned_objective < outcome.preset_objective
    assert outcome.tuned_row["metrics"]["overshoot"] <= 2.0
    # the CLI reports both gain sets from the same store (nothing is run twice)
    out = tmp_path / "tune"
    assert main(["tune", "--preset", "paper-2stage", "--samples", "2", "--iterations", "12",
                 "--workers", "1", "--out", str(out), "--quiet"]) == 0
    record = json.loads((out / "tuning.json").read_text())
    assert record["tuned"]["objective"] == outcome.tuned_objective
    assert record["improvement"] > 0
    assert (out / "step_response.png").stat().st_size > 5000
    assert (out / "step_response.svg").exists()
    report = (out / "report.html").read_text()
    assert "preset gains" in report and "tuned gains" in report
    tuned = load_lift(out / "tuned.yaml")
    assert tuned.controller.kp == outcome.tuned_gains["controller.kp"]


@pytest.mark.parametrize("arguments, fragment", [
    (["size", "--preset", "paper-2stage", "--vary", "link_lenght=3:5:3"],
     "did you mean 'link_length'"),
    (["size", "--preset", "paper-2stage", "--vary", "link_length=3:5"], "FROM:TO:N"),
    (["sweep", "--preset", "paper-2stage"], "--grid"),
    (["sweep", "--preset", "paper-2stage", "--samples", "3", "--grid", "link_length=3:4:2"],
     "not both"),
    (["sweep", "--preset", "paper-2stage", "--grid", "link_length=3:4:2", "--metrics",
      "peak_torque"], "unknown metric"),
])
def test_bad_study_input_is_one_line_and_exit_2(arguments, fragment, tmp_path, capsys):
    assert main([*arguments, "--out", str(tmp_path / "out"), "--quiet"]) == 2
    error = capsys.readouterr().err.strip().splitlines()
    assert len(error) == 1 and fragment in error[0]


def test_inverse_dynamics_sizing_follows_the_profile(tmp_path):
    from bondlift.cli import main

    out = tmp_path / "inverse"
    code = main(["size", "--preset", "paper-2stage", "--vary", "link_length=3.8:4.4:2",
                 "--profile", "scurve", "--max-speed", "0.1", "--inverse", "--out", str(out),
                 "--quiet", "--workers", "1"])
    assert code == 0
    import csv

    with open(out / "designs.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["status"] for r in rows] == ["ok", "ok"]
    for row in rows:
        # 1 m at 0.1 m/s, reaching full speed in 1 s: 11 s, peak speed exactly 0.1 m/s
        assert float(row["time_to_target"]) == pytest.approx(11.0, abs=0.02)
        assert float(row["peak_platform_speed"]) == pytest.approx(0.1, rel=1e-5)
    # longer links carry the same load at a worse lever: more torque
    assert float(rows[1]["peak_motor_torque"]) > float(rows[0]["peak_motor_torque"])
