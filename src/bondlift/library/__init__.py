"""The component library: one package per physical domain, plus the netlist registry.

Each domain follows one template: ``ports`` (the effort and flow of its bonds and how
its ports are named), ``components``, ``sources`` and ``sensors``:

- :mod:`bondlift.library.planar`: rigid links, point masses, sliders, revolute joints,
  ground and guides, applied forces, velocity sensors, ready-made mechanisms;
- :mod:`bondlift.library.electrical`: the DC motor and the voltage source;
- :mod:`bondlift.library.rotational`: gearboxes, lead screws, rack and pinion, with
  their efficiencies;
- :mod:`bondlift.library.hydraulic`: cylinders, valves, pumps, hoses, the tank;
- :mod:`bondlift.library.control`: PID and limiters, set-points, signal sensors.

Every port of every domain is an exposed 1-junction (its flow is the port's velocity,
angular velocity, current or volume flow); a bond drawn into a port delivers power to
the component. Components publish the signals applications read (``slider.velocity``,
``link.omega``, ``motor.current``, ``gauge.pressure``): applications never name a
component's internal elements.

The most used factories are importable from here directly (``from bondlift.library
import rigid_link, dc_motor, pid``); the names are loaded on first use, so importing
the package costs nothing.

.. code-block:: python

    from bondlift.library import COMPONENTS, dc_motor, rigid_link

    link = rigid_link(mass="45 kg", length="4 m")
    assert "RigidLink" in COMPONENTS
"""

from __future__ import annotations

import importlib
from typing import Any

_EXPORTS = {
    "bondlift.library.planar": (
        "applied_effort", "displacement_sensor", "ground", "guide", "pendulum_chain", "pin",
        "point_mass", "revolute_joint", "rigid_link", "roller_contact", "slider",
        "slider_crank", "velocity_port", "velocity_sensor"),
    "bondlift.library.electrical": ("dc_motor", "voltage_source"),
    "bondlift.library.rotational": ("Efficiency", "gearbox", "lead_screw",
                                    "lossy_transformer", "rack_and_pinion"),
    "bondlift.library.control": ("current_limiter", "limiter", "pid", "sensor",
                                 "setpoint_ramp", "setpoint_scurve", "setpoint_step"),
    "bondlift.library.parameters": ("quantity",),
    "bondlift.library.registry": ("COMPONENTS",),
}
_DOMAINS = ("planar", "electrical", "rotational", "hydraulic", "control", "registry",
            "parameters")
_HOME = {name: module for module, names in _EXPORTS.items() for name in names}

__all__ = sorted([*_HOME, *_DOMAINS])


def __getattr__(name: str) -> Any:
    if name in _HOME:
        value = getattr(importlib.import_module(_HOME[name]), name)
    elif name in _DOMAINS:
        value = importlib.import_module(f"{__name__}.{name}")
    else:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
