"""Workload: a hydraulic lifting table's 20 s raise against the motor-driven lift's move.

Issue 13's target: the hydraulic raise (stiff oil compliance: bulk modulus 1.2 GPa in a
litre of oil) runs within 3x the time of the motor-driven lift. Tools: bondlift on the
``paper-2stage`` preset (exact pins, DC motor, 30 s up move; the ratio base) and on the
``hydraulic-table`` preset (exact pins, cylinder, pump, check and lowering valves, 20 s
raise from 1.5 m to 2.5 m), both natively compiled, each producing its full time series
and summary (pin forces included); a third row runs the same table with a double-acting
cylinder, a hose-rupture valve in its port (the pressure line then its own compliance)
and a pressure-compensated lowering valve. The error column is the final height error
(m).
"""

from __future__ import annotations

import time

from benchmarks.timing import Measurement, median_time
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run
from bondlift.scissor.spec import LiftSpec, lift_from_dict, lift_to_dict

WORKLOAD = "hydraulic_raise"


def _guarded_table() -> LiftSpec:
    """The hydraulic table, double acting, with a rupture valve and a flow control."""
    data = lift_to_dict(load_preset("hydraulic-table"))
    drive = data["scissor_lift"]["drive"]
    drive["cylinder"]["acting"] = "double"
    drive.update(rupture_valve={"closing_flow": "12 L/min"}, flow_control={"flow": "4 L/min"})
    return lift_from_dict(data)


def _tool(preset: str | LiftSpec, label: str, repeats: int) -> Measurement:
    started = time.perf_counter()
    spec = load_preset(preset) if isinstance(preset, str) else preset
    prepared = prepare(spec, jit=True)
    run(prepared)  # the first run compiles the output functions
    compile_s = time.perf_counter() - started
    wall, lift_run = median_time(lambda: run(prepared), repeats)
    return Measurement(WORKLOAD, label, wall, compile_s,
                       abs(float(lift_run.summary["final_error"])),
                       {"states": len(prepared.model.state_names),
                        "steps": lift_run.summary["solver"]["steps"],
                        "simulated_s": prepared.spec.scenario.duration})


def measure(repeats: int = 5) -> list[Measurement]:
    """The motor lift first (the ratio base), then the hydraulic table, plain and with
    the double-acting cylinder and valves."""
    return [_tool("paper-2stage", "bondlift motor lift (paper-2stage, 30 s)", repeats),
            _tool("hydraulic-table", "bondlift hydraulic table (hydraulic-table, 20 s)",
                  repeats),
            _tool(_guarded_table(), "bondlift hydraulic table, double acting, valves", repeats)]
