"""Studies on a Dask scheduler and worker started as their own processes (issue 14).

The way a cluster is used: ``dask scheduler`` and ``dask worker ADDRESS`` in processes of
their own, on loopback, and ``bondlift size --scheduler tcp://...``. The designs must be
the local pool's, number for number; a worker killed in the middle of a study is
replaced (by its nanny) and the study completes with the same numbers; a scheduler that
goes away ends the study in one line, keeps the designs finished, and a run on a new
scheduler resumes from them.

The tests run in file order on one cluster (the last one stops its scheduler); every
process is started in a session of its own and killed by its process group at the end.
"""

import contextlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

from bondlift.cli import main

DASK = Path(sys.executable).with_name("dask")
pytestmark = pytest.mark.skipif(not DASK.exists() and shutil.which("dask") is None,
                                reason="the dask command line is not installed")
STUDY = ["size", "--preset", "paper-2stage", "--vary", "link_length=3.5:4.5:3", "--quiet"]
TIMEOUT = 120  # s: a hung study fails the test instead of the suite


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


class Cluster:
    """A ``dask scheduler`` and one ``dask worker`` (with its nanny) on loopback."""

    def __init__(self, logs: Path) -> None:
        command = str(DASK) if DASK.exists() else "dask"
        port = free_port()
        self.address = f"tcp://127.0.0.1:{port}"
        logs.mkdir(parents=True, exist_ok=True)
        self.files = [open(logs / "scheduler.log", "a"), open(logs / "worker.log", "a")]  # noqa: SIM115
        self.processes: list[subprocess.Popen] = []
        try:
            self.scheduler = self._start([command, "scheduler", "--host", "127.0.0.1",
                                          "--port", str(port), "--no-dashboard"], self.files[0])
            deadline = time.monotonic() + 60
            while time.monotonic() < deadline:  # wait until it listens
                with socket.socket() as probe:
                    if probe.connect_ex(("127.0.0.1", port)) == 0:
                        break
                time.sleep(0.2)
            self.nanny = self._start([command, "worker", self.address, "--nworkers", "1",
                                      "--nthreads", "1", "--no-dashboard"], self.files[1])
        except BaseException:
            self.stop()
            raise

    def _start(self, command: list[str], log) -> subprocess.Popen:
        process = subprocess.Popen(command, stdout=log, stderr=subprocess.STDOUT,
                                   start_new_session=True)
        self.processes.append(process)
        return process

    def worker_processes(self) -> list[psutil.Process]:
        """The worker processes the nanny runs (not the nanny itself)."""
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:
            children = psutil.Process(self.nanny.pid).children(recursive=True)
            if children:
                return children
            time.sleep(0.2)
        raise AssertionError("the dask worker did not start")

    def stop(self) -> None:
        for process in reversed(self.processes):
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)  # the process and what it started
            process.wait(timeout=20)
        for file in self.files:
            file.close()


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    running = Cluster(tmp_path_factory.mktemp("dask"))
    try:
        yield running
    finally:
        running.stop()


@pytest.fixture(scope="module")
def local_table(tmp_path_factory):
    """``designs.csv`` of the study on the local pool: the numbers to match."""
    out = tmp_path_factory.mktemp("local")
    assert main([*STUDY, "--workers", "1", "--out", str(out)]) == 0
    return (out / "designs.csv").read_text().splitlines()


def rows_in(out: Path) -> list[dict]:
    store = out / "results.jsonl"
    if not store.exists():
        return []
    return [json.loads(line) for line in store.read_text().splitlines() if line.strip()]


def run_in_background(arguments: list[str]) -> tuple[threading.Thread, dict]:
    outcome: dict = {}

    def run() -> None:
        outcome["code"] = main(arguments)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread, outcome


def wait_for_rows(out: Path, count: int, thread: threading.Thread) -> None:
    deadline = time.monotonic() + TIMEOUT
    while len(rows_in(out)) < count:
        assert thread.is_alive() or len(rows_in(out)) >= count, "the study ended early"
        assert time.monotonic() < deadline, "no design finished in time"
        time.sleep(0.05)


