"""Hydraulic sensors: pressure and flow signals from a circuit, drawing no power.

Ports follow :mod:`bondlift.library.hydraulic.ports`.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.library.hydraulic.ports import hydraulic_port


def pressure_sensor(name: str = "PressureSensor") -> BondGraph:
    """A pressure gauge: a zero-flow source on a line; its signal is the line pressure.

    Parameters
    ----------
    name
        Component name.

    Returns
    -------
    BondGraph
        A component without parameters.

    Ports
    -----
    ``port``: hydraulic port (1-junction) taking no flow; draw the bond from the line into
    it (``join(..., supplies=["gauge.port"])``).

    Signals
    -------
    ``pressure`` (Pa, gauge).
    """
    component = BondGraph(name)
    hydraulic_port(component, "port", "gauge port: no flow")
    component.add("probe", "Sf", "zero-flow probe", flow=0)
    component.connect("port", "probe")
    component.signal("pressure", "probe.e")
    return component


def flow_sensor(name: str = "FlowSensor") -> BondGraph:
    """A flow meter in series with a line: no pressure drop; its signal is the flow.

    Parameters
    ----------
    name
        Component name.

    Returns
    -------
    BondGraph
        A component without parameters.

    Ports
    -----
    ``inlet``, ``outlet``: hydraulic ports (1-junctions) in series; draw the bond into
    ``inlet`` and out of ``outlet``.

    Signals
    -------
    ``flow`` (m^3/s, inlet to outlet).
    """
    component = BondGraph(name)
    hydraulic_port(component, "inlet", "meter inlet (m^3/s)")
    hydraulic_port(component, "outlet", "meter outlet (m^3/s)")
    component.connect("inlet", "outlet")
    component.signal("flow", "inlet.f")
    return component
