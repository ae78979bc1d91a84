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


def add_motor_drive(lift: BondGraph, drive: MotorDrive, reference: str,
                    holding_voltage: float) -> None:
    """Add supply, PID, motor, gearbox and left-hand lead screw to the slider.

    Parameters
    ----------
    lift
        The mechanism from :func:`~bondlift.scissor.model.build_mechanism`.
    drive
        Motor, transmission and controller numbers.
    reference
        Reference height expression (m), e.g. ``"5 + 1*step(0)"``.
    holding_voltage
        The PID integral's preload (V), so that the loop starts at rest.
    """
    lift.signal("reference_height", reference)
    lift.instantiate("controller", pid(drive.kp, drive.ti, drive.td, drive.tameness,
                                       drive.anti_windup, drive.voltage_limit,
                                       integral0=holding_voltage),
                     inputs={"error": "reference_height - platform_height"})
    lift.instantiate("supply", voltage_source(), inputs={"u": "controller.output"})
    lift.instantiate("motor", dc_motor(drive.resistance, drive.inductance,
                                       drive.torque_constant, drive.rotor_inertia,
                                       drive.viscous_friction))
    lift.instantiate("gearbox", gearbox(drive.gear_ratio))
    lift.instantiate("screw", lead_screw(drive.screw_lead, hand="left"))
    lift.connect("supply.electrical", "motor.electrical")
    lift.connect("motor.shaft", "gearbox.input")
    lift.connect("gearbox.output", "screw.shaft")
    lift.connect("screw.nut", "slider.x")
    lift.signal("motor_speed", "motor.speed")
    lift.signal("motor_current", "motor.current")
    lift.signal("motor_voltage", "supply.voltage")
    lift.signal("motor_torque", "motor.torque")
    lift.signal("electrical_power", "supply.power")
