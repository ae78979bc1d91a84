"""The electrical domain: current ports, the DC motor and the voltage source.

Effort = voltage (V), flow = current (A). A port is an exposed 1-junction whose common
flow is the current through it; a bond drawn *into* a port delivers electrical power to
the component (the convention of every library domain: see
:mod:`bondlift.library.planar.ports`). The DC motor's shaft is an angular-velocity port
of :mod:`bondlift.library.rotational`.

.. code-block:: python

    from bondlift import BondGraph
    from bondlift.library import electrical

    bg = BondGraph("drive")
    bg.instantiate("supply", electrical.voltage_source(), inputs={"u": "12"})
    bg.instantiate("motor", electrical.dc_motor(resistance="1 ohm", inductance="1 mH",
                                                torque_constant="0.05 N*m/A",
                                                rotor_inertia="1e-4 kg*m^2"))
    bg.connect("supply.electrical", "motor.electrical")
"""

from bondlift.library.electrical.components import ARMATURE_FLUX, dc_motor
from bondlift.library.electrical.sources import voltage_source

__all__ = ["ARMATURE_FLUX", "dc_motor", "voltage_source"]
