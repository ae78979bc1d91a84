"""Hydraulic components: cylinder chambers, pistons, cylinders, valves, hose, leakage.

Ports follow :mod:`bondlift.library.hydraulic.ports`: effort = gauge pressure p (Pa),
flow = volume flow Q (m^3/s), a bond drawn into a port delivers fluid into the
component. Mechanical ports are velocity ports (1-junctions) as in
:mod:`bondlift.library.planar`.

Restrictions (orifices, valves, leaks) are R elements whose law gives the flow from the
pressure drop ``e = p_inlet - p_outlet`` (``flow: f(e)``, conductance causality); their
ports ``inlet`` and ``outlet`` are two 1-junctions in series, so the flow entering at
``inlet`` leaves at ``outlet``: draw the bond into ``inlet`` and out of ``outlet``.

Fluid defaults (a mineral hydraulic oil, ISO VG 32 to 46 at about 40 degC):
:data:`DEFAULT_BULK_MODULUS` and :data:`DEFAULT_DENSITY`.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError
from bondlift.library.hydraulic.ports import hydraulic_port
from bondlift.library.parameters import quantity
from bondlift.library.planar import pose_variable

DEFAULT_BULK_MODULUS = 1.2e9
"""Effective bulk modulus of the oil (Pa): 1.2 GPa, air-free mineral oil with hose walls."""

DEFAULT_DENSITY = 870.0
"""Density of the oil (kg/m^3)."""

DEFAULT_DISCHARGE_COEFFICIENT = 0.62
"""Discharge coefficient of a sharp-edged orifice at turbulent flow (-)."""

DEFAULT_TRANSITION_PRESSURE = 1.0e4
"""Pressure drop (Pa, 0.1 bar) below which an orifice's law is regularised (laminar)."""

MAX_TRANSITION_PRESSURE = 1.0e5
"""Largest allowed transition pressure (Pa, 1 bar): above it every orifice law is exact."""


# ----------------------------------------------------------------- restrictions
def orifice_law(area: str, transition_pressure: str = "transition_pressure",
                drop: str = "e") -> str:
    """The regularised sharp-edged orifice law as expression text.

    Parameters
    ----------
    area
        Expression of the flow area A (m^2).
    transition_pressure
        Expression of the transition pressure dp_t (Pa), positive.
    drop
        Expression of the pressure drop dp (Pa); ``e``, an R's own effort, by default.

    Returns
    -------
    str
        ``Q(dp)`` (m^3/s) in the names ``discharge_coefficient``, ``density``, ``area``,
        ``transition_pressure`` and ``drop``; see :func:`orifice`, Notes.
    """
    y = f"clip(({drop})/({transition_pressure}), -1, 1)"
    root = f"sqrt({transition_pressure})"
    return (f"discharge_coefficient*({area})*sqrt(2/density)*("
            f"sign({drop})*(sqrt(max(abs({drop}), {transition_pressure})) - {root})"
            f" + {root}*{y}*(5 - {y}^2)/4)")


def _restriction(name: str, law: str, description: str) -> BondGraph:
    """``inlet (1) -> outlet (1)`` with an R of flow law ``law`` on the inlet junction."""
    component = BondGraph(name)
    hydraulic_port(component, "inlet", "inlet: volume flow in (m^3/s)")
    hydraulic_port(component, "outlet", "outlet: volume flow out (m^3/s)")
    component.add("restriction", "R", description, flow=law)
    component.connect("inlet", "restriction")
    component.connect("inlet", "outlet")
    component.signal("flow", "inlet.f")
    component.signal("pressure_drop", "restriction.e")
    component.signal("power", "restriction.power")
    return component


def _fluid_parameters(component: BondGraph, discharge_coefficient: float | str,
                      density: float | str, transition_pressure: float | str) -> None:
    where = component.name
    cd = quantity(discharge_coefficient, f"{where}: discharge_coefficient", "",
                  positive=True)
    if cd > 1:
        raise ModelError(f"must lie in 0 < Cd <= 1, got {cd:g}",
                         f"{where}: discharge_coefficient")
    dp_t = quantity(transition_pressure, f"{where}: transition_pressure", "Pa",
                    positive=True)
    if dp_t > MAX_TRANSITION_PRESSURE:
        raise ModelError(f"must be at most 1 bar (1e5 Pa) so that the orifice law is exact "
                         f"above 1 bar, got {dp_t:g} Pa", f"{where}: transition_pressure")
    component.parameter("discharge_coefficient", cd, minimum=0)
    component.parameter("density", quantity(density, f"{where}: density", "kg/m^3",
                                            positive=True), minimum=0)
    component.parameter("transition_pressure", dp_t, minimum=0)


