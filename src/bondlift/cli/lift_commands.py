"""Scissor-lift commands: ``simulate`` (lift files), ``kinematics``, ``demo``, ``presets``,
``export``.

The commands parse arguments, call the library and print: the outputs are written by
:mod:`bondlift.reporting.outputs` (which returns the files it wrote), the report by
:mod:`bondlift.reporting.lift_report`, the demo by :mod:`bondlift.reporting.demo`.
"""

from __future__ import annotations

import argparse
import math
import os
from pathlib import Path
from typing import TYPE_CHECKING

from bondlift.cli.inputs import is_lift_file, lift_source, located, read
from bondlift.errors import ModelError
from bondlift.io.files import atomic_write, default_output, output_file, output_folder

if TYPE_CHECKING:  # heavy modules (numpy, sympy, casadi, pint) load in the commands
    import numpy as np

    from bondlift.cli.progress import PhaseProgress, SimulationProgress
    from bondlift.reporting.figure_workers import FigureWorkers
    from bondlift.scissor.simulation import LiftRun, PreparedLift
    from bondlift.scissor.spec import LiftSpec


def register(commands: argparse._SubParsersAction) -> None:
    """Add the lift commands to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The subcommands of the ``bondlift`` parser.
    """
    kinematics = commands.add_parser("kinematics", help="closed-form kinematics and statics "
                                     "of a lift over a range of heights")
    _add_lift_source(kinematics)
    kinematics.add_argument("--heights", default=None, metavar="FROM:TO:N",
                            help="platform heights (m), e.g. 4:6:21 (default: the scenario's)")
    kinematics.add_argument("--out", type=Path, help="also write the table as CSV")
    kinematics.set_defaults(run=kinematics_command)

    presets = commands.add_parser("presets", help="list the lift presets")
    presets.set_defaults(run=presets_command)

    cache = commands.add_parser("cache", help="show what the cache of compiled lifts holds "
                                "(native code, stored models; $BONDLIFT_CACHE), or --clear it")
    cache.add_argument("--clear", action="store_true",
                       help="remove it all: the next run of each lift compiles again")
    cache.set_defaults(run=cache_command)

    export = commands.add_parser("export", help="write a lift's generated bond graph as a "
                                 "netlist that 'bondlift simulate' runs (-o), or a lift or a "
                                 "netlist as an FMU (--fmu)")
    _add_lift_source(export)
    export.add_argument("-o", "--output", type=Path, help="netlist file (lift only)")
    export.add_argument("--fmu", type=Path, metavar="MODEL.fmu",
                        help="write a Functional Mock-up Unit (FMI 2.0, model exchange and "
                             "co-simulation; needs a C compiler) of the lift or netlist")
    export.add_argument("--fmi", type=int, default=None, metavar="VERSION",
                        help="FMI version of --fmu: 2 (the default; 3 is refused)")
    export.add_argument("--fmu-input", action="append", default=[], metavar="SPEC",
                        help="netlist FMU: an input, PARAM, NAME=PARAM, NAME=P1+P2 or "
                             "NAME=rate:STATE (repeat; a lift has its own)")
    export.add_argument("--fmu-output", action="append", default=[], metavar="NAME",
                        help="netlist FMU: an output (repeat; default the netlist's outputs)")
    export.set_defaults(run=export_command)

    demo = commands.add_parser("demo", help="the paper's two experiments (up 5->6 m, down "
                               "5->4 m) on the paper-2stage preset, exact and parasitic "
                               "pins, and motor torque against link length; with a report")
    demo.add_argument("--out", type=Path, default=Path("bondlift-demo"), help="output folder")
    demo.add_argument("--quiet", action="store_true", help="no progress bar")
    demo.set_defaults(run=demo_command)


