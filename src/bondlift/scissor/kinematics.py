"""The closed-form kinematics and statics of a lift over a range of heights.

The table of ``bondlift kinematics``: for each platform height the link angle, the
slider position, ``dH/ds``, the static slider force and motor torque (a slider drive)
and, for a drive along an actuator line, the actuator length, ``dl/dH``, the static
actuator force by virtual work and, for a cylinder, the pressure that holds the load.
"""

from __future__ import annotations

import numpy as np

from bondlift.scissor.actuators import actuator_length, static_actuator_force
from bondlift.scissor.drives import motor_drive_of
from bondlift.scissor.geometry import (
    angle_at_height,
    height_per_slider_travel,
    slider_position,
    static_slider_force,
)
from bondlift.scissor.simulation import design_of
from bondlift.scissor.spec import LiftSpec

COLUMNS = {"platform_height": "m", "link_angle": "rad", "slider_position": "m",
           "dH_ds": "-", "static_slider_force": "N", "static_motor_torque": "N*m"}
"""Every lift's columns and their units."""
ACTUATOR_COLUMNS = {"actuator_length": "m", "dlength_dH": "-", "static_actuator_force": "N"}
"""The columns of a drive along an actuator line."""
CYLINDER_COLUMNS = {"static_pressure": "Pa"}
"""The column of a hydraulic cylinder."""


def kinematics_table(spec: LiftSpec, heights: np.ndarray) -> dict[str, np.ndarray]:
    """The closed-form table at platform heights ``heights`` (m), SI units.

    Parameters
    ----------
    spec
        The lift.
    heights
        Platform heights (m), each in ``0 < H < n L``.

    Returns
    -------
    dict
        Column name to values, the columns of :func:`columns` of ``spec``; the static
        slider force and motor torque are those of a drive on the slider (NaN where the
        lift has none).
    """
    design = design_of(spec)
    heights = np.asarray(heights, float)
    angles = np.array([angle_at_height(h, design.stages, design.length) for h in heights])
    placement = spec.drive.placement
    force = static_slider_force(angles, design.stages, design.platform_weight,
                                design.links_weight)
    if placement is not None:
        force = np.full(len(heights), np.nan)
    torque = (motor_drive_of(spec).holding_torque(force) if spec.drive.type == "motor"
              and placement is None else np.full(len(heights), np.nan))
    table = {"platform_height": heights, "link_angle": angles,
             "slider_position": slider_position(angles, design.length),
             "dH_ds": height_per_slider_travel(angles, design.stages),
             "static_slider_force": force, "static_motor_torque": torque}
    if placement is not None:
        length, rate = actuator_length(placement, design.stages, design.length, angles)
        actuator = static_actuator_force(placement, design.stages, design.length,
                                         spec.link.mass, spec.platform.mass, spec.gravity,
                                         angles)
        table.update(actuator_length=length,
                     dlength_dH=rate / (design.stages * design.length * np.cos(angles)),
                     static_actuator_force=actuator)
        if spec.drive.cylinder is not None:
            table["static_pressure"] = actuator / (np.pi * spec.drive.cylinder.bore**2 / 4)
    return table


def columns(spec: LiftSpec) -> dict[str, str]:
    """The table's column names and units for ``spec``, in order.

    Parameters
    ----------
    spec
        The lift.
    """
    out = dict(COLUMNS)
    if spec.drive.placement is not None:
        out.update(ACTUATOR_COLUMNS)
        if spec.drive.cylinder is not None:
            out.update(CYLINDER_COLUMNS)
    return out