def orifice(area: float | str, discharge_coefficient: float | str = DEFAULT_DISCHARGE_COEFFICIENT,
            density: float | str = DEFAULT_DENSITY,
            transition_pressure: float | str = DEFAULT_TRANSITION_PRESSURE,
            name: str = "Orifice") -> BondGraph:
    """A sharp-edged orifice: ``Q = Cd A sqrt(2 |dp| / rho) sign(dp)``, regularised at 0.

    Parameters
    ----------
    area
        Flow area A (m^2), positive.
    discharge_coefficient
        Cd (-), 0 < Cd <= 1.
    density
        Oil density rho (kg/m^3), positive.
    transition_pressure
        dp_t (Pa), 0 < dp_t <= 1 bar: below it the law is the laminar cubic of Notes.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``area``, ``discharge_coefficient``, ``density``,
        ``transition_pressure``.

    Ports
    -----
    ``inlet``, ``outlet``: hydraulic ports (1-junctions), volume flow Q (m^3/s) from inlet
    to outlet, pressure (Pa); draw the bond into ``inlet`` and out of ``outlet``.

    Signals
    -------
    ``flow`` Q (m^3/s, inlet to outlet), ``pressure_drop`` dp = p_inlet - p_outlet (Pa),
    ``power`` dp Q (W, dissipated, >= 0).

    Notes
    -----
    With ``K = Cd A sqrt(2/rho)`` and ``y = clip(dp/dp_t, -1, 1)`` the law is
    ``Q = K (sign(dp) (sqrt(max(|dp|, dp_t)) - sqrt(dp_t)) + sqrt(dp_t) y (5 - y^2)/4)``:
    for ``|dp| >= dp_t`` exactly the turbulent law ``K sign(dp) sqrt(|dp|)``; for
    ``|dp| < dp_t`` the odd cubic ``K sqrt(dp_t) y (5 - y^2)/4``, which matches the
    turbulent law's value and slope at ``|dp| = dp_t`` (the law is C1) and has the finite
    slope ``5 K / (4 sqrt(dp_t))`` at dp = 0, as the laminar flow of a real orifice does,
    instead of the infinite slope of the square root that would stall a Newton solver.
    ``dp_t`` is at most 1 bar, so nothing changes above 1 bar.
    """
    component = _restriction(name, orifice_law("area"), "sharp-edged orifice")
    _fluid_parameters(component, discharge_coefficient, density, transition_pressure)
    component.parameter("area", quantity(area, f"{name}: area", "m^2", positive=True),
                        minimum=0)
    return component


def lowering_valve(discharge_coefficient: float | str = DEFAULT_DISCHARGE_COEFFICIENT,
                   density: float | str = DEFAULT_DENSITY,
                   transition_pressure: float | str = DEFAULT_TRANSITION_PRESSURE,
                   set_flow: float | str | None = None,
                   name: str = "LoweringValve") -> BondGraph:
    """A lowering valve: a sharp-edged orifice whose area is the input ``area``.

    With ``set_flow`` it is *pressure compensated* (a lowering valve with a flow
    control): the flow is the orifice's, limited smoothly to the set flow.

    Parameters
    ----------
    discharge_coefficient
        Cd (-), 0 < Cd <= 1.
    density
        Oil density rho (kg/m^3), positive.
    transition_pressure
        dp_t (Pa), 0 < dp_t <= 1 bar (see :func:`orifice`).
    set_flow
        Q_set (m^3/s), positive, or ``None`` (a plain orifice): the flow the pressure
        compensator regulates to (e.g. ``"10 L/min"``).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the declared input ``area`` (m^2; default 0, closed; negative
        values count as 0), bound by the parent, e.g.
        ``inputs={"area": "2e-6*clip(t - 5, 0, 1)"}``, and the parameters
        ``discharge_coefficient``, ``density``, ``transition_pressure`` (and ``set_flow``).

    Ports
    -----
    ``inlet``, ``outlet``: as :func:`orifice`.

    Signals
    -------
    ``flow`` (m^3/s), ``pressure_drop`` (Pa), ``power`` (W), ``opening`` = max(area, 0)
    (m^2).

    Notes
    -----
    The law is that of :func:`orifice` with ``A = max(area, 0)``, ``Q_o(dp)``; with a set
    flow, ``Q = Q_set tanh(Q_o(dp) / Q_set)``: the orifice's flow while it is well below
    the set flow (at ``Q_o = Q_set / 4`` 0.5 % less), within 1 % of Q_set whatever the
    load once the orifice alone would pass ``2.65 Q_set``, and 0 when the valve is
    closed. It models the valve's metering orifice and its compensator (a spool keeping
    the drop across the orifice constant) as one restriction, so no algebraic loop
    arises between them; the flow is odd in dp (it regulates both ways).
    """
    law = orifice_law("opening")
    if set_flow is not None:
        law = f"set_flow*tanh(({law})/set_flow)"
    valve = _restriction(name, law, "lowering valve (variable orifice)" if set_flow is None
                         else "pressure-compensated lowering valve")
    _fluid_parameters(valve, discharge_coefficient, density, transition_pressure)
    if set_flow is not None:
        valve.parameter("set_flow", quantity(set_flow, f"{name}: set_flow", "m^3/s",
                                             positive=True), minimum=0)
    valve.declare_input("area", 0.0)
    valve.signal("opening", "max(area, 0)")
    return valve


