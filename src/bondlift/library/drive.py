"""Electromechanical drive components: DC motor, voltage source, transmissions.

Ports follow the library convention (see :mod:`bondlift.library.planar`): every
mechanical or electrical port is an exposed **1-junction** whose common flow is
the port's angular speed (rad/s), velocity (m/s) or current (A); its efforts are
torques (N m), forces (N) or voltages (V). A bond between two such ports makes
the two flows equal whatever its drawn direction; a bond drawn *into* a port
delivers power into the component.

Transmissions are ideal transformers (TF, ``e1 = m e2``, ``f2 = m f1``; port 1
is the bond pointing into the TF): they store and dissipate nothing, so the
power at their two ports is equal at every instant.

Sign convention of the lift (``paper-notes.md`` section 5): positive motor
voltage, current, torque and speed raise the platform. The motor itself is
symmetric; the assembly chooses the direction with the lead screw's ``hand``.
"""

from __future__ import annotations

import math

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError, UnitError
from bondlift.units import registry, to_si

_ANGLE_UNITS = ("radian", "revolution", "turn", "degree", "arcminute", "arcsecond", "grade")


def quantity(value: float | str, where: str, dimension: str | None = None, *,
             positive: bool = False, non_negative: bool = False) -> float:
    """Convert a component argument to SI and check its sign.

    Parameters
    ----------
    value
        A number (SI) or a string with units (``"0.5 mH"``).
    where
        ``"Component: parameter"``, for the error message.
    dimension
        Expected units (``"ohm"``, ``"kg*m^2"``, ``""`` for dimensionless) or ``None``
        for any.
    positive, non_negative
        Require ``value > 0`` or ``value >= 0``.

    Returns
    -------
    float
        The value in SI base units.

    Raises
    ------
    ModelError
        The value is not finite or has the wrong sign.
    UnitError
        The units are unknown or do not match ``dimension``.
    """
    number = to_si(value, where, dimension)
    if not math.isfinite(number):
        raise ModelError(f"must be a finite number, got {number!r}", where)
    if positive and not number > 0:
        raise ModelError(f"must be positive, got {number:g}", where)
    if non_negative and number < 0:
        raise ModelError(f"must be non-negative, got {number:g}", where)
    return number


def _length_per_turn(value: float | str, where: str) -> float:
    """A lead in metres per turn: ``0.005``, ``"5 mm"`` or ``"5 mm/turn"``.

    pint treats angles as dimensionless, so ``"5 mm/turn"`` in base units would be
    metres per *radian*; a value written with an angle unit is converted to m/turn.
    """
    if isinstance(value, str) and not isinstance(value, bool):
        try:
            parsed = registry().Quantity(value.strip())
        except Exception:
            parsed = None
        units = getattr(parsed, "units", None)
        names = [str(unit) for unit in getattr(units, "_units", {})]
        if any(name in _ANGLE_UNITS for name in names):
            try:
                number = float(parsed.to("m/turn").magnitude)
            except Exception:
                raise UnitError(f"{value!r} is not a length per turn (e.g. '5 mm' or "
                                "'5 mm/turn')", where) from None
            return quantity(number, where, positive=True)
    return quantity(value, where, "m", positive=True)


