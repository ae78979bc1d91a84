"""``bondlift explore``: the interactive explorer of a lift in the browser.

Heavy modules (the explorer, Starlette, uvicorn, the lift pipeline) are imported only when
the command runs, so registering it costs the command line nothing at start-up.
"""

from __future__ import annotations

import argparse
from pathlib import Path


def register(commands: argparse._SubParsersAction) -> None:
    """Add ``explore`` to the ``bondlift`` parser.

    Parameters
    ----------
    commands
        The subcommands of the ``bondlift`` parser.
    """
    explore = commands.add_parser(
        "explore", help="change a lift's design in the browser and see its move at once "
        "(plots, numbers, warnings, the mechanism; served on 127.0.0.1 only)")
    explore.add_argument("lift", type=Path, nargs="?", help="lift file (.yaml)")
    explore.add_argument("--preset", help="a preset instead of a file (see 'bondlift presets')")
    explore.add_argument("--port", type=int, default=None,
                         help="TCP port on 127.0.0.1 (default: the first free from 8050)")
    explore.add_argument("--no-browser", action="store_true",
                         help="do not open the page in a browser")
    explore.add_argument("--time-limit", type=float, default=None, metavar="SECONDS",
                         help="stop a run that takes longer (default 10 s)")
    explore.set_defaults(run=explore_command)


def explore_command(arguments: argparse.Namespace) -> int:
    """``bondlift explore``: serve the explorer until Ctrl+C.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.cli.inputs import lift_source
    from bondlift.errors import ModelError
    from bondlift.explorer.server import serve
    from bondlift.explorer.worker import TIME_LIMIT

    spec, label = lift_source(arguments)
    if arguments.port is not None and not 0 < arguments.port < 65536:
        raise ModelError(f"must be a TCP port from 1 to 65535, got {arguments.port}", "--port")
    limit = TIME_LIMIT if arguments.time_limit is None else arguments.time_limit
    if not limit > 0:
        raise ModelError(f"must be a positive number of seconds, got {limit:g}", "--time-limit")
    serve(spec, label, port=arguments.port, open_browser=not arguments.no_browser,
          time_limit=limit)
    return 0
