"""What a command reads and checks: netlists, lift files and presets, numeric options.

Shared by the command modules (each imports from here, none from another's), so the
command line's modules import one way.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bondlift.errors import BondliftError, ModelError

if TYPE_CHECKING:  # heavy modules (sympy, casadi, pint) load in the functions that use them
    from bondlift.io.netlist import Netlist
    from bondlift.scissor.spec import LiftSpec


def component_library() -> dict:
    """Library components available to netlists by type name."""
    from bondlift.library.registry import COMPONENTS

    return COMPONENTS


def read(path: Path) -> Netlist:
    """The netlist at ``path``, with the component library.

    Parameters
    ----------
    path
        A netlist file (YAML).
    """
    from bondlift.io.netlist import load_netlist

    return load_netlist(path, component_library())


def located(path: Path | str, action):
    """Run ``action()``; prefix any bondlift error with the file name.

    Parameters
    ----------
    path
        The file being worked on, named in the message.
    action
        A function of no arguments.
    """
    try:
        return action()
    except BondliftError as exc:
        raise exc.located(str(path)) from None


def lift_source(arguments: argparse.Namespace) -> tuple[LiftSpec, str]:
    """The lift description named on the command line, and a label for messages.

    Parameters
    ----------
    arguments
        The parsed command line.
    """
    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.spec import load_lift

    if getattr(arguments, "preset", None):
        given = getattr(arguments, "lift", None) or getattr(arguments, "file", None)
        if given is not None:
            raise ModelError(f"give a lift file ({given}) or --preset "
                             f"{arguments.preset}, not both", "command line")
        return load_preset(arguments.preset), f"preset {arguments.preset!r}"
    path = getattr(arguments, "lift", None) or getattr(arguments, "file", None)
    if path is None:
        raise ModelError("give a lift file or --preset NAME", "command line")
    return load_lift(path), str(path)


def is_lift_file(path: Path) -> bool:
    """True if ``path`` is a YAML mapping with a top-level ``scissor_lift`` key.

    Parameters
    ----------
    path
        A YAML file.
    """
    from bondlift.io.yamlfile import load_yaml, read_text

    try:
        data = load_yaml(read_text(path))
    except BondliftError:
        return False
    return isinstance(data, dict) and "scissor_lift" in data


def check_numbers(arguments: argparse.Namespace, positive: tuple[str, ...] = (),
                  at_least_zero: tuple[str, ...] = ()) -> None:
    """Refuse a numeric option that is not finite, or outside its range.

    Parameters
    ----------
    arguments
        The parsed command line.
    positive
        Options (attribute names) that must be > 0 where given.
    at_least_zero
        Options that must be >= 0 where given.
    """
    for name in (*positive, *at_least_zero):
        value = getattr(arguments, name, None)
        if value is None:
            continue
        option = "--" + name.replace("_", "-")
        if not math.isfinite(value):
            raise ModelError(f"must be a finite number, got {value}", option)
        if name in positive and not value > 0:
            raise ModelError(f"must be positive, got {value:g}", option)
        if not value >= 0:
            raise ModelError(f"must be zero or more, got {value:g}", option)


def study_base(spec: LiftSpec, arguments: argparse.Namespace) -> LiftSpec:
    """The lift every design starts from: ``--set``, then ``--move``/``--profile``.

    Parameters
    ----------
    spec
        The lift file's lift.
    arguments
        The parsed command line.
    """
    from bondlift.scissor.spec import with_overrides

    overrides: dict[str, Any] = {}
    for text in arguments.set:
        key, sep, value = text.partition("=")
        if not sep or not key.strip():
            raise ModelError(f"{text!r} is not KEY=VALUE", "--set")
        overrides[key.strip()] = value.strip()
    move = getattr(arguments, "move", None)
    if move:
        parts = move.split(":")
        if len(parts) != 2:
            raise ModelError(f"{move!r} is not FROM:TO (heights in m, e.g. 5:6)", "--move")
        overrides["scenario.initial_height"], overrides["scenario.target_height"] = parts
    if getattr(arguments, "profile", None):
        overrides["scenario.reference"] = arguments.profile
    if getattr(arguments, "max_speed", None):
        overrides["scenario.max_speed"] = arguments.max_speed
    if getattr(arguments, "max_acceleration", None):
        overrides["scenario.max_acceleration"] = arguments.max_acceleration
    if overrides.get("scenario.reference") == "scurve" and \
            "scenario.max_acceleration" not in overrides and \
            spec.scenario.max_acceleration is None:
        speed = with_overrides(spec, {k: v for k, v in overrides.items()
                                      if k == "scenario.max_speed"}).scenario.max_speed
        if speed is not None:
            overrides["scenario.max_acceleration"] = speed  # full speed in 1 s
    return with_overrides(spec, overrides) if overrides else spec
