"""Design studies of the lift: motor sizing, parameter sweeps, PID tuning, at scale.

The lift is derived and compiled once per structure in each worker; every design
only changes the compiled model's parameters
(:func:`~bondlift.scissor.simulation.design_parameters`) and runs with the same code
as ``bondlift simulate``. Designs run on a local process pool (every core by default)
or, unchanged, on a Dask distributed cluster; finished designs go to an append-only
result store at once, so an interrupted study resumes where it stopped.

Modules: :mod:`~.designs` (grids, Latin hypercube samples, design keys),
:mod:`~.evaluate` (one design on a worker), :mod:`~.executors` (local pool, Dask),
:mod:`~.store` (the result store), :mod:`~.study` (running a study, its tables),
:mod:`~.tuning` (PID gains by optimisation), :mod:`~.figures` (plots).
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from bondlift.scissor.spec import LiftSpec
from bondlift.scissor.studies.designs import (
    Axis,
    grid_designs,
    parse_grid,
    parse_range,
    sample_designs,
)
from bondlift.scissor.studies.evaluate import SIZE_METRICS, evaluate
from bondlift.scissor.studies.executors import DaskCluster, LocalPool, open_executor
from bondlift.scissor.studies.store import ResultStore
from bondlift.scissor.studies.study import (
    SWEEP_METRICS,
    Study,
    StudyOutcome,
    run_study,
    size_study,
)
from bondlift.scissor.studies.tuning import TuningOutcome, tune

__all__ = ["Axis", "DaskCluster", "LocalPool", "ResultStore", "SIZE_METRICS",
           "SWEEP_METRICS", "Study", "StudyOutcome", "TuningOutcome", "evaluate",
           "grid_designs", "open_executor", "parse_grid", "parse_range", "run_study",
           "sample_designs", "size_study", "throughput", "tune"]


def platform_mass_designs(spec: LiftSpec, count: int, spread: float = 0.2) -> list[dict]:
    """``count`` designs of ``spec`` with the platform mass within +-``spread`` of its own.

    Parameters
    ----------
    spec
        The lift.
    count
        Number of designs.
    spread
        Relative spread of the platform mass (-).

    Returns
    -------
    list of dict
    """
    masses = spec.platform.mass * np.linspace(1 - spread, 1 + spread, count)
    return [{"platform.mass": float(m)} for m in masses]


def throughput(spec: LiftSpec, designs: int | Sequence[Mapping[str, float]],
               workers: int | None = None, scheduler: Any = None) -> float:
    """Designs per second of a study of ``spec`` (for the benchmarks).

    Parameters
    ----------
    spec
        The lift (its scenario is each design's run).
    designs
        The designs' overrides, or a count of designs varying the platform mass by up to
        20 % (:func:`platform_mass_designs`).
    workers
        Local worker processes (default: every core); ignored with ``scheduler``.
    scheduler
        ``tcp://HOST:PORT`` of a Dask scheduler, or a ``distributed.Client``; ``None``
        for the local pool.

    Returns
    -------
    float
        Designs finished per second of wall time, timed after every worker has compiled
        the lift (start-up and the one compile per worker are excluded); results are
        kept in memory, not written.
    """
    chosen = platform_mass_designs(spec, designs) if isinstance(designs, int) else \
        [dict(d) for d in designs]
    study = Study(spec, chosen, {"kind": "sweep"}, ())
    with open_executor(workers, scheduler) as executor:
        executor.warm(spec)
        started = time.perf_counter()
        outcome = run_study(study, None, executor)
        elapsed = time.perf_counter() - started
    return len(outcome.rows) / elapsed