def rupture_valve(closing_flow: float | str, area: float | str,
                  closing_band: float | str = 0.2, leakage: float | str = 1.0e-14,
                  discharge_coefficient: float | str = DEFAULT_DISCHARGE_COEFFICIENT,
                  density: float | str = DEFAULT_DENSITY,
                  transition_pressure: float | str = DEFAULT_TRANSITION_PRESSURE,
                  name: str = "RuptureValve") -> BondGraph:
    """A hose-rupture valve (pipe-break valve): shuts on an excessive outflow.

    It shuts when the flow out of the cylinder exceeds its closing flow. Screwed into
    the cylinder's port: flow *into* the cylinder passes freely, flow *out* passes
    freely up to the closing flow; beyond it the pressure drop across the valve
    snaps its poppet shut against its spring, and it then holds the load (up to its leak)
    for as long as the line stays below the cylinder's pressure, as after a burst.

    Parameters
    ----------
    closing_flow
        Q_c (m^3/s), positive: the outflow at which the valve starts to close (e.g.
        ``"15 L/min"``), above the lift's largest lowering flow.
    area
        Flow area when open A (m^2), positive.
    closing_band
        b (-), positive: the valve closes over the reverse drops from ``dp_c`` to
        ``(1 + b) dp_c`` (default 0.2).
    leakage
        G_l (m^3/s/Pa), non-negative: the leak through the shut seat (default 1e-14).
    discharge_coefficient
        Cd (-), 0 < Cd <= 1.
    density
        Oil density rho (kg/m^3), positive.
    transition_pressure
        dp_t (Pa), 0 < dp_t <= 1 bar (see :func:`orifice`).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``closing_flow``, ``area``, ``closing_band``,
        ``leakage``, ``discharge_coefficient``, ``density``, ``transition_pressure``.

    Ports
    -----
    ``inlet``: hydraulic port on the line's side; ``outlet``: on the cylinder's side
    (draw its bond into the cylinder's ``cap``). Q (m^3/s) positive from the line into
    the cylinder, ``dp = p_line - p_cylinder`` (Pa); the outflow it guards is Q < 0.

    Signals
    -------
    ``flow`` (m^3/s, into the cylinder), ``pressure_drop`` (Pa), ``power`` (W,
    dissipated), ``opening`` (-, 1 open to 0 shut), ``closing_pressure`` dp_c (Pa).

    Notes
    -----
    With the orifice law ``Q_o(dp)`` of :func:`orifice` for the area A, the reverse drop
    at which the open valve passes the closing flow is ``dp_c = rho/2 (Q_c/(Cd A))^2``
    (above 1 bar for any practical valve, where the orifice law is exact). With
    ``u = clip((-dp - dp_c)/(b dp_c), 0, 1)`` the opening is ``a = 1 - u^2 (3 - 2u)``
    and ``Q = a Q_o(dp) + G_l dp``: open in both directions up to ``-dp = dp_c`` (the
    outflow reaches Q_c), shut (the leak alone) beyond ``(1 + b) dp_c``; smooth (C1). The
    law is static: the valve stays shut as long as the drop stays above ``(1 + b)
    dp_c``, which a burst line ensures, and reopens when the pressures equalise, as a
    real valve's spring reopens it. The poppet's own dynamics (ms) are left out.
    """
    closing = "density/2*(closing_flow/(discharge_coefficient*area))^2"
    u = f"clip((-e - ({closing}))/(closing_band*({closing})), 0, 1)"
    law = f"(1 - {u}^2*(3 - 2*{u}))*{orifice_law('area')} + leakage*e"
    component = _restriction(name, law, "hose-rupture valve")
    _fluid_parameters(component, discharge_coefficient, density, transition_pressure)
    component.parameter("closing_flow", quantity(closing_flow, f"{name}: closing_flow",
                                                 "m^3/s", positive=True), minimum=0)
    component.parameter("area", quantity(area, f"{name}: area", "m^2", positive=True),
                        minimum=0)
    component.parameter("closing_band", quantity(closing_band, f"{name}: closing_band", "",
                                                 positive=True), minimum=0)
    component.parameter("leakage", quantity(leakage, f"{name}: leakage", "m^3/s/Pa",
                                            non_negative=True), minimum=0, strict=False)
    opened = u.replace("(-e ", "(-restriction.e ")
    component.signal("opening", f"1 - {opened}^2*(3 - 2*{opened})")
    component.signal("closing_pressure", closing)
    return component


