"""Planar sources: the fixed ground, one-axis guides, and applied forces or torques.

A ground or guide is a flow source (zero velocity) whose effort is the reaction; an
applied force is an effort source. Ports follow :mod:`bondlift.library.planar.ports`.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError


def ground(name: str = "Ground") -> BondGraph:
    """A fixed point: velocity ports ``x`` and ``y`` held at zero velocity.

    Parameters
    ----------
    name
        Component name.
    """
    fixed = BondGraph(name)
    for axis in ("x", "y"):
        fixed.add(f"still_{axis}", "Sf", flow=0)
        fixed.add(axis, "1")
        fixed.connect(f"still_{axis}", axis)
        fixed.expose(axis, axis)
    return fixed


def guide(axis: str, name: str = "Guide") -> BondGraph:
    """A one-axis constraint to the ground (roller contact or prismatic guide).

    Parameters
    ----------
    axis
        The constrained direction, ``"x"`` or ``"y"``: port ``axis`` has zero velocity.
    name
        Component name.

    Ports
    -----
    ``<axis>``: velocity port held still; signal ``reaction`` (N).
    """
    if axis not in ("x", "y"):
        raise ModelError(f"axis must be 'x' or 'y', got {axis!r}", f"{name}: axis")
    held = BondGraph(name)
    held.add("still", "Sf", flow=0)
    held.add(axis, "1")
    held.connect("still", axis)
    held.signal("reaction", "still.e")
    held.expose(axis, axis)
    return held


def applied_effort(name: str = "AppliedForce") -> BondGraph:
    """A prescribed force (N) or torque (N m) on a velocity port, from input ``value``.

    Parameters
    ----------
    name
        Component name.

    Ports
    -----
    ``port``: connect to a body's ``<port>_x``/``_y`` (force) or ``w`` (torque); positive
    ``value`` pushes along the positive axis (counter-clockwise for a torque).
    """
    load = BondGraph(name)
    load.declare_input("value")
    load.add("source", "MSe", effort="value")
    load.add("port", "1")
    load.connect("source", "port")
    load.expose("port", "port")
    return load
