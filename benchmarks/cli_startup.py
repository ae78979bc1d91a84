"""Workload: whole ``bondlift`` commands as a user runs them, start to exit (issue 18).

Rows: ``bondlift --help``, ``bondlift presets``, ``bondlift simulate --preset
paper-2stage --no-animation`` (figures as PNG), the same with ``--svg`` (every figure
also as SVG) and with the animation, each a fresh process
(``python -m bondlift``), with the native-code cache and the model store warm (one run
of each first, not counted); one row with the model store off (``BONDLIFT_MODEL_STORE=0``:
the lift built, derived and compiled by the command, the native code still cached).
The commands are run in turn, round after round, so that a change in the
machine's load shows in every row alike; ``wall_s`` is the median wall time of the
rounds, ``cpu_s`` the median processor time of the process (user + system, its helper
processes included). ``python -c pass`` is the interpreter's own start, the floor.

Issue 18's targets on the 2-core machine: --help and presets under 0.3 s, simulate
--no-animation under 1.5 s.
"""

from __future__ import annotations

import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from benchmarks.timing import Measurement

WORKLOAD = "cli_startup"
PRESET = "paper-2stage"
TARGETS = {"--help": 0.3, "presets": 0.3, "simulate --no-animation": 1.5}


def commands(folder: Path) -> dict[str, list[str]]:
    """Label -> argument vector of every row (outputs under ``folder``)."""
    python = [sys.executable]
    bondlift = [*python, "-m", "bondlift"]
    simulate = [*bondlift, "simulate", "--preset", PRESET, "--quiet"]
    return {
        "python -c pass (interpreter start)": [*python, "-c", "pass"],
        "bondlift --help": [*bondlift, "--help"],
        "bondlift presets": [*bondlift, "presets"],
        "bondlift simulate --no-animation": [*simulate, "--no-animation", "--out",
                                             str(folder / "still")],
        "bondlift simulate --no-animation --svg": [*simulate, "--no-animation", "--svg",
                                                   "--out", str(folder / "vector")],
        "bondlift simulate (with the animation)": [*simulate, "--out", str(folder / "gif")],
        # the lift built, derived and compiled in the command (native code still cached)
        "bondlift simulate --no-animation, model store off": [
            "env", "BONDLIFT_MODEL_STORE=0", *simulate, "--no-animation", "--out",
            str(folder / "cold")],
    }


def timed(argv: list[str]) -> tuple[float, float]:
    """Wall time and processor time (user + system, children included) of one run (s)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    started = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                          check=False, env={**os.environ, "PYTHONWARNINGS": "ignore"})
    wall = time.perf_counter() - started
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise RuntimeError(f"{' '.join(argv)} failed: {done.stderr.decode()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu


def measure(repeats: int = 5) -> list[Measurement]:
    """Every command ``repeats`` times, in turn; ``bondlift --help`` is the ratio base."""
    with tempfile.TemporaryDirectory(prefix="bondlift-cli-") as folder:
        rows = commands(Path(folder))
        for argv in rows.values():  # warm-up: native-code cache, page cache
            timed(argv)
        walls: dict[str, list[float]] = {label: [] for label in rows}
        cpus: dict[str, list[float]] = {label: [] for label in rows}
        for _ in range(max(repeats, 1)):
            for label, argv in rows.items():
                wall, cpu = timed(argv)
                walls[label].append(wall)
                cpus[label].append(cpu)
    load = os.getloadavg()[0]
    order = [label for label in rows if label.startswith("bondlift --help")]
    order += [label for label in rows if label not in order]
    measurements = []
    for label in order:
        target = next((t for key, t in TARGETS.items() if label == f"bondlift {key}"), None)
        measurements.append(Measurement(
            WORKLOAD, label, statistics.median(walls[label]), 0.0, 0.0,  # no error: a command
            {"cpu_s": statistics.median(cpus[label]), "wall_min_s": min(walls[label]),
             "wall_max_s": max(walls[label]), "target_s": target, "runs": len(walls[label]),
             "load_average_1min": load, "cores": os.cpu_count()}))
    return measurements


if __name__ == "__main__":
    for row in measure(int(sys.argv[1]) if len(sys.argv) > 1 else 5):
        print(f"{row.tool:44s} wall {row.wall_s:7.3f} s  cpu {row.extra['cpu_s']:7.3f} s  "
              f"(min {row.extra['wall_min_s']:.3f}, max {row.extra['wall_max_s']:.3f}; "
              f"target {row.extra['target_s']}; load {row.extra['load_average_1min']:.1f})")
