"""The hydraulic port convention, and helpers to make and join hydraulic ports.

Effort and flow
---------------
A hydraulic bond carries the **gauge pressure** p (Pa) as its effort and the **volume
flow** Q (m^3/s) as its flow; ``p Q`` is the hydraulic power (W) flowing along the bond.

Ports
-----
As everywhere in the library, a port is an exposed **1-junction**: its common flow is
the volume flow through the port and the bond attached to it carries the pressure there.
**A bond drawn into a port delivers fluid into the component**: draw bonds *into* the
ports that take fluid (a chamber, a hose, a valve's ``inlet``, a sensor) and *out of* the
ports that give it (a pump's ``outlet``, a valve's ``outlet``). Drawn the other way round
a port reads the pressure with the wrong sign, so prefer :func:`join`, which draws every
bond the right way.

A port takes **exactly one bond**. A port that gives fluid may be bonded straight to
one that takes it (``pump.outlet -> cylinder.cap``: one flow through both); everything
else meets at a **line**: a 0-junction, one pressure shared by everything attached, the
flows adding up (:func:`line`, :func:`join`). Two ports that both take fluid must not be
bonded to each other (each would read the other's pressure with the opposite sign). The
one exception is the tank, whose ``port`` is itself a line at tank pressure: any number
of returns may end on it.

Causality
---------
Valves, orifices and leaks are resistors in *conductance* causality (their law gives the
flow from the pressure drop), so every line they join needs a pressure from a
compliance (a hose, a cylinder chamber) or the tank. Two restrictions in series with no
compliance between them form a nonlinear algebraic loop, which the engine refuses: put
a hose between them.
"""

from __future__ import annotations

from collections.abc import Iterable

from bondlift.core.graph import BondGraph

PRESSURE_UNIT = "Pa"
"""Unit of the effort of a hydraulic bond (gauge pressure)."""

FLOW_UNIT = "m^3/s"
"""Unit of the flow of a hydraulic bond (volume flow)."""


def hydraulic_port(component: BondGraph, name: str, description: str = "") -> str:
    """Add a 1-junction to ``component`` and expose it as hydraulic port ``name``.

    Parameters
    ----------
    component
        The component being built (changed in place).
    name
        The port (and junction) name, e.g. ``"inlet"``.
    description
        Free text for the junction.

    Returns
    -------
    str
        ``name``, the junction to connect the component's inside to.
    """
    component.add(name, "1", description or f"hydraulic port {name}: volume flow (m^3/s)")
    component.expose(name, name)
    return name


def line(graph: BondGraph, name: str, description: str = "") -> str:
    """Add a hydraulic line to ``graph``: a 0-junction, one pressure for all attached.

    Parameters
    ----------
    graph
        The circuit being built (changed in place).
    name
        The line's name; ``NAME.e`` is its pressure (Pa).
    description
        Free text.

    Returns
    -------
    str
        ``name``.
    """
    graph.add(name, "0", description or "hydraulic line: common pressure (Pa)")
    return name


def join(graph: BondGraph, name: str, *, supplies: Iterable[str] = (),
         supplied_by: Iterable[str] = ()) -> str:
    """Join ports at hydraulic line ``name`` (made if ``graph`` has no element of that name).

    Parameters
    ----------
    graph
        The circuit being built (changed in place).
    name
        The line, a 0-junction of ``graph``.
    supplies
        Ports that take fluid *from* the line (``"cylinder.cap"``, ``"hose.port"``,
        ``"relief.inlet"``): bonds are drawn from the line into them.
    supplied_by
        Ports that deliver fluid *into* the line (``"pump.outlet"``,
        ``"check.outlet"``): bonds are drawn from them into the line.

    Returns
    -------
    str
        ``name``; ``NAME.e`` is the line pressure (Pa).

    Examples
    --------
    >>> join(bg, "supply", supplied_by=["pump.outlet"],
    ...      supplies=["hose.port", "relief.inlet", "check.inlet"])  # doctest: +SKIP
    """
    if name not in graph.elements:
        line(graph, name)
    for port in supplies:
        graph.connect(name, port)
    for port in supplied_by:
        graph.connect(port, name)
    return name