def _add_lift_source(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("lift", type=Path, nargs="?", help="lift file (.yaml)")
    parser.add_argument("--preset", help="a preset instead of a file (see 'bondlift presets')")


# ------------------------------------------------------------------ simulate
def simulate_command(arguments: argparse.Namespace) -> int:
    """``bondlift simulate`` of a lift file or preset: outputs and report.html.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.cli.progress import PhaseProgress
    from bondlift.reporting.figure_workers import FigureWorkers, warm_plotting

    # the processes drawing the figures are forked first: they import matplotlib while
    # this one reads the lift, compiles (or loads) and simulates it
    with FigureWorkers.started(warm=warm_plotting) as drawing:
        spec, label = lift_source(arguments)
        spec = located(label, lambda: with_command_line(spec, arguments))
        out = output_folder(arguments.out or default_output(spec.name))
        formats = ("png", "svg") if arguments.svg else ("png",)
        with PhaseProgress(spec.name, spec.scenario.duration, arguments.quiet) as progress:
            lift_run, artifacts = run_and_write(spec, label, out, quiet=arguments.quiet,
                                                animation=not arguments.no_animation,
                                                formats=formats, progress=progress,
                                                workers=drawing)
            progress.phase("report")
            report = write_report(out, spec, {"run": artifacts})
    if not arguments.quiet:
        print_summary(spec.name, lift_run, report)
    return 0


SCENARIO_OPTIONS = {"t_end": "scenario.duration", "dt_out": "scenario.output_step",
                    "rtol": "scenario.rtol", "atol": "scenario.atol"}
"""Command-line options of ``simulate`` and the lift-file keys they set."""


def with_command_line(spec: LiftSpec, arguments: argparse.Namespace) -> LiftSpec:
    """``spec`` with ``--t-end``, ``--dt-out``, ``--rtol`` and ``--atol`` applied.

    They are checked as the lift file's values are; ``--method`` is refused (lifts run
    CVODES BDF).

    Parameters
    ----------
    spec
        The lift file's or preset's lift.
    arguments
        The parsed command line of ``bondlift simulate``.
    """
    from bondlift.scissor.spec import with_overrides

    if getattr(arguments, "method", None) is not None:
        raise ModelError("lift runs use CVODES BDF, tuned for them; --method applies to "
                         "netlists only (set --rtol/--atol instead)", "--method")
    if getattr(arguments, "plot", False):
        raise ModelError("a lift run always writes its figures (PNG, and SVG with --svg; "
                         "listed in report.html); --plot applies to netlists only", "--plot")
    overrides = {key: getattr(arguments, option) for option, key in SCENARIO_OPTIONS.items()
                 if getattr(arguments, option, None) is not None}
    return with_overrides(spec, overrides) if overrides else spec


def run_and_write(spec: LiftSpec, label: str, out: Path, *, quiet: bool,
                  animation: bool = True, name: str = "", figures: bool = True,
                  formats: tuple[str, ...] = ("png",),
                  progress: PhaseProgress | None = None,
                  workers: FigureWorkers | None = None):
    """Simulate with a progress bar; the library writes the outputs.

    Simulate with a progress bar; the library writes the outputs (and, on failure, the
    partial files). Returns the run and its :class:`Artifacts`. The processes drawing
    the figures start before the build, drawing the lift's schematic and bond graph
    while this process compiles and solves.

    Parameters
    ----------
    spec
        The lift.
    label
        The lift's source, for messages.
    out
        The output folder.
    quiet
        No progress bar.
    animation
        Also write the animation.
    name
        Name of the run, prefixing its files.
    figures
        Also write the figures.
    formats
        Formats of the figures: ``("png",)`` or ``("png", "svg")``.
    progress
        The command's progress line, showing each phase (build, compile, solve, plots,
        animation); default a line of its own.
    workers
        Figure workers forked earlier (:meth:`FigureWorkers.started
        <bondlift.reporting.figure_workers.FigureWorkers.started>`), given this run's
        figures; default: forked here.
    """
    from contextlib import nullcontext

    from bondlift.cli.progress import PhaseProgress
    from bondlift.reporting.outputs import simulate_and_write, start_figures
    from bondlift.scissor.simulation import prepare_stored, store_prepared

    title = f"{spec.name} {name}".strip()
    with nullcontext(progress) if progress is not None else \
            PhaseProgress(title, spec.scenario.duration, quiet) as shown, \
            start_figures(spec, out, name=name, animation=animation, formats=formats,
                          workers=workers) \
            if figures else nullcontext(None) as drawing:
        # a lift of this structure compiled by an earlier command is loaded from the
        # model store (no build, no compile); else it is built, compiled and stored
        prepared = located(label, lambda: prepare_stored(spec, phase=shown.phase))
        outcome = located(label, lambda: simulate_and_write(
            spec, out, name=name, animation=animation, figures=figures, formats=formats,
            prepared=prepared, drawing=drawing, progress=shown, phase=shown.phase,
            step=shown.step, meanwhile=lambda: store_prepared(prepared)))
        return outcome


def write_report(out: Path, spec: LiftSpec, runs: dict, **options) -> Path:
    """report.html of ``runs`` (name -> Artifacts) in ``out``.

    Parameters
    ----------
    out
        The output folder.
    spec
        The lift.
    runs
        Run name to its :class:`Artifacts`.
    **options
        Passed on to :func:`write_lift_report`.
    """
    from bondlift.reporting.lift_report import RunMetadata, write_lift_report

    return write_lift_report(out / "report.html", spec, runs, metadata=RunMetadata.now(),
                             **options)


def print_summary(name: str, lift_run: LiftRun, report: Path) -> None:
    """One line of the run's main numbers, then its warnings.

    Parameters
    ----------
    name
        The run's name.
    lift_run
        The run.
    report
        The report file, named in the line.
    """
    s = lift_run.summary

    def show(value, unit, fmt=".3g"):
        return "n/a" if value is None else f"{value:{fmt}} {unit}"

    when = s.get("time_of_peak_motor_torque")
    at = f" at t = {when:.3g} s" if when is not None else ""
    print(f"{name}: {s['status']}; peak torque {show(s.get('peak_motor_torque'), 'N*m')}{at}, "
          f"RMS torque {show(s.get('rms_motor_torque'), 'N*m')}, "
          f"peak current {show(s.get('peak_motor_current'), 'A')}, overshoot "
          f"{show(s.get('overshoot'), '%')}, settling "
          f"{show(s.get('settling_time_2pct'), 's')}; wrote {report}")
    for warning in s["warnings"]:
        print(f"  warning: {warning}")


# ------------------------------------------------------------------ demo
def demo_command(arguments: argparse.Namespace) -> int:
    """``bondlift demo``: the library's demo into ``--out``; print where the report is.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.cli.progress import SimulationProgress
    from bondlift.reporting.demo import PRESET, run_demo

    def progress(label: str, duration: float) -> SimulationProgress:
        return SimulationProgress(label, duration, arguments.quiet)

    output_folder(arguments.out)
    outcome = located(f"preset {PRESET!r}", lambda: run_demo(arguments.out, progress=progress))
    if not arguments.quiet:
        for name, summary in outcome.summaries.items():
            print(f"{name}: peak torque {summary.get('peak_motor_torque'):.3g} N*m, "
                  f"RMS {summary.get('rms_motor_torque'):.3g} N*m, settling "
                  f"{summary.get('settling_time_2pct'):.3g} s")
        lengths = ", ".join(f"{row.link_length:g} m: {row.peak_torque:.3g}/{row.rms_torque:.3g}"
                            for row in outcome.sizing)
        print(f"peak/RMS motor torque (N*m) by link length: {lengths}")
    print(f"demo: the paper's two experiments on {PRESET!r}, exact and parasitic pins, and "
          f"motor torque against link length; open {outcome.report}")
    return 0


