"""Summary metrics and warnings of a lift run, from its continuous solution.

Every peak, RMS, integral and "time to" below is taken from the
:class:`~bondlift.numerics.dense.DenseSolution` of the run (the motion between the
output points, error-controlled), never from the output samples: a 10 ms output grid
steps right over the start-up current spike of a motor at its voltage limit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from bondlift.numerics.dense import DenseSolution

EN1570_SPEED = 0.15  # m/s: lifting tables faster than this are outside EN 1570-1's scope
UL2344_LOWERING = 0.1016  # m/s: UL 2344's cap on average lowering speed
SINGULAR_WARNING_MARGIN = 5.0  # deg from flat or vertical where a run is warned about
SATURATION_STRETCH = 1.0  # s at the voltage limit before warning
LOWERING_SPEED = 1e-4  # m/s: slower than this the platform counts as at rest
RELIEF_MARGIN = 0.9  # a cylinder pressure above this share of the relief setting is warned

MECHANISM_QUANTITIES = {
    "platform_height": "platform_height", "platform_velocity": "platform_velocity",
    "link_angle": "link_angle"}
MOTOR_QUANTITIES = {
    "motor_torque": "motor_torque", "motor_current": "motor_current",
    "motor_voltage": "motor_voltage", "motor_speed": "motor_speed",
    "electrical_power": "motor_voltage*motor_current",
    "controller_unlimited": "controller_unlimited",
    "time_weighted_error": "t*abs(reference_height - platform_height)"}
"""The quantities a lift's summary monitors between output points (expression texts)."""
HYDRAULIC_QUANTITIES = {
    "cylinder_pressure": "cylinder_pressure", "actuator_force": "actuator_force",
    "pump_power": "pump_power"}
"""The hydraulic drive's monitored quantities."""
DOUBLE_ACTING_QUANTITIES = {"rod_pressure": "rod_pressure"}
"""Those of a double-acting cylinder besides."""

FLOORS = {"platform_height": 1e-6, "platform_velocity": 1e-5, "link_angle": 1e-6,
          "motor_torque": 1e-3, "motor_current": 1e-3, "motor_voltage": 1e-3,
          "motor_speed": 1e-3, "electrical_power": 1e-2, "controller_unlimited": 1e-3,
          "time_weighted_error": 1e-6, "cylinder_pressure": 1e3, "actuator_force": 1.0,
          "pump_power": 1e-1, "rod_pressure": 1e2}
"""Magnitudes (SI) below which a monitored quantity counts as zero for its tolerance."""


@dataclass(frozen=True)
class MoveContext:
    """What a summary needs to know of the lift beyond its motion.

    Attributes
    ----------
    initial_height, target_height
        The move (m).
    voltage_limit
        The controller's voltage limit (V), or ``None`` (no limiter, or no motor).
    reference
        ``"step"``, ``"ramp"`` or ``"scurve"`` (motor drive), else ``None``.
    kp
        The controller's proportional gain (V/m), or ``None``.
    application
        ``"lifting_table"`` (EN 1570-1 applies), ``"mewp"`` (EN 280 / ISO 16368) or
        ``"other"``.
    rupture_time
        When the pressure line of a hydraulic drive bursts (s), or ``None``.
    rupture_valve
        The cylinder has a hose-rupture valve.
    relief_pressure
        The cracking pressure of a hydraulic drive's relief valve (Pa), or ``None``.
    """

    initial_height: float
    target_height: float
    voltage_limit: float | None = None
    reference: str | None = None
    kp: float | None = None
    application: str = "lifting_table"
    rupture_time: float | None = None
    rupture_valve: bool = False
    relief_pressure: float | None = None


def monitored_quantities(motor_driven: bool, hydraulic: bool = False,
                         double_acting: bool = False) -> dict[str, str]:
    """Name to expression text of what :func:`lift_summary` reads from the solution.

    Parameters
    ----------
    motor_driven
        The lift has a DC motor (its torque, current, voltage...).
    hydraulic
        The lift has a hydraulic drive (cylinder pressure and force, pump power).
    double_acting
        Its cylinder is double acting (the rod side's pressure).
    """
    return {**MECHANISM_QUANTITIES, **(MOTOR_QUANTITIES if motor_driven else {}),
            **(HYDRAULIC_QUANTITIES if hydraulic else {}),
            **(DOUBLE_ACTING_QUANTITIES if hydraulic and double_acting else {})}


