"""Scissor-lift commands: ``simulate`` (lift files), ``kinematics``, ``demo``, ``presets``,
``export``."""

from __future__ import annotations

import argparse
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import yaml

from bondlift.cli.progress import SimulationProgress
from bondlift.errors import BondliftError, ModelError, SimulationError
from bondlift.io.files import atomic_write
from bondlift.io.liftfile import LiftSpec, lift_to_dict, load_lift, load_preset, preset_names
from bondlift.io.netlist import SimulationOptions, netlist_dict
from bondlift.scissor.geometry import (
    angle_at_height,
    height_per_slider_travel,
    slider_position,
    static_slider_force,
)
from bondlift.scissor.simulation import (
    LiftRun,
    PreparedLift,
    design_of,
    motor_drive_of,
    prepare,
    run,
    write_timeseries,
)

KINEMATICS_COLUMNS = ("platform_height", "link_angle", "slider_position", "dH_ds",
                      "static_slider_force", "static_motor_torque")


def register(commands: argparse._SubParsersAction) -> None:
    """Add the lift commands to the ``bondlift`` parser."""
    kinematics = commands.add_parser("kinematics", help="closed-form kinematics and statics "
                                     "of a lift over a range of heights")
    _add_lift_source(kinematics)
    kinematics.add_argument("--heights", default=None, metavar="FROM:TO:N",
                            help="platform heights (m), e.g. 4:6:21 (default: the scenario's)")
    kinematics.add_argument("--out", type=Path, help="also write the table as CSV")
    kinematics.set_defaults(run=kinematics_command)

    presets = commands.add_parser("presets", help="list the lift presets")
    presets.set_defaults(run=presets_command)

    export = commands.add_parser("export", help="write a lift's generated bond graph as a "
                                 "netlist that 'bondlift simulate' runs")
    _add_lift_source(export)
    export.add_argument("-o", "--output", type=Path, required=True, help="netlist file")
    export.set_defaults(run=export_command)


def _add_lift_source(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("lift", type=Path, nargs="?", help="lift file (.yaml)")
    parser.add_argument("--preset", help="a preset instead of a file (see 'bondlift presets')")


def lift_source(arguments: argparse.Namespace) -> tuple[LiftSpec, str]:
    """The lift description named on the command line, and a label for messages."""
    if getattr(arguments, "preset", None):
        if getattr(arguments, "lift", None) is not None:
            raise ModelError("give a lift file or --preset, not both", "command line")
        return load_preset(arguments.preset), f"preset {arguments.preset!r}"
    path = getattr(arguments, "lift", None) or getattr(arguments, "file", None)
    if path is None:
        raise ModelError("give a lift file or --preset NAME", "command line")
    return load_lift(path), str(path)


def is_lift_file(path: Path) -> bool:
    """True if ``path`` is a YAML mapping with a top-level ``scissor_lift`` key."""
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError):
        return False
    return isinstance(data, dict) and "scissor_lift" in data


# ------------------------------------------------------------------ simulate
def simulate_lift(spec: LiftSpec, label: str, out: Path, quiet: bool,
                  animation: bool = True) -> int:
    """Simulate a lift scenario and write its outputs, plots and report to ``out``."""
    prepared = located(label, lambda: prepare(spec))
    lift_run = run_with_progress(prepared, label, quiet, out)
    write_run(out, spec, lift_run, animation)
    pages = {"run": {"summary": lift_run.summary, "figures": sorted(out.glob("*.png")),
                     "animation": out / "animation.gif" if animation else None}}
    write_lift_report(out / "report.html", spec, pages)
    if not quiet:
        _print_summary(spec.name, lift_run, out)
    return 0


def located(label: str, action):
    try:
        return action()
    except BondliftError as exc:
        raise exc.located(label) from None


def run_with_progress(prepared: PreparedLift, label: str, quiet: bool, out: Path,
                      name: str = "") -> LiftRun:
    scenario = prepared.spec.scenario
    with SimulationProgress(f"simulating {prepared.spec.name} {name}".strip(),
                            scenario.duration, quiet) as progress:
        try:
            return located(label, lambda: run(prepared, progress=progress))
        except SimulationError as error:
            _write_partial(out, getattr(error, "partial_run", None), name)
            raise


