"""A hydraulic lift drive: pump, relief, check and lowering valves, cylinder on a line.

The circuit of a lifting table (issue 13), from the library's hydraulic domain
(:mod:`bondlift.library.hydraulic`)::

    pump -> [supply line, its hose] -> check valve -> [pressure line] -> (rupture valve)
                  |                                        |  \\-> lowering valve -> tank
                  relief valve -> tank                     \\-> (burst line -> tank)
    -> cylinder cap; (double acting) tank -> directional valve B-T -> cylinder annulus

- Raising: the pump delivers its flow from t = 0 until the platform reaches the target
  height, where a level switch stops it (a tanh of width :data:`SWITCH_BAND`, off to 2 %
  at the target, so the solver sees no jump); the check valve then holds the load.
- Lowering: the lowering valve opens at t = 0 until the target height (the same switch).
  With ``flow_control`` it is pressure compensated (its flow limited to the set flow).
- ``hose_rupture``: at its time the pressure line bursts into an orifice of its area.
- ``rupture_valve``: a hose-rupture valve screwed into the cap port, between the
  cylinder and the pressure line; the line then has its own compliance (its
  ``hose.volume``, at least :data:`RUPTURE_LINE_VOLUME`), so a burst empties the line,
  not the cylinder, once the valve has shut.
- Without a rupture valve the pressure line's oil volume adds to the cap chamber's dead
  volume (one pressure, one compliance).
- ``acting: double``: the rod side is a chamber of oil, its port vented to the tank
  through the directional valve's B-T passage (an orifice, ``directional_valve.area``)
  while raising *and* lowering: a lifting table is lowered by its weight, so the
  directional valve never powers the rod side down. Raising, the annulus empties to the
  tank through it (a back pressure ``rho/2 (A_r v/(Cd A_T))^2`` on the annulus);
  lowering, it refills from the tank (the same drop as a small suction, about 0.1 bar in
  the preset's numbers, well above cavitation). The start has the rod side at tank
  pressure and the cap side holding the load.
- The cylinder's rod acts along the actuator line of
  :func:`~bondlift.scissor.actuators.add_linear_actuator`; its position is the line's
  length less the closed length.
- Before t = 0 the pump is off and the valves closed: the equilibrium the scenario starts
  from has the chamber pressure holding the load.
"""

from __future__ import annotations

import numpy as np

from bondlift.core.graph import BondGraph
from bondlift.library.hydraulic import (
    check_valve,
    cylinder,
    hose,
    join,
    lowering_valve,
    orifice,
    pump,
    relief_valve,
    rupture_valve,
    tank,
)
from bondlift.scissor.actuators import (
    Placement,
    holding_force_text,
    length_text,
    static_actuator_force,
)
from bondlift.scissor.spec import FluidSpec, LiftSpec

SWITCH_BAND = 0.01  # m: the level switch slows the pump or closes the valve over ~40 mm
SUPPLY_HOSE_VOLUME = 5e-5  # m^3: oil between pump and check valve (0.05 L)
CHECK_VALVE_AREA = 2e-5  # m^2: the check valve's open area (20 mm^2, not limiting)
RETURN_AREA = 2e-5  # m^2: the directional valve's rod-side passage to the tank (20 mm^2)
RUPTURE_LINE_VOLUME = 5e-5  # m^3: the least oil volume of the line beyond a rupture valve


def _defaults(lift: BondGraph, values: dict[str, float]) -> None:
    """Declare the parameters the lift file leaves out (their sections absent)."""
    for name, value in values.items():
        if name not in lift.parameters:
            lift.parameter(name, value)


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
    _defaults(lift, {"bulk_modulus": fluid.bulk_modulus, "fluid_density": fluid.density,
                     "hose_volume": 0.0})
    guarded = drive.rupture_valve is not None  # the line then has its own compliance
    double = drive.cylinder.acting == "double"
    placement: Placement = drive.placement
    stroke0 = f"({length_text(placement, spec.stages, angle0)} - cylinder_closed_length)"
    _add_cylinder(lift, spec, placement, angle0, stroke0, guarded, double)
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
    _add_check_valve(lift, spec, fluid)
    set_flow = drive.flow_control.flow if drive.flow_control is not None else None
    lift.instantiate("lowering", lowering_valve(drive.lowering_valve.discharge_coefficient,
                                                fluid.density, set_flow=set_flow),
                     parameters={"discharge_coefficient": "discharge_coefficient",
                                 "density": "fluid_density",
                                 **({"set_flow": "lowering_set_flow"} if set_flow else {})},
                     inputs={"area": f"lowering_valve_area*{switch}" if lowering else 0.0})
    lift.instantiate("tank", tank())
    join(lift, "supply_line", supplied_by=["pump.outlet"],
         supplies=["supply_hose.port", "relief.inlet", "check.inlet"])
    returns = ["relief.outlet", "lowering.outlet"]
    pressure_line = ["lowering.inlet"]
    if guarded:
        pressure_line += ["line_hose.port", "rupture_valve.inlet"]
    else:
        pressure_line.append("cylinder.cap")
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
    if double:  # the rod side's return through the directional valve, both ways
        lift.connect("tank.port", "rod_return.inlet")
        lift.connect("rod_return.outlet", "cylinder.annulus")
    lift.signal("cylinder_pressure", "cylinder.pressure")
    lift.signal("rod_pressure", "cylinder.rod_pressure")
    lift.signal("cylinder_stroke", "cylinder.position")
    lift.signal("pump_flow", "pump.flow")
    lift.signal("valve_flow", "lowering.flow")
    lift.signal("pump_power", "pump.power")
    lift.signal("line_pressure", "pressure_line.e")


