"""A long fuzzing run of the parsers: the hostile-input properties with many examples.

Usage: ``python benchmarks/fuzz.py [--minutes M] [--examples N]`` (``make fuzz``, with
``FUZZ_MINUTES``). Runs the Hypothesis properties of ``tests/hostile/test_hostile_parsers.py``
(netlists, lift files, expressions, quantities, YAML floods) and
``tests/hostile/test_hostile_options.py`` (command-line values) in rounds of ``N`` examples
each until ``M`` minutes are over; every round draws new inputs, and an accepted netlist
is also derived, compiled and run for a moment. Prints each failure (the falsifying
example and the exception) and a summary; exits 1 if any property failed.

Nothing is written to the working tree: no Hypothesis database, no pytest cache.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGETS = [ROOT / "tests" / "hostile" / name
           for name in ("test_hostile_parsers.py", "test_hostile_options.py")]


def one_round(examples: int, timeout: float) -> tuple[bool, str, float]:
    """One pytest run of the properties; (passed, its output, seconds)."""
    environment = {**os.environ, "BONDLIFT_FUZZ_EXAMPLES": str(examples),
                   "BONDLIFT_JIT": os.environ.get("BONDLIFT_JIT", "0")}
    started = time.perf_counter()
    try:
        finished = subprocess.run(
            [sys.executable, "-m", "pytest", *map(str, TARGETS), "-q", "-p", "no:cacheprovider",
             "-W", "ignore", "-x", "--tb=short"],
            capture_output=True, text=True, timeout=timeout, env=environment, cwd=ROOT)
    except subprocess.TimeoutExpired as exc:
        output = (exc.stdout or b"").decode() if isinstance(exc.stdout, bytes) else \
            (exc.stdout or "")
        return False, f"round timed out after {timeout:.0f} s (a hang?)\n{output[-3000:]}", \
            time.perf_counter() - started
    return finished.returncode == 0, finished.stdout + finished.stderr, \
        time.perf_counter() - started


def failure_summary(output: str) -> str:
    """The lines that say what failed: the test, the exception, the falsifying example."""
    keep = [line for line in output.splitlines()
            if re.match(r"(FAILED|E  |Falsifying|    \w+=)", line)]
    return "\n".join(keep[:60]) or output[-3000:]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--minutes", type=float,
                        default=float(os.environ.get("FUZZ_MINUTES") or 5))
    parser.add_argument("--examples", type=int, default=300,
                        help="examples per property and round (default 300)")
    arguments = parser.parse_args()
    deadline = time.perf_counter() + 60 * arguments.minutes
    rounds, failures, longest = 0, [], 0.0
    while time.perf_counter() < deadline:
        # a round's inputs are drawn afresh, so its time varies (33 to 155 s seen at 300
        # examples): a hang is a round past twice the longest yet, not one past the end
        left = max(60.0, 2 * longest, deadline - time.perf_counter() + 120)
        passed, output, seconds = one_round(arguments.examples, left)
        longest = max(longest, seconds)
        rounds += 1
        print(f"round {rounds}: {arguments.examples} examples per property, "
              f"{'passed' if passed else 'FAILED'} in {seconds:.1f} s", flush=True)
        if not passed:
            summary = failure_summary(output)
            failures.append(summary)
            print(summary, flush=True)
    properties = sum(len(re.findall(r"^@given", target.read_text(), re.MULTILINE))
                     for target in TARGETS)
    print(f"fuzz: {rounds} rounds of {arguments.examples} examples x {properties} "
          f"properties in {arguments.minutes:g} min; {len(failures)} failing round(s)")
    return 1 if failures else 0


if __name__ == "__main__":
    raise SystemExit(main())
