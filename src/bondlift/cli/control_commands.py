"""``bondlift compare-controllers``: the paper's PID beside the better controllers.

The command parses and prints; :mod:`bondlift.reporting.controller_comparison` designs,
runs and writes (and returns what it wrote).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from bondlift.errors import ModelError
from bondlift.io.files import default_output, output_folder

CONTROLLERS = ("pid", "feedforward_pid", "scheduled_pid", "state_feedback")


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``compare-controllers`` to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The sub-command action of the ``bondlift`` parser.
    """
    compare = commands.add_parser(
        "compare-controllers", help="the paper's PID beside a feedforward PID, a gain-scheduled "
        "PID and a state feedback designed from the linearisations, on the same moves",
        description="Design the better controllers of a lift from its linearisations, run "
        "every controller up and down from the scenario's start and low and high in the "
        "stroke, and write comparison.json, .csv, .md (the table) and comparison.png.")
    compare.add_argument("lift", type=Path, nargs="?", metavar="FILE", help="lift file (.yaml)")
    compare.add_argument("--preset", help="a lift preset instead of a file")
    compare.add_argument("--out", type=Path, default=None,
                         help="output folder (default: bondlift-out/NAME-controllers)")
    compare.add_argument("--controllers", default=",".join(CONTROLLERS), metavar="LIST",
                         help=f"comma-separated subset of {', '.join(CONTROLLERS)}")
    compare.add_argument("--reference", choices=("step", "ramp", "scurve"),
                         help="the moves' reference profile (default: the scenario's)")
    compare.add_argument("--max-speed", metavar="M/S", help="ramp and scurve speed limit")
    compare.add_argument("--max-acceleration", metavar="M/S^2",
                         help="scurve acceleration limit")
    compare.add_argument("--duration", type=float, metavar="S",
                         help="simulated time of each move (default: the scenario's)")
    compare.set_defaults(run=compare_command)


def compare_command(arguments: argparse.Namespace) -> int:
    """Design, run, write the comparison and print its table.

    Parameters
    ----------
    arguments
        The parsed command line.

    Returns
    -------
    int
        The exit code, 0.
    """
    from bondlift.cli.inputs import lift_source, located
    from bondlift.reporting.controller_comparison import (
        compare_controllers,
        comparison_table,
        write_comparison,
    )
    from bondlift.scissor.spec import with_overrides

    chosen = [name.strip() for name in arguments.controllers.split(",") if name.strip()]
    unknown = [name for name in chosen if name not in CONTROLLERS]
    if unknown or not chosen:
        raise ModelError(f"unknown controller {', '.join(unknown) or '(none)'}; choose from "
                         f"{', '.join(CONTROLLERS)}", "--controllers")
    if arguments.duration is not None and not arguments.duration > 0:
        raise ModelError(f"must be positive, got {arguments.duration!r}", "--duration")
    spec, label = lift_source(arguments)
    overrides = {f"scenario.{key}": getattr(arguments, key)
                 for key in ("reference", "max_speed", "max_acceleration")
                 if getattr(arguments, key) is not None}
    if overrides:
        spec = located(label, lambda: with_overrides(spec, overrides))
    out = output_folder(arguments.out or default_output(spec.name, "controllers"))
    outcome = located(label, lambda: compare_controllers(spec, controllers=chosen,
                                                         duration=arguments.duration))
    written = write_comparison(outcome, out)
    print(comparison_table(outcome), end="")
    print(f"wrote {', '.join(str(p) for p in written)}")
    return 0


def tune_poles_command(arguments: argparse.Namespace) -> int:
    """``bondlift tune --method poles``: pole placement, then the nonlinear runs.

    Writes ``tuned.yaml``, ``tuning.json`` (targets, the linear design's poles, the tuned
    nonlinear lift's poles, gains and both runs' metrics) and the comparison's table and
    figure of the preset and the tuned gains on the scenario's move and back.

    Parameters
    ----------
    arguments
        The parsed command line (``--settling-time``, ``--damping``, ``--schedule``).

    Returns
    -------
    int
        The exit code, 0.
    """
    import json
    from dataclasses import asdict

    from bondlift.cli.inputs import check_numbers, lift_source, located, study_base
    from bondlift.io.files import atomic_write
    from bondlift.reporting.controller_comparison import (
        comparison_table,
        run_variants,
        there_and_back,
        write_comparison,
    )
    from bondlift.scissor.spec import save_lift
    from bondlift.scissor.studies.tuning import tune_poles

    check_numbers(arguments, positive=("settling_time", "damping"))
    spec, label = lift_source(arguments)
    base = located(label, lambda: study_base(spec, arguments))
    out = output_folder(arguments.out or default_output(base.name, "tune"))
    kind = getattr(arguments, "controller", "pid")
    tuning = located(label, lambda: tune_poles(base, arguments.settling_time,
                                               arguments.damping, schedule=arguments.schedule,
                                               controller=kind))
    moves = there_and_back(base)
    outcome = located(label, lambda: run_variants(
        base.name, {"preset": base, "tuned": tuning.tuned}, moves))
    written = write_comparison(outcome, out)
    save_lift(tuning.tuned, out / "tuned.yaml")

    def poles(values) -> list[dict[str, float]]:
        return [{"real": float(p.real), "imag": float(p.imag)} for p in values]

    document = {"method": "poles", "settling_time": arguments.settling_time,
                "damping": arguments.damping, "scheduled": arguments.schedule,
                "controller": kind,
                "targets": poles(tuning.targets), "design_poles": poles(tuning.design_poles),
                "lift_poles": poles(tuning.lift_poles),
                "placement_error": tuning.placement_error,
                "gains": {k: v for k, v in tuning.gains.items() if k != "controller.schedule"},
                "schedule": tuning.gains.get("controller.schedule"),
                "margins": {name: asdict(value) for name, value in tuning.margins.items()},
                "rows": outcome.rows}
    with atomic_write(out / "tuning.json") as handle:
        json.dump(document, handle, indent=1)
    pair = ", ".join(f"{p.real:.4g}{p.imag:+.4g}j" for p in tuning.targets)
    print(f"tune (poles): placed {pair} 1/s; the tuned lift's linearisation has them to "
          f"{tuning.placement_error:.2g} (relative)")
    tuned = tuning.tuned.controller
    assert tuned is not None
    extra = (f", velocity_gain {tuned.velocity_gain:.4g} V s/m, current_gain "
             f"{tuned.current_gain:.4g} V/A" if tuned.type == "state_feedback" else
             " (scheduled over the height)" if arguments.schedule else "")
    print(f"  gains: kp {tuned.kp:.4g} V/m, ti {tuned.ti:.4g} s{extra}")
    for name, margin in tuning.margins.items():
        if margin.phase_margin is not None:
            gain = ("unbounded" if margin.gain_margin is None else
                    f"{margin.gain_margin:.3g} ({20 * math.log10(margin.gain_margin):.3g} dB)")
            print(f"  {name}: phase margin {margin.phase_margin:.3g} deg at "
                  f"{margin.crossover:.3g} rad/s, gain margin {gain}")
    if not arguments.quiet:
        print(comparison_table(outcome), end="")
    print(f"wrote {out / 'tuned.yaml'}, {out / 'tuning.json'}, "
          f"{', '.join(str(p) for p in written)}")
    return 0