def _add_cylinder(lift: BondGraph, spec: LiftSpec, placement: Placement, angle0: str,
                  stroke0: str, guarded: bool, double: bool) -> None:
    """The cylinder, its rod-side return when double acting and its rupture valve."""
    drive = spec.drive
    assert drive.cylinder is not None
    fluid = drive.fluid if drive.fluid is not None else FluidSpec()
    bore = drive.cylinder.bore
    dead = "cylinder_dead_volume" if guarded else "cylinder_dead_volume + hose_volume"
    # the rod side starts at tank pressure: the cap side holds the load alone
    pressure0 = f"{holding_force_text(placement, spec.stages, angle0)}/(pi*cylinder_bore^2/4)"
    bindings: dict[str, str | float] = {
        "bore": "cylinder_bore", "dead_volume": dead, "bulk_modulus": "bulk_modulus",
        "friction": "cylinder_friction", "pressure0": pressure0, "position0": stroke0}
    extra: dict = {}
    if double:
        assert drive.cylinder.rod is not None
        extra = {"rod": drive.cylinder.rod, "stroke": drive.cylinder.stroke,
                 "acting": "double"}
        bindings.update(rod_diameter="cylinder_rod", stroke="cylinder_stroke_length",
                        rod_dead_volume="cylinder_rod_dead_volume")
    ram = cylinder(bore, drive.cylinder.dead_volume, bulk_modulus=fluid.bulk_modulus,
                   friction=drive.cylinder.friction, name="Cylinder", **extra)
    lift.instantiate("cylinder", ram, parameters=bindings,
                     inputs={"position_in": "actuator_length - cylinder_closed_length"})
    if double:
        _defaults(lift, {"return_area": RETURN_AREA})
        lift.instantiate("rod_return", orifice(RETURN_AREA, name="RodReturn"),
                         parameters={"area": "return_area",
                                     "discharge_coefficient": "discharge_coefficient",
                                     "density": "fluid_density"})
    if guarded:
        valve = drive.rupture_valve
        assert valve is not None
        lift.instantiate("line_hose", hose(max(RUPTURE_LINE_VOLUME, _hose_volume(spec)),
                                           fluid.bulk_modulus),
                         parameters={"volume": f"max(hose_volume, {RUPTURE_LINE_VOLUME!r})",
                                     "bulk_modulus": "bulk_modulus",
                                     "pressure0": pressure0})
        lift.instantiate("rupture_valve", rupture_valve(valve.closing_flow, valve.area,
                                                        valve.closing_band,
                                                        density=fluid.density),
                         parameters={"closing_flow": "rupture_closing_flow",
                                     "area": "rupture_valve_area",
                                     "closing_band": "rupture_closing_band",
                                     "density": "fluid_density"})
        lift.connect("rupture_valve.outlet", "cylinder.cap")


def _hose_volume(spec: LiftSpec) -> float:
    return spec.drive.hose.volume if spec.drive.hose is not None else 0.0


def _add_check_valve(lift: BondGraph, spec: LiftSpec, fluid: FluidSpec) -> None:
    """The check valve from the supply line to the pressure line."""
    data = spec.drive.check_valve
    if data is None:
        lift.instantiate("check", check_valve(CHECK_VALVE_AREA, density=fluid.density),
                         parameters={"density": "fluid_density"})
        return
    lift.instantiate("check", check_valve(data.area, data.cracking_pressure,
                                          data.opening_pressure, data.leakage,
                                          density=fluid.density),
                     parameters={"area": "check_valve_area",
                                 "cracking_pressure": "check_cracking_pressure",
                                 "opening_pressure": "check_opening_pressure",
                                 "leakage": "check_leakage", "density": "fluid_density"})


def static_pressure_curve(spec: LiftSpec, samples: int = 101
                          ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The cylinder force and pressure that hold the lift still, against height.

    Virtual work (:func:`~bondlift.scissor.actuators.static_actuator_force`) over the
    heights the scenario visits; the pressure is on the cap side (the rod side of a
    double-acting cylinder at tank pressure, as at rest).

    Parameters
    ----------
    spec
        A hydraulic lift.
    samples
        Heights from the lower to the higher of the scenario's two heights.

    Returns
    -------
    tuple
        Heights (m), forces (N, pushing apart), pressures (Pa).
    """
    drive = spec.drive
    assert drive.cylinder is not None and drive.placement is not None
    low, high = sorted((spec.scenario.initial_height, spec.scenario.target_height))
    heights = np.linspace(low, high, samples) if high > low else np.array([low])
    theta = np.arcsin(heights / spec.max_height)
    force = np.asarray(static_actuator_force(drive.placement, spec.stages, spec.link.length,
                                             spec.link.mass, spec.platform.mass,
                                             spec.gravity, theta), float)
    return heights, force, force / (np.pi * drive.cylinder.bore**2 / 4)


def worst_static_point(spec: LiftSpec) -> dict[str, float]:
    """Where the holding pressure is highest over the scenario's heights.

    The lift's worst point for the cylinder (virtual work, :func:`static_pressure_curve`).

    Parameters
    ----------
    spec
        A hydraulic lift.

    Returns
    -------
    dict
        ``peak_static_pressure`` (Pa), ``peak_static_force`` (N) and
        ``height_of_peak_static_pressure`` (m).
    """
    heights, force, pressure = static_pressure_curve(spec, 401)
    worst = int(np.argmax(pressure))
    return {"peak_static_pressure": float(pressure[worst]),
            "peak_static_force": float(force[worst]),
            "height_of_peak_static_pressure": float(heights[worst])}
