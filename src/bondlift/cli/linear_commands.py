"""``bondlift linearize``: the linear model of a lift or a netlist at an operating point.

The command parses and prints; :mod:`bondlift.scissor.linear` linearises and
:func:`bondlift.reporting.linear_plots.write_linear_analysis` writes ``linear.json`` and
the figures (and returns what it wrote).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from bondlift.errors import ModelError
from bondlift.io.files import default_output, output_folder


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``linearize`` to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The sub-command action of the ``bondlift`` parser.
    """
    linear = commands.add_parser(
        "linearize", help="state-space model (A, B, C, D), poles, Bode and a small-step check "
        "of a lift at rest at a height or at a time of its run, or of a netlist",
        description="Linearise a lift file (or --preset) at rest at a height, over heights, "
        "or at the state of its run at a time; or a netlist at its initial state (--rest: "
        "at rest; --time: after a run), with --input parameters or rate perturbations. "
        "Writes linear.json and figures to the output folder.")
    linear.add_argument("lift", type=Path, nargs="?", metavar="FILE",
                        help="lift file or netlist (.yaml)")
    linear.add_argument("--preset", help="a lift preset instead of a file (see 'bondlift "
                        "presets')")
    where = linear.add_mutually_exclusive_group()
    where.add_argument("--height", type=float, metavar="H",
                       help="lift: platform height (m) of the static equilibrium (default: "
                            "the scenario's initial height)")
    where.add_argument("--heights", metavar="FROM:TO:N",
                       help="lift: a sweep of heights (m), e.g. 4:6:11: poles against height")
    where.add_argument("--time", type=float, metavar="T",
                       help="run up to T (s) and linearise there")
    linear.add_argument("--rest", action="store_true",
                        help="netlist: at rest (every rate zero) instead of the initial state")
    linear.add_argument("--input", action="append", default=[], metavar="SPEC",
                        help="netlist: an input, PARAM, NAME=PARAM, NAME=P1+P2 or "
                             "NAME=rate:STATE (repeat for several)")
    linear.add_argument("--output", action="append", default=[], metavar="NAME",
                        help="an output (repeat; default: the lift's motion, motor and pin "
                             "forces, or the netlist's outputs)")
    linear.add_argument("--out", type=Path, default=None,
                        help="output folder (default: bondlift-linear/NAME)")
    linear.add_argument("--no-plots", action="store_true", help="write linear.json only")
    linear.add_argument("--no-step", action="store_true",
                        help="lift: skip the nonlinear small-step comparison")
    linear.set_defaults(run=linearize_command)


def linearize_command(arguments: argparse.Namespace) -> int:
    """Linearise, write ``linear.json`` and the figures, print the poles.

    Parameters
    ----------
    arguments
        The parsed command line (source, operating point, inputs, outputs, folder).

    Returns
    -------
    int
        The exit code, 0.
    """
    from bondlift.cli.inputs import is_lift_file

    for option in ("height", "time"):
        value = getattr(arguments, option)
        if value is not None and not math.isfinite(value):
            raise ModelError(f"must be a finite number, got {value!r}", f"--{option}")
    if arguments.preset or (arguments.lift is not None and is_lift_file(arguments.lift)):
        return _lift_command(arguments)
    if arguments.lift is None:
        raise ModelError("give a lift file, a netlist or --preset NAME", "command line")
    return _netlist_command(arguments)


