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
from bondlift.library.control import current_limiter, pid
from bondlift.library.drive import (
    DEFAULT_LOAD_TIME,
    Efficiency,
    dc_motor,
    gearbox,
    lead_screw,
    voltage_source,
)
from bondlift.library.planar import applied_effort

DEFAULT_FRICTION_SPEED = 0.1
"""Motor speed (rad/s) over which lossy transmissions switch regime (see
:attr:`MotorDrive.friction_speed`): small against working speeds (tens to hundreds of
rad/s), large enough for the solver; a self-locking screw without current creeps at
about this motor speed."""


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
    current_limit
        I_max (A): the controller's command passes through a current-limited amplifier
        (:func:`~bondlift.library.control.current_limiter`); None for none.
    current_loop_time, current_limit_smoothing
        That amplifier's current-loop time constant tau_c (s) and the width (V) of its
        rounded saturation.
    gear_efficiency
        eta_g of the gearbox, both ways (0 < eta_g <= 1); None for an ideal gearbox.
    screw_efficiency, screw_back_efficiency
        eta_f (0 < eta_f <= 1) and eta_b (-1 <= eta_b <= 1, <= 0 self-locking) of the lead
        screw; None (both) for an ideal screw, one of them None for 1.
    friction_speed
        Motor speed (rad/s) over which a lossy gearbox and screw switch between their
        back-driving and motoring efficiencies (the regularisation scale; the screw's is
        ``friction_speed / gear_ratio`` at its shaft).
    friction_load_time
        Lag (s) with which their friction follows the transmitted load.
    rated_torque, rated_speed, max_speed
        The motor's continuous torque (N m) and speed (rad/s) ratings and its speed limit
        (rad/s), or None; for :mod:`bondlift.scissor.ratings` (not in the model).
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
    current_limit: float | None = None
    current_loop_time: float = 1e-3
    current_limit_smoothing: float = 0.1
    gear_efficiency: float | None = None
    screw_efficiency: float | None = None
    screw_back_efficiency: float | None = None
    friction_speed: float = DEFAULT_FRICTION_SPEED
    friction_load_time: float = DEFAULT_LOAD_TIME
    rated_torque: float | None = None
    rated_speed: float | None = None
    max_speed: float | None = None

    @property
    def lossy_gearbox(self) -> bool:
        """Whether the gearbox has losses (a gear efficiency is given)."""
        return self.gear_efficiency is not None

    @property
    def lossy_screw(self) -> bool:
        """Whether the lead screw has losses (a forward or back efficiency is given)."""
        return self.screw_efficiency is not None or self.screw_back_efficiency is not None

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
    ``ti`` (s), ``td`` (s), ``tameness`` and ``voltage_limit`` (V); with a current limit
    ``current_limit`` (A), ``current_loop_time`` (s) and ``current_limit_smoothing`` (V);
    with losses ``gear_efficiency``, ``screw_efficiency``, ``screw_back_efficiency`` (as
    present), ``friction_speed`` (rad/s) and ``friction_load_time`` (s).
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
    if drive.current_limit is not None:
        parameters["current_limit"] = float(drive.current_limit)
        parameters["current_loop_time"] = float(drive.current_loop_time)
        parameters["current_limit_smoothing"] = float(drive.current_limit_smoothing)
    if drive.lossy_gearbox:
        parameters["gear_efficiency"] = float(drive.gear_efficiency)
    if drive.lossy_screw:
        forward, back = drive.screw_efficiency, drive.screw_back_efficiency
        parameters["screw_efficiency"] = 1.0 if forward is None else float(forward)
        parameters["screw_back_efficiency"] = 1.0 if back is None else float(back)
    if drive.lossy_gearbox or drive.lossy_screw:
        parameters["friction_speed"] = float(drive.friction_speed)
        parameters["friction_load_time"] = float(drive.friction_load_time)
    return parameters


def holding_voltage_expression(slider_force: str) -> str:
    """Terminal voltage at rest (V) for a slider force expression (N), in the parameters
    of :func:`motor_parameters`: ``R_a tau_hold / K``, ``tau_hold = F ds/dtheta_m``."""
    return (f"motor_resistance*({slider_force})*(-screw_lead/(2*pi*gear_ratio))"
            "/motor_torque_constant")


