"""The demo: the paper's two experiments, exact against parasitic pins, and motor torque
against link length, with one report.

On the ``paper-2stage`` preset (Islam et al., AIM 2014): the platform up from 5 m to 6 m
and down from 5 m to 4 m, each with ideal pins (the ``exact`` formulation, Lagrange
multipliers) and with the paper's parasitic spring-damper pins; then the paper's main
result, peak and RMS motor torque for a few link lengths (the up move, exact pins,
every design run on the one compiled model: :meth:`PreparedLift.for_design`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np

from bondlift.errors import ModelError
from bondlift.reporting.lift_plots import pin_force_magnitudes, plot_formulations, ringing_joint
from bondlift.reporting.lift_report import RunMetadata, Section, write_lift_report
from bondlift.reporting.plots import new_figure, save_figure
from bondlift.reporting.report import format_value, table_html
from bondlift.scissor.model import FORMULATIONS as MODEL_FORMULATIONS
from bondlift.scissor.outputs import Artifacts
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import LiftRun, prepare_stored, run, store_prepared
from bondlift.scissor.spec import DEFAULT_FORMULATION, LiftSpec
from bondlift.scissor.studies.evaluate import static_holding_torque

PRESET = "paper-2stage"
INITIAL_HEIGHT = 5.0  # m, both of the paper's experiments start here
MOVES = {"up": 6.0, "down": 4.0}  # m, the paper's targets
FORMULATIONS = (DEFAULT_FORMULATION,
                *(name for name in MODEL_FORMULATIONS if name != DEFAULT_FORMULATION))
"""The formulations the demo compares, the default (exact) first."""
LINK_LENGTHS = (3.5, 3.8, 4.1, 4.4, 4.7, 5.0)  # m, the sizing study
RINGING_AFTER = 0.2  # s: the pin ringing is measured after the start-up transient
RINGING_WINDOW = 11  # samples of the moving average the ringing is measured against

Progress = Callable[[str, float], AbstractContextManager[Callable[[float], None] | None]]
"""``progress(label, duration)``: a context manager giving a callback of the simulated
time reached (or ``None``), e.g. the CLI's progress bar."""


@dataclass(frozen=True)
class SizingRow:
    """One link length of the sizing study (SI).

    Attributes
    ----------
    link_length
        L (m).
    peak_torque, time_of_peak, rms_torque
        Peak motor torque (N·m), when (s), RMS over the move (N·m).
    peak_current, peak_platform_speed, settling_time
        A, m/s, s (``None`` when it does not settle).
    holding_torque
        The static torque holding the lift at the larger of the two ends (N·m).
    """

    link_length: float
    peak_torque: float | None
    time_of_peak: float | None
    rms_torque: float | None
    peak_current: float | None
    peak_platform_speed: float | None
    settling_time: float | None
    holding_torque: float | None


@dataclass(frozen=True)
class DemoOutcome:
    """What the demo wrote: the report, every run's files, the sizing rows."""

    report: Path
    runs: Mapping[str, Artifacts]
    summaries: Mapping[str, Mapping[str, Any]]
    sizing: tuple[SizingRow, ...]


def paper_move(spec: LiftSpec, target: float, formulation: str) -> LiftSpec:
    """``spec`` moving from 5 m to ``target`` (m) with ``formulation``.

    Parameters
    ----------
    spec
        The lift (the paper's preset).
    target
        Target platform height (m).
    formulation
        ``"exact"`` or ``"parasitic"`` pins.
    """
    scenario = replace(spec.scenario, initial_height=INITIAL_HEIGHT, target_height=target,
                       formulation=formulation)
    return replace(spec, scenario=scenario)


def _with_length(spec: LiftSpec, length: float) -> LiftSpec:
    link = replace(spec.link, length=float(length))
    return replace(spec, link=link)


