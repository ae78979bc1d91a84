"""Drives of the lift: a prescribed slider force, or the paper's motor, screw and PID.

Motor drive (paper-notes s. 5): a modulated voltage source fed by a PID on the height
error, a DC motor, a gearbox (N_g motor turns per screw turn) and a lead screw (lead
l_s), left-handed so that ``w_m = -(2 pi N_g / l_s) ds/dt``: positive motor speed,
torque and voltage raise the platform.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bondlift.core.graph import BondGraph
from bondlift.library.control import (
    current_limiter,
    feedforward_pid,
    pid,
    scheduled_pid,
    state_feedback,
)
from bondlift.library.electrical import dc_motor, voltage_source
from bondlift.library.planar import applied_effort
from bondlift.library.rotational import DEFAULT_LOAD_TIME, Efficiency, gearbox, lead_screw
from bondlift.scissor.feedforward import feedforward_terms, holding_voltage_of_height
from bondlift.scissor.model import bound_values
from bondlift.scissor.spec import (
    CURRENT_LIMIT_SMOOTHING,
    CURRENT_LOOP_TIME,
    DEFAULT_FRICTION_SPEED,
    DEFAULT_TAMENESS,
    LiftSpec,
)

__all__ = ["DEFAULT_FRICTION_SPEED", "MotorDrive", "add_force_drive", "add_motor_drive",
           "holding_voltage_expression", "motor_drive_of"]


@dataclass(frozen=True, kw_only=True)
class MotorDrive:
    """Motor, transmission and controller numbers (SI), by keyword (:func:`motor_drive_of`).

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
    tameness: float = DEFAULT_TAMENESS
    voltage_limit: float | None = None
    anti_windup: str | None = None
    current_limit: float | None = None
    current_loop_time: float = CURRENT_LOOP_TIME
    current_limit_smoothing: float = CURRENT_LIMIT_SMOOTHING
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


def add_force_drive(lift: BondGraph, force: str | float, target: str = "slider.x") -> None:
    """Push the slider (or an actuator line) with a prescribed force.

    Parameters
    ----------
    lift
        The mechanism, its port ``target`` free.
    force
        The force (N): a number or an expression of ``t`` and the lift's names; on the
        slider +x away from the fixed pin, on an actuator line positive pushing apart.
    target
        ``slider.x``, or the line of :func:`~bondlift.scissor.actuators.add_linear_actuator`.
    """
    lift.instantiate("drive", applied_effort(), inputs={"value": force})
    lift.connect("drive.port", target)
    lift.signal("drive_force", "drive.source.e")


def motor_drive_of(spec: LiftSpec) -> MotorDrive:
    """The motor, transmission and controller numbers of a motor-driven lift.

    Parameters
    ----------
    spec
        A lift whose drive is a motor (``spec.drive.type == "motor"``).

    Returns
    -------
    MotorDrive
        Its numbers, by keyword from ``spec``'s drive, motor and controller.
    """
    drive, motor, controller = spec.drive, spec.drive.motor, spec.controller
    assert motor is not None and controller is not None, "a motor drive has both"
    assert drive.gear_ratio is not None and drive.screw_lead is not None
    ti = controller.ti if controller.ti is not None and math.isfinite(controller.ti) else None
    return MotorDrive(
        resistance=motor.resistance, inductance=motor.inductance,
        torque_constant=motor.torque_constant, rotor_inertia=motor.rotor_inertia,
        viscous_friction=motor.viscous_friction, gear_ratio=drive.gear_ratio,
        screw_lead=drive.screw_lead, kp=controller.kp, ti=ti, td=controller.td,
        tameness=controller.tameness, voltage_limit=controller.voltage_limit,
        anti_windup=controller.anti_windup, current_limit=drive.current_limit,
        gear_efficiency=drive.gear_efficiency, screw_efficiency=drive.screw_efficiency,
        screw_back_efficiency=drive.screw_back_efficiency, rated_torque=motor.rated_torque,
        rated_speed=motor.rated_speed, max_speed=motor.max_speed)


def holding_voltage_expression(slider_force: str) -> str:
    """Terminal voltage at rest (V) for a slider force: ``R_a tau_hold / K``.

    Parameters
    ----------
    slider_force
        The slider force (N, +x), an expression.

    Returns
    -------
    str
        In the motor drive's parameters (:func:`~bondlift.scissor.spec.design_parameters`),
        with ``tau_hold = F ds/dtheta_m``.
    """
    return holding_voltage_text(slider_force, "left")


