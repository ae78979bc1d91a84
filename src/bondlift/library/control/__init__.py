"""The control (signal) domain: blocks, sources and sensors.

Blocks read declared inputs and give signals (:mod:`bondlift.library.control.signals`);
controllers (:func:`pid` in :mod:`~bondlift.library.control.blocks`; :func:`feedforward_pid`,
:func:`scheduled_pid`, :func:`state_feedback` in :mod:`~bondlift.library.control.controllers`)
give their actuating signal as ``output``; sources (set-point profiles) are in
:mod:`~bondlift.library.control.sources`, the sensor in :mod:`~bondlift.library.control.sensors`.

.. code-block:: python

    from bondlift import BondGraph
    from bondlift.library import control as ctl

    bg = BondGraph("loop")
    bg.instantiate("reference", ctl.setpoint_step(0.0, 1.0, t0=0.5))
    bg.instantiate("pid", ctl.pid(kp=2.0, ti=1.0), inputs={"error": "reference.value"})
"""

from bondlift.library.control.blocks import (
    ANTI_WINDUP,
    current_limiter,
    limiter,
    pid,
    soft_maximum,
    soft_minimum,
)
from bondlift.library.control.controllers import feedforward_pid, scheduled_pid, state_feedback
from bondlift.library.control.sensors import sensor
from bondlift.library.control.signals import piecewise_linear
from bondlift.library.control.sources import setpoint_ramp, setpoint_scurve, setpoint_step

__all__ = [
    "ANTI_WINDUP", "current_limiter", "feedforward_pid", "limiter", "pid", "piecewise_linear",
    "scheduled_pid", "sensor", "setpoint_ramp", "setpoint_scurve", "setpoint_step",
    "soft_maximum", "soft_minimum", "state_feedback",
]