def pin_ringing(series: Mapping[str, np.ndarray]) -> float | None:
    """The largest RMS (N) of a pin's resultant about its own moving average.

    The largest RMS (N) of a pin's resultant about its own moving average after
    :data:`RINGING_AFTER`: oscillation faster than the motion, on the output samples.

    Parameters
    ----------
    series
        The run's time series with its ``pin_force_*`` columns (N).
    """
    time = np.asarray(series["time"], dtype=float)
    later = time >= time[0] + RINGING_AFTER
    if later.sum() <= RINGING_WINDOW:
        return None
    kernel = np.ones(RINGING_WINDOW) / RINGING_WINDOW
    worst = 0.0
    for magnitude in pin_force_magnitudes(series).values():
        values = magnitude[later]
        smooth = np.convolve(values, kernel, mode="valid")
        half = RINGING_WINDOW // 2
        deviation = values[half:half + len(smooth)] - smooth
        worst = max(worst, float(np.sqrt(np.mean(deviation**2))))
    return worst


def sizing_study(spec: LiftSpec, lengths: tuple[float, ...] = LINK_LENGTHS,
                 progress: Progress | None = None) -> tuple[SizingRow, ...]:
    """Peak and RMS motor torque of the up move for each link length (m).

    Parameters
    ----------
    spec
        The lift; its up move is run for each length.
    lengths
        Link lengths L (m).
    progress
        Progress display for each run, or ``None`` for none.
    """
    base = paper_move(spec, MOVES["up"], "exact")
    prepared = prepare_stored(base)
    rows = []
    for length in lengths:
        design = _with_length(base, length)
        with (progress or _silent)(f"sizing L = {length:g} m", design.scenario.duration) as bar:
            lift_run = run(prepared.for_design(design), progress=bar,
                           columns=("platform_height",))
        s = lift_run.summary
        rows.append(SizingRow(float(length), s.get("peak_motor_torque"),
                              s.get("time_of_peak_motor_torque"), s.get("rms_motor_torque"),
                              s.get("peak_motor_current"), s.get("peak_platform_speed"),
                              s.get("settling_time_2pct"), static_holding_torque(design)))
    store_prepared(prepared)  # for the next command
    return tuple(rows)


def _number(value: float | None) -> str:
    return "n/a" if value is None else f"{value:.3g}"


def _silent(label: str, duration: float) -> AbstractContextManager[None]:
    return nullcontext()


def plot_sizing(rows: tuple[SizingRow, ...]):
    """Peak motor torque, and RMS and static holding torque, against link length.

    Parameters
    ----------
    rows
        The rows of :func:`sizing_study`.
    """
    figure = new_figure(9.0, 3.6)
    peak_axis, rms_axis = figure.subplots(1, 2)
    lengths = [row.link_length for row in rows]

    def values(key: str) -> list[float]:
        return [np.nan if getattr(row, key) is None else getattr(row, key) for row in rows]

    peak_axis.plot(lengths, values("peak_torque"), "o-", lw=1.4, ms=5,
                   label="peak (start-up)")
    peak_axis.set_title("peak motor torque", fontsize="medium")
    rms_axis.plot(lengths, values("rms_torque"), "s-", lw=1.4, ms=5, color="tab:orange",
                  label="RMS over the move")
    rms_axis.plot(lengths, values("holding_torque"), "^--", lw=1.2, ms=5, color="tab:green",
                  label="static holding (closed form)")
    rms_axis.set_title("RMS and holding torque", fontsize="medium")
    for axis in (peak_axis, rms_axis):
        axis.set_xlabel("link length L (m)")
        axis.set_ylabel("motor torque (N·m)")
        axis.set_ylim(bottom=0.0)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="lower right", fontsize="small")
    figure.suptitle("Motor torque against link length (up 5 m -> 6 m, exact pins)")
    figure.tight_layout()
    return figure


