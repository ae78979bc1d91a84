"""Design-study commands: ``size`` (motor sizing), ``sweep`` (grids and samples), ``tune``
(PID gains by optimisation).

Each runs many designs of one lift on a model compiled once per worker, on a local
process pool (every core by default) or on a Dask cluster (``--scheduler
tcp://HOST:PORT``). Finished designs go to ``DIR/results.jsonl`` as they finish; the
same command run again after an interruption computes only what is missing.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bondlift.cli.inputs import check_numbers, lift_source, located, study_base
from bondlift.errors import ModelError
from bondlift.io.files import atomic_write, default_output, output_folder

if TYPE_CHECKING:  # the studies load numpy, sympy, casadi, pint and dask: see each command
    from rich.progress import Progress, TaskID

    from bondlift.scissor.spec import LiftSpec
    from bondlift.scissor.studies.study import Study, StudyOutcome

UNITS = {"peak_motor_torque": "N*m", "rms_motor_torque": "N*m", "peak_motor_current": "A",
         "peak_power": "W", "time_to_target": "s", "peak_platform_speed": "m/s"}


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``size``, ``sweep`` and ``tune`` to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The subcommands of the ``bondlift`` parser.
    """
    size = commands.add_parser(
        "size", help="motor sizing: peak/RMS torque, current, power and time to target "
        "over a grid of designs", description="Run the move for every design of a grid "
        "(e.g. --vary link_length=3:5:9 --vary platform.mass=300:800:6) and report peak "
        "and RMS motor torque, peak current and power, time to target, peak speed and "
        "whether the lift file's motor is adequate. Writes DIR/designs.csv and "
        ".parquet and the torque against link length plot.")
    _add_common(size)
    size.add_argument("--vary", action="append", required=True, metavar="KEY=FROM:TO:N",
                      help="a lift-file key and its values (FROM:TO:N or a,b,c); repeat "
                      "for more keys")
    size.add_argument("--move", metavar="FROM:TO", help="initial and target height (m)")
    size.add_argument("--profile", choices=("step", "ramp", "scurve"),
                      help="reference profile the controller follows")
    size.add_argument("--max-speed", help="profile speed limit (m/s)")
    size.add_argument("--max-acceleration", help="s-curve acceleration limit (m/s^2; "
                      "default: the lift file's, else reaching --max-speed in 1 s)")
    size.add_argument("--inverse", action="store_true",
                      help="inverse dynamics along the --profile (ramp or scurve) instead "
                      "of the closed loop: the torque that follows the profile exactly")
    size.add_argument("--rated-torque", type=float, metavar="N*m",
                      help="the motor's continuous torque: the RMS torque must not exceed it")
    size.add_argument("--max-torque", type=float, metavar="N*m", help="peak torque limit")
    size.add_argument("--max-current", type=float, metavar="A", help="peak current limit")
    size.add_argument("--max-power", type=float, metavar="W",
                      help="peak electrical power limit")
    size.set_defaults(run=size_command)

    sweep = commands.add_parser(
        "sweep", help="any lift-file keys over a grid or a Latin hypercube sample; every "
        "summary metric out", description="A full grid (--grid KEY=FROM:TO:N ...) or a "
        "Latin hypercube sample (--samples N --vary KEY=FROM:TO ...) of designs; writes "
        "DIR/designs.csv and .parquet with the summary metrics of each.",
        formatter_class=_MetricsHelp)
    _add_common(sweep)
    sweep.add_argument("--grid", action="append", metavar="KEY=FROM:TO:N",
                       help="grid values of a key (FROM:TO:N or a,b,c); repeat for more")
    sweep.add_argument("--samples", type=int, help="Latin hypercube sample size")
    sweep.add_argument("--vary", action="append", metavar="KEY=FROM:TO",
                       help="with --samples: the range of a key; repeat for more")
    sweep.add_argument("--seed", type=int, help="with --samples: sample seed (default 0)")
    sweep.add_argument("--metrics", help="comma-separated metric columns (default: all: "
                       f"{_SWEEP_METRICS})")
    sweep.set_defaults(run=sweep_command)

    tune = commands.add_parser(
        "tune", help="PID gains by optimisation (ITAE under overshoot, voltage and torque "
        "limits), compared with the lift file's gains", description="Sample the gains "
        "around the lift file's, then refine the best with Nelder-Mead; writes step "
        "response plots of both gain sets, report.html, tuned.yaml and tuning.json.")
    _add_common(tune)
    tune.add_argument("--max-overshoot", type=float, default=2.0, metavar="PERCENT",
                      help="overshoot limit, %% of the move (default 2)")
    tune.add_argument("--max-torque", type=float, metavar="N*m", help="peak torque limit")
    tune.add_argument("--max-current", type=float, metavar="A", help="peak current limit")
    tune.add_argument("--max-voltage", type=float, metavar="V", help="peak voltage limit "
                      "(the controller's limiter already caps it at voltage_limit)")
    tune.add_argument("--samples", type=int, default=8,
                      help="Latin hypercube samples of the gains (default 8)")
    tune.add_argument("--iterations", type=int, default=60,
                      help="Nelder-Mead run budget (default 60)")
    tune.add_argument("--span", type=float, default=4.0,
                      help="samples within gains/span .. gains*span (default 4)")
    tune.add_argument("--seed", type=int, default=0, help="sample seed (default 0)")
    tune.add_argument("--method", choices=("optimise", "poles"), default="optimise",
                      help="optimise: the search above (default); poles: place the dominant "
                      "closed-loop poles on the linearisation, then run the nonlinear lift")
    tune.add_argument("--settling-time", type=float, default=10.0, metavar="S",
                      help="poles: 2%% settling time of the dominant pair (default 10 s)")
    tune.add_argument("--damping", type=float, default=0.9,
                      help="poles: damping ratio of the dominant pair (default 0.9)")
    tune.add_argument("--controller", choices=("pid", "state_feedback"), default="pid",
                      help="poles: design the lift's PID (default) or a state feedback "
                      "(every pole placed: the pair and the motor's two fast ones)")
    tune.add_argument("--schedule", action="store_true",
                      help="poles: schedule the gains over the platform height "
                      "(a scheduled_pid keeping the poles over the stroke)")
    tune.set_defaults(run=tune_command)


