"""Drives of the lift: a prescribed slider force, or the paper's motor, screw and PID.

Motor drive (paper-notes s. 5): a modulated voltage source fed by a PID on the height
error, a DC motor, a gearbox (N_g motor turns per screw turn) and a lead screw (lead
l_s), left-handed so that ``w_m = -(2 pi N_g / l_s) ds/dt``: positive motor speed,
torque and voltage raise the platform.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bondlift.core.graph import BondGraph
from bondlift.library.control import pid
from bondlift.library.drive import dc_motor, gearbox, lead_screw, voltage_source
from bondlift.library.planar import applied_effort


@dataclass(frozen=True)
class MotorDrive:
    """Motor, transmission and controller numbers (SI).

    Attributes
    ----------
    resistance, inductance, torque_constant, rotor_inertia, viscous_friction
        R_a (ohm), L_a (H), K (N m/A), J_m (kg m^2), b_m (N m s/rad).
    gear_ratio
        N_g, motor turns per screw turn.
    screw_lead
        l_s, slider travel per screw turn (m).
    kp, ti, td, tameness
        PID gains: kp (V/m), ti (s, None for no integral action), td (s), tameness.
    voltage_limit
        |u| <= voltage_limit (V), None for no limiter.
    anti_windup
        None, ``"clamping"`` or ``"back_calculation"``.
    """

    resistance: float
    inductance: float
    torque_constant: float
    rotor_inertia: float
    viscous_friction: float
    gear_ratio: float
    screw_lead: float
    kp: float
    ti: float | None
    td: float
    tameness: float = 0.1
    voltage_limit: float | None = None
    anti_windup: str | None = None

    @property
    def slider_travel_per_motor_radian(self) -> float:
        """ds/d(theta_m) (m/rad), negative: positive motor rotation pulls the slider in."""
        return -self.screw_lead / (2 * np.pi * self.gear_ratio)

    def holding_torque(self, slider_force: float) -> float:
        """Motor torque (N m) that holds a slider force (N, +x) still."""
        return slider_force * self.slider_travel_per_motor_radian

    def holding_voltage(self, slider_force: float) -> float:
        """Terminal voltage (V) at rest for ``slider_force``: R_a times the holding current."""
        return self.resistance * self.holding_torque(slider_force) / self.torque_constant


def add_force_drive(lift: BondGraph, force: str | float) -> None:
    """Push the slider with a prescribed force (N, +x away from the fixed pin)."""
    lift.instantiate("drive", applied_effort(), inputs={"value": force})
    lift.connect("drive.port", "slider.x")
    lift.signal("drive_force", "drive.source.e")


MOTOR_PARAMETERS = ("motor_resistance", "motor_inductance", "motor_torque_constant",
                    "motor_rotor_inertia", "motor_viscous_friction", "gear_ratio", "screw_lead")


def motor_parameters(drive: MotorDrive) -> dict[str, float]:
    """The top-level parameters of :func:`add_motor_drive` for ``drive`` (SI).

    ``motor_resistance`` (ohm), ``motor_inductance`` (H), ``motor_torque_constant``
    (N m/A), ``motor_rotor_inertia`` (kg m^2), ``motor_viscous_friction`` (N m s/rad),
    ``gear_ratio``, ``screw_lead`` (m), ``kp`` (V/m) and, as the controller uses them,
    ``ti`` (s), ``td`` (s), ``tameness`` and ``voltage_limit`` (V).
    """
    values = (drive.resistance, drive.inductance, drive.torque_constant, drive.rotor_inertia,
              drive.viscous_friction, drive.gear_ratio, drive.screw_lead)
    parameters = {name: float(value) for name, value in zip(MOTOR_PARAMETERS, values,
                                                             strict=True)}
    parameters["kp"] = float(drive.kp)
    if drive.ti is not None:
        parameters["ti"] = float(drive.ti)
    if drive.td > 0:
        parameters["td"] = float(drive.td)
        parameters["tameness"] = float(drive.tameness)
    if drive.voltage_limit is not None:
        parameters["voltage_limit"] = float(drive.voltage_limit)
    return parameters


def holding_voltage_expression(slider_force: str) -> str:
    """Terminal voltage at rest (V) for a slider force expression (N), in the parameters
    of :func:`motor_parameters`: ``R_a tau_hold / K``, ``tau_hold = F ds/dtheta_m``."""
    return (f"motor_resistance*({slider_force})*(-screw_lead/(2*pi*gear_ratio))"
            "/motor_torque_constant")


def add_motor_drive(lift: BondGraph, drive: MotorDrive, reference: str,
                    holding_voltage: float | str) -> None:
    """Add supply, PID, motor, gearbox and left-hand lead screw to the slider.

    The drive's numbers become the top-level parameters of :func:`motor_parameters`
    (the components bind theirs to them), so a compiled lift serves other motors,
    transmissions and gains by its parameter vector.

    Parameters
    ----------
    lift
        The mechanism from :func:`~bondlift.scissor.model.build_mechanism`.
    drive
        Motor, transmission and controller numbers.
    reference
        Reference height expression (m), e.g. ``"5 + 1*step(0)"``.
    holding_voltage
        The PID integral's preload (V), so that the loop starts at rest: a number or an
        expression of the parameters (see :func:`holding_voltage_expression`).
    """
    for name, value in motor_parameters(drive).items():
        lift.parameter(name, value)
    lift.signal("reference_height", reference)
    controller = pid(drive.kp, drive.ti, drive.td, drive.tameness, drive.anti_windup,
                     drive.voltage_limit)
    gains = {"kp": "kp", "ti": "ti", "td": "td", "tameness": "tameness",
             "limit": "voltage_limit", "integral0": holding_voltage,
             # Astrom and Hagglund's default, as pid() computes it
             "tracking_time": "sqrt(ti*td)" if drive.td > 0 else "ti"}
    lift.instantiate("controller", controller,
                     parameters={k: v for k, v in gains.items() if k in controller.parameters},
                     inputs={"error": "reference_height - platform_height"})
    lift.instantiate("supply", voltage_source(), inputs={"u": "controller.output"})
    lift.instantiate("motor", dc_motor(drive.resistance, drive.inductance,
                                       drive.torque_constant, drive.rotor_inertia,
                                       drive.viscous_friction),
                     parameters={"resistance": "motor_resistance",
                                 "inductance": "motor_inductance",
                                 "torque_constant": "motor_torque_constant",
                                 "rotor_inertia": "motor_rotor_inertia",
                                 "viscous_friction": "motor_viscous_friction"})
    lift.instantiate("gearbox", gearbox(drive.gear_ratio), parameters={"ratio": "gear_ratio"})
    lift.instantiate("screw", lead_screw(drive.screw_lead, hand="left"),
                     parameters={"lead": "screw_lead"})
    lift.connect("supply.electrical", "motor.electrical")
    lift.connect("motor.shaft", "gearbox.input")
    lift.connect("gearbox.output", "screw.shaft")
    lift.connect("screw.nut", "slider.x")
    lift.signal("motor_speed", "motor.speed")
    lift.signal("motor_current", "motor.current")
    lift.signal("motor_voltage", "supply.voltage")
    lift.signal("motor_torque", "motor.torque")
    lift.signal("electrical_power", "supply.power")
