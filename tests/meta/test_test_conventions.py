"""Meta-test: the tests follow their own conventions (CONTRIBUTING.md, "Enforced by
``make test``").

- No test measures how long something takes (``time.perf_counter``, ``process_time``,
  ``timeit``): timings belong in ``benchmarks/``. ``time.monotonic`` stays allowed, for
  deadlines that keep a test from hanging.
- A Hypothesis test draws its cases from strategies, not from a seed that then drives
  ``random`` or numpy's generators: only drawn structure shrinks.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parents[1]
FILES = sorted(p for p in TESTS.rglob("*.py") if p.parent != Path(__file__).parent)
TIMERS = {"perf_counter", "perf_counter_ns", "process_time", "process_time_ns", "timeit"}
SEEDED = {"Random", "seed", "default_rng", "RandomState", "randoms"}


def names_used(tree: ast.AST) -> set[str]:
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Attribute):
            found.add(node.attr)
        elif isinstance(node, ast.Name):
            found.add(node.id)
        elif isinstance(node, ast.ImportFrom | ast.Import):
            found |= {alias.name.split(".")[-1] for alias in node.names}
            if isinstance(node, ast.ImportFrom) and node.module:
                found.add(node.module.split(".")[0])
            else:
                found |= {alias.name.split(".")[0] for alias in node.names}
    return found


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(TESTS)))
def test_no_test_times_itself(path):
    used = names_used(ast.parse(path.read_text(encoding="utf-8")))
    assert not used & TIMERS, f"{path.name} measures time ({', '.join(used & TIMERS)}): " \
        "put timings in benchmarks/"


@pytest.mark.parametrize("path", FILES, ids=lambda p: str(p.relative_to(TESTS)))
def test_hypothesis_tests_draw_structure_not_seeds(path):
    used = names_used(ast.parse(path.read_text(encoding="utf-8")))
    if "hypothesis" not in used:
        return
    seeded = used & SEEDED | ({"random"} & used)
    assert not seeded, f"{path.name} uses Hypothesis and {', '.join(sorted(seeded))}: draw " \
        "the case with strategies so that failures shrink"


def test_the_checks_catch_what_they_should():
    timed = ast.parse("import time\nstart = time.perf_counter()\nassert time.perf_counter()"
                      " - start < 1\n")
    seeded = ast.parse("import random\nfrom hypothesis import given\n"
                       "rng = random.Random(draw(st.integers()))\n")
    assert names_used(timed) & TIMERS == {"perf_counter"}
    assert "hypothesis" in names_used(seeded) and "Random" in names_used(seeded)
