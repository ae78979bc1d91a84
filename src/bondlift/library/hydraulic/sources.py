"""Hydraulic sources: ideal pump, motor-driven fixed-displacement pump, tank.

Ports follow :mod:`bondlift.library.hydraulic.ports`. A pump's ``outlet`` delivers fluid:
draw its bond out of the port into a line. The tank's ``port`` is a line itself (a
0-junction at tank pressure): draw any number of returns into it.
"""

from __future__ import annotations

import re
from typing import Any

from bondlift.core.graph import BondGraph
from bondlift.errors import UnitError
from bondlift.library.hydraulic.ports import hydraulic_port
from bondlift.library.parameters import quantity
from bondlift.units import parsed_quantity

_ANGLE_UNITS = ("radian", "revolution", "turn", "degree")


def pump(flow: float | str | None = None, name: str = "Pump") -> BondGraph:
    """An ideal pump: a modulated flow source (MSf) delivering the input ``flow_in``.

    Parameters
    ----------
    flow
        Default delivery (m^3/s) of the input ``flow_in`` (e.g. ``"6 L/min"``); ``None``:
        the parent must bind it (e.g. a level switch,
        ``inputs={"flow_in": "1e-4*(1 - step(12))"}``).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the declared input ``flow_in`` (m^3/s).

    Ports
    -----
    ``outlet``: hydraulic port (1-junction), the delivered flow (m^3/s); draw the bond
    out of it into the pressure line.

    Signals
    -------
    ``flow`` (m^3/s, delivered), ``pressure`` (Pa, at the outlet), ``power`` = p Q (W,
    hydraulic power delivered).
    """
    default = None if flow is None else quantity(flow, f"{name}: flow", "m^3/s")
    component = BondGraph(name)
    component.declare_input("flow_in", default)
    component.add("source", "MSf", "ideal pump (flow source)", flow="flow_in")
    hydraulic_port(component, "outlet", "pump outlet: delivered flow (m^3/s)")
    component.connect("source", "outlet")
    component.signal("flow", "outlet.f")
    component.signal("pressure", "source.e")
    component.signal("power", "source.power")
    return component


def _volume_per_turn(value: float | str, where: str) -> float:
    """A displacement in m^3 per revolution: ``8e-6``, ``"8 cm^3"`` or ``"8 cm^3/rev"``.

    pint treats angles as dimensionless (``"cm^3/rev"`` in base units would be m^3 per
    radian), so a value written with an angle unit is converted to m^3/turn.
    """
    if isinstance(value, str):
        parsed: Any
        try:  # "rev", the usual abbreviation on pump data sheets, is not a pint unit
            parsed = parsed_quantity(re.sub(r"\brev\b", "revolution", value), where)
        except UnitError:
            parsed = None
        names = [str(unit) for unit in getattr(getattr(parsed, "units", None), "_units", {})]
        if parsed is not None and any(name in _ANGLE_UNITS for name in names):
            try:
                number = float(parsed.to("m^3/turn").magnitude)
            except Exception:
                raise UnitError(f"{value!r} is not a volume per revolution (e.g. '8 cm^3' "
                                "or '8 cm^3/rev')", where) from None
            return quantity(number, where, positive=True)
    return quantity(value, where, "m^3", positive=True)


def displacement_pump(displacement: float | str, leakage: float | str = 0.0,
                      name: str = "DisplacementPump") -> BondGraph:
    """A fixed-displacement pump driven by a shaft: ``Q = D omega / (2 pi) - G_l p``.

    Parameters
    ----------
    displacement
        Displacement D (m^3 per revolution), positive: ``8e-6``, ``"8 cm^3"`` or
        ``"8 cm^3/rev"``.
    leakage
        Volumetric (internal) leakage conductance G_l (m^3/s/Pa), non-negative: the
        delivery falls by G_l p at the outlet pressure p (the case drain at 0 bar).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``displacement`` (m^3/rev) and ``leakage``.

    Ports
    -----
    ``shaft``: angular-velocity port (1-junction), shaft speed omega (rad/s), torque (N m);
    draw the bond from the motor's shaft into it.
    ``outlet``: hydraulic port (1-junction), the delivered flow (m^3/s); draw the bond
    out of it into the pressure line.

    Signals
    -------
    ``speed`` omega (rad/s), ``displacement_flow`` D omega / (2 pi) (m^3/s),
    ``leakage_flow`` (m^3/s), ``flow`` (m^3/s, delivered), ``pressure`` (Pa),
    ``torque`` = D p / (2 pi) (N m, the load on the shaft), ``power`` = p Q (W,
    hydraulic, delivered), ``volumetric_efficiency`` = flow / displacement_flow (-).

    Notes
    -----
    ``shaft -> TF(D/(2 pi)) -> delivery (0) -> outlet``, the leak an R from the delivery
    node: ``omega`` sets the displaced flow, the line sets the pressure. The
    displacement is lossless in torque (no mechanical losses; add a gearbox with an
    :class:`~bondlift.library.rotational.Efficiency` or a friction for them).
    """
    component = BondGraph(name)
    component.parameter("displacement", _volume_per_turn(displacement,
                                                         f"{name}: displacement"), minimum=0)
    component.parameter("leakage", quantity(leakage, f"{name}: leakage", "m^3/s/Pa",
                                            non_negative=True), minimum=0, strict=False)
    component.add("shaft", "1", "shaft speed (rad/s)")
    component.expose("shaft", "shaft")
    component.add("transmission", "TF", "displacement per radian",
                  modulus="displacement/(2*pi)")
    component.add("delivery", "0", "pump delivery pressure (Pa)")
    component.add("internal_leak", "R", "volumetric leakage to the case", conductance="leakage")
    hydraulic_port(component, "outlet", "pump outlet: delivered flow (m^3/s)")
    component.connect("shaft", "transmission")
    component.connect("transmission", "delivery")
    component.connect("delivery", "internal_leak")
    component.connect("delivery", "outlet")
    component.signal("speed", "shaft.f")
    component.signal("displacement_flow", "transmission.f2")
    component.signal("leakage_flow", "internal_leak.f")
    component.signal("flow", "outlet.f")
    component.signal("pressure", "transmission.e2")
    component.signal("torque", "transmission.e1")
    component.signal("power", "pressure*flow")
    component.signal("volumetric_efficiency", "flow/displacement_flow")
    return component


def tank(pressure: float | str = 0.0, name: str = "Tank") -> BondGraph:
    """A tank (reservoir): an effort source at the tank pressure (Se).

    Parameters
    ----------
    pressure
        Tank gauge pressure (Pa), 0 for a vented tank.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the parameter ``pressure``.

    Ports
    -----
    ``port``: a hydraulic *line* (0-junction) at the tank pressure: draw any number of
    bonds into it (returns, drains) or out of it (a suction line).

    Signals
    -------
    ``inflow`` (m^3/s): the net flow returned into the tank.
    """
    component = BondGraph(name)
    component.parameter("pressure", quantity(pressure, f"{name}: pressure", "Pa"))
    component.add("reservoir", "Se", "tank pressure", effort="pressure")
    component.add("port", "0", "tank line: tank pressure (Pa)")
    component.connect("port", "reservoir")
    component.expose("port", "port")
    component.signal("inflow", "-reservoir.f")
    return component