def holding_voltage_text(force: str, hand: str) -> str:
    """Terminal voltage at rest (V) for a force on the nut: ``R_a tau_hold / K``.

    Parameters
    ----------
    force
        The force on the nut (N) along its travel (+x on the slider; pushing apart on an
        actuator line), an expression.
    hand
        ``"left"`` (the slider drive: positive motor speed moves the nut towards the fixed
        pin) or ``"right"`` (an actuator that lengthens as the platform rises).

    Returns
    -------
    str
        In the motor drive's parameters.
    """
    sign = "-" if hand == "left" else ""
    return (f"motor_resistance*({force})*({sign}screw_lead/(2*pi*gear_ratio))"
            "/motor_torque_constant")


def add_motor_drive(lift: BondGraph, spec: LiftSpec, reference: str,
                    holding_voltage: float | str, *,
                    holding_force: float | str = 0.0, target: str = "slider.x",
                    hand: str = "left") -> None:
    """Add supply, PID, motor, gearbox and left-hand lead screw to the slider.

    ``lift`` already declares the drive's top-level parameters (those of
    :func:`~bondlift.scissor.spec.design_parameters` of ``spec``); the components bind
    theirs to them, so a compiled lift serves other motors, transmissions and gains by its
    parameter vector.

    Parameters
    ----------
    lift
        The mechanism from :func:`~bondlift.scissor.model.mechanism_graph`.
    spec
        A motor-driven lift: which controller actions, current limit and losses it has.
    reference
        Reference height expression (m), e.g. ``"5 + 1*step(0)"``.
    holding_voltage
        The PID integral's preload (V), so that the loop starts at rest: a number or an
        expression of the parameters (see :func:`holding_voltage_expression`).
    holding_force
        The static slider force (N, +x) at the start, a number or an expression: the
        initial load of lossy transmissions (their friction lag then starts at rest).
    target
        The port the nut drives: ``slider.x``, or an actuator line (an electric linear
        actuator, :func:`~bondlift.scissor.actuators.add_linear_actuator`).
    hand
        The screw's hand: ``"left"`` for the slider (positive motor speed raises the
        platform by pulling the slider in), ``"right"`` for a line that lengthens as the
        platform rises.

    Notes
    -----
    With a current limit the PID output is the command of a current-limited amplifier
    whose output feeds the voltage source; the signal ``motor_voltage`` is the applied
    voltage, ``amplifier_command`` the command. With losses the gearbox and screw are
    lossy transformers (:func:`~bondlift.library.rotational.lossy_transformer`); at rest their
    friction vanishes, so :func:`holding_voltage_expression` still holds the lift.
    """
    assert spec.controller is not None, "a motor drive has a controller"
    lift.signal("reference_height", reference)
    _add_controller(lift, spec, holding_voltage)
    bound: dict[str, str | float] = {
        "resistance": "motor_resistance", "inductance": "motor_inductance",
        "torque_constant": "motor_torque_constant", "rotor_inertia": "motor_rotor_inertia",
        "viscous_friction": "motor_viscous_friction"}
    value = bound_values(lift, bound)
    lift.instantiate("motor", dc_motor(value["resistance"], value["inductance"],
                                       value["torque_constant"], value["rotor_inertia"],
                                       value["viscous_friction"]), parameters=bound)
    _add_supply(lift, spec)
    _add_transmission(lift, spec, holding_force, hand)
    lift.connect("supply.electrical", "motor.electrical")
    lift.connect("motor.shaft", "gearbox.input")
    lift.connect("gearbox.output", "screw.shaft")
    lift.connect("screw.nut", target)
    lift.signal("motor_speed", "motor.speed")
    lift.signal("motor_current", "motor.current")
    lift.signal("motor_voltage", "supply.voltage")
    lift.signal("motor_torque", "motor.torque")
    lift.signal("electrical_power", "supply.power")