def _lift_command(arguments: argparse.Namespace) -> int:
    from bondlift.cli.inputs import lift_source, located
    from bondlift.cli.lift_commands import parse_heights
    from bondlift.reporting.linear_plots import write_linear_analysis
    from bondlift.scissor.linear import linearize_heights, linearize_lift, step_comparison
    from bondlift.scissor.simulation import prepare_stored, store_prepared

    if arguments.input:
        raise ModelError("a lift's inputs are fixed (reference_height, disturbance_voltage, "
                         "payload_force, slider_force); --input is for netlists", "--input")
    if arguments.rest:
        raise ModelError("a lift is linearised at rest unless --time is given; --rest is for "
                         "netlists", "--rest")
    spec, label = lift_source(arguments)
    out = output_folder(arguments.out or default_output(spec.name, root="bondlift-linear"))
    outputs = arguments.output or None
    prepared = located(label, lambda: prepare_stored(spec))
    heights = parse_heights(arguments.heights) if arguments.heights else None
    if heights is not None:
        systems = located(label, lambda: linearize_heights(prepared, heights, outputs))
    else:
        systems = [located(label, lambda: linearize_lift(
            prepared, height=arguments.height, time=arguments.time, outputs=outputs))]
    comparison = None
    if not arguments.no_step and "reference_height" in systems[0].inputs \
            and "platform_height" in systems[0].outputs:
        comparison = located(label, lambda: step_comparison(prepared, systems[0]))
        store_prepared(prepared)  # with the functions the step made, for the next command
    written = write_linear_analysis(out, systems, heights, comparison, name=spec.name,
                                    figures=not arguments.no_plots)
    for system in systems:
        _print_poles(system)
    if comparison is not None:
        caveat = "" if arguments.time is None else " (not an equilibrium: the linear model " \
            "holds only while the lift stays near this state and regime)"
        print(f"1 mm reference step: linear and nonlinear platform height differ by at most "
              f"{100 * comparison.largest_difference:.3g}% of the step{caveat}")
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


def _netlist_command(arguments: argparse.Namespace) -> int:
    from bondlift.cli.inputs import located, read
    from bondlift.core.equations import derive_equations
    from bondlift.numerics.compiled import compile_system
    from bondlift.numerics.linear import LinearInput, linearize, operating_state
    from bondlift.reporting.linear_plots import write_linear_analysis

    path = arguments.lift
    for option in ("height", "heights"):
        if getattr(arguments, option) is not None:
            raise ModelError("only for a lift file or preset", f"--{option}")
    if arguments.no_step:
        raise ModelError("only for a lift file or preset (a netlist has no reference step "
                         "to compare)", "--no-step")
    netlist = located(path, lambda: read(path))
    out = output_folder(arguments.out or default_output(netlist.graph.name,
                                                        root="bondlift-linear"))
    model = located(path, lambda: compile_system(
        derive_equations(netlist.graph), prefer=netlist.simulation.prefer_states,
        pivoting=netlist.simulation.pivoting))
    inputs = [located(path, lambda text=text: LinearInput.parse(text))
              for text in arguments.input]
    outputs = arguments.output or netlist.outputs or None
    time = arguments.time or 0.0
    state = located(path, lambda: operating_state(model, time=time, rest=arguments.rest))
    where = ("rest" if arguments.rest else "initial state" if time == 0 else
             "state of the run") + f" at t = {time:g} s"
    system = located(path, lambda: linearize(model, state, time=time, inputs=inputs,
                                             outputs=outputs, description=where))
    written = write_linear_analysis(out, [system], name=netlist.graph.name,
                                    figures=not arguments.no_plots)
    _print_poles(system)
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


def _print_poles(system) -> None:
    point = system.operating_point
    print(f"{point.description}: {len(system.states)} states, inputs "
          f"{', '.join(system.inputs) or 'none'}")
    print(f"  {'pole (1/s)':>28}  {'f_n (Hz)':>10}  {'damping':>8}")
    for pole, frequency, damping in zip(system.eigenvalues, system.natural_frequencies_hz,
                                        system.damping_ratios, strict=True):
        if pole.imag < 0:
            continue  # one line per conjugate pair
        text = f"{pole.real:.6g}" + (f" +/- {pole.imag:.6g}j" if pole.imag > 0 else "")
        shown = "-" if math.isnan(damping) else f"{damping:.4g}"
        print(f"  {text:>28}  {frequency:>10.4g}  {shown:>8}")