def _sizing_section(rows: tuple[SizingRow, ...], folder: Path) -> Section:
    figure, _ = save_figure(plot_sizing(rows), folder / "sizing_torque_vs_length")
    table = table_html(
        ("link length L (m)", "peak torque (N·m)", "at t (s)", "RMS torque (N·m)",
         "peak current (A)", "peak platform speed (m/s)", "settling, 2 % (s)",
         "static holding torque, larger end (N·m)"),
        [(r.link_length, r.peak_torque, r.time_of_peak, r.rms_torque, r.peak_current,
          r.peak_platform_speed, r.settling_time, r.holding_torque) for r in rows],
        numeric=(True,) * 8)
    first, last = rows[0], rows[-1]
    text = ("The paper's claim is that the model gives \"a clear idea about motor torque "
            "sizing for different link lengths\". Here it is for the paper-2stage lift: the "
            "up move 5 m -> 6 m with exact pins, the link length varied from "
            f"{first.link_length:g} m to {last.link_length:g} m, everything else as in the "
            "preset (the same motor, gearbox, screw and PID gains), every design run on the "
            "one compiled model. Peaks and RMS values are those of the continuous solution.")
    trend = (f"From L = {first.link_length:g} m to {last.link_length:g} m the RMS torque goes "
             f"from {_number(first.rms_torque)} to {_number(last.rms_torque)} N·m and the "
             f"peak from {_number(first.peak_torque)} to {_number(last.peak_torque)} N·m. "
             "Longer links stand flatter at the same platform height (θ = asin(H / (n L))), "
             "so the slider force n (W + W_a/2) cot θ, and with it the holding torque, grow "
             "with L; the peak is the start-up transient, when the step reference puts the "
             "motor at its voltage limit, and it is several times the RMS torque, which "
             "sizes the motor thermally.")
    return Section("Motor torque against link length (the paper's main result)",
                   (text, trend), (table,), ((figure, "peak and RMS motor torque against link "
                                        "length"),))


COMPARED = (("peak_motor_torque", "peak motor torque (N·m)"),
            ("time_of_peak_motor_torque", "  at t (s)"),
            ("rms_motor_torque", "RMS motor torque (N·m)"),
            ("peak_motor_current", "peak motor current (A)"),
            ("peak_platform_speed", "peak platform speed (m/s)"),
            ("overshoot", "overshoot (%)"),
            ("settling_time_2pct", "settling time, 2 % (s)"),
            ("energy_drawn", "energy drawn (J)"))


def _comparison_section(runs: Mapping[str, tuple[LiftSpec, LiftRun]], spec: LiftSpec,
                        folder: Path) -> Section:
    names = list(runs)
    rows = [(label, *(runs[name][1].summary.get(key) for name in names))
            for key, label in COMPARED]
    rows.append(("pin ringing after 0.2 s, largest pin (N RMS)",
                 *(pin_ringing(runs[name][1].series) for name in names)))
    rows.append(("solver steps", *(runs[name][1].summary["solver"].get("steps")
                                   for name in names)))
    rows.append(("states integrated", *(runs[name][1].summary["solver"].get("states")
                                        for name in names)))
    table = table_html(("", *names), rows, numeric=(False, *(True,) * len(names)))
    figures = []
    for move in MOVES:
        moves = {formulation: runs[f"{move} {formulation}"][1] for formulation in FORMULATIONS}
        # the joint is chosen on the common output grid, drawn at every resolved point
        joint = ringing_joint({name: run.series for name, run in moves.items()})
        figure = plot_formulations({name: run.plotted for name, run in moves.items()},
                                   window=0.5, joints=[joint] if joint else [],
                                   title=f"Move {move}: exact and parasitic pins, first half "
                                   "second")
        png, _ = save_figure(figure, folder / f"{move}_formulations")
        figures.append((png, f"move {move}: platform height, slider acceleration and the "
                             "pin force that differs most, exact against parasitic pins"))
    up = {f: runs[f"up {f}"][1] for f in FORMULATIONS}
    joints = spec.joints
    if joints is None:  # the parasitic runs above needed them
        raise ModelError("the demo's lift needs joints: {stiffness, damping} for its "
                         "parasitic runs", "scissor_lift.joints")
    why = (
        "Where they differ: in the pin forces and in the first fraction of a second. The "
        "paper closes every revolute joint with a parasitic spring and damper "
        f"(here k = {format_value(joints.stiffness)} N/m, c = "
        f"{format_value(joints.damping)} N·s/m); bondlift's exact formulation holds the "
        "pins with Lagrange multipliers instead. At t = 0 the step reference puts the "
        "controller at its voltage limit at once; the motor's current and torque jump, "
        "and the drive's rotor inertia, reflected through the gearbox and the screw to a "
        "large equivalent mass at the slider, is accelerated through the pins. With "
        "springs in the pins, links, platform and drive then oscillate against each other "
        "on the pin compliance: the pin forces ring, decaying with the pin damping, and "
        "the start-up peaks of torque, current and acceleration are not those of rigid "
        "pins (peak torque "
        f"{format_value(up['exact'].summary.get('peak_motor_torque'))} N·m exact against "
        f"{format_value(up['parasitic'].summary.get('peak_motor_torque'))} N·m parasitic "
        "on the way up). Everything slower than that mode agrees: the height, the speed, "
        "the settling time, the RMS torque and the energy. The pin stiffness is not a "
        "measured property of the lift but a numerical device, so the exact pins are the "
        "reference; the parasitic model also needs many more solver steps for its stiff "
        "pin states. (The figures draw the solution at the output points, every "
        f"{format_value(spec.scenario.output_step)} s, and at the points its dense "
        "solution added where the drive and the pin forces change fast.)")
    return Section("Exact and parasitic pins: the paper's two experiments",
                   ("Both of the paper's experiments (5 m -> 6 m and 5 m -> 4 m, step "
                    "reference) run on the paper-2stage preset twice: with ideal pins (the "
                    "exact formulation, bondlift's default) and with the paper's parasitic "
                    "spring-damper pins. The full results of the exact runs follow below; "
                    "the parasitic runs' data files are beside them (*_parasitic_*).", why),
                   (table,), tuple(figures))


