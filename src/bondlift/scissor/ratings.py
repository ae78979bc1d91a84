"""The motor against its ratings: warnings from a run's summary, and its torque-speed
envelope.

A permanent-magnet DC motor fed at most ``V`` (the controller's voltage limit) through
an amplifier limited to ``I_max`` (``drive.current_limit``) can deliver, at speed
``w >= 0``, the electromagnetic torque ``K (V - K w) / R`` clipped at ``K I_max``: its
*peak* envelope. Its *continuous* envelope is the rated torque up to the rated speed
(``drive.motor.rated_torque``, ``rated_speed``). The motor is symmetric: the other
quadrants mirror the first.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from bondlift.errors import ModelError

CURRENT_TOLERANCE = 0.01
"""Relative margin above the current limit before the peak current is reported (the
current-limited amplifier keeps ``|i| <= I_max``; a peak beyond it is a transient the
limiter did not catch)."""

RPM = 60 / (2 * np.pi)  # rpm per rad/s


@dataclass(frozen=True)
class TorqueSpeedEnvelope:
    """The motor's envelopes on the torque-speed plane (first quadrant, SI).

    Attributes
    ----------
    peak_speed, peak_torque
        Speed (rad/s) and electromagnetic torque (N m) at the voltage and current
        limits, from 0 to the no-load speed ``V/K`` (or ``max_speed`` if lower);
        ``None`` without a voltage or a current limit.
    continuous_speed, continuous_torque
        The rated torque (N m) from 0 to the rated speed (rad/s; ``max_speed`` or the
        no-load speed if no rated speed is given); ``None`` without a rated torque.
    voltage
        The supply voltage of the peak envelope (V), or ``None``.
    current_limit
        The current limit (A), or ``None``.
    max_speed
        The motor's speed limit (rad/s), or ``None``.
    """

    peak_speed: np.ndarray | None
    peak_torque: np.ndarray | None
    continuous_speed: np.ndarray | None
    continuous_torque: np.ndarray | None
    voltage: float | None
    current_limit: float | None
    max_speed: float | None


def _motor(spec):
    if spec.drive.type != "motor" or spec.drive.motor is None or spec.controller is None:
        raise ModelError("has no motor drive: the ratings need 'drive: {type: motor, ...}' "
                         "and a controller", f"lift {spec.name!r}")
    return spec.drive.motor


def torque_speed_envelope(spec, points: int = 101) -> TorqueSpeedEnvelope:
    """The continuous (rated) and peak envelopes of the motor of ``spec``.

    Parameters
    ----------
    spec
        A motor-driven :class:`~bondlift.scissor.spec.LiftSpec`.
    points
        Samples of the peak curve (>= 2).

    Returns
    -------
    TorqueSpeedEnvelope
        Speeds in rad/s, torques in N m.

    Raises
    ------
    ModelError
        ``spec`` has no motor drive.
    """
    motor = _motor(spec)
    k, r = motor.torque_constant, motor.resistance
    voltage = spec.controller.voltage_limit
    current = spec.drive.current_limit
    no_load = voltage / k if voltage is not None else None
    ends = [s for s in (no_load, motor.max_speed) if s is not None]
    top = min(ends) if ends else None
    peak_speed = peak_torque = None
    if top is not None and (voltage is not None or current is not None):
        peak_speed = np.linspace(0.0, top, max(int(points), 2))
        peak_torque = np.full_like(peak_speed, np.inf)
        if voltage is not None:
            peak_torque = k * (voltage - k * peak_speed) / r
        if current is not None:
            peak_torque = np.minimum(peak_torque, k * current)
    continuous_speed = continuous_torque = None
    rated_end = motor.rated_speed if motor.rated_speed is not None else top
    if motor.rated_torque is not None and rated_end is not None:
        continuous_speed = np.array([0.0, rated_end])
        continuous_torque = np.full(2, motor.rated_torque)
    return TorqueSpeedEnvelope(peak_speed, peak_torque, continuous_speed, continuous_torque,
                               voltage, current, motor.max_speed)


def rating_warnings(summary: Mapping, spec) -> list[str]:
    """Sentences where a run exceeds the motor's ratings or the drive's current limit.

    Parameters
    ----------
    summary
        A run's summary; reads ``rms_motor_torque`` (N m), ``peak_motor_speed`` (rad/s)
        and ``peak_motor_current`` (A) where present (missing or ``None``: not checked).
    spec
        The :class:`~bondlift.scissor.spec.LiftSpec` of the run; a force drive, or a
        motor without ratings and current limit, gives no warnings.

    Returns
    -------
    list of str
        One sentence per exceeded rating: RMS torque above the rated (continuous)
        torque; peak speed above ``max_speed`` (or, without it, above the rated speed);
        peak current above the current limit by more than :data:`CURRENT_TOLERANCE`.
    """
    if spec.drive.type != "motor" or spec.drive.motor is None:
        return []
    motor = spec.drive.motor
    warnings = []
    rms = summary.get("rms_motor_torque")
    if rms is not None and motor.rated_torque is not None and rms > motor.rated_torque:
        warnings.append(f"the RMS motor torque over the run, {rms:.3g} N m, exceeds the "
                        f"motor's rated (continuous) torque of {motor.rated_torque:.3g} N m "
                        f"({rms / motor.rated_torque:.0%}): it overheats if this cycle "
                        "repeats; choose a larger motor or a higher gear ratio")
    speed = summary.get("peak_motor_speed")
    if speed is not None:
        if motor.max_speed is not None and speed > motor.max_speed:
            warnings.append(f"the motor speed reaches {speed:.4g} rad/s ({speed * RPM:.0f} "
                            f"rpm), above its maximum of {motor.max_speed:.4g} rad/s "
                            f"({motor.max_speed * RPM:.0f} rpm)")
        elif motor.max_speed is None and motor.rated_speed is not None \
                and speed > motor.rated_speed:
            warnings.append(f"the motor speed reaches {speed:.4g} rad/s ({speed * RPM:.0f} "
                            f"rpm), above its rated speed of {motor.rated_speed:.4g} rad/s "
                            f"({motor.rated_speed * RPM:.0f} rpm); no max_speed is given "
                            "to check it against")
    current = summary.get("peak_motor_current")
    limit = spec.drive.current_limit
    if current is not None and limit is not None and current > limit * (1 + CURRENT_TOLERANCE):
        warnings.append(f"the motor current reaches {current:.3g} A, above the current limit "
                        f"of {limit:.3g} A: the amplifier's limit does not hold it (a "
                        "transient faster than its current loop)")
    return warnings
