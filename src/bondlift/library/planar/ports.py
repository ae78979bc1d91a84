"""The planar port convention, and helpers that pin bodies together.

Effort and flow
---------------
A planar mechanical bond carries a **force** component (N) as its effort and a
**velocity** component (m/s) as its flow, along x (to the right) or y (up); an angular
bond carries a torque (N m) and an angular velocity (rad/s, counter-clockwise).

Ports
-----
Every port is a **velocity port**: an exposed 1-junction whose common flow is one
velocity component of one point of the body. A bond between two velocity ports makes
the two velocities equal whatever its drawn direction, so connections need no
orientation care; a bond drawn *into* a port delivers power to the body.

Names: the ports of point ``P`` of a body are ``P_x`` and ``P_y`` (a rigid link's ends
``A_x``, ``A_y``, ``B_x``, ``B_y``, its centre ``G_x``, ``G_y``, its angular port ``w``).
A component that *is* a single point (a ground, a slider, a point mass, a guide) names
its ports by the axis alone: ``x`` and ``y``. A **port stem** names a point in a
mechanism: ``"A1.B"`` (instance ``A1``, point ``B``: ports ``A1.B_x``, ``A1.B_y``) or
``"base"`` (a one-point instance: ports ``base.x``, ``base.y``); :func:`velocity_port`
turns a stem and an axis into the port.

Joints
------
A joint component (:func:`~bondlift.library.planar.components.revolute_joint`) has ports
``first_<axis>`` and ``second_<axis>``; :func:`pin` and :func:`roller_contact` connect it
between two stems. The pin force ``force_<axis>`` acts -F on the first body and +F on
the second.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph

AXES = ("x", "y")
"""The two translational axes of the plane."""


def velocity_port(graph: BondGraph, stem: str, axis: str) -> str:
    """The velocity port of point ``stem`` along ``axis`` in ``graph``.

    Parameters
    ----------
    graph
        The mechanism the stem's instance belongs to.
    stem
        ``"instance.point"`` for a point of a multi-point body, or ``"instance"`` for a
        component that is a single point (an instance of ``graph``).
    axis
        ``"x"`` or ``"y"``.

    Returns
    -------
    str
        ``"instance.point_axis"``, or ``"instance.axis"`` for a one-point instance.
    """
    if stem in graph.instances:
        return f"{stem}.{axis}"
    return f"{stem}_{axis}"


def pin(graph: BondGraph, joint: str, first: str, second: str) -> None:
    """Connect joint instance ``joint`` between the points ``first`` and ``second``.

    Parameters
    ----------
    graph
        The mechanism the bodies and the joint are instances of; connected in place.
    joint
        Instance name of a two-axis joint (``revolute_joint``).
    first, second
        Port stems such as ``"link1.B"`` or ``"base"`` (see :func:`velocity_port`).
    """
    for axis in AXES:
        graph.connect(velocity_port(graph, first, axis), f"{joint}.first_{axis}")
        graph.connect(f"{joint}.second_{axis}", velocity_port(graph, second, axis))


def roller_contact(graph: BondGraph, joint: str, first: str, second: str,
                   axis: str = "y") -> None:
    """Connect a one-axis joint between the ``axis`` velocity ports of two points.

    A roller: the two points move together along ``axis`` only and slide freely across
    it. When ``second`` is a body whose contact point slides along it (a
    ``rigid_link`` port in ``sliding_ports``), its lever arm follows the contact.

    Parameters
    ----------
    graph
        The mechanism the bodies and the joint are instances of; connected in place.
    joint
        Instance name of a one-axis joint (``revolute_joint(..., axes=axis)``).
    first, second
        Port stems such as ``"A1.B"`` or ``"base"`` (see :func:`velocity_port`).
    axis
        ``"x"`` or ``"y"``: the direction along which the points move together.
    """
    graph.connect(velocity_port(graph, first, axis), f"{joint}.first_{axis}")
    graph.connect(f"{joint}.second_{axis}", velocity_port(graph, second, axis))
