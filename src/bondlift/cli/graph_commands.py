"""Commands on bond graph netlists: ``simulate``, ``causality``, ``equations``.

``simulate``, ``causality`` and ``equations`` also take a lift file (or ``--preset``): they
hand it to :mod:`bondlift.cli.lift_commands`."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import TYPE_CHECKING

from bondlift.cli.inputs import is_lift_file, lift_source, located, read
from bondlift.errors import ModelError, SimulationError, closest
from bondlift.io.files import atomic_write, default_output, output_folder
from bondlift.numerics.methods import METHODS

if TYPE_CHECKING:  # heavy modules (sympy, casadi, pint) load in the commands that use them
    from bondlift.numerics.compiled import CompiledModel
    from bondlift.numerics.result import Result


def register(commands: argparse._SubParsersAction) -> None:
    """Add the netlist commands to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The subcommands of the ``bondlift`` parser.
    """
    run = commands.add_parser("simulate", help="simulate a lift file or a bond graph netlist",
                              description="Simulate a lift file (or --preset) or a netlist; "
                              "write timeseries.csv, summary.json, plots (and for a lift an "
                              "animation and report.html) to the output folder.")
    run.add_argument("file", type=Path, nargs="?", help="lift file or netlist (.yaml)")
    run.add_argument("--preset", help="simulate a lift preset (see 'bondlift presets')")
    run.add_argument("--no-animation", action="store_true", help="lift: skip the GIF")
    run.add_argument("--t-end", type=float, help="final time (s), overrides simulate.t_end")
    run.add_argument("--dt-out", type=float, help="output interval (s)")
    run.add_argument("--method", choices=METHODS, help="solver (default cvodes)")
    run.add_argument("--rtol", type=float, help="relative tolerance")
    run.add_argument("--atol", type=float, help="absolute tolerance")
    run.add_argument("--out", type=Path, help="output folder (default: bondlift-out/NAME)")
    run.add_argument("--plot", action="store_true", help="also write timeseries.png/.svg")
    run.add_argument("--svg", action="store_true",
                     help="lift: also write every figure as SVG (vector) beside its PNG "
                          "(takes a third longer)")
    run.add_argument("--quiet", action="store_true", help="no progress bar")
    run.set_defaults(run=simulate_command)

    causality = commands.add_parser("causality", help="print the causality assignment, the "
                                    "storage eliminated and the states that remain")
    causality.add_argument("file", type=Path, nargs="?", help="netlist or lift file (.yaml)")
    causality.add_argument("--preset", help="a lift preset instead of a file")
    causality.set_defaults(run=causality_command)

    equations = commands.add_parser("equations", help="print the state equations")
    equations.add_argument("file", type=Path, nargs="?", help="netlist or lift file (.yaml)")
    equations.add_argument("--preset", help="a lift preset instead of a file")
    equations.add_argument("--latex", action="store_true", help="print LaTeX")
    equations.set_defaults(run=equations_command)


def graph_of(arguments: argparse.Namespace):
    """The bond graph named on the command line, a label and the preferred states.

    The bond graph named on the command line (netlist, lift file or preset), a label.

    Also the states the netlist prefers to keep independent (none for a lift).

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.scissor.simulation import build_lift_graph

    if arguments.preset or (arguments.file is not None and is_lift_file(
            arguments.file)):
        spec, label = lift_source(arguments)
        return located(label, lambda: build_lift_graph(spec)), label, []
    if arguments.file is None:
        raise ModelError("give a netlist, a lift file or --preset NAME", "command line")
    netlist = read(arguments.file)
    return netlist.graph, str(arguments.file), netlist.simulation.prefer_states


def causality_command(arguments: argparse.Namespace) -> int:
    """``bondlift causality``: the causal assignment and what is eliminated.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.core.causality import assign_causality
    from bondlift.core.equations import derive_equations
    from bondlift.numerics.compiled import compile_system

    graph, label, prefer = graph_of(arguments)
    causal = located(label, lambda: assign_causality(graph))
    print(causal.describe())
    system = located(label, lambda: derive_equations(causal))
    print(f"eliminated (derivative causality, solved from the motion): "
          f"{', '.join(d.element for d in system.dependent) or 'none'}")
    print(f"ideal constraints (Lagrange multipliers): "
          f"{', '.join(c.element for c in system.constraints) or 'none'}")
    print(f"states of the equations ({len(system.states)}): {', '.join(system.state_names)}")
    if system.constraints:
        model = located(label, lambda: compile_system(system, prefer=prefer))
        if model.partition is None:
            print("coordinate partitioning: not possible (redundant constraints); every "
                  "momentum is integrated and the multipliers hold the constraints")
        else:
            print(f"recovered from the constraints ({len(model.dependent_state_names)}): "
                  f"{', '.join(model.dependent_state_names)}")
            print(f"integrated ({len(model.state_names)}): {', '.join(model.state_names)} "
                  f"(condition number of the partition at the start "
                  f"{model.partition.condition:.3g})")
    return 0


def equations_command(arguments: argparse.Namespace) -> int:
    """``bondlift equations``: the state equations as text or LaTeX.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.core.equations import derive_equations

    graph, label, _ = graph_of(arguments)
    system = located(label, lambda: derive_equations(graph))
    print(system.to_latex() if arguments.latex else system.to_text())
    return 0