# ------------------------------------------------------------------ kinematics
def parse_heights(text: str) -> np.ndarray:
    """``"4:6:21"`` -> 21 heights from 4 m to 6 m.

    Parameters
    ----------
    text
        ``FROM:TO:N``, heights in m.
    """
    import numpy as np

    try:
        start, stop, count = text.split(":")
        low, high, number = float(start), float(stop), int(count)
    except ValueError:
        raise ModelError(f"{text[:60]!r} is not FROM:TO:N (e.g. 4:6:21)", "--heights") from None
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ModelError(f"heights must be finite numbers (m), got {text[:60]!r}", "--heights")
    if number < 1:
        raise ModelError("N must be at least 1", "--heights")
    try:
        limit = int(os.environ.get("BONDLIFT_MAX_HEIGHTS") or MAX_HEIGHTS)
    except ValueError:
        raise ModelError("must be a whole number", "BONDLIFT_MAX_HEIGHTS") from None
    if number > limit:
        raise ModelError(f"{number:,} heights is more than the limit of {limit:,}; give "
                         "fewer, or raise it with BONDLIFT_MAX_HEIGHTS=N (docs/limits.md)",
                         "--heights")
    return np.linspace(low, high, number)


MAX_HEIGHTS = 10_000
"""Heights of ``kinematics --heights`` and ``linearize --heights`` at the most (checked
before they are made); the environment variable ``BONDLIFT_MAX_HEIGHTS`` raises it."""