# ---------------------------------------------------------------------- motor
def dc_motor(resistance: float | str, inductance: float | str, torque_constant: float | str,
             rotor_inertia: float | str, viscous_friction: float | str = 0.0,
             current0: float | str = 0.0, speed0: float | str = 0.0,
             name: str = "DCMotor") -> BondGraph:
    """A permanent-magnet DC motor: armature R and L, gyrator K, rotor J and b.

    Parameters
    ----------
    resistance
        Armature resistance R_a (ohm), positive.
    inductance
        Armature inductance L_a (H), positive.
    torque_constant
        Torque constant K (N m/A, equal to the back-EMF constant in V s/rad), positive.
    rotor_inertia
        Rotor moment of inertia J_m (kg m^2), positive.
    viscous_friction
        Viscous friction coefficient b_m (N m s/rad), non-negative.
    current0
        Initial armature current (A), e.g. the holding current of a scenario.
    speed0
        Initial rotor speed (rad/s).
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with parameters ``resistance``, ``inductance``,
        ``torque_constant``, ``rotor_inertia``, ``viscous_friction``, ``current0``,
        ``speed0``.

    States
    ------
    ``armature_inductance.p``: flux linkage L_a i (Wb = V s);
    ``rotor.p``: rotor angular momentum J_m omega (N m s).

    Ports
    -----
    ``electrical``: current port (1-junction), flow = armature current i (A), effort =
    terminal voltage (V); a bond into it delivers electrical power to the motor.
    ``shaft``: angular-velocity port (1-junction), flow = rotor speed omega (rad/s),
    effort = torque (N m); a bond drawn out of it delivers shaft power to the load.

    Signals
    -------
    ``current`` (A), ``speed`` (rad/s), ``torque`` = K i (N m, electromagnetic),
    ``back_emf`` = K omega (V), ``terminal_voltage`` (V, the sum of the armature
    voltages), ``shaft_torque`` (N m, the torque delivered to the load through
    ``shaft``: K i - J_m omega' - b_m omega).

    Notes
    -----
    The equations are ``L_a di/dt = u - R_a i - K omega`` and
    ``J_m domega/dt = K i - b_m omega - tau_load``. The gyrator ``emf`` (modulus K)
    joins the electrical 1-junction (port 1) to the shaft 1-junction (port 2):
    ``e1 = K f2`` is the back-EMF, ``e2 = K f1`` the torque.
    """
    where = f"{name}"
    motor = BondGraph(name)
    motor.parameter("resistance", quantity(resistance, f"{where}: resistance", "ohm",
                                           positive=True), minimum=0)
    motor.parameter("inductance", quantity(inductance, f"{where}: inductance", "H",
                                           positive=True), minimum=0)
    motor.parameter("torque_constant", quantity(torque_constant, f"{where}: torque_constant",
                                                "N*m/A", positive=True), minimum=0)
    motor.parameter("rotor_inertia", quantity(rotor_inertia, f"{where}: rotor_inertia",
                                              "kg*m^2", positive=True), minimum=0)
    motor.parameter("viscous_friction", quantity(viscous_friction,
                                                 f"{where}: viscous_friction", "N*m*s",
                                                 non_negative=True), minimum=0, strict=False)
    motor.parameter("current0", quantity(current0, f"{where}: current0", "A"))
    motor.parameter("speed0", quantity(speed0, f"{where}: speed0", "rad/s"))
    motor.add("electrical", "1", "armature current")
    motor.add("armature_resistance", "R", "armature resistance", resistance="resistance")
    motor.add("armature_inductance", "I", "armature inductance (p = flux linkage)",
              inertia="inductance")
    motor.add("emf", "GY", "electromechanical conversion", modulus="torque_constant")
    motor.add("shaft", "1", "rotor speed")
    motor.add("rotor", "I", "rotor inertia (p = angular momentum)", inertia="rotor_inertia")
    motor.add("friction", "R", "viscous friction", resistance="viscous_friction")
    motor.connect("electrical", "armature_resistance")
    motor.connect("electrical", "armature_inductance")
    motor.connect("electrical", "emf")
    motor.connect("emf", "shaft")
    motor.connect("shaft", "rotor")
    motor.connect("shaft", "friction")
    motor.set_initial("armature_inductance", "inductance*current0")
    motor.set_initial("rotor", "rotor_inertia*speed0")
    motor.signal("current", "electrical.f")
    motor.signal("speed", "shaft.f")
    motor.signal("torque", "torque_constant*current")
    motor.signal("back_emf", "torque_constant*speed")
    motor.signal("terminal_voltage", "armature_resistance.e + armature_inductance.e + emf.e1")
    motor.signal("shaft_torque", "emf.e2 - rotor.e - friction.e")
    motor.expose("electrical", "electrical")
    motor.expose("shaft", "shaft")
    return motor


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


# --------------------------------------------------------------- transmissions
def _transmission(name: str, first: str, second: str, modulus: str, description: str,
                  signals: tuple[str, str, str, str]) -> BondGraph:
    """Two 1-junction ports joined by a TF ``first -> transmission -> second``.

    ``signals`` names the first port's flow, the second port's flow, the first port's
    effort and the second port's effort.
    """
    component = BondGraph(name)
    component.add(first, "1", f"port {first}")
    component.add("transmission", "TF", description, modulus=modulus)
    component.add(second, "1", f"port {second}")
    component.connect(first, "transmission")
    component.connect("transmission", second)
    component.expose(first, first)
    component.expose(second, second)
    for signal, variable in zip(signals, (f"{first}.f", f"{second}.f", "transmission.e1",
                                          "transmission.e2"), strict=True):
        component.signal(signal, variable)
    return component


