"""Summary metrics and warnings of a lift run, from its time series."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from scipy.integrate import trapezoid

EN1570_SPEED = 0.15  # m/s: lifting tables faster than this are outside EN 1570-1's scope
UL2344_LOWERING = 0.1016  # m/s: UL 2344's cap on average lowering speed
SINGULAR_MARGIN = np.radians(5.0)  # rad from theta = 0 or 90 deg
SATURATION_STRETCH = 1.0  # s at the voltage limit before warning


def _peak(values: np.ndarray) -> float | None:
    return float(np.nanmax(np.abs(values))) if np.isfinite(values).any() else None


def _rms(time: np.ndarray, values: np.ndarray) -> float | None:
    if not np.isfinite(values).any() or time[-1] <= time[0]:
        return None
    return float(np.sqrt(trapezoid(values**2, time) / (time[-1] - time[0])))


def _longest_stretch(time: np.ndarray, flag: np.ndarray) -> float:
    longest, start = 0.0, None
    for t, on in zip(time, flag, strict=True):
        if on and start is None:
            start = t
        if not on and start is not None:
            longest, start = max(longest, t - start), None
    if start is not None:
        longest = max(longest, time[-1] - start)
    return longest


def lift_summary(series: Mapping[str, np.ndarray], initial_height: float,
                 target_height: float, voltage_limit: float | None = None) -> dict:
    """Peak and RMS motor torque, peak current and power, overshoot, settling, energy.

    Parameters
    ----------
    series
        Time series by column name (SI), as written to ``timeseries.csv``.
    initial_height, target_height
        The move (m).
    voltage_limit
        The controller's voltage limit (V), for the saturation warning.

    Returns
    -------
    dict
        JSON-ready: ``peak_motor_torque`` (N m), ``rms_motor_torque`` (N m),
        ``peak_motor_current`` (A), ``peak_electrical_power`` (W),
        ``peak_platform_speed`` (m/s), ``overshoot`` (% of the move),
        ``settling_time_2pct`` (s), ``final_error`` (m), ``energy_drawn`` (J),
        ``warnings`` (list of sentences).
    """
    time = np.asarray(series["time"], float)
    height = np.asarray(series["platform_height"], float)
    speed = np.asarray(series["platform_velocity"], float)
    torque = np.asarray(series["motor_torque"], float)
    current = np.asarray(series["motor_current"], float)
    voltage = np.asarray(series["motor_voltage"], float)
    power = voltage * current
    move = target_height - initial_height
    direction = np.sign(move) if move else 1.0
    beyond = (height - target_height) * direction
    overshoot = max(float(beyond.max()), 0.0) / abs(move) * 100 if move else 0.0
    band = 0.02 * abs(move) if move else 0.02 * max(abs(target_height), 1e-3)
    outside = np.abs(height - target_height) > band
    if not outside.any():
        settling = 0.0
    elif outside[-1]:
        settling = None
    else:
        settling = float(time[np.nonzero(outside)[0][-1] + 1])
    summary = {
        "peak_motor_torque": _peak(torque),
        "rms_motor_torque": _rms(time, torque),
        "peak_motor_current": _peak(current),
        "peak_electrical_power": _peak(power),
        "peak_platform_speed": _peak(speed),
        "overshoot": overshoot,
        "settling_time_2pct": settling,
        "final_error": float(target_height - height[-1]),
        "energy_drawn": float(trapezoid(power, time)) if np.isfinite(power).any() else None,
    }
    summary["warnings"] = lift_warnings(series, summary, initial_height, target_height,
                                        voltage_limit)
    return summary


def lift_warnings(series: Mapping[str, np.ndarray], summary: Mapping, initial_height: float,
                  target_height: float, voltage_limit: float | None) -> list[str]:
    """Sentences for speeds outside the standards, saturation and singular approach."""
    time = np.asarray(series["time"], float)
    speed = np.asarray(series["platform_velocity"], float)
    warnings = []
    peak = summary.get("peak_platform_speed") or 0.0
    if peak > EN1570_SPEED:
        warnings.append(f"platform speed reaches {peak:.3g} m/s, above {EN1570_SPEED} m/s: "
                        "outside the scope of EN 1570-1 (lifting tables)")
    if target_height < initial_height:
        lowering = speed < 0
        if lowering.any():
            moving = time[lowering]
            average = (initial_height - float(np.min(series["platform_height"]))) / max(
                moving[-1] - moving[0], 1e-9)
            if average > UL2344_LOWERING:
                warnings.append(f"average lowering speed {average:.3g} m/s exceeds the UL 2344 "
                                f"limit of {UL2344_LOWERING} m/s")
    if voltage_limit is not None and "controller_unlimited" in series:
        saturated = np.abs(np.asarray(series["controller_unlimited"])) > voltage_limit
        stretch = _longest_stretch(time, saturated)
        if stretch >= SATURATION_STRETCH:
            warnings.append(f"the motor voltage is held at its limit of {voltage_limit:g} V for "
                            f"{stretch:.3g} s at a stretch: the motor or the gains are too "
                            "small for this move")
    angle = np.asarray(series["link_angle"], float)
    low, high = float(np.min(angle)), float(np.max(angle))
    if low < SINGULAR_MARGIN or high > np.pi / 2 - SINGULAR_MARGIN:
        warnings.append(f"the link angle comes within 5 deg of a singular configuration "
                        f"(range {np.degrees(low):.1f} to {np.degrees(high):.1f} deg): actuator "
                        "forces grow without bound near flat, control is lost near vertical")
    return warnings
