"""Workload: the paper's PID against the better controllers on the paper's moves.

The ``paper-2stage`` preset's two moves (5 -> 6 m and 5 -> 4 m, step reference, 30 s),
each controller designed from the lift's linearisations
(:func:`bondlift.scissor.controllers.controller_variants`) and natively compiled. Per
controller the wall time is that of both moves; the error column is the larger RMS
tracking error of the two (m), and the extra columns give overshoot (%), 2% settling
time (s), peak and RMS motor torque (N m) and current (A) of each move.
"""

from __future__ import annotations

import time

from benchmarks.timing import Measurement, median_time
from bondlift.reporting.controller_comparison import Move, compare_controllers
from bondlift.scissor.presets import load_preset

WORKLOAD = "controllers"
MOVES = (Move("up", 5.0, 6.0), Move("down", 5.0, 4.0))  # the paper's (paper-notes s. 1)
KEYS = ("overshoot", "settling_time_2pct", "peak_motor_torque", "rms_motor_torque",
        "peak_motor_current", "rms_motor_current", "rms_tracking_error")


def measure(repeats: int = 1) -> list[Measurement]:
    """One row per controller, the paper's PID first (the ratio base)."""
    spec = load_preset("paper-2stage")
    started = time.perf_counter()
    compare_controllers(spec, MOVES, ["pid"], jit=True)  # compile and cache the native code
    compile_s = time.perf_counter() - started
    rows = []
    for name in ("pid", "feedforward_pid", "scheduled_pid", "state_feedback"):
        wall, outcome = median_time(lambda name=name: compare_controllers(
            spec, MOVES, [name], jit=True), repeats)
        extra = {f"{row['move']}_{key}": row.get(key) for row in outcome.rows for key in KEYS}
        error = max(row["rms_tracking_error"] or float("inf") for row in outcome.rows)
        rows.append(Measurement(WORKLOAD, f"bondlift {name} (paper moves)", wall, compile_s,
                                error, extra))
    return rows