def _peak(dense: DenseSolution, name: str) -> tuple[float | None, float | None]:
    if name not in dense.names:
        return None, None
    extreme = dense.peak(name)
    return extreme.value, extreme.time


def lift_summary(series: Mapping[str, np.ndarray], dense: DenseSolution,
                 context: MoveContext) -> dict:
    """Peak and RMS motor torque, peak current and power, overshoot, settling, energy.

    Parameters
    ----------
    series
        Time series by column name (SI), as written to ``timeseries.csv``: only its
        last platform height is read (the final error).
    dense
        The run's continuous solution of :func:`monitored_quantities`.
    context
        The move and the drive's limits.

    Returns
    -------
    dict
        JSON-ready: ``peak_motor_torque`` (N m) and ``time_of_peak_motor_torque`` (s),
        ``rms_motor_torque`` (N m), ``peak_motor_current`` (A) and its time,
        ``rms_motor_current`` (A), ``peak_motor_voltage`` (V), ``peak_motor_speed``
        (rad/s), ``peak_electrical_power`` (W) and its time, ``peak_platform_speed``
        (m/s) and its time, ``overshoot`` (% of the move), ``settling_time_2pct`` (s),
        ``final_error`` (m), ``energy_drawn`` (J), ``itae`` (m s^2) and ``warnings``
        (sentences). Motor entries are ``None`` for a force drive.
    """
    move = context.target_height - context.initial_height
    height_max = dense.maximum("platform_height").value
    height_min = dense.minimum("platform_height").value
    beyond = (height_max - context.target_height) if move >= 0 else \
        (context.target_height - height_min)
    overshoot = max(beyond, 0.0) / abs(move) * 100 if move else 0.0
    band = 0.02 * abs(move) if move else 0.02 * max(abs(context.target_height), 1e-3)
    settling = dense.last_outside("platform_height", context.target_height - band,
                                  context.target_height + band)
    motor = "motor_torque" in dense.names
    summary: dict = {}
    for key, name in (("motor_torque", "motor_torque"), ("motor_current", "motor_current"),
                      ("electrical_power", "electrical_power"),
                      ("platform_speed", "platform_velocity")):
        value, when = _peak(dense, name)
        summary[f"peak_{key}"] = value
        summary[f"time_of_peak_{key}"] = when
    summary.update(
        rms_motor_torque=dense.rms("motor_torque") if motor else None,
        rms_motor_current=dense.rms("motor_current") if motor else None,
        peak_motor_voltage=_peak(dense, "motor_voltage")[0],
        peak_motor_speed=_peak(dense, "motor_speed")[0],
        overshoot=overshoot,
        settling_time_2pct=settling,
        final_error=float(context.target_height - np.asarray(series["platform_height"])[-1]),
        energy_drawn=dense.integral("electrical_power") if motor else None,
        itae=dense.integral("time_weighted_error") if motor else None)
    if "cylinder_pressure" in dense.names:
        summary.update(_hydraulic_summary(dense, context))
    summary["warnings"] = lift_warnings(dense, summary, context)
    return summary


def _hydraulic_summary(dense: DenseSolution, context: MoveContext) -> dict:
    """Peak cylinder pressure and force, peak pump power and the pump's work, descent
    speeds (hydraulic); the rod side's highest and lowest pressure (double acting)."""
    pressure, force = dense.peak("cylinder_pressure"), dense.peak("actuator_force")
    descent = dense.minimum("platform_velocity")
    summary = {"peak_cylinder_pressure": pressure.value,
               "time_of_peak_cylinder_pressure": pressure.time,
               # the run's worst point for the cylinder
               "height_at_peak_cylinder_pressure": float(
                   dense.at("platform_height", [pressure.time])[0]),
               "peak_cylinder_force": force.value, "time_of_peak_cylinder_force": force.time,
               "peak_pump_power": dense.peak("pump_power").value,
               "peak_descent_speed": max(-descent.value, 0.0) + 0.0}  # no -0.0
    if "rod_pressure" in dense.names:  # double acting: back pressure and suction
        rod = dense.maximum("rod_pressure")
        summary.update(peak_rod_pressure=rod.value, time_of_peak_rod_pressure=rod.time,
                       lowest_rod_pressure=dense.minimum("rod_pressure").value)
    summary["pump_energy"] = dense.integral("pump_power")
    if context.rupture_time is not None and context.rupture_time < float(dense.time[-1]):
        after = dense.time >= context.rupture_time
        speeds = -dense.values[after, dense.names.index("platform_velocity")]
        summary["descent_speed_after_rupture"] = float(max(speeds.max(initial=0.0), 0.0))
    return summary


