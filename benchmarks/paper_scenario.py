"""Workload: the paper's closed-loop move, 2-stage lift 5 m -> 6 m, motor + PID, 30 s.

Tools, bondlift exact first (the ratio base): bondlift exact (ideal pins, coordinate
partitioning: 5 states), bondlift parasitic (the paper's method, the preset's pins: 48
states), each with native code (CasADi JIT, the default where a C compiler is found)
and in CasADi's virtual machine; the exact lift again at looser tolerances (a
work-precision line: the parasitic lift's error at rtol 1e-6 is the accuracy to match);
and the hand-written reduced 1-DOF closed-loop model integrated by scipy (what a user
would write instead; LSODA, the usual choice for a mildly stiff motor model). The error
of every tool is ``max |H(t) - H_ref(t)|`` (m) against the reduced model at rtol 1e-11
(Radau). Every lift run produces the full time series (27 columns, pin forces included).
"""

from __future__ import annotations

import statistics
import time
from dataclasses import replace

import numpy as np

from benchmarks.timing import Measurement, median_time
from bondlift import simulate
from bondlift.scissor.geometry import angle_at_height
from bondlift.scissor.presets import load_preset
from bondlift.scissor.reduced import ReducedClosedLoop
from bondlift.scissor.simulation import (
    SINGULAR_STOPS,
    highest_order,
    prepare,
    run,
    timeseries_columns,
)

WORKLOAD = "paper_scenario"


def _spec(formulation: str):
    spec = load_preset("paper-2stage")
    return replace(spec, scenario=replace(spec.scenario, formulation=formulation))


def _reference(spec) -> tuple[np.ndarray, np.ndarray]:
    scenario = spec.scenario
    times = np.arange(0.0, scenario.duration + 1e-9, scenario.output_step)
    theta0 = angle_at_height(scenario.initial_height, spec.stages, spec.link.length)
    model = ReducedClosedLoop.of(spec)
    return times, model.simulate(theta0, scenario.target_height, times)


def bondlift_tool(formulation: str, repeats: int, reference: np.ndarray, jit: bool = True,
                  rtol: float = 1e-6) -> Measurement:
    started = time.perf_counter()
    prepared = prepare(_spec(formulation), jit=jit)
    atol = rtol * 1e-2
    run(prepared, rtol=rtol, atol=atol)  # the first run compiles the output functions
    compile_s = time.perf_counter() - started
    solves: list[float] = []

    def once():
        lift_run = run(prepared, rtol=rtol, atol=atol)
        solves.append(lift_run.summary["solver"]["wall_time"])
        return lift_run

    wall, lift_run = median_time(once, repeats)
    error = float(np.abs(lift_run.series["platform_height"] - reference).max())
    duration = prepared.spec.scenario.duration
    code = "native" if prepared.model.native is not None else "virtual machine"
    return Measurement(WORKLOAD, f"bondlift {formulation} ({code}, rtol {rtol:.0e})", wall,
                       compile_s, error,
                       {"states": len(prepared.model.state_names),
                        "steps": lift_run.summary["solver"]["steps"],
                        "real_time_factor": duration / wall,
                        # the run's own split: the solve, and the rest (the dense solution,
                        # structure and summary from it, the series)
                        "solve_s": statistics.median(solves),
                        "post_processing_s": wall - statistics.median(solves),
                        "dense_nodes": lift_run.summary["solver"].get("dense_nodes")})


def series_tool(repeats: int, reference: np.ndarray, rtol: float = 1e-6) -> Measurement:
    """The exact lift's solve and full time series alone (no continuous-solution summary):
    the integration :func:`run` makes (same model, start, tolerances, order cap and stop
    events) and the 27 columns at its 3001 output points."""
    prepared = prepare(_spec("exact"), jit=True)
    scenario = prepared.spec.scenario
    columns = timeseries_columns(prepared.spec)[1:]
    atol = rtol * 1e-2

    def once():
        result = simulate(prepared.model, scenario.duration, scenario.output_step,
                          parameters=prepared.parameters or None,
                          initial=prepared.initial_state, rtol=rtol, atol=atol,
                          max_order=highest_order(prepared.model, rtol),
                          events=SINGULAR_STOPS)
        return result, result.select(columns)

    once()  # compiles the output functions
    wall, (result, series) = median_time(once, repeats)
    code = "native" if prepared.model.native is not None else "virtual machine"
    return Measurement(WORKLOAD, f"bondlift exact ({code}, rtol {rtol:.0e}): solve and "
                       "series only", wall, 0.0,
                       float(np.abs(series["platform_height"] - reference).max()),
                       {"steps": result.statistics["steps"], "columns": len(columns),
                        "note": "without the summary's continuous-solution peaks"})


def scipy_tool(method: str, rtol: float, repeats: int, reference: np.ndarray) -> Measurement:
    spec = _spec("exact")
    scenario = spec.scenario
    times = np.arange(0.0, scenario.duration + 1e-9, scenario.output_step)
    theta0 = angle_at_height(scenario.initial_height, spec.stages, spec.link.length)
    model = ReducedClosedLoop.of(spec)

    def once():
        return model.simulate(theta0, scenario.target_height, times, rtol=rtol,
                              atol=rtol * 1e-2, method=method)

    wall, height = median_time(once, repeats)
    return Measurement(WORKLOAD, f"scipy {method} reduced 1-DOF (rtol {rtol:.0e})", wall, 0.0,
                       float(np.abs(height - reference).max()),
                       {"real_time_factor": scenario.duration / wall})


def measure(repeats: int = 5) -> list[Measurement]:
    """Run every tool on the workload; bondlift exact first (the ratio base)."""
    _, reference = _reference(_spec("exact"))
    return [
        bondlift_tool("exact", repeats, reference),
        bondlift_tool("exact", repeats, reference, jit=False),
        series_tool(repeats, reference),
        *[bondlift_tool("exact", repeats, reference, rtol=rtol) for rtol in (1e-5, 1e-4, 1e-3)],
        bondlift_tool("parasitic", repeats, reference),
        bondlift_tool("parasitic", repeats, reference, jit=False),
        scipy_tool("LSODA", 1e-6, max(1, repeats // 2), reference),
        scipy_tool("Radau", 1e-6, max(1, repeats // 2), reference),
        scipy_tool("LSODA", 1e-8, max(1, repeats // 2), reference),
    ]
