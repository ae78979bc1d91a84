"""Timing helpers and the measurement record shared by all workloads."""

from __future__ import annotations

import resource
import statistics
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from typing import Any


@dataclass
class Measurement:
    """One tool on one workload: median wall time (s), compile time (s), error."""

    workload: str
    tool: str
    wall_s: float
    compile_s: float
    error: float
    extra: dict[str, Any] = field(default_factory=dict)

    def record(self) -> dict[str, Any]:
        data = asdict(self)
        data.update(data.pop("extra"))
        data["peak_rss_mb"] = peak_rss_mb()
        return data


def median_time(run: Callable[[], Any], repeats: int) -> tuple[float, Any]:
    """Median wall time of ``repeats`` calls of ``run`` and the last return value."""
    times, value = [], None
    for _ in range(max(repeats, 1)):
        started = time.perf_counter()
        value = run()
        times.append(time.perf_counter() - started)
    return statistics.median(times), value


def peak_rss_mb() -> float:
    """Peak resident memory of this process so far (MB)."""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