def test_a_study_on_a_scheduler_started_by_hand_gives_the_local_numbers(cluster, local_table,
                                                                       tmp_path):
    assert main([*STUDY, "--scheduler", cluster.address, "--out", str(tmp_path)]) == 0
    distributed = (tmp_path / "designs.csv").read_text().splitlines()
    assert len(distributed) == 4
    assert distributed == local_table  # every metric to the last digit, and the statuses


def test_a_worker_killed_in_the_middle_of_a_study_loses_no_design(cluster, local_table,
                                                                 tmp_path):
    thread, outcome = run_in_background([*STUDY, "--scheduler", cluster.address,
                                         "--out", str(tmp_path)])
    wait_for_rows(tmp_path, 1, thread)
    killed = cluster.worker_processes()
    for worker in killed:  # mid-study: the next design is running
        worker.kill()
    thread.join(TIMEOUT)
    assert not thread.is_alive() and outcome["code"] == 0
    assert not {w.pid for w in killed} & {w.pid for w in cluster.worker_processes()}
    rows = rows_in(tmp_path)
    assert len(rows) == 3 and all(row["status"] == "ok" for row in rows)
    assert (tmp_path / "designs.csv").read_text().splitlines() == local_table


def test_a_scheduler_that_goes_away_keeps_the_finished_designs_and_a_rerun_resumes(
        cluster, local_table, tmp_path, capsys):
    thread, outcome = run_in_background([*STUDY, "--scheduler", cluster.address,
                                         "--out", str(tmp_path)])
    wait_for_rows(tmp_path, 1, thread)
    os.killpg(cluster.scheduler.pid, signal.SIGKILL)
    thread.join(TIMEOUT)
    assert not thread.is_alive()
    err = capsys.readouterr().err.strip()
    assert outcome["code"] == 2 and len(err.splitlines()) == 1
    assert "Dask cluster failed" in err and "run the same command to resume" in err
    kept = rows_in(tmp_path)
    assert kept and all(row["status"] == "ok" for row in kept)  # none recorded as failed

    again = Cluster(tmp_path / "logs")
    try:
        assert main([*STUDY, "--scheduler", again.address, "--out", str(tmp_path)]) == 0
    finally:
        again.stop()
    assert len(rows_in(tmp_path)) == 3
    assert (tmp_path / "designs.csv").read_text().splitlines() == local_table


@pytest.mark.parametrize("address, match", [
    ("tcp://127.0.0.1:notaport", "not a scheduler address"),
    ("127.0.0.1:8786", "not a scheduler address"),
])
def test_a_bad_scheduler_address_is_one_line(address, match, tmp_path, capsys):
    code = main(["size", "--preset", "paper-2stage", "--vary", "link_length=3.5:4.5:2",
                 "--scheduler", address, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1


def test_a_row_recording_a_lost_cluster_is_run_again(tmp_path):
    # stores written before 0e77fc7 hold designs "failed" because the scheduler went away
    from bondlift.scissor.studies.store import ResultStore

    rows = [{"key": "a", "design": {"link_length": 3.5}, "metrics": {"x": 1.0},
             "status": "ok"},
            {"key": "b", "design": {"link_length": 4.0}, "metrics": {},
             "status": "failed: FutureCancelledError: bondlift-designs-b cancelled for "
                       "reason: scheduler-connection-lost."},
            {"key": "c", "design": {"link_length": 4.5}, "metrics": {},
             "status": "failed: the worker process died 3 times while running this design"}]
    (tmp_path / "results.jsonl").write_text("".join(json.dumps(r) + "\n" for r in rows))
    store = ResultStore(tmp_path)
    try:
        assert sorted(store.rows) == ["a", "c"]  # b is no result: it runs again
        assert store.add("b", {"design": {"link_length": 4.0}, "metrics": {"x": 2.0},
                               "status": "ok"})
    finally:
        store.close()
    again = ResultStore(tmp_path)
    try:
        assert again.rows["b"]["status"] == "ok" and len(again) == 3
    finally:
        again.close()
