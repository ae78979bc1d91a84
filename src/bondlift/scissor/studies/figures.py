"""Figures of a study, drawn from its table rows; saving them is the caller's job.

Each function returns a matplotlib figure (python-control's split between results and
plotting): :func:`torque_against_key` is the paper's claim, motor torque against link
length, one curve per combination of the other varied keys;
:func:`pressure_against_height` a hydraulic cylinder's holding pressure and force
against height per design, with each run's worst point; :func:`step_responses`
overlays step responses (tuning: preset against tuned gains).
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping, Sequence

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

LABELS = {"peak_motor_torque": "peak motor torque (N·m)",
          "rms_motor_torque": "RMS motor torque (N·m)",
          "link_length": "link length L (m)", "link.length": "link length L (m)",
          "peak_cylinder_pressure": "peak cylinder pressure (Pa)",
          "peak_cylinder_force": "peak cylinder force (N)",
          "drive.cylinder.bore": "cylinder bore (m)"}


def _figure(**options) -> Figure:
    """A figure on its own Agg canvas: no pyplot state, no backend switched for anyone."""
    figure = Figure(**options)
    FigureCanvasAgg(figure)
    return figure


def _label(key: str) -> str:
    return LABELS.get(key, key)


def torque_against_key(designs: Sequence[Mapping[str, float]], rows: Sequence[Mapping],
                       x_key: str,
                       metrics: Sequence[str] = ("peak_motor_torque", "rms_motor_torque"),
                       ) -> Figure:
    """Metrics against ``x_key``, one curve per combination of the other varied keys.

    Dashed lines on the peak-torque panel: the static holding torque at the worse end of
    the move (closed form), the bound the peak cannot fall below.

    Parameters
    ----------
    designs
        The designs' overrides.
    rows
        Their store rows (``metrics``, ``status``), same order; failed designs are gaps.
    x_key
        The key on the horizontal axis (e.g. ``link_length``).
    metrics
        One panel per metric.
    """
    others = [k for k in dict.fromkeys(itertools.chain.from_iterable(designs)) if k != x_key]
    curves: dict[tuple, list[tuple[float, list[float], float]]] = {}
    for design, row in zip(designs, rows, strict=True):
        values = row.get("metrics") or {}
        group = tuple(design.get(k) for k in others)
        static = values.get("static_holding_torque")
        curves.setdefault(group, []).append(
            (design[x_key], [np.nan if values.get(m) is None else values[m] for m in metrics],
             np.nan if static is None else static))
    figure = _figure(figsize=(7, 2.6 * len(metrics) + 0.8))
    axes = figure.subplots(len(metrics), 1, sharex=True, squeeze=False)
    for group, points in sorted(curves.items(), key=lambda item: str(item[0])):
        points.sort(key=lambda point: point[0])
        x = [p[0] for p in points]
        label = ", ".join(f"{k} = {v:.4g}" for k, v in zip(others, group, strict=True)) or None
        for index, (axis, metric) in enumerate(zip(axes[:, 0], metrics, strict=True)):
            line, = axis.plot(x, [p[1][index] for p in points], marker="o", ms=3.5, lw=1.4,
                              label=label)
            if metric == "peak_motor_torque":  # the closed-form lower bound
                axis.plot(x, [p[2] for p in points], ls="--", lw=1.0, color=line.get_color())
    for axis, metric in zip(axes[:, 0], metrics, strict=True):
        axis.set_ylabel(_label(metric))
        axis.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel(_label(x_key))
    if "peak_motor_torque" in metrics:
        axes[0, 0].plot([], [], ls="--", lw=1.0, color="0.4",
                        label="static holding torque (closed form)")
    if axes[0, 0].get_legend_handles_labels()[1]:  # no empty legend for a single curve
        axes[0, 0].legend(fontsize=7.5, loc="best")
    what = "motor torque" if any("torque" in m for m in metrics) else \
        " and ".join(_label(m).split(" (")[0] for m in metrics)
    figure.suptitle(f"{what} against {_label(x_key)}")
    figure.tight_layout()
    return figure


def pressure_against_height(curves: Sequence[tuple[str, np.ndarray, np.ndarray, np.ndarray]],
                            peaks: Sequence[tuple[float, float, float] | None]) -> Figure:
    """Holding pressure and force of a cylinder against platform height, per design.

    One curve per design, with each run's peak (its worst point) marked.

    Parameters
    ----------
    curves
        Per design: its label, heights (m), holding forces (N) and pressures (Pa) (the
        virtual-work statics over the move).
    peaks
        Per design, same order: the run's peak pressure (Pa), the force (N) at its peak
        and the height (m) where the pressure peaked, or ``None`` (a failed run).
    """
    figure = _figure(figsize=(7, 6.0))
    pressure_axis, force_axis = figure.subplots(2, 1, sharex=True)
    for (label, heights, force, pressure), peak in zip(curves, peaks, strict=True):
        line, = pressure_axis.plot(heights, pressure / 1e5, lw=1.3, label=label)
        force_axis.plot(heights, force / 1e3, lw=1.3, color=line.get_color())
        if peak is not None:
            pressure_axis.plot(peak[2], peak[0] / 1e5, marker="o", ms=4,
                               color=line.get_color())
            force_axis.plot(peak[2], peak[1] / 1e3, marker="o", ms=4, color=line.get_color())
    pressure_axis.plot([], [], marker="o", ls="none", color="0.4",
                       label="peak of the run (its worst point)")
    pressure_axis.set_ylabel("holding pressure (bar)")
    force_axis.set_ylabel("holding force (kN)")
    force_axis.set_xlabel("platform height H (m)")
    for axis in (pressure_axis, force_axis):
        axis.grid(True, alpha=0.3)
    if len(curves) <= 16:
        pressure_axis.legend(fontsize=7, loc="best", ncol=2)
    figure.suptitle("cylinder pressure and force against height (statics; dots: run peaks)")
    figure.tight_layout()
    return figure


def step_responses(series: Mapping[str, Mapping[str, np.ndarray]]) -> Figure:
    """Platform height (with the reference), motor voltage and torque of several runs.

    Parameters
    ----------
    series
        Run label to its time series (``time``, ``platform_height``,
        ``reference_height``, ``motor_voltage``, ``motor_torque``).
    """
    panels = (("platform_height", "platform height H (m)"),
              ("motor_voltage", "motor voltage (V)"), ("motor_torque", "motor torque (N·m)"))
    figure = _figure(figsize=(7, 7.2))
    axes = figure.subplots(len(panels), 1, sharex=True)
    for label, run in series.items():
        for axis, (column, _) in zip(axes, panels, strict=True):
            axis.plot(run["time"], run[column], lw=1.4, label=label)
    first = next(iter(series.values()), None)
    if first is not None and "reference_height" in first:
        axes[0].plot(first["time"], first["reference_height"], lw=1.1, ls="--", color="0.35",
                     label="reference")
    for axis, (_, text) in zip(axes, panels, strict=True):
        axis.set_ylabel(text)
        axis.grid(True, alpha=0.3)
    axes[0].legend(fontsize=8)
    axes[-1].set_xlabel("time (s)")
    figure.suptitle("step response: preset against tuned gains")
    figure.tight_layout()
    return figure