def relief_valve(cracking_pressure: float | str, flow_gradient: float | str = 1.0e-10,
                 smoothing: float | str = 1.0e5, name: str = "ReliefValve") -> BondGraph:
    """A pressure relief valve: no flow below the cracking pressure, linear above it.

    Parameters
    ----------
    cracking_pressure
        p_c (Pa), positive: the pressure drop at which the valve starts to open.
    flow_gradient
        G = dQ/dp above cracking (m^3/s/Pa), positive; the pressure override at a flow
        Q is Q/G (default 1e-10: 6 L/min per 10 bar).
    smoothing
        s (Pa), positive: the band above p_c over which the flow's slope rises from 0 to
        G (default 1 bar).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``cracking_pressure``, ``flow_gradient``,
        ``smoothing``.

    Ports
    -----
    ``inlet`` (the protected line), ``outlet`` (the return): hydraulic ports, as
    :func:`orifice`.

    Signals
    -------
    ``flow`` (m^3/s), ``pressure_drop`` (Pa), ``power`` (W, dissipated).

    Notes
    -----
    With ``z = dp - p_c``: ``Q = G (clip(z, 0, s)^2 / (2 s) + max(z - s, 0))``, exactly 0
    for ``dp <= p_c`` (reverse flow included), C1, and ``Q = G (z - s/2)`` for
    ``z >= s``. A relief valve passing a flow Q therefore holds the pressure drop
    ``dp = p_c + s/2 + Q/G`` (for ``Q >= G s/2``).
    """
    law = ("flow_gradient*(clip(e - cracking_pressure, 0, smoothing)^2/(2*smoothing)"
           " + max(e - cracking_pressure - smoothing, 0))")
    component = _restriction(name, law, "relief valve")
    component.parameter("cracking_pressure", quantity(cracking_pressure,
                                                      f"{name}: cracking_pressure", "Pa",
                                                      positive=True), minimum=0)
    component.parameter("flow_gradient", quantity(flow_gradient, f"{name}: flow_gradient",
                                                  "m^3/s/Pa", positive=True), minimum=0)
    component.parameter("smoothing", quantity(smoothing, f"{name}: smoothing", "Pa",
                                              positive=True), minimum=0)
    return component


def check_valve(area: float | str, cracking_pressure: float | str = 0.5e5,
                opening_pressure: float | str = 2.0e5, leakage: float | str = 1.0e-14,
                discharge_coefficient: float | str = DEFAULT_DISCHARGE_COEFFICIENT,
                density: float | str = DEFAULT_DENSITY,
                transition_pressure: float | str = DEFAULT_TRANSITION_PRESSURE,
                name: str = "CheckValve") -> BondGraph:
    """A check (non-return) valve: free flow inlet to outlet, only a leak the other way.

    Parameters
    ----------
    area
        Flow area when fully open A (m^2), positive.
    cracking_pressure
        p_c (Pa), non-negative: the forward pressure drop where the valve starts to open
        (its spring; default 0.5 bar).
    opening_pressure
        dp_o (Pa), positive: the further pressure drop over which it opens fully
        (default 2 bar).
    leakage
        G_l (m^3/s/Pa), non-negative: the leak conductance through the closed seat
        (default 1e-14: 0.06 mL/min per bar).
    discharge_coefficient
        Cd (-), 0 < Cd <= 1.
    density
        Oil density rho (kg/m^3), positive.
    transition_pressure
        dp_t (Pa), 0 < dp_t <= 1 bar (see :func:`orifice`).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``area``, ``cracking_pressure``,
        ``opening_pressure``, ``leakage``, ``discharge_coefficient``, ``density``,
        ``transition_pressure``.

    Ports
    -----
    ``inlet``, ``outlet``: hydraulic ports, as :func:`orifice`; flow passes from inlet to
    outlet.

    Signals
    -------
    ``flow`` (m^3/s), ``pressure_drop`` (Pa), ``power`` (W, dissipated),
    ``opening`` (-, 0 closed to 1 fully open).

    Notes
    -----
    ``Q = a(dp) Q_orifice(dp) + G_l dp`` with ``Q_orifice`` the law of :func:`orifice`
    for the area A and the opening ``a = u^2 (3 - 2 u)``, ``u = clip((dp - p_c)/dp_o, 0,
    1)`` (smooth, C1). For ``dp <= p_c``, and for every reverse pressure drop, the flow
    is exactly the leak ``G_l dp``: a closed check valve holding a load lets it sink at
    ``G_l p / A_piston``.
    """
    u = "clip((e - cracking_pressure)/opening_pressure, 0, 1)"
    law = f"{u}^2*(3 - 2*{u})*{orifice_law('area')} + leakage*e"
    component = _restriction(name, law, "check valve")
    _fluid_parameters(component, discharge_coefficient, density, transition_pressure)
    component.parameter("area", quantity(area, f"{name}: area", "m^2", positive=True),
                        minimum=0)
    component.parameter("cracking_pressure", quantity(cracking_pressure,
                                                      f"{name}: cracking_pressure", "Pa",
                                                      non_negative=True),
                        minimum=0, strict=False)
    component.parameter("opening_pressure", quantity(opening_pressure,
                                                     f"{name}: opening_pressure", "Pa",
                                                     positive=True), minimum=0)
    component.parameter("leakage", quantity(leakage, f"{name}: leakage", "m^3/s/Pa",
                                            non_negative=True), minimum=0, strict=False)
    opened = u.replace("(e ", "(restriction.e ")
    component.signal("opening", f"{opened}^2*(3 - 2*{opened})")
    return component


