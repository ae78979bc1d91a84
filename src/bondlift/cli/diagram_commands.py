"""``bondlift diagram``: draw the bond graph of a netlist, a lift file or a preset.

The command parses and prints; :mod:`bondlift.reporting.diagram` draws and writes.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from bondlift.cli.graph_commands import graph_of
from bondlift.cli.inputs import located
from bondlift.io.files import output_file


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``diagram`` to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The subcommand table of the ``bondlift`` parser.
    """
    draw = commands.add_parser(
        "diagram", help="draw the bond graph with its causal strokes (SVG, PNG or PDF)",
        description="Draw the bond graph of a netlist, a lift file or a preset in standard "
        "notation: TYPE:name labels, 0/1 junctions, half-arrows for the power direction, "
        "the causal stroke at the end the effort acts on, signals as full arrows. A model "
        "with components is drawn one box per component unless --expand.")
    draw.add_argument("file", type=Path, nargs="?", help="netlist or lift file (.yaml)")
    draw.add_argument("--preset", help="a lift preset instead of a file")
    draw.add_argument("-o", "--output", type=Path, metavar="FILE",
                      help="write FILE (.svg, .png or .pdf); default: SVG on standard output")
    draw.add_argument("--expand", action="store_true", help="draw every element")
    draw.add_argument("--component", metavar="NAME",
                      help="draw the inside of one component instance (e.g. A1, motor)")
    draw.add_argument("--direction", choices=("auto", "LR", "TB"), default="auto",
                      help="power from left to right, top to bottom, or the one that fits "
                      "a page better (default)")
    draw.set_defaults(run=diagram_command)


def diagram_command(arguments: argparse.Namespace) -> int:
    """Draw the model named on the command line; return the exit code.

    Parameters
    ----------
    arguments
        ``file`` or ``preset``, ``output`` (``None``: SVG on standard output),
        ``expand``, ``component`` and ``direction``.
    """
    from bondlift.reporting.diagram import check_suffix, diagram, write_diagram

    if arguments.output is not None:
        check_suffix(arguments.output)  # before the model is built
        output_file(arguments.output)
    graph, label, _ = graph_of(arguments)
    options = dict(expand=arguments.expand, component=arguments.component,
                   direction=arguments.direction)
    if arguments.output is None:
        sys.stdout.write(located(label, lambda: diagram(graph, **options)))
        return 0
    path = located(label, lambda: write_diagram(graph, arguments.output, **options))
    print(f"wrote {path}")
    return 0
