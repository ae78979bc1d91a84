"""Electrical sources: the modulated voltage source of a drive amplifier."""

from __future__ import annotations

from bondlift.core.graph import BondGraph


def voltage_source(name: str = "VoltageSource") -> BondGraph:
    """A modulated voltage source (MSe) driven by the signal input ``u``.

    Parameters
    ----------
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the declared input ``u`` (V), bound by the parent:
        ``inputs={"u": "pid.output"}``.

    Ports
    -----
    ``electrical``: current port (1-junction), flow = current i (A) delivered by the
    source, effort = the source voltage u (V). Draw the bond *out of* this port
    into the load.

    Signals
    -------
    ``voltage`` = u (V), ``current`` (A), ``power`` = u i (W, delivered).
    """
    source = BondGraph(name)
    source.declare_input("u")
    source.add("source", "MSe", "modulated voltage source", effort="u")
    source.add("electrical", "1", "source current")
    source.connect("source", "electrical")
    source.signal("voltage", "u")
    source.signal("current", "electrical.f")
    source.signal("power", "voltage*current")
    source.expose("electrical", "electrical")
    return source