_SWEEP_METRICS = "{sweep_metrics}"  # placeholder: the names load the studies (numpy, casadi)


class _MetricsHelp(argparse.HelpFormatter):
    """Help that names the sweep metrics, imported only when help is printed."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        text = super()._get_help_string(action)
        if text is not None and _SWEEP_METRICS in text:
            from bondlift.scissor.studies.study import SWEEP_METRICS

            text = text.replace(_SWEEP_METRICS, ", ".join(SWEEP_METRICS))
        return text


def _add_common(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("lift", type=Path, nargs="?", help="lift file (.yaml)")
    parser.add_argument("--preset", help="a preset instead of a file (see 'bondlift presets')")
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                        help="fix a lift-file key for every design (e.g. "
                        "scenario.duration=20)")
    parser.add_argument("--out", type=Path, help="output folder (default: "
                        "bondlift-out/NAME-COMMAND); rerun with the same folder to resume")
    parser.add_argument("--workers", type=int, help="local worker processes (default: "
                        "every core)")
    parser.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                        help="run on this Dask distributed scheduler instead")
    parser.add_argument("--quiet", action="store_true", help="no progress bar, no table")
    parser.add_argument("--max-designs", type=int, metavar="N",
                        help="refuse a study of more than N designs (default 100000, or "
                        "BONDLIFT_MAX_DESIGNS; see docs/limits.md)")


def design_limit_of(arguments: argparse.Namespace) -> int:
    """The most designs the command may run (``--max-designs``, else the default).

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.scissor.studies.designs import design_limit

    return design_limit(getattr(arguments, "max_designs", None))


# ------------------------------------------------------------------ shared steps
def _rate_column():
    from rich.progress import ProgressColumn
    from rich.text import Text

    class _Rate(ProgressColumn):
        def render(self, task) -> Text:
            speed = task.finished_speed or task.speed
            return Text("" if speed is None else f"{speed:.3g} designs/s")

    return _Rate()


class StudyProgress:
    """A progress bar of designs finished, with their rate and the time remaining.

    Parameters
    ----------
    label
        What is run, shown before the bar.
    quiet
        Show nothing.
    """

    def __init__(self, label: str, quiet: bool = False) -> None:
        self.label, self.quiet = label, quiet
        self.progress: Progress | None = None
        self.task: TaskID | None = None
        self.start = 0

    def __enter__(self) -> StudyProgress:
        return self

    def __call__(self, done: int, total: int) -> None:
        if self.quiet:
            return
        if self.progress is None:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeRemainingColumn,
            )

            self.start = done
            self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                     MofNCompleteColumn(), _rate_column(), TimeRemainingColumn(),
                                     console=Console(file=sys.stderr), transient=True)
            self.progress.start()
            self.task = self.progress.add_task(self.label, total=total, completed=done)
            return
        if self.task is not None:
            self.progress.update(self.task, completed=done, total=total)

    def __exit__(self, *exc_info: object) -> None:
        if self.progress is not None:
            self.progress.stop()


