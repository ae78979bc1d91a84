"""A design study: many designs of one lift, run where the executor says, kept in a store.

:func:`run_study` takes the designs that are not yet in the store, runs them on the
executor (a local pool or a Dask cluster), records each finished design at once, and
writes the tables (``designs.csv`` and ``designs.parquet``) from the store at the end.
Started again with the same designs it computes only what is missing.
"""

from __future__ import annotations

import csv
import json
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from bondlift.io.files import atomic_write
from bondlift.scissor.spec import LiftSpec
from bondlift.scissor.studies.designs import Design, design_key
from bondlift.scissor.studies.evaluate import (
    HYDRAULIC_SIZE_METRICS,
    SIZE_METRICS,
    SUMMARY_METRICS,
)
from bondlift.scissor.studies.store import MemoryStore, ResultStore

SWEEP_METRICS = (*SUMMARY_METRICS, "peak_power", "time_to_target", "peak_motor_voltage",
                 "itae")
"""The metric columns of ``bondlift sweep`` (every summary metric, SI)."""


@dataclass(frozen=True)
class Study:
    """Designs of one base lift and what each run is asked.

    Attributes
    ----------
    base
        The lift every design starts from.
    designs
        Overrides per design (``{key: value}``, keys as the user named them).
    task
        ``kind`` and limits (see :func:`~bondlift.scissor.studies.evaluate.judge`).
    columns
        Metric columns of the tables, after the varied keys and before ``status``.
    """

    base: LiftSpec
    designs: Sequence[Design]
    task: Mapping[str, Any] = field(default_factory=lambda: {"kind": "sweep"})
    columns: Sequence[str] = SWEEP_METRICS

    @property
    def keys(self) -> list[str]:
        """The design keys, in design order (duplicates of a design share one key)."""
        return [design_key(self.base, design, self.task) for design in self.designs]

    @property
    def varied(self) -> list[str]:
        """The varied lift-file keys, in the order they were given."""
        names: list[str] = []
        for design in self.designs:
            names += [k for k in design if k not in names]
        return names


def size_study(base: LiftSpec, designs: Sequence[Design], **limits: float | None) -> Study:
    """A motor-sizing study: the :data:`SIZE_METRICS` columns and the motor's verdict.

    Parameters
    ----------
    base
        The lift.
    designs
        Its designs (overrides).
    **limits
        The motor's limits (see :func:`~bondlift.scissor.studies.evaluate.judge`).

    Returns
    -------
    Study
    """
    task = {"kind": "size", **{k: v for k, v in limits.items() if v is not None}}
    if base.drive.type == "hydraulic":
        # a cylinder is sized by its pressure: the relief valve's setting unless given
        assert base.drive.pump is not None
        task.setdefault("max_pressure", base.drive.pump.relief_pressure)
        return Study(base, list(designs), task, HYDRAULIC_SIZE_METRICS)
    return Study(base, list(designs), task, SIZE_METRICS)


@dataclass
class StudyOutcome:
    """Rows of every design of a study, in design order, and what this run did."""

    study: Study
    rows: list[dict]
    computed: int
    reused: int
    seconds: float

    @property
    def failed(self) -> int:
        return sum(1 for row in self.rows if str(row.get("status", "")).startswith("failed"))


ProgressCallback = Callable[[int, int], None]


def run_study(study: Study, folder: str | Path | None, executor,
              progress: ProgressCallback | None = None,
              manifest: Mapping[str, Any] | None = None) -> StudyOutcome:
    """Run the designs not yet in ``folder``'s store; write the tables there.

    Parameters
    ----------
    study
        The designs.
    folder
        Output folder with the result store; ``None`` keeps results in memory only.
    executor
        A :class:`~bondlift.scissor.studies.executors.LocalPool` or
        :class:`~bondlift.scissor.studies.executors.DaskCluster`.
    progress
        Called with (designs finished, designs in total) as designs finish.
    manifest
        Written to ``folder/study.json`` (with the designs and their keys) once the
        store is locked: what the study is, for people and tools.

    Returns
    -------
    StudyOutcome
    """
    started = time.perf_counter()
    keys = study.keys
    store = ResultStore(folder) if folder is not None else MemoryStore()
    try:
        if folder is not None and manifest is not None:
            record = {**manifest, "task": dict(study.task), "varied": study.varied,
                      "designs": [{"key": k, "design": d}
                                  for k, d in zip(keys, study.designs, strict=True)]}
            with atomic_write(Path(folder) / "study.json") as handle:
                json.dump(record, handle, indent=1, default=repr)
                handle.write("\n")
        pending: dict[str, tuple] = {}
        task = dict(study.task)  # one object: the executors batch designs sharing it
        for key, design in zip(keys, study.designs, strict=True):
            if key not in store.rows and key not in pending:
                pending[key] = (study.base, design, task)
        unique = len(set(keys))
        reused = unique - len(pending)
        done = reused
        if progress is not None:
            progress(done, unique)
        for key, row in executor.run(pending):
            if store.add(key, {"design": pending[key][1], **row}):
                done += 1
                if progress is not None:
                    progress(done, unique)
        rows = [store.rows[key] for key in keys]
    finally:
        store.close()
    outcome = StudyOutcome(study, rows, len(pending), reused, time.perf_counter() - started)
    if folder is not None:
        write_tables(outcome, Path(folder))
    return outcome


def table(outcome: StudyOutcome) -> tuple[list[str], list[list[Any]]]:
    """Header and rows of ``designs.csv``: varied keys, metrics, ``status``.

    Parameters
    ----------
    outcome
        A study's outcome.

    Returns
    -------
    tuple
    """
    study = outcome.study
    header = [*study.varied, *study.columns, "status"]
    rows = []
    for design, row in zip(study.designs, outcome.rows, strict=True):
        metrics = row.get("metrics") or {}
        rows.append([design.get(k) for k in study.varied]
                    + [metrics.get(c) for c in study.columns] + [row.get("status")])
    return header, rows


def write_tables(outcome: StudyOutcome, folder: Path) -> list[Path]:
    """Write ``designs.csv`` and ``designs.parquet`` atomically.

    Parameters
    ----------
    outcome
        A study's outcome.
    folder
        Where to write.

    Returns
    -------
    list of pathlib.Path
    """
    header, rows = table(outcome)
    csv_path = folder / "designs.csv"
    with atomic_write(csv_path, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in rows:
            writer.writerow(["" if v is None else repr(float(v)) if isinstance(v, int | float)
                             and not isinstance(v, bool) else v for v in row])
    paths = [csv_path]
    try:
        import pyarrow as pa
        import pyarrow.parquet as pq
    except ImportError:  # pragma: no cover - a dependency of bondlift
        return paths
    columns = {}
    for index, name in enumerate(header):
        values = [row[index] for row in rows]
        kind = pa.string() if name == "status" else pa.float64()
        columns[name] = pa.array([None if v is None else (str(v) if name == "status"
                                                           else float(v)) for v in values],
                                 type=kind)
    parquet_path = folder / "designs.parquet"
    with atomic_write(parquet_path, "wb") as handle:
        pq.write_table(pa.table(columns), handle)
    paths.append(parquet_path)
    return paths