def kinematics_command(arguments: argparse.Namespace) -> int:
    """``bondlift kinematics``: closed-form kinematics and statics over heights.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    import numpy as np

    from bondlift.scissor.simulation import write_timeseries

    spec, label = lift_source(arguments)
    if arguments.heights is None:
        low, high = sorted((spec.scenario.initial_height, spec.scenario.target_height))
        heights = np.linspace(low, high, 11) if high > low else np.array([low])
    else:
        heights = parse_heights(arguments.heights)
    if arguments.out is not None:
        output_file(arguments.out)  # before the table is computed and printed
    from bondlift.scissor.kinematics import columns, kinematics_table

    table = located(label, lambda: kinematics_table(spec, heights))
    units = columns(spec)
    print("  ".join(f"{c} ({u})" for c, u in units.items()))
    for row in np.column_stack([table[c] for c in units]):
        print("  ".join("" if not np.isfinite(v) else f"{v:.6g}" for v in row))
    if arguments.out is not None:
        write_timeseries(table, arguments.out)
    return 0


def presets_command(arguments: argparse.Namespace) -> int:
    """``bondlift presets``: the presets, one line each.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    for name, lift in _preset_files().items():
        description = str(lift.get("description") or "")
        first = description.strip().splitlines()[0] if description.strip() else ""
        length = _metres(lift.get("link", {}).get("length"), f"preset {name!r}")
        print(f"{name:18s} {lift.get('stages')} stage(s), L = {length:g} m: {first}")
    return 0


def cache_command(arguments: argparse.Namespace) -> int:
    """``bondlift cache``: the cache folder's contents by kind, or ``--clear`` them.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.numerics import model_store
    from bondlift.numerics.native import cache_directory

    folder = cache_directory()
    if arguments.clear:
        files, size = model_store.clear_cache()
        print(f"removed {files} files ({size / 1e6:.1f} MB) from {folder}")
        return 0
    usage = model_store.cache_usage()
    limit = model_store.cache_limit()
    print(f"cache folder: {folder} (BONDLIFT_CACHE moves it; "
          f"store {'on' if model_store.enabled() else 'off: BONDLIFT_MODEL_STORE=0'})")
    print(f"stored models kept within {limit / 1e6:.0f} MB ({model_store.LIMIT_ENVIRONMENT}, "
          "MB), the least recently used removed first")
    words = {"native": "native-code libraries", "models": "stored compiled models",
             "fmu": "FMU builds", "other": "other files"}
    for kind, (files, size) in usage.items():
        if files or kind in ("native", "models"):
            print(f"  {words[kind]:24s} {files:5d} files {size / 1e6:9.1f} MB")
    return 0


def _preset_files() -> dict[str, dict]:
    # the presets' YAML as written: listing them needs no LiftSpec, whose quantities
    # would load pint (bondlift.scissor.presets parses and checks them in full)
    from importlib import resources

    from bondlift.io.yamlfile import load_yaml

    files = sorted((item for item in resources.files("bondlift.presets").iterdir()
                    if item.name.endswith(".yaml")), key=lambda item: item.name)
    return {item.name[:-len(".yaml")]: load_yaml(item.read_text(encoding="utf-8"))
            .get("scissor_lift", {}) for item in files}


def _metres(value: object, where: str) -> float:
    # "4 m" and plain numbers without pint; any other unit through bondlift.units
    text = str(value).strip()
    number = text[:-1].strip() if text.endswith(" m") else text
    try:
        return float(number)
    except ValueError:
        from bondlift.units import to_si

        return to_si(text, f"{where}: scissor_lift.link.length", "m")


def export_command(arguments: argparse.Namespace) -> int:
    """``bondlift export``: the generated bond graph as a netlist, or an FMU (``--fmu``).

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    if arguments.fmu is not None:
        return export_fmu_command(arguments)
    for option, value in (("--fmi", arguments.fmi), ("--fmu-input", arguments.fmu_input),
                          ("--fmu-output", arguments.fmu_output)):
        if value:
            raise ModelError("applies to --fmu only; add --fmu MODEL.fmu", option)
    if arguments.output is None:
        raise ModelError("give -o NETLIST (the lift's generated bond graph) or --fmu "
                         "MODEL.fmu", "command line")
    output_file(arguments.output)  # before the lift is built
    from bondlift.scissor.simulation import prepare

    spec, label = lift_source(arguments)
    prepared = located(label, lambda: prepare(spec))
    write_export(prepared, arguments.output)
    print(f"wrote {arguments.output}: {len(prepared.graph.flatten().elements)} elements, "
          f"{len(prepared.model.state_names)} states")
    return 0


