"""The planar mechanics domain: ports, components, sources, sensors and mechanisms.

x to the right, y up, angles counter-clockwise. Effort = force (N) or torque (N m), flow
= velocity (m/s) or angular velocity (rad/s); every port is a velocity port
(:mod:`bondlift.library.planar.ports`).

.. code-block:: python

    from bondlift import BondGraph
    from bondlift.library import planar

    bg = BondGraph("pendulum")
    bg.instantiate("base", planar.ground())
    bg.instantiate("rod", planar.rigid_link(mass=1.0, length=0.5))
    bg.instantiate("hinge", planar.revolute_joint(None))
    planar.pin(bg, "hinge", "base", "rod.A")
"""

from bondlift.library.planar.components import (
    SLIDER_MOMENTUM,
    point_mass,
    pose_variable,
    revolute_joint,
    rigid_link,
    slider,
)
from bondlift.library.planar.mechanisms import pendulum_chain, slider_crank
from bondlift.library.planar.ports import AXES, pin, roller_contact, velocity_port
from bondlift.library.planar.sensors import displacement_sensor, velocity_sensor
from bondlift.library.planar.sources import applied_effort, ground, guide

__all__ = ["AXES", "SLIDER_MOMENTUM", "applied_effort", "displacement_sensor", "ground", "guide",
           "pendulum_chain", "pin", "point_mass", "pose_variable", "revolute_joint",
           "rigid_link", "roller_contact", "slider", "slider_crank", "velocity_port",
           "velocity_sensor"]
