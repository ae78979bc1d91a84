"""``bondlift linearize``: the linear model of a lift at an operating point.

The command parses and prints; :mod:`bondlift.scissor.linear` linearises and
:func:`bondlift.reporting.linear_plots.write_linear_analysis` writes ``linear.json`` and
the figures (and returns what it wrote).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from bondlift.errors import ModelError


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``linearize`` to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The sub-command action of the ``bondlift`` parser.
    """
    linear = commands.add_parser(
        "linearize", help="state-space model (A, B, C, D), poles, Bode and a small-step check "
        "of a lift at rest at a height, or at a time of its run")
    linear.add_argument("lift", type=Path, nargs="?", help="lift file (.yaml)")
    linear.add_argument("--preset", help="a preset instead of a file (see 'bondlift presets')")
    where = linear.add_mutually_exclusive_group()
    where.add_argument("--height", type=float, metavar="H",
                       help="platform height (m) of the static equilibrium (default: the "
                            "scenario's initial height)")
    where.add_argument("--heights", metavar="FROM:TO:N",
                       help="a sweep of heights (m), e.g. 4:6:11: poles against height")
    where.add_argument("--time", type=float, metavar="T",
                       help="run the scenario up to T (s) and linearise there")
    linear.add_argument("--out", type=Path, default=None,
                        help="output folder (default: bondlift-linear/NAME)")
    linear.add_argument("--no-plots", action="store_true", help="write linear.json only")
    linear.add_argument("--no-step", action="store_true",
                        help="skip the nonlinear small-step comparison")
    linear.set_defaults(run=linearize_command)


def linearize_command(arguments: argparse.Namespace) -> int:
    """Linearise, write ``linear.json`` and the figures, print the poles.

    Parameters
    ----------
    arguments
        The parsed command line (lift source, operating point, output folder).

    Returns
    -------
    int
        The exit code, 0.
    """
    from bondlift.cli.graph_commands import located
    from bondlift.cli.lift_commands import lift_source, parse_heights
    from bondlift.reporting.linear_plots import write_linear_analysis
    from bondlift.scissor.linear import linearize_heights, linearize_lift, step_comparison
    from bondlift.scissor.simulation import prepare

    for option in ("height", "time"):
        value = getattr(arguments, option)
        if value is not None and not math.isfinite(value):
            raise ModelError(f"must be a finite number, got {value!r}", f"--{option}")
    spec, label = lift_source(arguments)
    out = arguments.out or Path("bondlift-linear") / spec.name
    prepared = located(label, lambda: prepare(spec))
    heights = parse_heights(arguments.heights) if arguments.heights else None
    if heights is not None:
        systems = located(label, lambda: linearize_heights(prepared, heights))
    else:
        systems = [located(label, lambda: linearize_lift(prepared, height=arguments.height,
                                                         time=arguments.time))]
    comparison = None
    if not arguments.no_step and "reference_height" in systems[0].inputs:
        comparison = located(label, lambda: step_comparison(prepared, systems[0]))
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