def export_fmu_command(arguments: argparse.Namespace) -> int:
    """``bondlift export --fmu``: a lift or a netlist as an FMI 2.0 FMU.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    if arguments.output is not None:
        raise ModelError("give -o (a netlist) or --fmu (an FMU), one per command", "-o")
    version = 2 if arguments.fmi is None else arguments.fmi
    if version != 2:
        raise ModelError(f"FMI {version} is not written; bondlift exports FMI 2.0 (model "
                         "exchange and co-simulation in one FMU): give --fmi 2 or leave it "
                         "out", "--fmi")
    output_file(arguments.fmu)  # before anything is compiled
    from bondlift.fmu import export_fmu, exported_model

    if arguments.preset or (arguments.lift is not None and is_lift_file(arguments.lift)):
        if arguments.fmu_input or arguments.fmu_output:
            raise ModelError("a lift's FMU has the inputs of its linearisation and its "
                             "timeseries.csv columns as outputs; --fmu-input and --fmu-output "
                             "apply to netlists", "command line")
        from bondlift.scissor.simulation import prepare

        spec, label = lift_source(arguments)
        source = located(label, lambda: prepare(spec, jit=False))
    elif arguments.lift is None:
        raise ModelError("give a lift file, a netlist or --preset NAME", "command line")
    else:

        label, source = str(arguments.lift), read(arguments.lift)
    exported = located(label, lambda: exported_model(source, arguments.fmu_input,
                                                     arguments.fmu_output or None))
    path = located(label, lambda: export_fmu(exported, arguments.fmu, fmi_version=version))
    print(f"wrote {path}: FMI 2.0 model exchange and co-simulation, "
          f"{len(exported.model.state_names)} states, {len(exported.inputs)} inputs, "
          f"{len(exported.outputs)} outputs, {len(exported.model.parameter_names)} parameters")
    return 0


def write_export(prepared: PreparedLift, path: Path) -> None:
    """The generated graph as a netlist, starting from the same equilibrium state.

    Parameters
    ----------
    prepared
        The prepared lift.
    path
        The netlist file to write.
    """
    import yaml

    from bondlift.io.netlist import SimulationOptions, netlist_dict
    from bondlift.scissor.simulation import SERIES_COLUMNS, pin_force_columns

    spec = prepared.spec
    outputs = [c for c in SERIES_COLUMNS[1:] if c in prepared.model.output_names]
    outputs += pin_force_columns(spec.stages, spec.scenario.formulation)
    options = SimulationOptions(spec.scenario.duration, spec.scenario.output_step)
    assert prepared.graph is not None, "prepare() builds the graph (not prepare_stored)"
    data = netlist_dict(prepared.graph, outputs, options)
    model = prepared.model
    for name, value in zip(model.state_names, prepared.initial_state, strict=True):
        element = name.rpartition(".")[0]
        if name.endswith((".p", ".q")) and element in data["elements"]:
            data["initial"][element] = float(value)
    with atomic_write(path) as handle:
        handle.write(f"# generated by 'bondlift export' from lift {spec.name!r}\n")
        yaml.safe_dump(data, handle, sort_keys=False, default_flow_style=None, width=100)