def execute(study: Study, out: Path, arguments: argparse.Namespace, label: str,
            command: str) -> StudyOutcome:
    """Run ``study`` into ``out`` on the executor the command line chose.

    Parameters
    ----------
    study
        The designs to run.
    out
        The study folder.
    arguments
        The parsed command line.
    label
        The lift's source, for messages.
    command
        The command's name, recorded in the manifest.
    """
    from bondlift.scissor.spec import lift_to_dict
    from bondlift.scissor.studies.executors import open_executor
    from bondlift.scissor.studies.study import run_study

    manifest = {"command": command, "argv": sys.argv[1:], "lift": lift_to_dict(study.base)}
    with open_executor(arguments.workers, arguments.scheduler) as executor, \
            StudyProgress(f"{command} {study.base.name}", arguments.quiet) as progress:
        try:
            return located(label, lambda: run_study(study, out, executor, progress, manifest))
        except KeyboardInterrupt:
            sys.stderr.write(f"bondlift: {command} interrupted; finished designs are kept in "
                             f"{out / 'results.jsonl'}: run the same command to resume\n")
            raise


def _report_outcome(outcome: StudyOutcome, out: Path, command: str, quiet: bool) -> None:
    print(f"{command}: {len(outcome.rows)} designs ({outcome.computed} computed, "
          f"{outcome.reused} from an earlier run, {outcome.failed} failed) in "
          f"{outcome.seconds:.3g} s; wrote {out / 'designs.csv'}")
    if quiet or len(outcome.rows) > 40:
        return
    from bondlift.scissor.studies.study import table

    header, rows = table(outcome)
    print("  ".join(header))
    for row in rows:
        print("  ".join("" if v is None else f"{v:.4g}" if isinstance(v, float) else str(v)
                        for v in row))


def _stem(key: str) -> str:
    return re.sub(r"[^A-Za-z0-9_]+", "_", key)