def _write_partial(out: Path, partial: LiftRun | None, name: str) -> None:
    out.mkdir(parents=True, exist_ok=True)
    stem = f"{name}_" if name else ""
    (out / f"{stem}timeseries.csv").unlink(missing_ok=True)
    summary = {"status": "failed", "partial": True}
    if partial is not None:
        write_timeseries(partial.series, out / f"{stem}timeseries.partial.csv")
        summary.update(_jsonable(partial.summary))
        summary["status"], summary["partial"] = "failed", True
    with atomic_write(out / f"{stem}summary.json") as handle:
        json.dump(summary, handle, indent=2)


def _jsonable(value):
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def write_run(out: Path, spec: LiftSpec, lift_run: LiftRun, animation: bool,
              name: str = "") -> None:
    """timeseries.csv, summary.json, plots and the GIF for one run."""
    from bondlift.reporting.animation import animate_lift
    from bondlift.reporting.lift_plots import write_lift_plots

    stem = f"{name}_" if name else ""
    out.mkdir(parents=True, exist_ok=True)
    (out / f"{stem}timeseries.partial.csv").unlink(missing_ok=True)
    write_timeseries(lift_run.series, out / f"{stem}timeseries.csv")
    summary = _jsonable({"lift": spec.name, "scenario": _scenario_label(spec),
                         **lift_run.summary})
    with atomic_write(out / f"{stem}summary.json") as handle:
        json.dump(summary, handle, indent=2)
        handle.write("\n")
    write_lift_plots(lift_run.series, out, prefix=stem)
    if animation:
        animate_lift(lift_run.series, spec.stages, spec.link.length, out / f"{stem}animation.gif")


def _scenario_label(spec: LiftSpec) -> str:
    scenario = spec.scenario
    return (f"{scenario.reference} {scenario.initial_height:g} m -> "
            f"{scenario.target_height:g} m, {scenario.formulation}")


def write_lift_report(path: Path, spec: LiftSpec, runs: dict) -> None:
    from bondlift.reporting.report import write_report

    write_report(path, f"bondlift: {spec.name}", runs, lift_to_dict(spec))


def _print_summary(name: str, lift_run: LiftRun, out: Path) -> None:
    s = lift_run.summary

    def show(value, unit, fmt=".3g"):
        return "n/a" if value is None else f"{value:{fmt}} {unit}"

    print(f"{name}: {s['status']}; peak torque {show(s['peak_motor_torque'], 'N*m')}, "
          f"peak current {show(s['peak_motor_current'], 'A')}, overshoot "
          f"{show(s['overshoot'], '%')}, settling {show(s['settling_time_2pct'], 's')}; "
          f"wrote {out}/report.html")
    for warning in s["warnings"]:
        print(f"  warning: {warning}")


# ------------------------------------------------------------------ demo
def demo_lift(out: Path, quiet: bool) -> int:
    """The paper's two experiments on the paper-2stage preset: up 5->6 m, down 5->4 m."""
    spec = load_preset("paper-2stage")
    moves = {"up": 6.0, "down": 4.0}
    pages, series = {}, {}
    for name, target in moves.items():
        scenario = replace(spec.scenario, initial_height=5.0, target_height=target)
        move = replace(spec, scenario=scenario)
        prepared = prepare(move)
        lift_run = run_with_progress(prepared, "preset 'paper-2stage'", quiet, out, name)
        write_run(out, move, lift_run, animation=True, name=name)
        pages[f"{name}: 5 m -> {target:g} m"] = {
            "summary": lift_run.summary, "figures": sorted(out.glob(f"{name}_*.png")),
            "animation": out / f"{name}_animation.gif"}
        series[f"{name} 5 -> {target:g} m"] = lift_run.series
        if not quiet:
            _print_summary(f"{spec.name} {name}", lift_run, out)
    from bondlift.reporting.lift_plots import plot_comparison
    from bondlift.reporting.plots import save_figure

    save_figure(plot_comparison(series), out / "comparison")
    pages = {"both moves": {"summary": {"warnings": []}, "figures": [out / "comparison.png"],
                            "animation": None}, **pages}
    write_lift_report(out / "report.html", spec, pages)
    print(f"demo: the paper's two experiments on 'paper-2stage'; open {out}/report.html")
    return 0