def flow_control_valve(set_flow: float | str, regulating_pressure: float | str = 5.0e5,
                       name: str = "FlowControlValve") -> BondGraph:
    """A pressure-compensated flow control valve: the flow is limited to a set value.

    Parameters
    ----------
    set_flow
        Q_set (m^3/s), positive: the regulated flow (e.g. ``"10 L/min"``).
    regulating_pressure
        dp_r (Pa), positive: the pressure drop the compensator needs to regulate
        (default 5 bar).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``set_flow``, ``regulating_pressure``.

    Ports
    -----
    ``inlet``, ``outlet``: hydraulic ports, as :func:`orifice`.

    Signals
    -------
    ``flow`` (m^3/s), ``pressure_drop`` (Pa), ``power`` (W, dissipated).

    Notes
    -----
    ``Q = Q_set tanh(dp / dp_r)``: a restrictor of conductance ``Q_set/dp_r`` at small
    drops, the set flow within 1 % for ``|dp| > 2.65 dp_r`` whatever the load. It
    regulates both ways; for free reverse flow put a :func:`check_valve` in parallel.
    """
    component = _restriction(name, "set_flow*tanh(e/regulating_pressure)",
                             "pressure-compensated flow control valve")
    component.parameter("set_flow", quantity(set_flow, f"{name}: set_flow", "m^3/s",
                                             positive=True), minimum=0)
    component.parameter("regulating_pressure", quantity(regulating_pressure,
                                                        f"{name}: regulating_pressure",
                                                        "Pa", positive=True), minimum=0)
    return component


def leakage(conductance: float | str, name: str = "Leakage") -> BondGraph:
    """A laminar leak: ``Q = G dp`` (a linear R), e.g. across a piston seal.

    Parameters
    ----------
    conductance
        G (m^3/s/Pa), non-negative.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the parameter ``conductance``.

    Ports
    -----
    ``inlet``, ``outlet``: hydraulic ports, as :func:`orifice`.

    Signals
    -------
    ``flow`` (m^3/s), ``pressure_drop`` (Pa), ``power`` (W, dissipated).
    """
    component = _restriction(name, "conductance*e", "laminar leakage")
    component.parameter("conductance", quantity(conductance, f"{name}: conductance",
                                                "m^3/s/Pa", non_negative=True),
                        minimum=0, strict=False)
    return component


# ------------------------------------------------------------------ compliance
def hose(volume: float | str, bulk_modulus: float | str = DEFAULT_BULK_MODULUS,
         pressure0: float | str = 0.0, name: str = "Hose") -> BondGraph:
    """The fluid compliance of a hose or pipe of fixed volume: C = V / beta.

    Parameters
    ----------
    volume
        Oil volume V (m^3), positive (e.g. ``"0.3 L"``).
    bulk_modulus
        Effective bulk modulus beta (Pa), positive (oil and hose wall).
    pressure0
        Initial pressure (Pa).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``volume``, ``bulk_modulus``, ``pressure0``.

    States
    ------
    ``compliance.q``: compressed volume q (m^3), ``p = beta q / V``.

    Ports
    -----
    ``port``: hydraulic port (1-junction), flow into the hose (m^3/s); attach it to a
    line (``join(..., supplies=["hose.port"])``).

    Signals
    -------
    ``pressure`` (Pa), ``flow`` (m^3/s, in), ``stored_energy`` = p^2 V / (2 beta) (J).
    """
    component = BondGraph(name)
    component.parameter("volume", quantity(volume, f"{name}: volume", "m^3", positive=True),
                        minimum=0)
    component.parameter("bulk_modulus", quantity(bulk_modulus, f"{name}: bulk_modulus", "Pa",
                                                 positive=True), minimum=0)
    component.parameter("pressure0", quantity(pressure0, f"{name}: pressure0", "Pa"))
    hydraulic_port(component, "port")
    component.add("compliance", "C", "fluid compliance (q = compressed volume)",
                  compliance="volume/bulk_modulus")
    component.connect("port", "compliance")
    component.set_initial("compliance", "pressure0*volume/bulk_modulus")
    component.signal("pressure", "compliance.e")
    component.signal("flow", "port.f")
    component.signal("stored_energy", "pressure^2*volume/(2*bulk_modulus)")
    return component


