"""Workload: a hydraulic lifting table's 20 s raise against the motor-driven lift's move.

Issue 13's target: the hydraulic raise (stiff oil compliance: bulk modulus 1.2 GPa in a
litre of oil) runs within 3x the time of the motor-driven lift. Tools: bondlift on the
``paper-2stage`` preset (exact pins, DC motor, 30 s up move; the ratio base) and on the
``hydraulic-table`` preset (exact pins, cylinder, pump, check and lowering valves, 20 s
raise from 1.5 m to 2.5 m), both natively compiled, each producing its full time series
and summary (pin forces included). The error column is the final height error (m).
"""

from __future__ import annotations

import time

from benchmarks.timing import Measurement, median_time
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run

WORKLOAD = "hydraulic_raise"


def _tool(preset: str, label: str, repeats: int) -> Measurement:
    started = time.perf_counter()
    prepared = prepare(load_preset(preset), jit=True)
    run(prepared)  # the first run compiles the output functions
    compile_s = time.perf_counter() - started
    wall, lift_run = median_time(lambda: run(prepared), repeats)
    return Measurement(WORKLOAD, label, wall, compile_s,
                       abs(float(lift_run.summary["final_error"])),
                       {"states": len(prepared.model.state_names),
                        "steps": lift_run.summary["solver"]["steps"],
                        "simulated_s": prepared.spec.scenario.duration})


def measure(repeats: int = 5) -> list[Measurement]:
    """The motor lift first (the ratio base), then the hydraulic table."""
    return [_tool("paper-2stage", "bondlift motor lift (paper-2stage, 30 s)", repeats),
            _tool("hydraulic-table", "bondlift hydraulic table (hydraulic-table, 20 s)",
                  repeats)]
