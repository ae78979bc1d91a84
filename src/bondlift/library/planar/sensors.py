"""Planar sensors: a point's velocity and displacement along an axis, drawing no power.

Ports follow :mod:`bondlift.library.planar.ports`. The bodies themselves publish the
signals applications read (``slider.velocity``, ``slider.acceleration``,
``link.omega``, ``mass.x_acceleration``, ...: see each component's *Signals*); a sensor
measures a point that has no such signal, such as a joint or a port of a link.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.library.parameters import quantity


def velocity_sensor(name: str = "VelocitySensor") -> BondGraph:
    """A velocity probe: a zero-force source on a velocity port; its signal is the velocity.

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
    ``port``: velocity port (1-junction) taking no force: bond it to the point's port
    (``A1.B_x``, ``slider.x``).

    Signals
    -------
    ``velocity`` (m/s, or rad/s on an angular port).
    """
    probe = BondGraph(name)
    probe.add("port", "1", "measured velocity")
    probe.add("probe", "Se", "zero-force probe", effort=0)
    probe.connect("probe", "port")
    probe.signal("velocity", "port.f")
    probe.expose("port", "port")
    return probe


def displacement_sensor(initial: float | str = 0.0,
                        name: str = "DisplacementSensor") -> BondGraph:
    """A displacement probe: the integral of a port's velocity from ``initial``.

    Parameters
    ----------
    initial
        Displacement at the start (m, or rad on an angular port).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameter ``initial``.

    States
    ------
    ``displacement`` (m or rad).

    Ports
    -----
    ``port``: velocity port (1-junction) taking no force.

    Signals
    -------
    ``velocity`` (m/s or rad/s), ``displacement`` (m or rad).
    """
    probe = velocity_sensor(name)
    probe.parameter("initial", quantity(initial, f"{name}: initial"))
    probe.integrator("displacement", "port.f", "initial")
    return probe
