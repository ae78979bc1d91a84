"""A hydraulic lift drive: pump, relief, check and lowering valves, cylinder on a line.

The circuit of a lifting table (issue 13), from the library's hydraulic domain
(:mod:`bondlift.library.hydraulic`)::

    pump -> [supply line, its hose] -> check valve -> [pressure line] -> cylinder cap
                  |                                        |  \\-> lowering valve -> tank
                  relief valve -> tank                     \\-> (burst line -> tank)

- Raising: the pump delivers its flow from t = 0 until the platform reaches the target
  height, where a level switch stops it (a tanh of width :data:`SWITCH_BAND`, off to 2 %
  at the target, so the solver sees no jump); the check valve then holds the load.
- Lowering: the lowering valve opens at t = 0 until the target height (the same switch).
- ``hose_rupture``: at its time the pressure line bursts into an orifice of its area.
- The cylinder's rod acts along the actuator line of
  :func:`~bondlift.scissor.actuators.add_linear_actuator`; its position is the line's
  length less the closed length. The pressure line's oil volume adds to the cap chamber's
  dead volume (one pressure, one compliance).
- Before t = 0 the pump is off and the valves closed: the equilibrium the scenario starts
  from has the chamber pressure holding the load.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.library.hydraulic import (
    check_valve,
    cylinder,
    hose,
    join,
    lowering_valve,
    pump,
    relief_valve,
    tank,
)
from bondlift.scissor.actuators import Placement, holding_force_text, length_text
from bondlift.scissor.spec import FluidSpec, LiftSpec

SWITCH_BAND = 0.01  # m: the level switch slows the pump or closes the valve over ~40 mm
SUPPLY_HOSE_VOLUME = 5e-5  # m^3: oil between pump and check valve (0.05 L)
CHECK_VALVE_AREA = 2e-5  # m^2: the check valve's open area (20 mm^2, not limiting)


def add_hydraulic_drive(lift: BondGraph, spec: LiftSpec, line: str, angle0: str) -> None:
    """Add the circuit of the module docstring to ``lift``, the rod on ``line``.

    Parameters
    ----------
    lift
        The lift with its actuator line; it declares
        :func:`~bondlift.scissor.spec.design_parameters` of ``spec``.
    spec
        A hydraulic lift.
    line
        The actuator line (a 0-junction) the rod pushes along.
    angle0
        The lift angle at t = 0 (rad) as an expression of the parameters.
    """
    drive = spec.drive
    assert drive.cylinder is not None and drive.pump is not None
    assert drive.lowering_valve is not None and drive.placement is not None
    fluid = drive.fluid if drive.fluid is not None else FluidSpec()
    for name, value in (("bulk_modulus", fluid.bulk_modulus),
                        ("fluid_density", fluid.density), ("hose_volume", 0.0)):
        if name not in lift.parameters:  # the defaults, where the file gives no section
            lift.parameter(name, value)
    placement: Placement = drive.placement
    stroke0 = f"({length_text(placement, spec.stages, angle0)} - cylinder_closed_length)"
    ram = cylinder(drive.cylinder.bore, drive.cylinder.dead_volume,
                   bulk_modulus=fluid.bulk_modulus, friction=drive.cylinder.friction,
                   name="Cylinder")
    lift.instantiate("cylinder", ram, parameters={
        "bore": "cylinder_bore", "dead_volume": "cylinder_dead_volume + hose_volume",
        "bulk_modulus": "bulk_modulus", "friction": "cylinder_friction",
        "pressure0": f"{holding_force_text(placement, spec.stages, angle0)}"
                     "/(pi*cylinder_bore^2/4)", "position0": stroke0},
        inputs={"position_in": "actuator_length - cylinder_closed_length"})
    lift.connect("cylinder.rod", line)
    raising = spec.scenario.target_height > spec.scenario.initial_height
    lowering = spec.scenario.target_height < spec.scenario.initial_height
    # the level switch: 1 on the far side of the target, 0 past it, smooth in between
    towards = "(target_height - platform_height)" if raising else \
        "(platform_height - target_height)"
    # (centred two bands before the target, so that at the target it is off to 2 %)
    switch = f"step(0)*(1 + tanh({towards}/{SWITCH_BAND!r} - 2))/2"
    lift.instantiate("pump", pump(drive.pump.flow),
                     inputs={"flow_in": f"pump_delivery*{switch}" if raising else 0.0})
    lift.instantiate("supply_hose", hose(SUPPLY_HOSE_VOLUME, fluid.bulk_modulus),
                     parameters={"bulk_modulus": "bulk_modulus"})
    lift.instantiate("relief", relief_valve(drive.pump.relief_pressure),
                     parameters={"cracking_pressure": "relief_pressure"})
    lift.instantiate("check", check_valve(CHECK_VALVE_AREA))
    lift.instantiate("lowering", lowering_valve(drive.lowering_valve.discharge_coefficient,
                                                fluid.density),
                     parameters={"discharge_coefficient": "discharge_coefficient",
                                 "density": "fluid_density"},
                     inputs={"area": f"lowering_valve_area*{switch}" if lowering else 0.0})
    lift.instantiate("tank", tank())
    join(lift, "supply_line", supplied_by=["pump.outlet"],
         supplies=["supply_hose.port", "relief.inlet", "check.inlet"])
    returns = ["relief.outlet", "lowering.outlet"]
    pressure_line = ["cylinder.cap", "lowering.inlet"]
    if drive.hose_rupture is not None:  # the burst: an orifice opening at its time
        lift.instantiate("burst", lowering_valve(drive.lowering_valve.discharge_coefficient,
                                                 fluid.density, name="Burst"),
                         parameters={"discharge_coefficient": "discharge_coefficient",
                                     "density": "fluid_density"},
                         inputs={"area": "rupture_area*step(rupture_time)"})
        pressure_line.append("burst.inlet")
        returns.append("burst.outlet")
    join(lift, "pressure_line", supplied_by=["check.outlet"], supplies=pressure_line)
    for port in returns:
        lift.connect(port, "tank.port")
    lift.signal("cylinder_pressure", "cylinder.pressure")
    lift.signal("cylinder_stroke", "cylinder.position")
    lift.signal("pump_flow", "pump.flow")
    lift.signal("valve_flow", "lowering.flow")
    lift.signal("pump_power", "pump.power")
