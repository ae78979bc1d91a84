"""The paper's PID beside the better controllers, on the same moves: a table and a figure.

:func:`compare_controllers` designs the controllers of a lift from its linearisations
(:func:`~bondlift.scissor.controllers.controller_variants`), runs each on the same moves
(:func:`comparison_moves`: up and down from the scenario's start, and the same step low
and high in the stroke), and :func:`write_comparison` writes ``comparison.json``,
``comparison.csv``, ``comparison.md`` (the table) and ``comparison.png`` (height and
motor torque against time, one column per move) and ``comparison_poles.png`` (each
controller's slowest closed-loop pole at rest over the stroke).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from bondlift.errors import SimulationError
from bondlift.io.files import atomic_write
from bondlift.reporting.plots import new_figure, save_figure
from bondlift.scissor.controllers import controller_variants, schedule_heights
from bondlift.scissor.simulation import LiftRun, prepare, run
from bondlift.scissor.spec import LiftSpec, with_overrides

METRICS = (("overshoot", "overshoot (%)", 1.0), ("settling_time_2pct", "settling 2% (s)", 1.0),
           ("peak_motor_torque", "peak torque (N m)", 1.0),
           ("rms_motor_torque", "RMS torque (N m)", 1.0),
           ("peak_motor_current", "peak current (A)", 1.0),
           ("rms_motor_current", "RMS current (A)", 1.0),
           ("rms_tracking_error", "RMS tracking error (mm)", 1e3),
           ("itae", "ITAE (m s^2)", 1.0))
"""(summary key, column title, factor to the column's unit) of the table."""


@dataclass(frozen=True)
class Move:
    """One move of the comparison: a name and its initial and target heights (m)."""

    name: str
    initial_height: float
    target_height: float


@dataclass
class ControllerComparison:
    """The runs of every controller on every move.

    Attributes
    ----------
    lift
        The lift's name.
    moves
        The moves.
    variants
        Controller name -> its lift (gains designed).
    rows
        One per (controller, move): ``controller``, ``move``, the metrics of
        :data:`METRICS` (SI; None where a run failed) and ``status``.
    runs
        (controller, move name) -> the run, for the figure.
    heights, slowest_poles
        Platform heights (m) and, per controller, the slowest closed-loop pole (1/s) of
        the lift linearised at rest at each (:func:`sweep_poles`), or None and empty.
    """

    lift: str
    moves: list[Move]
    variants: dict[str, LiftSpec]
    rows: list[dict] = field(default_factory=list)
    runs: dict[tuple[str, str], LiftRun] = field(default_factory=dict)
    heights: np.ndarray | None = None
    slowest_poles: dict[str, np.ndarray] = field(default_factory=dict)


def comparison_moves(spec: LiftSpec) -> list[Move]:
    """The scenario's step up and down from its start, and low and high in the stroke.

    Parameters
    ----------
    spec
        A motor-driven lift.

    Returns
    -------
    list of Move
        ``up`` (from the lower of the scenario's heights by its step), ``down`` (from the
        initial height down by the step, the paper's second move; where that leaves the
        schedule's span, the up move reversed), ``low up`` and ``high up`` (the step, at
        most the span, from the lowest schedule height and up to the highest).
    """
    start, end = spec.scenario.initial_height, spec.scenario.target_height
    step = abs(end - start)
    heights = schedule_heights(spec)
    low, high = float(heights[0]), float(heights[-1])
    bottom = min(start, end)
    down = (Move("down", start, start - step) if start - step >= low
            else Move("down", bottom + step, bottom))
    span = min(step, high - low)
    return [Move("up", bottom, bottom + step), down, Move("low up", low, low + span),
            Move("high up", high - span, high)]


def there_and_back(spec: LiftSpec) -> list[Move]:
    """The scenario's move and the move back (both heights the lift file's own).

    Parameters
    ----------
    spec
        A lift.

    Returns
    -------
    list of Move
        ``scenario`` and ``back``.
    """
    start, end = spec.scenario.initial_height, spec.scenario.target_height
    return [Move("scenario", start, end), Move("back", end, start)]


def _tracking_error(series: Mapping[str, np.ndarray]) -> float:
    """RMS of reference minus height over the run (m), by the trapezoidal rule."""
    time = series["time"]
    error = series["reference_height"] - series["platform_height"]
    return float(math.sqrt(np.trapezoid(error**2, time) / (time[-1] - time[0])))


def compare_controllers(spec: LiftSpec, moves: Sequence[Move] | None = None,
                        controllers: Sequence[str] | None = None, *,
                        duration: float | None = None,
                        jit: bool | None = None) -> ControllerComparison:
    """Design the controllers of ``spec`` and run each on each move.

    Parameters
    ----------
    spec
        A motor-driven lift with a PID (integral and derivative actions).
    moves
        The moves; default :func:`comparison_moves`.
    controllers
        Which of ``pid``, ``feedforward_pid``, ``scheduled_pid``, ``state_feedback``;
        default all.
    duration
        Simulated time of each move (s); default the scenario's.
    jit
        Native code (see :func:`~bondlift.scissor.simulation.prepare`).

    Returns
    -------
    ControllerComparison
    """
    moves = list(comparison_moves(spec) if moves is None else moves)
    variants = controller_variants(spec, jit=jit)
    if controllers is not None:
        variants = {name: variants[name] for name in controllers if name in variants}
    outcome = run_variants(spec.name, variants, moves, duration=duration, jit=jit)
    sweep_poles(outcome, schedule_heights(spec).tolist(), jit=jit)
    return outcome


def sweep_poles(outcome: ControllerComparison, heights: Sequence[float], *,
                jit: bool | None = None) -> None:
    """The slowest closed-loop pole of each controller at rest at each height.

    Fills ``outcome.heights`` and ``outcome.slowest_poles`` (1/s): the lift as compiled,
    linearised (:func:`~bondlift.scissor.linear.linearize_lift`) at each height.

    Parameters
    ----------
    outcome
        From :func:`run_variants`.
    heights
        Platform heights (m).
    jit
        Native code.
    """
    from bondlift.scissor.linear import linearize_lift

    outcome.heights = np.asarray(heights, float)
    for name, variant in outcome.variants.items():
        prepared = prepare(variant, jit=jit)
        slowest = []
        for height in outcome.heights:
            system = linearize_lift(prepared, height=float(height),
                                    outputs=("platform_height",))
            poles = np.linalg.eigvals(np.asarray(system.A, float))
            slowest.append(poles[np.argmin(np.abs(poles))])
        outcome.slowest_poles[name] = np.array(slowest)


def poles_figure(outcome: ControllerComparison) -> Figure:
    """Natural frequency and damping of each controller's slowest pole against height.

    Parameters
    ----------
    outcome
        With :func:`sweep_poles` done.

    Returns
    -------
    matplotlib.figure.Figure
    """
    figure = new_figure(7.5, 3.4)
    left, right = figure.subplots(1, 2)
    base = next(iter(outcome.variants), None)
    colours = dict(zip(outcome.variants, ("black", "tab:blue", "tab:orange", "tab:green",
                                          "tab:red", "tab:purple"), strict=False))
    assert outcome.heights is not None
    for name, poles in outcome.slowest_poles.items():
        style = ({"color": "black", "ls": "--", "zorder": 3} if name == base
                 else {"color": colours.get(name), "ls": "-"})
        modulus = np.abs(poles)
        left.plot(outcome.heights, modulus, marker=".", label=name, **style)
        right.plot(outcome.heights, -poles.real / modulus, marker=".", **style)
    left.set_ylabel("natural frequency |p| (rad/s)")
    right.set_ylabel("damping ratio -Re(p)/|p|")
    for axis in (left, right):
        axis.set_xlabel("platform height (m)")
        axis.grid(True, alpha=0.3)
    left.legend(fontsize=8)
    figure.suptitle(f"{outcome.lift}: slowest closed-loop pole at rest over the stroke",
                    fontsize=10)
    figure.tight_layout()
    return figure


def run_variants(name: str, variants: Mapping[str, LiftSpec], moves: Sequence[Move], *,
                 duration: float | None = None,
                 jit: bool | None = None) -> ControllerComparison:
    """Run each lift of ``variants`` on each of ``moves`` (one compile per lift).

    Parameters
    ----------
    name
        The lift's name (for titles).
    variants
        Label -> lift (its controller designed).
    moves
        The moves.
    duration
        Simulated time of each move (s); default each lift's scenario's.
    jit
        Native code.

    Returns
    -------
    ControllerComparison
    """
    outcome = ControllerComparison(name, list(moves), dict(variants))
    for label, variant in variants.items():
        if duration is not None:
            variant = with_overrides(variant, {"scenario.duration": duration,
                                               "scenario.output_step": min(
                                                   variant.scenario.output_step,
                                                   duration / 100)})
        prepared = prepare(variant, jit=jit)
        for move in moves:
            design = with_overrides(variant, {"scenario.initial_height": move.initial_height,
                                              "scenario.target_height": move.target_height})
            row: dict = {"controller": label, "move": move.name,
                         "initial_height": move.initial_height,
                         "target_height": move.target_height}
            try:
                lift_run = run(prepared.for_design(design), columns=("reference_height",))
            except SimulationError as error:
                row.update({key: None for key, _, _ in METRICS}, status=f"failed: {error}")
                outcome.rows.append(row)
                continue
            summary = lift_run.summary
            row.update({key: summary.get(key) for key, _, _ in METRICS})
            row["rms_tracking_error"] = _tracking_error(lift_run.series)
            row["status"] = summary.get("status", "complete")
            outcome.rows.append(row)
            outcome.runs[(label, move.name)] = lift_run
    return outcome


def comparison_table(outcome: ControllerComparison) -> str:
    """The comparison as a Markdown table (one row per controller and move).

    Parameters
    ----------
    outcome
        From :func:`compare_controllers`.
    """
    header = ["move", "controller", *(title for _, title, _ in METRICS)]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for row in sorted(outcome.rows, key=lambda r: ([m.name for m in outcome.moves]
                                                    .index(r["move"]))):
        cells = [row["move"], row["controller"]]
        for key, _, factor in METRICS:
            value = row.get(key)
            cells.append("-" if value is None else f"{value * factor:.4g}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def comparison_figure(outcome: ControllerComparison) -> Figure:
    """Platform height (with the reference) and motor torque against time, per move.

    Parameters
    ----------
    outcome
        From :func:`compare_controllers`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    columns = len(outcome.moves)
    figure = new_figure(3.6 * columns + 0.8, 6.4)
    axes = figure.subplots(2, columns, squeeze=False, sharex="col")
    colours = dict(zip(outcome.variants, ("black", "tab:blue", "tab:orange", "tab:green",
                                          "tab:red", "tab:purple"), strict=False))
    base = next(iter(outcome.variants), None)
    for column, move in enumerate(outcome.moves):
        top, bottom = axes[0, column], axes[1, column]
        for name in outcome.variants:
            lift_run = outcome.runs.get((name, move.name))
            if lift_run is None:
                continue
            series = lift_run.plotted
            # the baseline dashed on top: the others may lie on it
            style = ({"color": "black", "lw": 1.1, "ls": "--", "zorder": 3} if name == base
                     else {"color": colours.get(name), "lw": 1.6, "ls": "-"})
            top.plot(series["time"], series["platform_height"], label=name, **style)
            bottom.plot(series["time"], series["motor_torque"], **style)
        _torque_limits(bottom, [outcome.runs[(name, move.name)].plotted
                                for name in outcome.variants
                                if (name, move.name) in outcome.runs])
        top.axhline(move.target_height, color="0.6", lw=0.8, ls=":")
        top.set_title(f"{move.name}: {move.initial_height:.3g} -> {move.target_height:.3g} m",
                      fontsize=10)
        bottom.set_xlabel("time (s)")
        for axis in (top, bottom):
            axis.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("platform height (m)")
    axes[1, 0].set_ylabel("motor torque (N m)")
    axes[0, 0].legend(fontsize=8, loc="best")
    figure.suptitle(f"{outcome.lift}: {base} (dashed) and the other controllers")
    figure.tight_layout()
    return figure


def _torque_limits(axis, runs: Sequence[Mapping[str, np.ndarray]]) -> None:
    """Scale the torque axis to the move after its first 2% (a step's start-up spike, the
    stalled motor at the voltage limit, would flatten the rest); say where it went."""
    if not runs:
        return
    spans, peaks = [], []
    for series in runs:
        time, torque = series["time"], series["motor_torque"]
        later = time > time[0] + 0.02 * (time[-1] - time[0])
        if np.any(later):
            spans.append((float(np.min(torque[later])), float(np.max(torque[later]))))
        peaks.append(float(np.max(np.abs(torque))))
    if not spans:
        return
    low, high = min(s[0] for s in spans), max(s[1] for s in spans)
    margin = 0.15 * max(high - low, 1e-3 * max(abs(high), 1.0))
    if max(peaks) > max(abs(low), abs(high)) + margin:
        axis.set_ylim(low - margin, high + margin)
        axis.text(0.98, 0.95, "start-up spike off scale (its peak: the table)",
                  transform=axis.transAxes, ha="right", va="top", fontsize=8, color="0.35")


def write_comparison(outcome: ControllerComparison, out: str | Path,
                     formats: Sequence[str] = ("png",)) -> list[Path]:
    """Write ``comparison.json``, ``.csv``, ``.md`` and the figure into ``out``.

    Parameters
    ----------
    outcome
        From :func:`compare_controllers`.
    out
        Output folder (created).
    formats
        Image formats of the figure.

    Returns
    -------
    list of Path
        The files written.
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    gains = {name: {key: value for key, value in _controller_dict(spec).items()
                    if value is not None} for name, spec in outcome.variants.items()}
    document = {"lift": outcome.lift,
                "moves": [{"name": m.name, "initial_height": m.initial_height,
                           "target_height": m.target_height} for m in outcome.moves],
                "controllers": gains, "rows": outcome.rows,
                "pole_sweep": None if outcome.heights is None else {
                    "heights": outcome.heights.tolist(),
                    "slowest_poles": {name: [{"real": float(p.real), "imag": float(p.imag)}
                                             for p in poles]
                                      for name, poles in outcome.slowest_poles.items()}},
                "units": {"overshoot": "%", "settling_time_2pct": "s",
                          "peak_motor_torque": "N m", "rms_motor_torque": "N m",
                          "peak_motor_current": "A", "rms_motor_current": "A",
                          "rms_tracking_error": "m", "itae": "m s^2"}}
    written = []
    path = folder / "comparison.json"
    with atomic_write(path) as handle:
        json.dump(document, handle, indent=1)
    written.append(path)
    path = folder / "comparison.csv"
    columns = ["move", "controller", "initial_height", "target_height",
               *(key for key, _, _ in METRICS), "status"]
    with atomic_write(path, newline="") as handle:
        writer = csv.writer(handle)
        writer.writerow(columns)
        for row in outcome.rows:
            writer.writerow(["" if row.get(c) is None else row.get(c) for c in columns])
    written.append(path)
    path = folder / "comparison.md"
    with atomic_write(path) as handle:
        handle.write(f"# {outcome.lift}: controllers compared\n\n")
        handle.write(comparison_table(outcome))
    written.append(path)
    written += save_figure(comparison_figure(outcome), folder / "comparison", formats)
    if outcome.heights is not None and outcome.slowest_poles:
        written += save_figure(poles_figure(outcome), folder / "comparison_poles", formats)
    return written


def _controller_dict(spec: LiftSpec) -> dict:
    from bondlift.scissor.spec import lift_to_dict

    return dict(lift_to_dict(spec)["scissor_lift"].get("controller") or {})