def gearbox(ratio: float | str, name: str = "Gearbox") -> BondGraph:
    """An ideal gearbox: output speed = input speed / ratio.

    Parameters
    ----------
    ratio
        Gear ratio N_g, input (motor) turns per output turn (dimensionless), positive.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the parameter ``ratio``.

    Ports
    -----
    ``input``: angular-velocity port (1-junction), omega_in (rad/s), torque (N m).
    ``output``: angular-velocity port (1-junction), omega_out = omega_in / N_g (rad/s).

    Signals
    -------
    ``input_speed``, ``output_speed`` (rad/s); ``input_torque``, ``output_torque``
    (N m, positive when power flows from input to output; output = N_g * input).

    Notes
    -----
    A TF ``input -> transmission -> output`` with modulus 1/N_g: ``f2 = f1 / N_g``,
    ``e1 = e2 / N_g``. Lossless: ``input_torque*input_speed ==
    output_torque*output_speed``.
    """
    n = quantity(ratio, f"{name}: ratio", "", positive=True)
    box = _transmission(name, "input", "output", "1/ratio", "gear ratio",
                        ("input_speed", "output_speed", "input_torque", "output_torque"))
    box.parameter("ratio", n, minimum=0)
    return box


def lead_screw(lead: float | str, hand: str = "right", name: str = "LeadScrew") -> BondGraph:
    """An ideal lead screw: rotation of the screw to translation of the nut.

    Parameters
    ----------
    lead
        Lead l_s, nut travel per screw turn (m/turn), positive: ``0.005``, ``"5 mm"``
        or ``"5 mm/turn"``.
    hand
        ``"right"``: positive screw speed moves the nut in its positive direction,
        ``v = l_s/(2 pi) omega``; ``"left"``: ``v = -l_s/(2 pi) omega``.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the parameter ``lead`` (m per turn).

    Ports
    -----
    ``shaft``: angular-velocity port (1-junction), omega (rad/s), torque (N m).
    ``nut``: velocity port (1-junction), v (m/s), force (N).

    Signals
    -------
    ``speed`` (rad/s), ``velocity`` (m/s), ``torque`` (N m) and ``force`` (N),
    positive when power flows from the shaft to the nut.

    Notes
    -----
    A TF ``shaft -> transmission -> nut`` with modulus ``m = +-l_s/(2 pi)`` (m/rad):
    ``v = m omega``, ``torque = m force``. Lossless (no thread friction).
    """
    where = f"{name}"
    pitch = _length_per_turn(lead, f"{where}: lead")
    if hand not in ("right", "left"):
        raise ModelError(f"must be 'right' or 'left', got {hand!r}", f"{where}: hand")
    sign = "" if hand == "right" else "-"
    screw = _transmission(name, "shaft", "nut", f"{sign}lead/(2*pi)",
                          f"{hand}-hand lead screw", ("speed", "velocity", "torque", "force"))
    screw.parameter("lead", pitch, minimum=0)
    return screw


def rack_and_pinion(radius: float | str, name: str = "RackAndPinion") -> BondGraph:
    """An ideal rack and pinion: pinion rotation to rack translation, ``v = r omega``.

    Parameters
    ----------
    radius
        Pitch radius r of the pinion (m), positive.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the parameter ``radius``.

    Ports
    -----
    ``shaft``: angular-velocity port (1-junction) of the pinion, omega (rad/s),
    torque (N m).
    ``rack``: velocity port (1-junction) of the rack, v = r omega (m/s), force (N).

    Signals
    -------
    ``speed`` (rad/s), ``velocity`` (m/s), ``torque`` (N m), ``force`` (N); torque =
    r force.
    """
    r = quantity(radius, f"{name}: radius", "m", positive=True)
    rack = _transmission(name, "shaft", "rack", "radius", "pinion radius",
                         ("speed", "velocity", "torque", "force"))
    rack.parameter("radius", r, minimum=0)
    return rack
