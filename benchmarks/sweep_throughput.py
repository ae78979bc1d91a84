"""Workload: sweep throughput, a 200-design link-length sweep of the paper scenario.

Designs per second (30 s closed-loop move each, exact formulation) with 1 and 2 local
worker processes and with a ``distributed.LocalCluster`` of 1 and 2 workers, timed after
every worker has compiled the lift once (:func:`bondlift.scissor.studies.throughput`).
``wall_s`` is the time per design (1 / designs per second); the error column is unused.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from benchmarks.timing import Measurement
from bondlift.scissor.presets import load_preset
from bondlift.scissor.studies import throughput

WORKLOAD = "sweep_throughput"
DESIGNS = 200


def measure(repeats: int = 1) -> list[Measurement]:
    """Local pool then LocalCluster, 1 and 2 workers (``repeats`` is not used)."""
    from distributed import Client, LocalCluster

    spec = load_preset("paper-2stage")
    spec = replace(spec, scenario=replace(spec.scenario, formulation="exact"))
    designs = [{"link_length": float(length)} for length in np.linspace(3.8, 4.6, DESIGNS)]
    measurements = []
    for workers in (1, 2):
        rate = throughput(spec, designs, workers)
        measurements.append(Measurement(WORKLOAD, f"local pool, {workers} worker(s)", 1 / rate,
                                        0.0, float("nan"), {"designs_per_s": rate}))
    for workers in (1, 2):
        with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                          dashboard_address=None) as cluster, Client(cluster) as client:
            rate = throughput(spec, designs, scheduler=client)
        measurements.append(Measurement(WORKLOAD, f"Dask LocalCluster, {workers} worker(s)",
                                        1 / rate, 0.0, float("nan"), {"designs_per_s": rate}))
    return measurements
