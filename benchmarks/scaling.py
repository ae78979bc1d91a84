"""Workload: scaling with the number of stages, n = 1, 2, 3, 5, 10.

For each n and formulation: model build + derive + compile time (``compile_s``) and the
simulation time (``wall_s``) of a 10 s closed-loop move from 0.625 n L to 0.75 n L with
the paper-2stage drive and gains. The table's error column is the height difference to
the reduced closed-loop model (rtol 1e-11), so both cost and accuracy are visible. The
growth exponents of the costs (log-log fit) are added as an extra row.
"""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np

from benchmarks.timing import Measurement, median_time
from bondlift.scissor.geometry import angle_at_height
from bondlift.scissor.presets import load_preset
from bondlift.scissor.reduced import ReducedClosedLoop
from bondlift.scissor.simulation import prepare, run

WORKLOAD = "scaling"
STAGES = (1, 2, 3, 5, 10)


def lift(stages: int, formulation: str):
    spec = load_preset("paper-2stage")
    length = spec.link.length
    return replace(spec, stages=stages, scenario=replace(
        spec.scenario, initial_height=0.625 * stages * length,
        target_height=0.75 * stages * length, duration=10.0, formulation=formulation))


def measure(repeats: int = 3) -> list[Measurement]:
    """Each (n, formulation); then the fitted growth exponents."""
    measurements = []
    for formulation in ("exact", "parasitic"):
        for stages in STAGES:
            spec = lift(stages, formulation)
            started = time.perf_counter()
            prepared = prepare(spec)
            compile_s = time.perf_counter() - started
            wall, lift_run = median_time(lambda prepared=prepared: run(prepared), repeats)
            times = lift_run.series["time"]
            theta0 = angle_at_height(spec.scenario.initial_height, stages, spec.link.length)
            reference = ReducedClosedLoop.of(spec).simulate(theta0, spec.scenario.target_height,
                                                            times)
            error = float(np.abs(lift_run.series["platform_height"] - reference).max())
            measurements.append(Measurement(
                WORKLOAD, f"bondlift {formulation} n={stages}", wall, compile_s, error,
                {"stages": stages, "formulation": formulation,
                 "states": len(prepared.model.state_names)}))
    for formulation in ("exact", "parasitic"):
        rows = [m for m in measurements if m.extra.get("formulation") == formulation]
        n = np.log([m.extra["stages"] for m in rows])
        build = np.polyfit(n, np.log([m.compile_s for m in rows]), 1)[0]
        simulate = np.polyfit(n, np.log([m.wall_s for m in rows]), 1)[0]
        measurements.append(Measurement(
            WORKLOAD, f"growth exponent {formulation} (build, run)", float(simulate),
            float(build), float("nan"), {"build_exponent": float(build),
                                        "run_exponent": float(simulate)}))
    return measurements
