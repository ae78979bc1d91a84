"""Electrical and electromechanical components: the permanent-magnet DC motor.

Ports follow :mod:`bondlift.library.electrical` (current ports) and
:mod:`bondlift.library.rotational` (angular-velocity ports).
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.library.parameters import ARMATURE_FLUX, quantity

__all__ = ["ARMATURE_FLUX", "dc_motor"]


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
