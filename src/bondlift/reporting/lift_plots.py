"""Plots of a scissor-lift run, drawn from plain arrays (the columns of ``timeseries.csv``).

Every function takes ``series``, a mapping of column name to 1-D array in SI units
(``time``, ``platform_height``, ``reference_height``, ``slider_position``, ...,
``motor_torque``, ``pin_force_<joint>_x``/``_y``), and returns a matplotlib figure with
labelled axes; :func:`write_lift_plots` saves them all with
:func:`bondlift.reporting.plots.save_figure`. The panels follow the paper's Figs. 10-17
(platform height, driving-link displacement, velocity, acceleration) plus the motor and
the pin forces.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display is assumed
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from bondlift.reporting.plots import save_figure  # noqa: E402

Series = Mapping[str, np.ndarray]

TIME_LABEL = "time (s)"
HEIGHT_LABEL = "platform height H (m)"
SLIDER_PANELS = (
    ("slider_position", "slider position s (m)"),
    ("slider_velocity", "slider velocity (m/s)"),
    ("slider_acceleration", "slider accel. (m/s²)"),
)
MOTOR_PANELS = (
    ("motor_torque", "motor torque (N·m)"),
    ("motor_current", "motor current (A)"),
    ("motor_voltage", "motor voltage (V)"),
)
MOTOR_COLUMNS = ("motor_speed", "motor_current", "motor_voltage", "motor_torque")
PIN_FORCE = re.compile(r"^pin_force_(?P<joint>.+)_(?P<axis>[xy])$")

_LINE = {"lw": 1.4}
_REFERENCE = {"lw": 1.1, "ls": "--", "color": "0.35"}


def _column(series: Series, name: str) -> np.ndarray:
    if name not in series:
        raise KeyError(f"series has no column {name!r}")
    return np.asarray(series[name], dtype=float)


def _finite(values: np.ndarray | None) -> bool:
    return values is not None and bool(np.any(np.isfinite(values)))


def _optional(series: Series, name: str) -> np.ndarray | None:
    return np.asarray(series[name], dtype=float) if name in series else None


def _panels(count: int, title: str | None, height: float = 1.9,
            width: float = 7.0) -> tuple[Figure, list[Axes]]:
    figure, axes = plt.subplots(count, 1, sharex=True, figsize=(width, height * count + 0.9),
                                squeeze=False)
    column = list(axes[:, 0])
    for axis in column:
        axis.grid(True, alpha=0.3)
    column[-1].set_xlabel(TIME_LABEL)
    if title:
        figure.suptitle(title)
    return figure, column


def _plot_height_on(axis: Axes, series: Series, label: str = "platform height",
                    color: str | None = None, reference_label: str | None = "reference") -> None:
    time = _column(series, "time")
    (line,) = axis.plot(time, _column(series, "platform_height"), label=label, color=color,
                        **_LINE)
    reference = _optional(series, "reference_height")
    if _finite(reference):
        style = dict(_REFERENCE)
        if color is not None or reference_label is None:
            style["color"] = line.get_color()
        axis.plot(time, reference, label=reference_label, **style)
    axis.set_ylabel(HEIGHT_LABEL)


def plot_height(series: Series, title: str | None = "Platform height") -> Figure:
    """Platform height against time, with the reference (desired) height dashed.

    Parameters
    ----------
    series
        Columns ``time``, ``platform_height`` and (optional) ``reference_height``.
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        One axis.
    """
    figure, (axis,) = _panels(1, title, height=3.0)
    _plot_height_on(axis, series)
    axis.legend(loc="best", fontsize="small")
    figure.tight_layout()
    return figure


def plot_slider(series: Series, title: str | None = "Driving link (slider)") -> Figure:
    """Slider (driving-link) position, velocity and acceleration in three panels.

    Returns
    -------
    matplotlib.figure.Figure
        Three axes, top to bottom: position (m), velocity (m/s), acceleration (m/s²).
    """
    figure, axes = _panels(len(SLIDER_PANELS), title)
    time = _column(series, "time")
    for axis, (name, label) in zip(axes, SLIDER_PANELS, strict=True):
        axis.plot(time, _column(series, name), **_LINE)
        axis.set_ylabel(label)
    figure.align_ylabels(axes)
    figure.tight_layout()
    return figure


def has_motor(series: Series) -> bool:
    """Whether ``series`` carries motor data (a force drive leaves the columns NaN)."""
    return any(_finite(_optional(series, name)) for name in MOTOR_COLUMNS)


def plot_motor(series: Series, title: str | None = "DC motor") -> Figure | None:
    """Motor torque, current and voltage in three panels.

    Returns
    -------
    matplotlib.figure.Figure or None
        Three axes (torque N·m, current A, voltage V); ``None`` when the run has no motor
        (all motor columns missing or NaN, e.g. a force drive).
    """
    if not has_motor(series):
        return None
    figure, axes = _panels(len(MOTOR_PANELS), title)
    time = _column(series, "time")
    for axis, (name, label) in zip(axes, MOTOR_PANELS, strict=True):
        values = _optional(series, name)
        if values is None:
            values = np.full_like(time, np.nan)
        axis.plot(time, values, **_LINE)
        axis.set_ylabel(label)
    figure.align_ylabels(axes)
    figure.tight_layout()
    return figure


def pin_force_columns(series: Series) -> dict[str, dict[str, str]]:
    """``{joint: {"x": column, "y": column}}`` for every ``pin_force_<joint>_<axis>`` column.

    Joints keep the order of the columns (base to platform for a lift's time series); a
    joint may have one axis only (the platform roller carries vertical force only).
    """
    joints: dict[str, dict[str, str]] = {}
    for name in series:
        match = PIN_FORCE.match(name)
        if match:
            joints.setdefault(match["joint"], {})[match["axis"]] = name
    return joints


def plot_pin_forces(series: Series, title: str | None = "Pin forces") -> Figure | None:
    """Pin (joint) forces: x components, y components and magnitude, one colour per joint.

    Returns
    -------
    matplotlib.figure.Figure or None
        Three axes (F_x, F_y, |F|, all in N) and one legend beside them; ``None`` when
        ``series`` has no ``pin_force_*`` columns.
    """
    joints = pin_force_columns(series)
    if not joints:
        return None
    time = _column(series, "time")
    figure, axes = _panels(3, title, width=8.6)
    colours = plt.get_cmap("tab10")
    handles = []
    for index, (joint, axes_of_joint) in enumerate(joints.items()):
        # ten colours, then the same colours dashed, then dotted
        style = {"color": colours(index % 10), "ls": ("-", "--", ":")[(index // 10) % 3],
                 **_LINE}
        components = {axis: _column(series, column) for axis, column in axes_of_joint.items()}
        for axis, key in zip(axes[:2], ("x", "y"), strict=True):
            if key in components:
                axis.plot(time, components[key], **style)
        magnitude = np.sqrt(sum(values**2 for values in components.values()))
        axes[2].plot(time, magnitude, **style)
        handles.append(Line2D([], [], label=joint, **style))
    axes[0].set_ylabel("horizontal F_x (N)")
    axes[1].set_ylabel("vertical F_y (N)")
    axes[2].set_ylabel("magnitude |F| (N)")
    for axis in axes:
        axis.axhline(0.0, color="0.6", lw=0.8)
    figure.align_ylabels(axes)
    figure.tight_layout(rect=(0.0, 0.0, 0.8, 1.0))
    figure.legend(handles=handles, title="joint", loc="center left",
                  bbox_to_anchor=(0.8, 0.5), fontsize="small", frameon=False,
                  ncols=1 if len(handles) <= 16 else 2)
    return figure


def plot_comparison(runs: Mapping[str, Series],
                    title: str | None = "Comparison of runs") -> Figure:
    """Several runs overlaid: platform height (reference dashed) and the slider panels.

    Parameters
    ----------
    runs
        ``{label: series}``, e.g. ``{"up 5->6 m": up, "down 5->4 m": down}``.

    Returns
    -------
    matplotlib.figure.Figure
        Four axes: height (m), slider position (m), velocity (m/s), acceleration (m/s²).
    """
    if not runs:
        raise ValueError("plot_comparison needs at least one run")
    figure, axes = _panels(1 + len(SLIDER_PANELS), title)
    colours = plt.get_cmap("tab10")
    handles = []
    for index, (label, series) in enumerate(runs.items()):
        colour = colours(index % colours.N)
        _plot_height_on(axes[0], series, label=label, color=colour, reference_label=None)
        time = _column(series, "time")
        for axis, (name, _) in zip(axes[1:], SLIDER_PANELS, strict=True):
            axis.plot(time, _column(series, name), color=colour, **_LINE)
        handles.append(Line2D([], [], color=colour, label=label, **_LINE))
    if any(_finite(_optional(series, "reference_height")) for series in runs.values()):
        handles.append(Line2D([], [], label="reference height", **_REFERENCE))
    for axis, (_, label) in zip(axes[1:], SLIDER_PANELS, strict=True):
        axis.set_ylabel(label)
    axes[0].legend(handles=handles, loc="best", fontsize="small")
    figure.align_ylabels(axes)
    figure.tight_layout()
    return figure


def write_lift_plots(series: Series, out_dir: str | Path, prefix: str = "") -> list[Path]:
    """Draw every plot of one run and save each as PNG and SVG in ``out_dir``.

    Files are ``<prefix>height``, ``<prefix>slider``, ``<prefix>motor`` (only with motor
    data) and ``<prefix>pin_forces`` (only with pin-force columns), ``.png`` and ``.svg``,
    each written atomically.

    Returns
    -------
    list of Path
        The files written, PNG before SVG for each plot.
    """
    directory = Path(out_dir)
    directory.mkdir(parents=True, exist_ok=True)
    makers = {
        "height": plot_height,
        "slider": plot_slider,
        "motor": plot_motor,
        "pin_forces": plot_pin_forces,
    }
    paths: list[Path] = []
    for name, make in makers.items():
        figure = make(series)  # one figure open at a time; save_figure closes it
        if figure is None:
            continue
        try:
            paths += save_figure(figure, directory / f"{prefix}{name}")
        finally:
            plt.close(figure)
    return paths