def check_outputs(model: CompiledModel, outputs: list[str]) -> None:
    """Raise ModelError for an output name the model does not have.

    Parameters
    ----------
    model
        The compiled model.
    outputs
        Output names asked for.
    """
    known = set(model.output_names) | set(model.state_names)
    for name in outputs:
        if name not in known:
            match = closest(name, sorted(known))
            hint = f"did you mean {match!r}?" if match else "use ELEMENT.e, .f, .power, " \
                ".p (I), .q (C), a signal or an integrator"
            raise ModelError(f"unknown output; {hint}", f"outputs: {name!r}")


def simulate_command(arguments: argparse.Namespace) -> int:
    """``bondlift simulate`` of a netlist (a lift file goes to the lift command).

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.cli import lift_commands

    if arguments.preset or (arguments.file is not None and is_lift_file(
            arguments.file)):
        return lift_commands.simulate_command(arguments)
    if arguments.svg:
        raise ModelError("applies to lift files and presets (a netlist's --plot writes "
                         "timeseries.png and .svg)", "--svg")
    from bondlift.cli.progress import SimulationProgress
    from bondlift.core.equations import derive_equations
    from bondlift.numerics.compiled import StopEvent, compile_system
    from bondlift.numerics.simulate import simulate

    if arguments.file is None:
        raise ModelError("give a lift file, a netlist or --preset NAME", "command line")
    if arguments.no_animation:
        raise ModelError("only for a lift file or preset (a netlist run has no animation)",
                         "--no-animation")
    netlist = read(arguments.file)
    out = output_folder(arguments.out or default_output(netlist.graph.name))
    options = netlist.simulation
    for key in ("t_end", "dt_out", "method", "rtol", "atol"):
        value = getattr(arguments, key)
        if value is not None:
            setattr(options, key, value)
    model = located(arguments.file, lambda: compile_system(
        derive_equations(netlist.graph), prefer=netlist.simulation.prefer_states,
        pivoting=netlist.simulation.pivoting))
    outputs = netlist.outputs or list(model.full_state_names)
    located(arguments.file, lambda: check_outputs(model, outputs))
    events = [StopEvent(name, expression, direction)
              for name, expression, direction in options.stop_when]
    with SimulationProgress(f"simulating {netlist.graph.name}", options.t_end,
                            arguments.quiet) as progress:
        try:
            result = located(arguments.file, lambda: simulate(
                model, options.t_end, options.dt_out, method=options.method,
                rtol=options.rtol, atol=options.atol, events=events, progress=progress))
        except SimulationError as exc:
            write_outputs(out, exc.partial, outputs, partial=True)
            raise
    write_outputs(out, result, outputs, partial=False, plot=arguments.plot)
    if not arguments.quiet:
        print(f"{netlist.graph.name}: {result.status}, t = {result.time[-1]:.6g} s, "
              f"{result.statistics.get('steps', 0)} steps, "
              f"{result.statistics['wall_time'] * 1e3:.1f} ms; wrote {out}/timeseries.csv, "
              f"{out}/summary.json")
    return 0


def write_outputs(out: Path, result: Result | None, outputs: list[str], partial: bool,
                  plot: bool = False) -> None:
    """Write the CSV and summary; a failed run's files are named and marked partial.

    Parameters
    ----------
    out
        The output folder (made if missing).
    result
        The run's result, or ``None`` where it failed before any output.
    outputs
        The columns to write.
    partial
        The run failed: write ``*.partial.csv`` and mark the summary.
    plot
        Also plot the outputs.
    """
    out.mkdir(parents=True, exist_ok=True)
    if partial:
        (out / "timeseries.csv").unlink(missing_ok=True)  # never leave a stale complete file
        if result is not None:
            result.to_csv(out / "timeseries.partial.csv", outputs)
            summary = result.summary(outputs)
        else:
            summary = {"status": "failed"}
        summary["partial"] = True
        with atomic_write(out / "summary.json") as handle:
            json.dump(summary, handle, indent=2)
        return
    (out / "timeseries.partial.csv").unlink(missing_ok=True)
    assert result is not None  # only a failed (partial) run may have none
    result.to_csv(out / "timeseries.csv", outputs)
    result.write_summary(out / "summary.json", outputs)
    if plot:
        from bondlift.reporting.plots import plot_result, save_figure

        save_figure(plot_result(result, outputs), out / "timeseries")