# ---------------------------------------------------------------- cylinders
def cylinder_chamber(area: float | str, dead_volume: float | str,
                     bulk_modulus: float | str = DEFAULT_BULK_MODULUS,
                     pressure0: float | str = 0.0, position0: float | str = 0.0,
                     name: str = "CylinderChamber") -> BondGraph:
    """A cylinder chamber: fluid compliance of volume ``V(x) = dead_volume + area x``.

    Parameters
    ----------
    area
        Piston area A on this chamber's side (m^2), positive.
    dead_volume
        Volume at x = 0 (m^3), positive: the end clearance and the ports.
    bulk_modulus
        Effective bulk modulus beta (Pa), positive.
    pressure0
        Initial pressure (Pa) (e.g. the pressure holding the load).
    position0
        The input ``position`` at t = 0 (m): sets the initial compressed volume
        ``pressure0 V(position0) / beta``.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the declared input ``position`` x (m, the piston's distance
        from this chamber's end, bound by the parent) and parameters ``area``,
        ``dead_volume``, ``bulk_modulus``, ``pressure0``, ``position0``.

    States
    ------
    ``compliance.q``: compressed volume q (m^3): ``p = beta q / V(x)``.

    Ports
    -----
    ``port``: hydraulic port (1-junction), the flow Q entering the chamber (m^3/s).
    ``piston``: hydraulic port (1-junction), the volume flow dV/dt = A dx/dt (m^3/s)
    swept by the piston; draw its bond into a :func:`piston`'s ``fluid`` port (or any
    transformer to the mechanism whose flow is dV/dt).

    Signals
    -------
    ``pressure`` p (Pa), ``volume`` V(x) (m^3), ``compressed_volume`` q (m^3), ``flow`` Q
    (m^3/s, in), ``stored_energy`` p^2 V / (2 beta) (J), ``compression_power``
    p (Q - dV/dt) (W).

    Notes
    -----
    *Model.* Linearised compressibility: the fluid in the chamber, brought to zero gauge
    pressure, would take the volume V + q; ``p = beta q / V`` is the first-order law
    ``dp = beta dV_fluid / V`` for q << V. The compressed volume changes with the net
    inflow and with the chamber's dilation,
    ``dq/dt = Q - dV/dt + (q/V) dV/dt``, so that ``dp/dt = beta/V (Q - dV/dt)``: the
    standard hydraulic chamber equation (Merritt), which conserves the fluid volume in
    steady motion (``Q = A v`` exactly at constant pressure). The term ``(q/V) dV/dt =
    (p/beta) dV/dt`` is the element ``dilation`` (an MSf on the chamber's fluid node).

    *Limits.* beta is constant (no entrained air, no pressure dependence; real oil
    stiffens by about 1 % per 10 bar and air softens it at low pressure); the pressure is
    uniform in the chamber (no wave effects, fine below the chamber's acoustic
    frequencies, kHz); against the exact constant-modulus law ``p = beta ln(1 + q/V)``
    the linear law's relative error is about p/(2 beta): 0.3 % at 80 bar, 1 % at 250
    bar. The chamber never empties: V(x) > 0 is needed
    (``dead_volume > 0``; the position is not limited here, end stops are the
    mechanism's). *Energy*: no linear-compressibility model with force = A p has an
    exact energy function; the work done compressing the fluid, integral of
    ``compression_power`` = integral of ``p V dp/dt / beta``, differs from the change of
    ``stored_energy`` by the integral of ``p^2 dV/dt / (2 beta)``, a fraction p/(2 beta)
    of the piston work. Energy balances should use ``compression_power``.
    """
    component = BondGraph(name)
    component.parameter("area", quantity(area, f"{name}: area", "m^2", positive=True),
                        minimum=0)
    component.parameter("dead_volume", quantity(dead_volume, f"{name}: dead_volume", "m^3",
                                                positive=True), minimum=0)
    component.parameter("bulk_modulus", quantity(bulk_modulus, f"{name}: bulk_modulus",
                                                 "Pa", positive=True), minimum=0)
    component.parameter("pressure0", quantity(pressure0, f"{name}: pressure0", "Pa"))
    component.parameter("position0", quantity(position0, f"{name}: position0", "m"))
    component.declare_input("position")
    component.signal("volume", "dead_volume + area*position")
    hydraulic_port(component, "port", "chamber port: volume flow in (m^3/s)")
    component.add("fluid", "0", "chamber fluid: pressure (Pa)")
    component.add("compliance", "C", "fluid compliance (q = compressed volume)",
                  effort="bulk_modulus*q/volume")
    component.add("dilation", "MSf", "compressed volume carried by the dilation (p/beta) dV/dt",
                  flow="compliance.q/volume*piston.f")
    hydraulic_port(component, "piston", "volume swept by the piston: dV/dt (m^3/s)")
    component.connect("port", "fluid")
    component.connect("fluid", "compliance")
    component.connect("dilation", "fluid")
    component.connect("fluid", "piston")
    component.set_initial("compliance", "pressure0*(dead_volume + area*position0)/bulk_modulus")
    component.signal("pressure", "compliance.e")
    component.signal("compressed_volume", "compliance.q")
    component.signal("flow", "port.f")
    component.signal("stored_energy", "pressure^2*volume/(2*bulk_modulus)")
    component.signal("compression_power", "pressure*(port.f - piston.f)")
    return component


