"""Library components by netlist type name.

A netlist element whose ``type`` is a key of :data:`COMPONENTS` is an instance of
that library component: its other YAML keys are passed to the factory
(``factory(**keys)``; numbers in SI or strings with units), ``inputs:`` binds its
declared inputs.

.. code-block:: yaml

    elements:
      motor:  {type: DCMotor, resistance: "1.2 ohm", inductance: "0.5 mH",
               torque_constant: "0.05 N*m/A", rotor_inertia: "1e-4 kg*m^2"}
      supply: {type: VoltageSource, inputs: {u: "pid.output"}}
    bonds: [[supply.electrical, motor.electrical]]

Use ``parse_netlist(text, COMPONENTS)`` or ``load_netlist(path, COMPONENTS)``; from
Python, :func:`component` builds one with its arguments checked.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from bondlift.core.graph import BondGraph
from bondlift.errors import NetlistError, did_you_mean
from bondlift.io.netlist import build_component
from bondlift.library.control import (
    feedforward_pid,
    limiter,
    pid,
    scheduled_pid,
    sensor,
    setpoint_ramp,
    setpoint_scurve,
    setpoint_step,
    state_feedback,
)
from bondlift.library.electrical import dc_motor, voltage_source
from bondlift.library.hydraulic import (
    check_valve,
    cylinder,
    cylinder_chamber,
    displacement_pump,
    flow_control_valve,
    flow_sensor,
    hose,
    leakage,
    lowering_valve,
    orifice,
    piston,
    pressure_sensor,
    pump,
    relief_valve,
    rupture_valve,
    tank,
)
from bondlift.library.planar import (
    applied_effort,
    displacement_sensor,
    ground,
    guide,
    point_mass,
    revolute_joint,
    rigid_link,
    slider,
    velocity_sensor,
)
from bondlift.library.rotational import gearbox, lead_screw, rack_and_pinion

COMPONENTS: dict[str, Callable[..., BondGraph]] = {
    # planar mechanics
    "RigidLink": rigid_link,
    "RevoluteJoint": revolute_joint,
    "Ground": ground,
    "Slider": slider,
    "Guide": guide,
    "PointMass": point_mass,
    "AppliedForce": applied_effort,
    "VelocitySensor": velocity_sensor,
    "DisplacementSensor": displacement_sensor,
    # drive
    "DCMotor": dc_motor,
    "VoltageSource": voltage_source,
    "Gearbox": gearbox,
    "LeadScrew": lead_screw,
    "RackAndPinion": rack_and_pinion,
    # control
    "PID": pid,
    "FeedforwardPID": feedforward_pid,
    "ScheduledPID": scheduled_pid,
    "StateFeedback": state_feedback,
    "Limiter": limiter,
    "SetpointStep": setpoint_step,
    "SetpointRamp": setpoint_ramp,
    "SetpointSCurve": setpoint_scurve,
    "Sensor": sensor,
    # hydraulics
    "Cylinder": cylinder,
    "CylinderChamber": cylinder_chamber,
    "Piston": piston,
    "Orifice": orifice,
    "LoweringValve": lowering_valve,
    "ReliefValve": relief_valve,
    "CheckValve": check_valve,
    "FlowControlValve": flow_control_valve,
    "RuptureValve": rupture_valve,
    "Hose": hose,
    "Leakage": leakage,
    "Pump": pump,
    "DisplacementPump": displacement_pump,
    "Tank": tank,
    "PressureSensor": pressure_sensor,
    "FlowSensor": flow_sensor,
}
"""Netlist type name to component factory."""


def component(type_name: str, **arguments: Any) -> BondGraph:
    """Build the library component ``type_name`` with its arguments checked.

    The Python twin of a netlist element ``{type: TYPE, ...}``: an unknown type, an
    unknown argument or a missing one is a :class:`~bondlift.errors.NetlistError` naming
    the component, the argument and the accepted ones (with a did-you-mean), not a
    ``TypeError``.

    Parameters
    ----------
    type_name
        A key of :data:`COMPONENTS` (``PointMass``, ``DCMotor``, ...).
    **arguments
        The factory's arguments (numbers in SI or strings with units).

    Returns
    -------
    BondGraph
        The component.
    """
    if type_name not in COMPONENTS:
        raise NetlistError(f"unknown library component{did_you_mean(type_name, COMPONENTS)} "
                           f"(components: {', '.join(sorted(COMPONENTS))})", repr(type_name))
    return build_component(type_name, COMPONENTS[type_name], arguments)
