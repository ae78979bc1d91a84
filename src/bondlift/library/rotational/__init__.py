"""The rotational domain and its transmissions: gearbox, lead screw, rack and pinion.

Effort = torque (N m), flow = angular velocity (rad/s); a transmission's translational
side is a velocity port of :mod:`bondlift.library.planar.ports` (force N, velocity m/s).
A port is an exposed 1-junction; a bond drawn *into* a port delivers power to the
component.

.. code-block:: python

    from bondlift.library import rotational

    screw = rotational.lead_screw(lead="10 mm")
    gears = rotational.gearbox(ratio=10, efficiency=rotational.Efficiency(forward=0.9))
"""

from bondlift.library.rotational.components import (
    DEFAULT_LOAD_TIME,
    DEFAULT_TRANSITION_FLOW,
    Efficiency,
    gearbox,
    lead_screw,
    lossy_transformer,
    rack_and_pinion,
)

__all__ = ["DEFAULT_LOAD_TIME", "DEFAULT_TRANSITION_FLOW", "Efficiency", "gearbox",
           "lead_screw", "lossy_transformer", "rack_and_pinion"]
