"""The ``bondlift`` command line.

Every user error becomes one line on stderr and exit code 2; a solver failure
exits 1 after writing what was computed to files marked partial.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from typing import NoReturn

from bondlift.errors import BondliftError, SimulationError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, exit 2 (argparse prints usage too)
        sys.stderr.write(f"bondlift: error: {message} (see bondlift {self._subcommand()}--help)\n")
        raise SystemExit(2)

    def _subcommand(self) -> str:
        words = self.prog.split()[1:]
        return " ".join(words) + " " if words else ""


def build_parser() -> argparse.ArgumentParser:
    """The ``bondlift`` argument parser with every command registered."""
    from bondlift import __version__
    from bondlift.cli import (
        control_commands,
        diagram_commands,
        explore_commands,
        graph_commands,
        lift_commands,
        linear_commands,
        study_commands,
    )

    parser = _Parser(prog="bondlift", description="Bond-graph modelling and dynamic analysis "
                     "of mechanisms, starting with scissor lifts.")
    parser.add_argument("--version", action="version", version=f"bondlift {__version__}")
    commands = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    graph_commands.register(commands)
    lift_commands.register(commands)
    study_commands.register(commands)
    diagram_commands.register(commands)
    linear_commands.register(commands)
    control_commands.register(commands)
    explore_commands.register(commands)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the exit code.

    Parameters
    ----------
    argv
        The arguments, without the program name; default ``sys.argv[1:]``.
    """
    parser = build_parser()
    arguments = parser.parse_args(argv)
    if arguments.command is None:
        parser.print_help(sys.stderr)
        return 2
    try:
        return int(arguments.run(arguments) or 0)
    except SimulationError as exc:
        sys.stderr.write(f"bondlift: simulation failed: {one_line(str(exc))}\n")
        return 1
    except BondliftError as exc:
        sys.stderr.write(f"bondlift: error: {one_line(str(exc))}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("bondlift: interrupted\n")
        return 130
    except OSError as exc:  # a path the user named: missing, a folder, read-only, disk full
        if os.environ.get("BONDLIFT_DEBUG"):
            raise
        sys.stderr.write(f"bondlift: error: {_os_error_text(exc)}\n")
        return 2
    except Exception as exc:  # a bug of ours: one line, the traceback on request
        if os.environ.get("BONDLIFT_DEBUG"):
            raise
        message = " ".join(str(exc).split())[:300]
        sys.stderr.write(f"bondlift: internal error: {type(exc).__name__}: {message} "
                         "(re-run with BONDLIFT_DEBUG=1 for the traceback, and please "
                         "report it)\n")
        return 1


MAX_LINE = 600  # characters of the one line an error prints, at the most


def one_line(text: str) -> str:
    """``text`` on one line of at most :data:`MAX_LINE` characters (an excerpt if longer).

    Parameters
    ----------
    text
        An error's message.
    """
    flat = " ".join(text.split())
    return flat if len(flat) <= MAX_LINE else flat[:MAX_LINE] + f"... ({len(flat)} characters)"


def _os_error_text(exc: OSError) -> str:
    """``PATH: what went wrong`` of an operating-system error, on one line."""
    reason = exc.strerror or " ".join(str(exc).split())
    names = [str(n) for n in (exc.filename, exc.filename2) if n is not None]
    return f"{' -> '.join(names)}: {reason}" if names else reason


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
