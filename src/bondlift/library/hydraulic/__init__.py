"""The hydraulic domain: ports, components, sources and sensors.

Effort = gauge pressure p (Pa), flow = volume flow Q (m^3/s); a bond drawn into a port
delivers fluid into the component (:mod:`bondlift.library.hydraulic.ports`).

.. code-block:: python

    from bondlift import BondGraph
    from bondlift.library import hydraulic as hy

    bg = BondGraph("raise")
    bg.instantiate("pump", hy.pump(flow="6 L/min"))
    bg.instantiate("hose", hy.hose(volume="0.3 L"))
    bg.instantiate("relief", hy.relief_valve(cracking_pressure="250 bar"))
    bg.instantiate("tank", hy.tank())
    hy.join(bg, "supply", supplied_by=["pump.outlet"], supplies=["hose.port", "relief.inlet"])
    bg.connect("relief.outlet", "tank.port")
"""

from bondlift.library.hydraulic.components import (
    DEFAULT_BULK_MODULUS,
    DEFAULT_DENSITY,
    DEFAULT_DISCHARGE_COEFFICIENT,
    DEFAULT_TRANSITION_PRESSURE,
    check_valve,
    cylinder,
    cylinder_chamber,
    flow_control_valve,
    hose,
    leakage,
    lowering_valve,
    orifice,
    orifice_law,
    piston,
    relief_valve,
    rupture_valve,
)
from bondlift.library.hydraulic.ports import hydraulic_port, join, line
from bondlift.library.hydraulic.sensors import flow_sensor, pressure_sensor
from bondlift.library.hydraulic.sources import displacement_pump, pump, tank

__all__ = [
    "DEFAULT_BULK_MODULUS", "DEFAULT_DENSITY", "DEFAULT_DISCHARGE_COEFFICIENT",
    "DEFAULT_TRANSITION_PRESSURE", "check_valve", "cylinder", "cylinder_chamber",
    "displacement_pump", "flow_control_valve", "flow_sensor", "hose", "hydraulic_port",
    "join", "leakage", "line", "lowering_valve", "orifice", "orifice_law", "piston",
    "pressure_sensor", "pump", "relief_valve", "rupture_valve", "tank",
]