def run_demo(folder: str | Path, *, progress: Progress | None = None,
             animation: bool = True, argv: list[str] | None = None,
             lengths: tuple[float, ...] = LINK_LENGTHS) -> DemoOutcome:
    """Run the demo and write its files and ``report.html`` into ``folder``.

    Parameters
    ----------
    folder
        Output folder: ``<move>_*`` (exact pins: data, figures, animation),
        ``<move>_parasitic_*`` (data files), the comparison and sizing figures,
        ``report.html``.
    progress
        Progress display per run (:data:`Progress`), or ``None``.
    animation
        Write the GIFs of the exact runs.
    argv
        The command line for the report's metadata (default ``sys.argv``).
    lengths
        Link lengths (m) of the sizing study.

    Raises
    ------
    SimulationError
        A run failed (its partial files are written).
    """
    from bondlift.reporting.outputs import simulate_and_write

    folder = Path(folder)
    spec = load_preset(PRESET)
    progress = progress or _silent
    runs: dict[str, tuple[LiftSpec, LiftRun]] = {}
    artifacts: dict[str, Artifacts] = {}
    for formulation in FORMULATIONS:
        for move, target in MOVES.items():
            variant = paper_move(spec, target, formulation)
            exact = formulation == "exact"
            name = move if exact else f"{move}_parasitic"
            with progress(f"simulating {spec.name} {move} ({formulation})",
                          variant.scenario.duration) as bar:
                lift_run, files = simulate_and_write(variant, folder, name=name,
                                                     animation=animation, figures=exact,
                                                     progress=bar)
            runs[f"{move} {formulation}"] = (variant, lift_run)
            artifacts[f"{move} {formulation}"] = files
    rows = sizing_study(spec, lengths, progress)
    sections = [_comparison_section(runs, spec, folder), _sizing_section(rows, folder)]
    shown = {f"{move}: 5 m -> {target:g} m, exact pins": artifacts[f"{move} exact"]
             for move, target in MOVES.items()}
    report = write_lift_report(folder / "report.html", paper_move(spec, MOVES["up"], "exact"),
                               shown, metadata=RunMetadata.now(argv),
                               title=f"bondlift demo: {spec.name}, the paper's experiments",
                               sections=sections)
    return DemoOutcome(report, artifacts,
                       {name: lift_run.summary for name, (_, lift_run) in runs.items()},
                       rows)
