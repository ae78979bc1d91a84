"""Run the benchmarks side by side with the peers; print tables, write results.json.

Usage: ``python benchmarks/run.py [--repeats N] [--only WORKLOAD ...]`` (``make bench``).
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from benchmarks import (  # noqa: E402
    cli_startup,
    controllers,
    explorer_latency,
    hydraulic_raise,
    paper_scenario,
    passive_lift,
    scaling,
    stiff_chain,
    sweep_throughput,
)
from benchmarks.timing import peak_rss_mb  # noqa: E402

WORKLOADS = {
    passive_lift.WORKLOAD: passive_lift.measure,
    hydraulic_raise.WORKLOAD: hydraulic_raise.measure,
    paper_scenario.WORKLOAD: paper_scenario.measure,
    scaling.WORKLOAD: scaling.measure,
    stiff_chain.WORKLOAD: stiff_chain.measure,
    sweep_throughput.WORKLOAD: sweep_throughput.measure,
    controllers.WORKLOAD: controllers.measure,
    explorer_latency.WORKLOAD: explorer_latency.measure,
    cli_startup.WORKLOAD: cli_startup.measure,
}


def table(measurements) -> str:
    base = measurements[0]
    lines = [f"== {base.workload} ==",
             f"{'tool':52s} {'wall (s)':>10s} {'compile (s)':>12s} {'error':>10s} "
             f"{'x bondlift':>11s}"]
    for m in measurements:
        lines.append(f"{m.tool:52s} {m.wall_s:10.4f} {m.compile_s:12.3f} {m.error:10.2e} "
                     f"{m.wall_s / base.wall_s:11.2f}")
    return "\n".join(lines)


def run_isolated(name: str, repeats: int) -> tuple[list, list[dict], float]:
    """Run one workload in a fresh process: its own peak resident memory (MB)."""
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=1, mp_context=context) as pool:
        return pool.submit(_child, name, repeats).result()


def _child(name: str, repeats: int) -> tuple[list, list[dict], float]:
    measurements = WORKLOADS[name](repeats)
    records = [m.record() for m in measurements]
    return measurements, records, peak_rss_mb()


def _previous(path: Path) -> list[dict]:
    try:
        return list(json.loads(path.read_text()))
    except (OSError, ValueError):
        return []


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--repeats", type=int, default=7)
    parser.add_argument("--only", nargs="*", choices=sorted(WORKLOADS))
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results.json")
    arguments = parser.parse_args()
    chosen = arguments.only or list(WORKLOADS)
    # a partial run (--only) replaces its workloads' rows and keeps the others
    records = [r for r in _previous(arguments.out) if r.get("workload") not in chosen]
    for name in chosen:
        measurements, rows, peak = run_isolated(name, arguments.repeats)
        print(table(measurements), flush=True)
        print(f"peak resident memory of the workload's process: {peak:.0f} MB", flush=True)
        records += rows
    temporary = arguments.out.with_suffix(".json.part")
    temporary.write_text(json.dumps(records, indent=2) + "\n")
    os.replace(temporary, arguments.out)
    print(f"wrote {arguments.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