def piston(area: float | str, side: str = "cap", name: str = "Piston") -> BondGraph:
    """A piston face: a transformer from chamber pressure and flow to force and velocity.

    Parameters
    ----------
    area
        Piston area A (m^2), positive (the bore area, or the annulus on the rod side).
    side
        ``"cap"``: pressure on this face pushes the rod out, ``F = A p``,
        ``Q = A v``; ``"rod"``: the annulus face, ``F = -A p``, ``Q = -A v``.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the parameter ``area``.

    Ports
    -----
    ``fluid``: hydraulic port (1-junction), the volume flow Q leaving the chamber
    into the face (m^3/s), pressure p (Pa); draw the bond from the chamber's
    ``piston`` port into it.
    ``rod``: velocity port (1-junction), rod velocity v (m/s, positive extending), force
    F (N, pushing the cylinder's ends apart); draw the bond out of it into the load.

    Signals
    -------
    ``force`` F (N), ``velocity`` v (m/s), ``pressure`` p (Pa), ``flow`` Q (m^3/s).

    Notes
    -----
    A TF ``fluid -> face -> rod`` of modulus ``+-1/A``: ``v = +-Q/A``, ``p = +-F/A``; it
    stores and dissipates nothing, ``p Q = F v``.
    """
    if side not in ("cap", "rod"):
        raise ModelError(f"must be 'cap' or 'rod', got {side!r}", f"{name}: side")
    component = BondGraph(name)
    component.parameter("area", quantity(area, f"{name}: area", "m^2", positive=True),
                        minimum=0)
    hydraulic_port(component, "fluid", "fluid into the piston face: A v (m^3/s)")
    sign = "" if side == "cap" else "-"
    component.add("face", "TF", f"piston face ({side} side)", modulus=f"{sign}1/area")
    component.add("rod", "1", "rod velocity (m/s)")
    component.connect("fluid", "face")
    component.connect("face", "rod")
    component.expose("rod", "rod")
    component.signal("force", "face.e2")
    component.signal("velocity", "rod.f")
    component.signal("pressure", "face.e1")
    component.signal("flow", "fluid.f")
    return component


