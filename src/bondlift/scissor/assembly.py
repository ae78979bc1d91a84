"""The complete bond graph of a lift, assembled from its description.

:func:`build_lift_graph` puts the mechanism (:mod:`bondlift.scissor.model`), the drive
(:mod:`~bondlift.scissor.drives`, :mod:`~bondlift.scissor.hydraulic_drive`, an
actuator line of :mod:`~bondlift.scissor.actuators`), the reference and the controller
together. It is the one place the lift application builds with the bond-graph engine
(and sympy); :mod:`bondlift.scissor.simulation` imports it only to compile.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError
from bondlift.library.control import setpoint_ramp, setpoint_scurve, setpoint_step
from bondlift.scissor.actuators import add_linear_actuator, holding_force_text
from bondlift.scissor.drives import (
    add_force_drive,
    add_motor_drive,
    holding_voltage_expression,
    holding_voltage_text,
)
from bondlift.scissor.hydraulic_drive import add_hydraulic_drive
from bondlift.scissor.model import (
    holding_force_expression,
    lift_angle_expression,
    mechanism_graph,
)
from bondlift.scissor.simulation import screw_hand
from bondlift.scissor.spec import LiftSpec, ScenarioSpec, design_parameters


def _reference(lift: BondGraph, scenario: ScenarioSpec) -> None:
    start, end = scenario.initial_height, scenario.target_height
    bound: dict[str, str | float] = {"initial": "initial_height", "final": "target_height"}
    if scenario.reference != "step" and (
            scenario.max_speed is None
            or (scenario.reference == "scurve" and scenario.max_acceleration is None)):
        raise ModelError(f"a {scenario.reference} reference needs max_speed"
                         + (" and max_acceleration" if scenario.reference == "scurve" else ""),
                         "scenario.reference")
    if scenario.reference == "step":
        block = setpoint_step(start, end, 0.0)
    elif scenario.reference == "ramp":
        assert scenario.max_speed is not None
        block = setpoint_ramp(start, end, scenario.max_speed, 0.0)
        bound["rate"] = "max_speed"
    else:
        assert scenario.max_speed is not None and scenario.max_acceleration is not None
        block = setpoint_scurve(start, end, scenario.max_speed, scenario.max_acceleration, 0.0)
        bound.update(max_speed="max_speed", max_acceleration="max_acceleration")
    lift.instantiate("reference", block, parameters=bound)


def build_lift_graph(spec: LiftSpec) -> BondGraph:
    """The complete bond graph of a lift: mechanism, drive, controller.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    BondGraph
        Its top-level parameters are :func:`~bondlift.scissor.spec.design_parameters` of
        ``spec`` (and, for a force drive, ``drive_hold``); the holding force and the PID
        preload are expressions of them, so the start is an equilibrium for any
        parameter values.
    """
    scenario = spec.scenario
    lift = mechanism_graph(spec.stages, design_parameters(spec), scenario.formulation)
    # the slider's free body: what its drive and its guide exert on it
    lift.signal("slider_drive_force", "slider_mass*slider_acceleration + "
                "slider_friction*slider_velocity - pin_force_slide_x")
    lift.signal("guide_reaction", "slider.guide_force + slider_mass*gravity")
    hold = holding_force_expression(spec.stages)
    lift.signal("holding_force", hold)
    placement = spec.drive.placement
    if spec.drive.type == "force":
        # before t = 0 the lift is held (drive_hold = 1 for the equilibrium); then the
        # prescribed force acts
        lift.parameter("drive_hold", 0.0)
        if placement is not None:  # along the actuator line, positive pushing apart
            line = add_linear_actuator(lift, placement, spec.stages)
            lift.signal("actuator_hold_force", holding_force_text(
                placement, spec.stages, lift_angle_expression(spec.stages)))
            add_force_drive(lift, "drive_hold*actuator_hold_force + (1 - drive_hold)*"
                            f"({spec.drive.force})", line)
            lift.signal("actuator_force", "drive_force")
            return lift
        add_force_drive(lift, f"drive_hold*holding_force + (1 - drive_hold)*({spec.drive.force})")
        return lift
    if spec.drive.type == "hydraulic":
        assert placement is not None
        line = add_linear_actuator(lift, placement, spec.stages)
        angle0 = lift_angle_expression(spec.stages)
        lift.signal("actuator_hold_force", holding_force_text(placement, spec.stages, angle0))
        add_hydraulic_drive(lift, spec, line, angle0)
        lift.signal("actuator_force", "cylinder.force")
        return lift
    _reference(lift, scenario)
    if placement is not None:  # an electric linear actuator: motor, gearbox, screw jack
        line = add_linear_actuator(lift, placement, spec.stages)
        angle0 = lift_angle_expression(spec.stages)
        hand = screw_hand(spec)
        force = holding_force_text(placement, spec.stages, angle0)
        lift.signal("actuator_hold_force", force)
        add_motor_drive(lift, spec, "reference.value", holding_voltage_text(force, hand),
                        holding_force=force, target=line, hand=hand)
        lift.signal("actuator_force", "actuator_line.e")
    else:
        add_motor_drive(lift, spec, "reference.value", holding_voltage_expression(hold),
                        holding_force=hold)
    lift.signal("controller_unlimited", "controller.unlimited")
    return lift
