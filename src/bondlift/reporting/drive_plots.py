"""Plots of a lift's drive: the DC motor over time, its torque-speed plane, power and
energy. Drawn from the columns of ``timeseries.csv`` (SI units, see
:mod:`bondlift.reporting.lift_plots`); each function returns a figure.

Sign convention (docs/sign-conventions.md): positive motor speed, torque and voltage
raise the platform.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from bondlift.reporting.lift_plots import fit_panels, panels, plot_readable
from bondlift.reporting.plots import new_figure
from bondlift.scissor.simulation import MOTOR_QUANTITIES

Series = Mapping[str, np.ndarray]

MOTOR_PANELS = (
    ("motor_torque", "motor torque (N·m)"),
    ("motor_current", "motor current (A)"),
    ("motor_voltage", "motor voltage (V)"),
    ("motor_speed", "motor speed (rad/s)"),
)
# line properties for matplotlib (keyword arguments of several types)
_LIMIT: dict[str, Any] = {"lw": 1.1, "ls": ":", "color": "tab:red"}
_RATING: dict[str, Any] = {"lw": 1.1, "ls": "--", "color": "tab:green"}


@dataclass(frozen=True)
class MotorLimits:
    """What bounds the motor's operating points (``None`` where not given).

    Attributes
    ----------
    torque_constant
        K (N·m/A, also V·s/rad).
    resistance
        Armature resistance R (ohm).
    voltage_limit
        The controller's voltage limit (V).
    current_limit
        The amplifier's current limit (A).
    rated_torque, rated_speed, max_speed
        Motor ratings (N·m, rad/s, rad/s).
    """

    torque_constant: float | None = None
    resistance: float | None = None
    voltage_limit: float | None = None
    current_limit: float | None = None
    rated_torque: float | None = None
    rated_speed: float | None = None
    max_speed: float | None = None


def _values(series: Series, name: str) -> np.ndarray:
    if name in series:
        return np.asarray(series[name], dtype=float)
    return np.full(len(series["time"]), np.nan)


def has_motor(series: Series) -> bool:
    """Whether ``series`` carries motor data (a force drive leaves the columns NaN).

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    """
    return any(name in series and bool(np.any(np.isfinite(np.asarray(series[name], float))))
               for name in MOTOR_QUANTITIES)


def plot_motor(series: Series, limits: MotorLimits | None = None,
               title: str | None = "DC motor") -> Figure | None:
    """Motor torque, current, voltage and speed in four panels, with their limits.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    limits
        Motor constants, limits and ratings drawn as lines; default none.
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure or None
        Four axes (torque N·m, current A, voltage V, speed rad/s); ``None`` when the run
        has no motor (all motor columns missing or NaN, e.g. a force drive).
    """
    if not has_motor(series):
        return None
    limits = limits or MotorLimits()
    figure, axes = panels(len(MOTOR_PANELS), title)
    time = np.asarray(series["time"], dtype=float)
    for axis, (name, label) in zip(axes, MOTOR_PANELS, strict=True):
        plot_readable(axis, time, _values(series, name))
        axis.set_ylabel(label)
    lines = {"motor_voltage": (limits.voltage_limit, "voltage limit"),
             "motor_current": (limits.current_limit, "current limit"),
             "motor_torque": (limits.rated_torque, "rated torque"),
             "motor_speed": (limits.max_speed, "maximum speed")}
    for axis, (name, _) in zip(axes, MOTOR_PANELS, strict=True):
        value, label = lines[name]
        if value is not None:
            style = _LIMIT if name in ("motor_voltage", "motor_current") else _RATING
            axis.axhline(value, label=f"{label} ±{value:.3g}", **style)
            axis.axhline(-value, **style)
            axis.legend(loc="lower right", fontsize="x-small")
    fit_panels(figure, axes)
    return figure


def voltage_limit_line(limits: MotorLimits, speed: np.ndarray, sign: float = 1.0,
                       ) -> np.ndarray | None:
    """Steady torque reachable at the voltage limit: ``K (±V - K w) / R`` (N·m).

    ``None`` when the motor constants or the limit are not known.

    Parameters
    ----------
    limits
        Torque constant K (N m/A), armature resistance R (ohm) and voltage limit V (V).
    speed
        Motor speeds w (rad/s).
    sign
        +1 for the line at +V, -1 for -V.
    """
    k, r, v = limits.torque_constant, limits.resistance, limits.voltage_limit
    if k is None or r is None or v is None or r <= 0:
        return None
    return k * (sign * v - k * speed) / r


def _range(values: np.ndarray, bound: float | None) -> tuple[float, float]:
    """Axis limits around ``values`` and ``bound`` (and zero), with a margin."""
    extremes = [0.0, *values.tolist()] if values.size else [0.0, 1.0]
    if bound is not None:
        extremes.append(bound)
    low, high = min(extremes), max(extremes)
    span = max(high - low, 1e-3)
    return low - 0.12 * span, high + 0.12 * span


def _draw_envelope(axis, envelope) -> None:
    """The motor's peak and continuous envelopes, in the first quadrant and mirrored
    into the third (lowering drives the motor the other way)."""
    curves = ((envelope.peak_speed, envelope.peak_torque, "peak envelope (voltage and "
               "current limits)", _LIMIT),
              (envelope.continuous_speed, envelope.continuous_torque,
               "continuous (rated) envelope", _RATING))
    for speed, torque, label, style in curves:
        if speed is None or torque is None:
            continue
        speed, torque = np.asarray(speed, float), np.asarray(torque, float)
        axis.plot(speed, torque, label=label, **style)
        axis.plot(-speed, -torque, **style)


def plot_torque_speed(series: Series, limits: MotorLimits | None = None, *,
                      peak_torque: float | None = None, envelope=None,
                      title: str | None = "Torque-speed plane") -> Figure | None:
    """The motor's operating points over the move on its torque-speed plane.

    The points (motor speed, motor torque) of every output sample, coloured by time,
    with the steady voltage-limit lines ``K (±V - K w)/R``, the current limit
    (``±K I_max``) and the ratings where they are known; or, given ``envelope`` (a
    :class:`bondlift.scissor.ratings.TorqueSpeedEnvelope`), the motor's peak and
    continuous envelopes instead. ``peak_torque`` (N·m, the summary's peak of the
    continuous solution, which the output samples may step over) is drawn as a line.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    limits
        Motor constants, limits and ratings; default none.
    peak_torque
        Peak motor torque of the continuous solution (N m), drawn as a line, or ``None``.
    envelope
        The motor's peak and continuous torque-speed envelopes, drawn instead of the
        voltage-limit lines, or ``None``.
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure or None
        One axis (rad/s, N·m) and a time colour bar; ``None`` without motor data.
    """
    if not has_motor(series):
        return None
    limits = limits or MotorLimits()
    speed, torque = _values(series, "motor_speed"), _values(series, "motor_torque")
    time = np.asarray(series["time"], dtype=float)
    figure = new_figure(7.0, 4.6)
    axis = figure.subplots()
    axis.plot(speed, torque, color="0.7", lw=0.8, zorder=1)
    points = axis.scatter(speed, torque, c=time, s=6, cmap="viridis", zorder=2)
    figure.colorbar(points, ax=axis, label="time (s)")
    finite = np.isfinite(speed) & np.isfinite(torque)
    w_low, w_high = _range(speed[finite], limits.max_speed)
    t_low, t_high = _range(torque[finite], peak_torque)
    grid = np.linspace(w_low, w_high, 200)
    if envelope is not None:
        _draw_envelope(axis, envelope)
    else:
        for sign in (1.0, -1.0):
            line = voltage_limit_line(limits, grid, sign)
            if line is not None:
                axis.plot(grid, line, label="voltage limit, steady" if sign > 0 else None,
                          **_LIMIT)
    if envelope is None and limits.current_limit is not None and \
            limits.torque_constant is not None:
        bound = limits.torque_constant * limits.current_limit
        axis.axhline(bound, label=f"current limit (±{bound:.3g} N·m)",
                     **{**_LIMIT, "color": "tab:orange"})
        axis.axhline(-bound, **{**_LIMIT, "color": "tab:orange"})
    if envelope is None and limits.rated_torque is not None:
        axis.axhline(limits.rated_torque, label=f"rated torque {limits.rated_torque:.3g} N·m",
                     **_RATING)
        axis.axhline(-limits.rated_torque, **_RATING)
    if limits.max_speed is not None:
        axis.axvline(limits.max_speed, label="maximum speed", **{**_RATING, "ls": "-."})
        axis.axvline(-limits.max_speed, **{**_RATING, "ls": "-."})
    axis.axhline(0.0, color="0.5", lw=0.8)
    axis.axvline(0.0, color="0.5", lw=0.8)
    if peak_torque is not None:
        axis.axhline(peak_torque, color="tab:purple", lw=1.0, ls="-.",
                     label=f"peak of the continuous solution, {peak_torque:.3g} N·m")
    axis.set_xlim(w_low, w_high)
    axis.set_ylim(t_low, t_high)
    axis.set_xlabel("motor speed ω (rad/s)")
    axis.set_ylabel("motor torque (N·m)")
    axis.grid(True, alpha=0.3)
    if axis.get_legend_handles_labels()[0]:
        axis.legend(loc="lower left", fontsize="x-small")
    if title:
        axis.set_title(title)
    figure.tight_layout()
    return figure


def _cumulative(time: np.ndarray, power: np.ndarray) -> np.ndarray:
    clean = np.where(np.isfinite(power), power, 0.0)
    steps = 0.5 * (clean[1:] + clean[:-1]) * np.diff(time)
    return np.concatenate([[0.0], np.cumsum(steps)])


def plot_energy(series: Series, title: str | None = "Power and energy") -> Figure | None:
    """Electrical power ``u i`` and shaft power ``T ω``, and the energy drawn.

    The energy is the trapezoidal integral of the output samples (the summary's
    ``energy_drawn`` integrates the continuous solution); positive power flows from the
    supply into the motor, negative power is regenerated.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure or None
        Two axes (W, kJ); ``None`` without motor data.
    """
    if not has_motor(series):
        return None
    time = np.asarray(series["time"], dtype=float)
    electrical = _values(series, "motor_voltage") * _values(series, "motor_current")
    shaft = _values(series, "motor_torque") * _values(series, "motor_speed")
    figure, (power, energy) = panels(2, title, height=2.4)
    plot_readable(power, time, electrical, label="electrical u·i")
    power.plot(time, shaft, lw=1.2, ls="--", label="shaft T·ω")
    power.axhline(0.0, color="0.5", lw=0.8)
    power.set_ylabel("power (W)")
    power.legend(loc="upper left", bbox_to_anchor=(0.05, 1.0), fontsize="x-small")
    energy.plot(time, _cumulative(time, electrical) / 1e3, lw=1.4, label="electrical")
    energy.plot(time, _cumulative(time, shaft) / 1e3, lw=1.2, ls="--", label="shaft")
    energy.set_ylabel("energy since t = 0 (kJ)")
    energy.legend(loc="best", fontsize="x-small")
    fit_panels(figure, [power, energy])
    return figure


def plot_hydraulics(series: Series, relief_pressure: float | None = None,
                    title: str | None = "Hydraulic drive") -> Figure | None:
    """Cylinder pressure, pump and lowering-valve flows and the cylinder force over time.

    Parameters
    ----------
    series
        A hydraulic lift's columns (``cylinder_pressure`` Pa, ``pump_flow`` and
        ``valve_flow`` m^3/s, ``actuator_force`` N).
    relief_pressure
        The relief valve's cracking pressure (Pa), drawn as a line.
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure or None
        Three axes (bar, L/min, kN); ``None`` without a hydraulic drive.
    """
    if "cylinder_pressure" not in series:
        return None
    time = np.asarray(series["time"], float)
    figure, axes = panels(3, title, height=2.0)
    axes[0].plot(time, np.asarray(series["cylinder_pressure"]) / 1e5, lw=1.3,
                 label="cylinder (cap side)")
    if relief_pressure is not None:
        axes[0].axhline(relief_pressure / 1e5, color="#c22", ls=":", lw=1.0,
                        label=f"relief {relief_pressure / 1e5:g} bar")
    axes[0].set_ylabel("pressure (bar)")
    axes[0].legend(loc="best", fontsize="small")
    for column, label in (("pump_flow", "pump"), ("valve_flow", "lowering valve")):
        axes[1].plot(time, np.asarray(series[column]) * 6e4, lw=1.3, label=label)
    axes[1].set_ylabel("flow (L/min)")
    axes[1].legend(loc="best", fontsize="small")
    axes[2].plot(time, np.asarray(series["actuator_force"]) / 1e3, lw=1.3)
    axes[2].set_ylabel("cylinder force (kN)")
    axes[2].set_xlabel("time (s)")
    fit_panels(figure, axes)
    return figure