def add_motor_drive(lift: BondGraph, drive: MotorDrive, reference: str,
                    holding_voltage: float | str, *,
                    holding_force: float | str = 0.0) -> None:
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
    holding_force
        The static slider force (N, +x) at the start, a number or an expression: the
        initial load of lossy transmissions (their friction lag then starts at rest).

    Notes
    -----
    With ``drive.current_limit`` the PID output is the command of a current-limited
    amplifier whose output feeds the voltage source; the signal ``motor_voltage`` is
    the applied voltage, ``amplifier_command`` the command. With losses the gearbox and
    screw are lossy transformers (:func:`~bondlift.library.drive.lossy_transformer`);
    at rest their friction vanishes, so :func:`holding_voltage_expression` still holds
    the lift.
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
    lift.instantiate("motor", dc_motor(drive.resistance, drive.inductance,
                                       drive.torque_constant, drive.rotor_inertia,
                                       drive.viscous_friction),
                     parameters={"resistance": "motor_resistance",
                                 "inductance": "motor_inductance",
                                 "torque_constant": "motor_torque_constant",
                                 "rotor_inertia": "motor_rotor_inertia",
                                 "viscous_friction": "motor_viscous_friction"})
    _add_supply(lift, drive)
    _add_transmission(lift, drive, holding_force)
    lift.connect("supply.electrical", "motor.electrical")
    lift.connect("motor.shaft", "gearbox.input")
    lift.connect("gearbox.output", "screw.shaft")
    lift.connect("screw.nut", "slider.x")
    lift.signal("motor_speed", "motor.speed")
    lift.signal("motor_current", "motor.current")
    lift.signal("motor_voltage", "supply.voltage")
    lift.signal("motor_torque", "motor.torque")
    lift.signal("electrical_power", "supply.power")


def _add_supply(lift: BondGraph, drive: MotorDrive) -> None:
    """The voltage source, fed by the PID directly or through the current limiter."""
    if drive.current_limit is None:
        lift.instantiate("supply", voltage_source(), inputs={"u": "controller.output"})
        return
    amplifier = current_limiter(drive.current_limit, drive.resistance, drive.inductance,
                                drive.current_loop_time, drive.current_limit_smoothing)
    lift.instantiate("amplifier", amplifier,
                     parameters={"current_limit": "current_limit",
                                 "resistance": "motor_resistance",
                                 "inductance": "motor_inductance",
                                 "loop_time": "current_loop_time",
                                 "smoothing": "current_limit_smoothing"},
                     inputs={"command": "controller.output", "current": "motor.current",
                             "back_emf": "motor.back_emf"})
    lift.instantiate("supply", voltage_source(), inputs={"u": "amplifier.output"})
    lift.signal("amplifier_command", "controller.output")


def _add_transmission(lift: BondGraph, drive: MotorDrive, holding_force: float | str) -> None:
    """The gearbox and the left-hand lead screw, ideal or lossy."""
    gear_bindings = {"ratio": "gear_ratio"}
    screw_bindings = {"lead": "screw_lead"}
    gear_losses = screw_losses = None
    if drive.lossy_gearbox:
        gear_losses = Efficiency(drive.gear_efficiency, drive.gear_efficiency,
                                 drive.friction_speed, drive.friction_load_time)
        # the gearbox's output torque at rest: the ideal screw torque of the holding force
        gear_bindings.update(forward_efficiency="gear_efficiency",
                             back_efficiency="gear_efficiency",
                             transition_flow="friction_speed",
                             load_time="friction_load_time",
                             load0=f"-screw_lead/(2*pi)*({holding_force})")
    if drive.lossy_screw:
        forward = 1.0 if drive.screw_efficiency is None else drive.screw_efficiency
        back = 1.0 if drive.screw_back_efficiency is None else drive.screw_back_efficiency
        screw_losses = Efficiency(forward, back, drive.friction_speed / drive.gear_ratio,
                                  drive.friction_load_time)
        screw_bindings.update(forward_efficiency="screw_efficiency",
                              back_efficiency="screw_back_efficiency",
                              transition_flow="friction_speed/gear_ratio",
                              load_time="friction_load_time", load0=f"{holding_force}")
    lift.instantiate("gearbox", gearbox(drive.gear_ratio, efficiency=gear_losses),
                     parameters=gear_bindings)
    lift.instantiate("screw", lead_screw(drive.screw_lead, hand="left", efficiency=screw_losses),
                     parameters=screw_bindings)