# ------------------------------------------------------------------ size
def size_command(arguments: argparse.Namespace) -> int:
    """``bondlift size``: motor sizing over a grid of designs.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    check_numbers(arguments, positive=("rated_torque", "max_torque", "max_current",
                                       "max_power"))
    limit = design_limit_of(arguments)
    from bondlift.scissor.studies.designs import check_axes, grid_designs, parse_grid
    from bondlift.scissor.studies.study import size_study

    spec, label = lift_source(arguments)
    base = located(label, lambda: study_base(spec, arguments))
    if base.drive.type == "force":
        raise ModelError("sizing needs a motor or hydraulic drive ('drive: {type: motor, "
                         "...}' or '{type: hydraulic, ...}'); a prescribed force has nothing "
                         "to size", f"{label}: scissor_lift.drive.type")
    if base.drive.type == "hydraulic" and arguments.inverse:
        raise ModelError("inverse dynamics sizes a motor drive; a hydraulic lift is sized "
                         "by its closed-loop runs", f"{label}: --inverse")
    if arguments.inverse and (base.scenario.reference == "step"
                              or base.scenario.max_speed is None):
        raise ModelError("inverse dynamics follows a motion profile: add --profile ramp or "
                         "--profile scurve with --max-speed", f"{label}: --inverse")
    axes = located(label, lambda: [parse_grid(text, "--vary", limit)
                                       for text in arguments.vary])
    located(label, lambda: check_axes(base, axes))
    study = size_study(base, grid_designs(axes, limit), rated_torque=arguments.rated_torque,
                       max_torque=arguments.max_torque, max_current=arguments.max_current,
                       max_power=arguments.max_power, inverse=arguments.inverse or None)
    out = output_folder(arguments.out or default_output(base.name, "size"), create=False)
    outcome = execute(study, out, arguments, label, "size")
    write_size_plots(outcome, out)
    _report_outcome(outcome, out, "size", arguments.quiet)
    return 0


def write_size_plots(outcome: StudyOutcome, out: Path) -> list[Path]:
    """Motor torque against link length (or the first varied key), one curve per other.

    Parameters
    ----------
    outcome
        The finished study.
    out
        The study folder.
    """
    from bondlift.reporting.plots import save_figure
    from bondlift.scissor.studies.figures import torque_against_key

    varied = outcome.study.varied
    x_key = next((k for k in ("link_length", "link.length", "scissor_lift.link.length")
                  if k in varied), varied[0])
    if outcome.study.base.drive.type == "hydraulic":
        figure = torque_against_key(outcome.study.designs, outcome.rows, x_key,
                                    ("peak_cylinder_pressure", "peak_cylinder_force"))
        saved = save_figure(figure, out / f"pressure_vs_{_stem(x_key)}")
        return saved + save_figure(_pressure_against_height(outcome),
                                   out / "pressure_vs_height")
    figure = torque_against_key(outcome.study.designs, outcome.rows, x_key)
    return save_figure(figure, out / f"torque_vs_{_stem(x_key)}")


def _pressure_against_height(outcome: StudyOutcome) -> Any:
    """The holding pressure and force against height of each design that ran."""
    from bondlift.scissor.hydraulic_drive import static_pressure_curve
    from bondlift.scissor.spec import with_overrides
    from bondlift.scissor.studies.figures import pressure_against_height

    curves: list = []
    peaks: list[tuple[float, float, float] | None] = []
    for design, row in zip(outcome.study.designs, outcome.rows, strict=True):
        values = row.get("metrics") or {}
        if values.get("peak_cylinder_pressure") is None:
            continue  # refused or failed: nothing ran
        spec = with_overrides(outcome.study.base, design)
        label = ", ".join(f"{k} = {v:.4g}" for k, v in design.items())
        curves.append((label, *static_pressure_curve(spec)))
        force, height = (values.get("peak_cylinder_force"),
                         values.get("height_at_peak_cylinder_pressure"))
        peaks.append(None if force is None or height is None else
                     (float(values["peak_cylinder_pressure"]), float(force), float(height)))
    return pressure_against_height(curves, peaks)


# ------------------------------------------------------------------ sweep
def sweep_command(arguments: argparse.Namespace) -> int:
    """``bondlift sweep``: any metrics over a grid or a sample of designs.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    limit = design_limit_of(arguments)
    from bondlift.scissor.studies.designs import (
        check_axes,
        grid_designs,
        parse_grid,
        parse_range,
        sample_designs,
    )
    from bondlift.scissor.studies.evaluate import ALL_METRICS
    from bondlift.scissor.studies.study import SWEEP_METRICS, Study

    spec, label = lift_source(arguments)
    base = located(label, lambda: study_base(spec, arguments))
    if arguments.samples is not None:
        if arguments.grid:
            raise ModelError("give --grid, or --samples with --vary, not both", "command line")
        if not arguments.vary:
            raise ModelError("--samples needs the ranges: --vary KEY=FROM:TO ...", "--samples")
        axes = located(label, lambda: [parse_range(t, "--vary") for t in arguments.vary])
        designs = located(label, lambda: sample_designs(axes, arguments.samples,
                                                        arguments.seed or 0, limit))
    else:
        if not arguments.grid:
            raise ModelError("give --grid KEY=FROM:TO:N ..., or --samples N --vary "
                             "KEY=FROM:TO ...", "command line")
        if arguments.vary:
            raise ModelError("--vary goes with --samples; a grid is --grid KEY=FROM:TO:N",
                             "--vary")
        if arguments.seed is not None:
            raise ModelError("--seed goes with --samples; a grid has no randomness", "--seed")
        axes = located(label, lambda: [parse_grid(t, "--grid", limit)
                                       for t in arguments.grid])
        designs = located(label, lambda: grid_designs(axes, limit))
    located(label, lambda: check_axes(base, axes, "--grid" if arguments.samples is None
                                       else "--vary"))
    columns = SWEEP_METRICS
    if arguments.metrics:
        columns = tuple(m.strip() for m in arguments.metrics.split(",") if m.strip())
        for metric in columns:
            if metric not in ALL_METRICS:
                raise ModelError(f"unknown metric {metric!r} (metrics: "
                                 f"{', '.join(ALL_METRICS)})", "--metrics")
    study = Study(base, designs, {"kind": "sweep"}, columns)
    out = output_folder(arguments.out or default_output(base.name, "sweep"), create=False)
    outcome = execute(study, out, arguments, label, "sweep")
    _report_outcome(outcome, out, "sweep", arguments.quiet)
    return 0


