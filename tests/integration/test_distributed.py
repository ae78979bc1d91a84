"""Studies on a Dask scheduler and worker started as their own processes (issue 14).

The way a cluster is used: ``dask scheduler`` and ``dask worker ADDRESS`` in processes of
their own, on loopback, and ``bondlift size --scheduler tcp://...``. The designs must be
the local pool's, number for number.
"""

import shutil
import socket
import subprocess
import sys
import time
from pathlib import Path

import pytest

from bondlift.cli import main

DASK = Path(sys.executable).with_name("dask")
pytestmark = pytest.mark.skipif(not DASK.exists() and shutil.which("dask") is None,
                                reason="the dask command line is not installed")


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture(scope="module")
def scheduler(tmp_path_factory):
    command = str(DASK) if DASK.exists() else "dask"
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = tmp_path_factory.mktemp("dask")
    files = [open(logs / "scheduler.log", "w"), open(logs / "worker.log", "w")]  # noqa: SIM115
    processes = [subprocess.Popen([command, "scheduler", "--host", "127.0.0.1", "--port",
                                   str(port), "--no-dashboard"],
                                  stdout=files[0], stderr=subprocess.STDOUT)]
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:  # wait until it listens
        with socket.socket() as probe:
            if probe.connect_ex(("127.0.0.1", port)) == 0:
                break
        time.sleep(0.2)
    processes.append(subprocess.Popen([command, "worker", address, "--nworkers", "1",
                                       "--nthreads", "1", "--no-dashboard"],
                                      stdout=files[1], stderr=subprocess.STDOUT))
    yield address
    for process in reversed(processes):
        process.terminate()
        try:
            process.wait(timeout=20)
        except subprocess.TimeoutExpired:
            process.kill()
    for file in files:
        file.close()


def test_a_study_on_a_scheduler_started_by_hand_gives_the_local_numbers(scheduler, tmp_path):
    arguments = ["size", "--preset", "paper-2stage", "--vary", "link_length=3.5:4.5:3",
                 "--quiet"]
    assert main([*arguments, "--scheduler", scheduler, "--out", str(tmp_path / "dask")]) == 0
    assert main([*arguments, "--workers", "1", "--out", str(tmp_path / "local")]) == 0
    distributed = (tmp_path / "dask" / "designs.csv").read_text().splitlines()
    local = (tmp_path / "local" / "designs.csv").read_text().splitlines()
    assert len(distributed) == 4
    assert distributed == local  # every metric to the last digit, and the statuses


@pytest.mark.parametrize("address, match", [
    ("tcp://127.0.0.1:notaport", "not a scheduler address"),
    ("127.0.0.1:8786", "not a scheduler address"),
])
def test_a_bad_scheduler_address_is_one_line(address, match, tmp_path, capsys):
    code = main(["size", "--preset", "paper-2stage", "--vary", "link_length=3.5:4.5:2",
                 "--scheduler", address, "--out", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1