def _add_controller(lift: BondGraph, spec: LiftSpec, holding_voltage: float | str) -> None:
    """The controller of ``spec`` on the height error, with the actions it has.

    Its integral starts at what holds the lift at rest (the holding voltage; less the
    feedforward's, plus the current feedback's share), so the loop starts in equilibrium.
    """
    controller = spec.controller
    assert controller is not None
    declared = lift.parameters
    gains: dict[str, str | float] = {"kp": "kp", "ti": "ti", "td": "td",
                                     "tameness": "tameness", "limit": "voltage_limit"}
    value = bound_values(lift, {k: v for k, v in gains.items() if v in declared})
    inputs: dict[str, str | float] = {"error": "reference_height - platform_height"}
    # Astrom and Hagglund's default tracking time, as pid() computes it
    gains.update(integral0=holding_voltage,
                 tracking_time="tracking_time" if "tracking_time" in declared
                 else "sqrt(ti*td)" if "td" in declared else "ti")
    if controller.type == "state_feedback":
        gains.update(velocity_gain="velocity_gain", current_gain="current_gain",
                     integral0=f"({holding_voltage})*(1 + current_gain/motor_resistance)")
        feedback = bound_values(lift, {"velocity": "velocity_gain", "current": "current_gain"})
        block = state_feedback(value["kp"], feedback, value.get("ti"), controller.anti_windup,
                               value.get("limit"))
        inputs.update(velocity="platform_velocity", current="motor.current")
    elif controller.type == "scheduled_pid":
        table = controller.schedule
        assert table is not None, "a scheduled_pid has a schedule (checked by the spec)"
        block = scheduled_pid(table.heights, table.kp, table.ti or None, table.td or None,
                              value.get("tameness", controller.tameness),
                              controller.anti_windup, value.get("limit"),
                              tracking_time=controller.tracking_time)
        inputs["scheduling"] = "platform_height"
    elif controller.type == "feedforward_pid":
        terms = feedforward_terms(spec)
        for name in ("torque", "voltage"):
            lift.signal(f"feedforward_{name}", terms[name])
        gains["integral0"] = (f"({holding_voltage}) - "
                              f"{holding_voltage_of_height(spec.stages, 'initial_height')}")
        block = feedforward_pid(value["kp"], value.get("ti"), value.get("td", 0.0),
                                value.get("tameness", controller.tameness),
                                controller.anti_windup, value.get("limit"))
        inputs["feedforward"] = "feedforward_voltage"
    else:
        block = pid(value["kp"], value.get("ti"), value.get("td", 0.0),
                    value.get("tameness", controller.tameness), controller.anti_windup,
                    value.get("limit"))
    lift.instantiate("controller", block,
                     parameters={k: v for k, v in gains.items() if k in block.parameters},
                     inputs=inputs)


def _add_supply(lift: BondGraph, spec: LiftSpec) -> None:
    """The voltage source, fed by the PID directly or through the current limiter."""
    if spec.drive.current_limit is None:
        lift.instantiate("supply", voltage_source(), inputs={"u": "controller.output"})
        return
    bound: dict[str, str | float] = {
        "current_limit": "current_limit", "resistance": "motor_resistance",
        "inductance": "motor_inductance", "loop_time": "current_loop_time",
        "smoothing": "current_limit_smoothing"}
    value = bound_values(lift, bound)
    amplifier = current_limiter(value["current_limit"], value["resistance"],
                                value["inductance"], value["loop_time"], value["smoothing"])
    lift.instantiate("amplifier", amplifier, parameters=bound,
                     inputs={"command": "controller.output", "current": "motor.current",
                             "back_emf": "motor.back_emf"})
    lift.instantiate("supply", voltage_source(), inputs={"u": "amplifier.output"})
    lift.signal("amplifier_command", "controller.output")


def _add_transmission(lift: BondGraph, spec: LiftSpec, holding_force: float | str,
                      hand: str = "left") -> None:
    """The gearbox and the lead screw (of ``hand``), ideal or lossy."""
    sign = "-" if hand == "left" else ""
    drive = spec.drive
    gear_bindings: dict[str, str | float] = {"ratio": "gear_ratio"}
    screw_bindings: dict[str, str | float] = {"lead": "screw_lead"}
    gear_losses = screw_losses = None
    if drive.lossy_gearbox:
        # the gearbox's output torque at rest: the ideal screw torque of the holding force
        gear_bindings.update(forward_efficiency="gear_efficiency",
                             back_efficiency="gear_efficiency",
                             transition_flow="friction_speed",
                             load_time="friction_load_time",
                             load0=f"{sign}screw_lead/(2*pi)*({holding_force})")
        value = bound_values(lift, gear_bindings)
        gear_losses = Efficiency(value["forward_efficiency"], value["back_efficiency"],
                                 value["transition_flow"], value["load_time"])
    if drive.lossy_screw:
        screw_bindings.update(forward_efficiency="screw_efficiency",
                              back_efficiency="screw_back_efficiency",
                              transition_flow="friction_speed/gear_ratio",
                              load_time="friction_load_time", load0=f"{holding_force}")
        value = bound_values(lift, screw_bindings)
        screw_losses = Efficiency(value["forward_efficiency"], value["back_efficiency"],
                                  value["transition_flow"], value["load_time"])
    lift.instantiate("gearbox", gearbox(bound_values(lift, {"ratio": "gear_ratio"})["ratio"],
                                        efficiency=gear_losses),
                     parameters=gear_bindings)
    lift.instantiate("screw", lead_screw(bound_values(lift, {"lead": "screw_lead"})["lead"],
                                         hand=hand, efficiency=screw_losses),
                     parameters=screw_bindings)