# ------------------------------------------------------------------ kinematics
def parse_heights(text: str) -> np.ndarray:
    """``"4:6:21"`` -> 21 heights from 4 m to 6 m."""
    try:
        start, stop, count = text.split(":")
        values = np.linspace(float(start), float(stop), int(count))
    except ValueError:
        raise ModelError(f"{text!r} is not FROM:TO:N (e.g. 4:6:21)", "--heights") from None
    if len(values) < 1:
        raise ModelError("N must be at least 1", "--heights")
    return values


def kinematics_table(spec: LiftSpec, heights: np.ndarray) -> dict[str, np.ndarray]:
    """The closed-form table of ``bondlift kinematics``, SI units."""
    design = design_of(spec)
    angles = np.array([angle_at_height(h, design.stages, design.length) for h in heights])
    force = static_slider_force(angles, design.stages, design.platform_weight,
                                design.links_weight)
    torque = (motor_drive_of(spec).holding_torque(force) if spec.drive.type == "motor"
              else np.full(len(heights), np.nan))
    return {"platform_height": heights, "link_angle": angles,
            "slider_position": slider_position(angles, design.length),
            "dH_ds": height_per_slider_travel(angles, design.stages),
            "static_slider_force": force, "static_motor_torque": torque}


def kinematics_command(arguments: argparse.Namespace) -> int:
    spec, label = lift_source(arguments)
    if arguments.heights is None:
        low, high = sorted((spec.scenario.initial_height, spec.scenario.target_height))
        heights = np.linspace(low, high, 11) if high > low else np.array([low])
    else:
        heights = parse_heights(arguments.heights)
    table = located(label, lambda: kinematics_table(spec, heights))
    units = ("m", "rad", "m", "-", "N", "N*m")
    print("  ".join(f"{c} ({u})" for c, u in zip(KINEMATICS_COLUMNS, units, strict=True)))
    for row in np.column_stack([table[c] for c in KINEMATICS_COLUMNS]):
        print("  ".join("" if not np.isfinite(v) else f"{v:.6g}" for v in row))
    if arguments.out is not None:
        write_timeseries(table, arguments.out)
    return 0


def presets_command(arguments: argparse.Namespace) -> int:
    for name in preset_names():
        spec = load_preset(name)
        first = spec.description.strip().splitlines()[0] if spec.description else ""
        print(f"{name:18s} {spec.stages} stage(s), L = {spec.link.length:g} m: {first}")
    return 0


def export_command(arguments: argparse.Namespace) -> int:
    spec, label = lift_source(arguments)
    prepared = located(label, lambda: prepare(spec))
    write_export(prepared, arguments.output)
    print(f"wrote {arguments.output}: {len(prepared.graph.flatten().elements)} elements, "
          f"{len(prepared.model.state_names)} states")
    return 0


def write_export(prepared: PreparedLift, path: Path) -> None:
    """The generated graph as a netlist, starting from the same equilibrium state."""
    from bondlift.scissor.simulation import SERIES_COLUMNS, pin_force_columns

    spec = prepared.spec
    outputs = [c for c in SERIES_COLUMNS[1:] if c in prepared.model.output_names]
    outputs += pin_force_columns(spec.stages, spec.scenario.formulation)
    options = SimulationOptions(spec.scenario.duration, spec.scenario.output_step)
    data = netlist_dict(prepared.graph, outputs, options)
    model = prepared.model
    for name, value in zip(model.state_names, prepared.initial_state, strict=True):
        element = name.rpartition(".")[0]
        if name.endswith((".p", ".q")) and element in data["elements"]:
            data["initial"][element] = float(value)
    with atomic_write(path) as handle:
        handle.write(f"# generated by 'bondlift export' from lift {spec.name!r}\n")
        yaml.safe_dump(data, handle, sort_keys=False, default_flow_style=None, width=100)