# ------------------------------------------------------------------ tune
def tune_command(arguments: argparse.Namespace) -> int:
    """``bondlift tune``: PID gains by optimisation under overshoot, voltage and torque limits.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    if getattr(arguments, "method", "optimise") == "poles":
        from bondlift.cli.control_commands import tune_poles_command

        return tune_poles_command(arguments)
    check_numbers(arguments, positive=("max_torque", "max_current", "max_voltage", "span"),
                  at_least_zero=("max_overshoot", "samples", "iterations"))
    if not 0 <= arguments.seed < 2**32:
        raise ModelError(f"must be a whole number from 0 to 2**32 - 1, got {arguments.seed}",
                         "--seed")
    from bondlift.scissor.studies.designs import check_design_count

    check_design_count(1 + arguments.samples + arguments.iterations,
                       design_limit_of(arguments), "--samples + --iterations")
    from bondlift.scissor.spec import with_overrides
    from bondlift.scissor.studies.executors import open_executor
    from bondlift.scissor.studies.tuning import tune

    spec, label = lift_source(arguments)
    base = located(label, lambda: study_base(spec, arguments))
    limits = {"max_overshoot": arguments.max_overshoot, "max_torque": arguments.max_torque,
              "max_current": arguments.max_current, "max_voltage": arguments.max_voltage}
    out = output_folder(arguments.out or default_output(base.name, "tune"), create=False)
    with open_executor(arguments.workers, arguments.scheduler) as executor, \
            StudyProgress(f"tune {base.name}", arguments.quiet) as progress:
        try:
            outcome = located(label, lambda: tune(
                base, executor, limits, arguments.samples, arguments.iterations,
                arguments.span, arguments.seed, out, progress))
        except KeyboardInterrupt:
            sys.stderr.write(f"bondlift: tune interrupted; the runs so far are kept in "
                             f"{out / 'results.jsonl'}: run the same command to resume\n")
            raise
    tuned = with_overrides(base, outcome.tuned_gains)
    write_tuning_report(base, tuned, outcome, out)
    _print_tuning(outcome, out)
    return 0


def write_tuning_report(base: LiftSpec, tuned: LiftSpec, outcome, out: Path) -> None:
    """Step responses of both gain sets, report.html, tuned.yaml and tuning.json.

    Parameters
    ----------
    base
        The lift with its original gains.
    tuned
        The lift with the tuned gains.
    outcome
        The tuning's outcome.
    out
        The output folder.
    """
    from bondlift.reporting.plots import save_figure
    from bondlift.reporting.report import write_report
    from bondlift.scissor.simulation import prepare_stored, run, store_prepared
    from bondlift.scissor.spec import lift_to_dict, save_lift
    from bondlift.scissor.studies.evaluate import design_metrics
    from bondlift.scissor.studies.figures import step_responses

    prepared = prepare_stored(base)
    runs = {"preset gains": (base, run(prepared), outcome.preset_gains,
                             outcome.preset_objective),
            "tuned gains": (tuned, run(prepared.for_design(tuned)), outcome.tuned_gains,
                            outcome.tuned_objective)}
    store_prepared(prepared)  # for the next command
    figure = step_responses({f"{name} ({_gains_text(gains)})": lift_run.series
                             for name, (_, lift_run, gains, _) in runs.items()})
    figures = save_figure(figure, out / "step_response")
    pages = {}
    for name, (spec, lift_run, gains, value) in runs.items():
        metrics = design_metrics(spec, lift_run)
        summary = {**lift_run.summary, "itae": metrics["itae"],
                   "objective": value if math.isfinite(value) else None,
                   **{key: gain for key, gain in gains.items()}}
        pages[name] = {"summary": summary, "figures": [figures[0]], "animation": None}
    limits = {k: v for k, v in outcome.limits.items() if v is not None}
    write_report(out / "report.html", f"bondlift tune: {base.name}", pages,
                 {"limits": limits, **lift_to_dict(tuned)})
    save_lift(tuned, out / "tuned.yaml")
    record = {"limits": limits, "evaluations": len(outcome.history),
              "improvement": outcome.improvement,
              "preset": {"gains": outcome.preset_gains,
                         "objective": _finite(outcome.preset_objective),
                         "metrics": outcome.preset_row.get("metrics")},
              "tuned": {"gains": outcome.tuned_gains,
                        "objective": _finite(outcome.tuned_objective),
                        "metrics": outcome.tuned_row.get("metrics")}}
    with atomic_write(out / "tuning.json") as handle:
        json.dump(record, handle, indent=2)
        handle.write("\n")


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _gains_text(gains: dict[str, float]) -> str:
    units = {"controller.kp": "V/m", "controller.ti": "s", "controller.td": "s"}
    return ", ".join(f"{k.split('.')[-1]} {v:.4g} {units.get(k, '')}".strip()
                     for k, v in gains.items())


def _print_tuning(outcome, out: Path) -> None:
    before, after = outcome.preset_objective, outcome.tuned_objective
    print(f"tune: objective (ITAE with limit penalties) {before:.4g} -> {after:.4g} "
          f"({-100 * outcome.improvement:+.1f} %) after {len(outcome.history)} runs")
    print(f"  preset gains: {_gains_text(outcome.preset_gains)}")
    print(f"  tuned gains:  {_gains_text(outcome.tuned_gains)}")
    print(f"  wrote {out / 'report.html'}, {out / 'tuned.yaml'}")