def cylinder(bore: float | str, dead_volume: float | str, rod: float | str | None = None,
             stroke: float | str | None = None, rod_dead_volume: float | str | None = None,
             bulk_modulus: float | str = DEFAULT_BULK_MODULUS, friction: float | str = 0.0,
             acting: str = "single", pressure0: float | str = 0.0,
             rod_pressure0: float | str = 0.0, position0: float | str = 0.0,
             driven_position: bool = True, name: str = "Cylinder") -> BondGraph:
    """A hydraulic cylinder: chambers, pistons and rod friction.

    Parameters
    ----------
    bore
        Bore diameter D (m), positive; cap-side area ``A = pi D^2 / 4``.
    dead_volume
        Cap-side volume at x = 0 (m^3), positive (clearance, port, fittings).
    rod
        Rod diameter d (m), 0 < d < D; needed when double acting.
    stroke
        Stroke (m), positive; needed when double acting (the rod side's volume).
    rod_dead_volume
        Rod-side volume at full stroke (m^3), positive; default ``dead_volume``.
    bulk_modulus
        Effective bulk modulus beta (Pa), positive.
    friction
        Viscous friction of piston and rod seals b (N s/m), non-negative.
    acting
        ``"single"`` (the rod side vented: only the cap chamber) or ``"double"`` (two
        chambers, areas A and the annulus ``A_r = pi (D^2 - d^2) / 4``).
    pressure0, rod_pressure0
        Initial cap-side and rod-side pressures (Pa).
    position0
        Initial piston position x (m) (the initial chamber volumes).
    driven_position
        Take the position from the input ``position_in`` (m; the mechanism knows it);
        else integrate it from the rod velocity, starting at ``position0``.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``bore``, ``dead_volume``, ``bulk_modulus``,
        ``friction``, ``pressure0``, ``position0`` and, when double acting,
        ``rod_diameter``, ``stroke``, ``rod_dead_volume``, ``rod_pressure0`` (``stroke``
        and ``rod_diameter`` also when given for a single-acting cylinder).

    States
    ------
    ``cap_chamber.compliance.q`` (and ``rod_chamber.compliance.q``): compressed volumes
    (m^3) (see :func:`cylinder_chamber`); ``position`` (m) unless ``driven_position``.

    Ports
    -----
    ``cap``: hydraulic port of the cap-end chamber (flow in, m^3/s; pressure, Pa).
    ``annulus`` (double acting): hydraulic port of the rod-side chamber.
    ``rod``: velocity port (1-junction) along the actuator line: flow = rod velocity v
    (m/s, positive extending); draw the bond out of it into the load, its effort is then
    the force pushing the cylinder's ends apart (N).

    Signals
    -------
    ``position`` x (m, 0 retracted), ``velocity`` v (m/s), ``pressure`` (Pa, cap side),
    ``rod_pressure`` (Pa, double acting; 0 when single acting), ``flow`` (m^3/s into
    ``cap``), ``rod_flow`` (m^3/s into ``annulus``), ``hydraulic_force`` A p - A_r p_r
    (N), ``friction_force`` b v (N), ``force`` = hydraulic_force - friction_force (N,
    delivered through ``rod``), ``power`` = force v (W, delivered), ``compression_power``
    (W) and ``stored_energy`` (J) of the fluid in the chambers.

    Notes
    -----
    Cap chamber volume ``dead_volume + A x``; rod chamber ``rod_dead_volume + A_r
    (stroke - x)``. The chambers are :func:`cylinder_chamber`, the faces :func:`piston`,
    joined on the rod's 1-junction with the friction R.
    """
    where = name
    if acting not in ("single", "double"):
        raise ModelError(f"must be 'single' or 'double', got {acting!r}", f"{where}: acting")
    diameter = quantity(bore, f"{where}: bore", "m", positive=True)
    double = acting == "double"
    if double and (rod is None or stroke is None):
        missing = " and ".join(k for k, v in (("rod", rod), ("stroke", stroke)) if v is None)
        raise ModelError(f"a double-acting cylinder needs {missing} (the rod-side chamber)",
                         f"{where}: acting")
    component = BondGraph(name)
    component.parameter("bore", diameter, minimum=0)
    beta = quantity(bulk_modulus, f"{where}: bulk_modulus", "Pa", positive=True)
    component.parameter("bulk_modulus", beta, minimum=0)
    dead = quantity(dead_volume, f"{where}: dead_volume", "m^3", positive=True)
    component.parameter("dead_volume", dead, minimum=0)
    component.parameter("friction", quantity(friction, f"{where}: friction", "N*s/m",
                                             non_negative=True), minimum=0, strict=False)
    component.parameter("pressure0", quantity(pressure0, f"{where}: pressure0", "Pa"))
    x0 = quantity(position0, f"{where}: position0", "m")
    component.parameter("position0", x0)
    if rod is not None:
        d = quantity(rod, f"{where}: rod", "m", positive=True)
        if not d < diameter:
            raise ModelError(f"the rod ({d:g} m) must be thinner than the bore "
                             f"({diameter:g} m)", f"{where}: rod")
        component.parameter("rod_diameter", d, minimum=0)
    if stroke is not None:
        component.parameter("stroke", quantity(stroke, f"{where}: stroke", "m",
                                               positive=True), minimum=0)
    pose_variable(component, "position", "rod.f", "position0", driven_position)

    area = "pi*bore^2/4"
    component.add("rod", "1", "rod velocity along the actuator line (m/s)")
    component.add("rod_friction", "R", "viscous friction of the seals", resistance="friction")
    component.connect("rod", "rod_friction")
    component.expose("rod", "rod")
    _chamber_and_face(component, "cap", area, dead, beta, x0, "dead_volume", "pressure0",
                      "position", "position0")
    component.expose("cap", "cap_chamber.port")
    hydraulic = "cap_face.force"
    if double:
        component.parameter("rod_dead_volume", quantity(
            rod_dead_volume if rod_dead_volume is not None else dead,
            f"{where}: rod_dead_volume", "m^3", positive=True), minimum=0)
        component.parameter("rod_pressure0", quantity(rod_pressure0, f"{where}: rod_pressure0",
                                                      "Pa"))
        _chamber_and_face(component, "rod", "pi*(bore^2 - rod_diameter^2)/4", dead, beta,
                          0.0, "rod_dead_volume", "rod_pressure0", "stroke - position",
                          "stroke - position0")
        component.expose("annulus", "rod_chamber.port")
        hydraulic += " + rod_face.force"
        component.signal("rod_pressure", "rod_chamber.pressure")
        component.signal("rod_flow", "rod_chamber.flow")
        energy = ("cap_chamber.{0} + rod_chamber.{0}")
    else:
        component.signal("rod_pressure", 0.0)
        component.signal("rod_flow", 0.0)
        energy = "cap_chamber.{0}"
    component.signal("velocity", "rod.f")
    component.signal("pressure", "cap_chamber.pressure")
    component.signal("flow", "cap_chamber.flow")
    component.signal("hydraulic_force", hydraulic)
    component.signal("friction_force", "rod_friction.e")
    component.signal("force", "hydraulic_force - friction_force")
    component.signal("power", "force*velocity")
    component.signal("compression_power", energy.format("compression_power"))
    component.signal("stored_energy", energy.format("stored_energy"))
    return component


def _chamber_and_face(component: BondGraph, side: str, area: str, dead: float, beta: float,
                      x0: float, dead_name: str, pressure0: str, position: str,
                      position0: str) -> None:
    """Place ``<side>_chamber`` and ``<side>_face`` in a cylinder, the face on ``rod``."""
    chamber = cylinder_chamber(1.0, dead, beta, 0.0, x0, name=f"{side}_chamber")
    component.instantiate(f"{side}_chamber", chamber,
                          parameters={"area": area, "dead_volume": dead_name,
                                      "bulk_modulus": "bulk_modulus", "pressure0": pressure0,
                                      "position0": position0},
                          inputs={"position": position})
    component.instantiate(f"{side}_face", piston(1.0, side=side, name=f"{side}_face"),
                          parameters={"area": area})
    component.connect(f"{side}_chamber.piston", f"{side}_face.fluid")
    component.connect(f"{side}_face.rod", "rod")