def lift_warnings(dense: DenseSolution, summary: Mapping, context: MoveContext) -> list[str]:
    """Sentences for speeds outside the standards, saturation and singular approach.

    Parameters
    ----------
    dense
        The run's continuous solution.
    summary
        Its metrics (:func:`lift_summary`).
    context
        The move and the drive's limits.
    """
    warnings = []
    peak = summary.get("peak_platform_speed") or 0.0
    if context.application == "lifting_table" and peak > EN1570_SPEED:
        warnings.append(f"platform speed reaches {peak:.3g} m/s at t = "
                        f"{summary['time_of_peak_platform_speed']:.3g} s, above "
                        f"{EN1570_SPEED} m/s: outside the scope of EN 1570-1 (lifting tables)")
    after = summary.get("descent_speed_after_rupture")
    if after is not None and after > EN1570_SPEED:
        advice = ("its rupture valve does not stop it: lower the valve's closing_flow"
                  if context.rupture_valve else "fit a hose-rupture valve or a smaller line")
        warnings.append(f"after the hose rupture at t = {context.rupture_time:g} s the "
                        f"platform descends at up to {after:.3g} m/s, above {EN1570_SPEED} "
                        f"m/s (EN 1570-1): {advice}")
    relief, pressure = context.relief_pressure, summary.get("peak_cylinder_pressure")
    if relief is not None and pressure is not None and pressure >= RELIEF_MARGIN * relief:
        where = (f"at t = {summary['time_of_peak_cylinder_pressure']:.3g} s, H = "
                 f"{summary['height_at_peak_cylinder_pressure']:.3g} m")
        state = ("above the relief valve's setting: the relief opens and part of the pump's "
                 "flow goes over it as heat" if pressure >= relief else
                 f"within {100 * (1 - RELIEF_MARGIN):.0f} % of the relief valve's setting")
        warnings.append(f"the cylinder pressure reaches {pressure / 1e5:.4g} bar {where}, "
                        f"{state} ({relief / 1e5:.4g} bar): give a larger bore, a higher "
                        "relief pressure or other attachment points")
    if context.target_height < context.initial_height:
        lowering = dense.spans_below("platform_velocity", -LOWERING_SPEED)
        if lowering:
            drop = context.initial_height - dense.minimum("platform_height").value
            average = drop / max(lowering[-1][1] - lowering[0][0], 1e-9)
            if average > UL2344_LOWERING:
                warnings.append(f"average lowering speed {average:.3g} m/s exceeds the UL 2344 "
                                f"limit of {UL2344_LOWERING} m/s")
    limit = context.voltage_limit
    if limit is not None and "controller_unlimited" in dense.names:
        saturated = dense.spans("controller_unlimited", limit) + \
            dense.spans_below("controller_unlimited", -limit)
        stretch = max((b - a for a, b in saturated), default=0.0)
        if stretch >= SATURATION_STRETCH:
            warnings.append(_saturation_warning(limit, stretch, context))
    low = dense.minimum("link_angle").value
    high = dense.maximum("link_angle").value
    margin = np.radians(SINGULAR_WARNING_MARGIN)
    if low < margin or high > np.pi / 2 - margin:
        warnings.append(f"the link angle comes within {SINGULAR_WARNING_MARGIN:g} deg of a "
                        f"singular configuration (range {np.degrees(low):.1f} to "
                        f"{np.degrees(high):.1f} deg): actuator forces grow without bound "
                        "near flat, control is lost near vertical")
    return warnings


def _saturation_warning(limit: float, stretch: float, context: MoveContext) -> str:
    """Why the voltage sits at its limit, and what to change."""
    text = (f"the motor voltage is held at its limit of {limit:g} V for {stretch:.3g} s at a "
            "stretch")
    move = abs(context.target_height - context.initial_height)
    if context.reference == "step" and context.kp is not None and context.kp * move > limit:
        return (f"{text}: the step reference asks for kp x step = {context.kp:g} V/m x "
                f"{move:g} m = {context.kp * move:.3g} V at once; use a ramp or S-curve "
                "reference (scenario.reference: ramp | scurve, with max_speed) so the "
                "controller stays out of saturation")
    return f"{text}: the motor or the gains are too small for this move"
