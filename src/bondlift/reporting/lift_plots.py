"""Plots of a scissor-lift's motion, drawn from plain arrays (the columns of
``timeseries.csv``).

Every function takes ``series``, a mapping of column name to 1-D array in SI units
(``time``, ``platform_height``, ``reference_height``, ``slider_position``, ...,
``pin_force_<joint>_x``/``_y``), and returns a :class:`~matplotlib.figure.Figure` with
labelled axes (on its own Agg canvas: :func:`bondlift.reporting.plots.new_figure`).
:func:`plot_paper_figures` has one panel per figure of the paper (Figs. 10-13 for the
move up, 14-17 down: platform height, driving-link displacement, velocity,
acceleration); the drive's figures are in :mod:`bondlift.reporting.drive_plots`.

Accelerations of a step response start with a spike (the controller's first volts on a
resting lift) far above the rest of the move: :func:`plot_readable` scales the axis to
the move and shows the spike in an inset.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, TypeGuard

import numpy as np
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from matplotlib.text import Text
from matplotlib.ticker import MaxNLocator
from matplotlib.typing import ColorType

from bondlift.reporting.pin_forces import (  # noqa: F401 - re-exported
    PIN_FORCE,
    pin_force_envelope,
    pin_force_groups,
    pin_force_magnitudes,
)
from bondlift.reporting.plots import freeze_ticks, new_figure

Series = Mapping[str, np.ndarray]

TIME_LABEL = "time (s)"
HEIGHT_LABEL = "platform height H (m)"
SLIDER_PANELS = (
    ("slider_position", "slider position s (m)"),
    ("slider_velocity", "slider velocity (m/s)"),
    ("slider_acceleration", "slider accel. (m/s²)"),
)
PAPER_PANELS = (
    ("platform_height", "platform height", HEIGHT_LABEL),
    ("slider_position", "driving-link (slider) displacement", "slider position s (m)"),
    ("slider_velocity", "driving-link (slider) velocity", "slider velocity (m/s)"),
    ("slider_acceleration", "driving-link (slider) acceleration", "slider accel. (m/s²)"),
)
"""The paper's four plots of each move (Figs. 10-13 up, 14-17 down): column, what the
paper plots, axis label."""
PAPER_FIRST_FIGURE = {"up": 10, "down": 14}
SPIKE_RATIO = 4.0
"""An acceleration peak this many times the 98th percentile of the move's is a spike."""

# line properties for matplotlib (keyword arguments of several types)
_LINE: dict[str, Any] = {"lw": 1.4}
_REFERENCE: dict[str, Any] = {"lw": 1.1, "ls": "--", "color": "0.35"}
_LIMIT: dict[str, Any] = {"lw": 1.1, "ls": ":", "color": "tab:red"}


def _column(series: Series, name: str) -> np.ndarray:
    if name not in series:
        raise KeyError(f"series has no column {name!r}")
    return np.asarray(series[name], dtype=float)


def _finite(values: np.ndarray | None) -> TypeGuard[np.ndarray]:
    return values is not None and bool(np.any(np.isfinite(values)))


def _optional(series: Series, name: str) -> np.ndarray | None:
    return np.asarray(series[name], dtype=float) if name in series else None


def panels(count: int, title: str | None, height: float = 1.9,
           width: float = 7.0) -> tuple[Figure, list[Axes]]:
    """A figure of ``count`` panels stacked on a shared time axis, gridded.

    Parameters
    ----------
    count
        Number of panels.
    title
        The figure title, or ``None`` for none.
    height
        Height of one panel (inches).
    width
        Width of the figure (inches).
    """
    figure = new_figure(width, height * count + 0.9)
    axes = figure.subplots(count, 1, sharex=True, squeeze=False)
    column = list(axes[:, 0])
    for axis in column:
        axis.grid(True, alpha=0.3)
    column[-1].set_xlabel(TIME_LABEL)
    if title:
        figure.suptitle(title)
    return figure, column


_MARGIN = 0.06  # inches of white around the outermost text of a panel figure
_POINT = 1 / 72  # inches


def fit_panels(figure: Figure, axes: Sequence[Axes],
               rect: tuple[float, float, float, float] = (0.0, 0.0, 1.0, 1.0)) -> None:
    """Lay out the stacked panels of :func:`panels` around their text, y labels aligned.

    What ``figure.align_ylabels(axes)`` and ``figure.tight_layout(rect=rect)`` give, in
    about a third of their time: the margins come from the sizes of the texts around the
    panels (the widest y tick label of any panel, the y labels, the x tick labels and x
    label of the bottom panel, the titles and offset texts above each panel) measured
    once at the figure's resolution, and the y labels are placed at one distance from
    the axes rather than recomputed from every sibling's ticks each time the figure is
    drawn. Call it once everything is drawn: the ticks are fixed to those at the data
    limits then (:func:`~bondlift.reporting.plots.freeze_ticks`), and the x labels and
    titles placed where matplotlib would place them, not recomputed at every draw.

    Parameters
    ----------
    figure
        The figure of :func:`panels`.
    axes
        Its panels, top to bottom, sharing the x axis.
    rect
        The part of the figure (fractions: left, bottom, right, top) the panels and
        their labels fill, e.g. leaving room for a legend beside them.
    """
    renderer = figure.canvas.get_renderer()  # type: ignore[attr-defined]  # Agg canvas
    dpi = figure.dpi
    width, height = figure.get_size_inches()

    def size(text) -> tuple[float, float]:  # inches; nothing for an empty or hidden text
        if not text.get_visible() or not text.get_text():
            return 0.0, 0.0
        box = text.get_window_extent(renderer)
        return box.width / dpi, box.height / dpi

    def tick_space(tick_axis) -> float:  # tick length and the pad between it and its label
        (tick,) = tick_axis.get_major_ticks(1)
        return (tick.get_tick_padding() + tick.get_pad()) * _POINT

    def drawn(tick_axis) -> list[tuple[float, float]]:  # sizes of the tick labels in view
        # as the axis would label its ticks at these limits, measured on one text like
        # its tick labels rather than on ticks made for it (more than are drawn once
        # the panels have their size)
        (tick,) = tick_axis.get_major_ticks(1)
        if not tick.label1.get_visible():
            return []
        locations = tick_axis.get_major_locator()()
        labels = tick_axis.get_major_formatter().format_ticks(locations)
        low, high = sorted(tick_axis.get_view_interval())
        slack = 1e-9 * max(abs(low), abs(high), 1e-300)
        measure = Text(figure=figure)
        measure.update_from(tick.label1)
        sizes = []
        for location, label in zip(locations, labels, strict=True):
            if low - slack <= location <= high + slack:
                measure.set_text(label)
                sizes.append(size(measure))
        return sizes

    tick_labels = max((width for axis in axes for width, _ in drawn(axis.yaxis)), default=0.0)
    y_labels = max((size(axis.yaxis.label)[0] for axis in axes), default=0.0)
    label_pad = max(axis.yaxis.labelpad for axis in axes) * _POINT
    reach = tick_space(axes[0].yaxis) + tick_labels + label_pad  # axes to y label
    left = reach + y_labels + _MARGIN

    bottom_axis = axes[-1]
    x_ticks = max((height for _, height in drawn(bottom_axis.xaxis)), default=0.0)
    bottom = tick_space(bottom_axis.xaxis) + x_ticks + \
        bottom_axis.xaxis.labelpad * _POINT + size(bottom_axis.xaxis.label)[1] + _MARGIN

    def above(axis) -> float:  # what stands above a panel: its title or its offset text
        title = max(size(text)[1] for text in (axis.title, axis._left_title,  # loc=left
                                                axis._right_title))
        offset = size(axis.yaxis.get_offset_text())[1]
        pad = axis.titleOffsetTrans.get_matrix()[1, 2] / dpi if title else 0.0
        return max(title + pad, offset) + _MARGIN

    suptitle = getattr(figure, "_suptitle", None)  # the figure's title (suptitle), if any
    top = above(axes[0])
    if suptitle is not None and suptitle.get_text():
        top += (1.0 - suptitle.get_position()[1]) * height + size(suptitle)[1] + _MARGIN
    gap = max((above(axis) + _MARGIN for axis in axes[1:]), default=0.0)

    x0, y0, x1, y1 = rect
    right = 0.3  # the last x tick label reaches half its width past the axes
    inner = (y1 - y0) * height - bottom - top - gap * (len(axes) - 1)
    panel = max(inner / len(axes), 0.1)
    figure.subplots_adjust(left=x0 + left / width, right=x1 - right / width,
                           bottom=y0 + bottom / height, top=y1 - top / height,
                           hspace=gap / panel)
    for axis in axes:  # aligned, and not recomputed from the siblings at every draw
        axis.yaxis.set_label_coords(-reach / ((x1 - x0) * width - left - right), 0.5)
    freeze_ticks(axes)  # those of the panels' final size (the locators follow it)
    # the x label where matplotlib puts it (labelpad below the lowest drawn tick label),
    # and no panel's (empty) x label placed from all its siblings' tick labels at each draw
    below = (tick_space(bottom_axis.xaxis) + x_ticks if x_ticks > 0 else 0.0) + \
        bottom_axis.xaxis.labelpad * _POINT
    for axis in axes:
        axis.xaxis.set_label_coords(0.5, -below / (axis.get_position().height * height))
    for axis in axes:
        _fix_titles(axis, renderer)


def _fix_titles(axis: Axes, renderer) -> None:
    # matplotlib places an axes' titles at each draw, above any inset, top x tick label
    # or y offset text in their way, measuring every such axis' ticks; with none in the
    # way (as in these panels) they stay where they are, at the top of the axes
    if not hasattr(axis, "_autotitlepos") or axis._autotitlepos is False:
        return
    titles = [axis.title, *(getattr(axis, side) for side in ("_left_title", "_right_title"))]
    top = axis.get_position().y1
    for child in axis.child_axes:
        locator = child.get_axes_locator()
        if locator is None or locator(axis, renderer).y1 > top:
            return
    for inner in (axis, *axis.child_axes):
        if inner.yaxis.get_major_formatter().get_offset() or \
                inner.xaxis.get_label_position() != "bottom" or \
                inner.xaxis.get_major_ticks(1)[0].label2.get_visible():
            return
    top_pixels = axis.transAxes.transform((0.0, 1.0))[1]
    for title in titles:
        title.set_y(1.0)
        if title.get_text() and title.get_window_extent(renderer).y0 < top_pixels:
            return
    axis._autotitlepos = False


def plot_readable(axis: Axes, time: np.ndarray, values: np.ndarray, **style) -> bool:
    """Plot ``values`` against ``time``, scaled to the move rather than a start-up spike.

    When the peak is more than :data:`SPIKE_RATIO` times the 98th percentile of
    ``|values|`` and the spike lies in the first fifth of the run, the axis is limited to
    the rest of the move and an inset shows the spike at full scale.

    Parameters
    ----------
    axis
        The axes to draw on.
    time
        Times (s).
    values
        Values at those times.
    **style
        Line properties, over the default line style.

    Returns
    -------
    bool
        Whether an inset was drawn.
    """
    axis.plot(time, values, **{**_LINE, **style})
    finite = np.isfinite(values)
    if finite.sum() < 10:
        return False
    magnitude = np.abs(np.where(finite, values, 0.0))
    typical = float(np.quantile(magnitude[finite], 0.98))
    peak_index = int(np.argmax(magnitude))
    if typical <= 0.0 or magnitude[peak_index] < SPIKE_RATIO * typical:
        return False
    outside = np.flatnonzero(magnitude > 1.5 * typical)
    end = min(outside[-1] + 3, len(time) - 1)
    if time[end] - time[0] > 0.2 * (time[-1] - time[0]):
        return False  # not a start-up spike: keep the full scale
    body = values[finite & (magnitude <= 1.5 * typical)]
    low, high = float(body.min()), float(body.max())
    pad = 0.15 * max(high - low, typical)
    # the move in the lower half of the axis, the inset above it
    span = high - low + 2 * pad
    axis.set_ylim(low - pad, high + pad + 1.25 * span)
    inset = axis.inset_axes((0.42, 0.5, 0.56, 0.4))
    window = slice(0, end + 1)
    inset.plot(time[window], values[window], **{**_LINE, **style, "label": None})
    inset.set_xlim(time[0], time[end])
    inset.tick_params(labelsize="x-small")
    # few ticks: the start-up lasts milliseconds, whose labels are long ("0.0025")
    inset.xaxis.set_major_locator(MaxNLocator(nbins=4))
    inset.grid(True, alpha=0.3)
    inset.text(0.98, 0.92, f"start-up: peak {values[peak_index]:.3g} at "
               f"t = {time[peak_index]:.3g} s", transform=inset.transAxes, ha="right",
               va="top", fontsize="x-small",
               bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})
    return True


def _plot_height_on(axis: Axes, series: Series, label: str = "platform height",
                    color: ColorType | None = None,
                    reference_label: str | None = "reference") -> None:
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
        Columns ``time``, ``platform_height`` (m) and (optional) ``reference_height`` (m).
    title
        Figure title.

    Returns
    -------
    matplotlib.figure.Figure
        One axis.
    """
    figure, (axis,) = panels(1, title, height=3.0)
    _plot_height_on(axis, series)
    axis.legend(loc="best", fontsize="small")
    fit_panels(figure, [axis])
    return figure


def plot_slider(series: Series, title: str | None = "Driving link (slider)") -> Figure:
    """Slider (driving-link) position, velocity and acceleration in three panels.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure
        Three axes, top to bottom: position (m), velocity (m/s), acceleration (m/s²).
    """
    figure, axes = panels(len(SLIDER_PANELS), title)
    time = _column(series, "time")
    for axis, (name, label) in zip(axes, SLIDER_PANELS, strict=True):
        plot_readable(axis, time, _column(series, name))
        axis.set_ylabel(label)
    fit_panels(figure, axes)
    return figure


def move_direction(series: Series) -> str:
    """``"up"`` or ``"down"``: where the reference (or else the platform) goes.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    """
    reference = _optional(series, "reference_height")
    height = reference if _finite(reference) else _column(series, "platform_height")
    finite = height[np.isfinite(height)]
    return "down" if finite[-1] < finite[0] else "up"


def plot_paper_figures(series: Series, title: str | None = None) -> Figure:
    """The paper's four plots of one move, one labelled panel each.

    Panels (a)-(d): platform height (with the reference), driving-link (slider)
    displacement, velocity and acceleration, labelled with the paper's figure numbers
    (10-13 for a move up, 14-17 down). The acceleration is drawn with
    :func:`plot_readable`.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    title
        The figure title; ``None`` names the paper's figures of the move.

    Returns
    -------
    matplotlib.figure.Figure
        Four axes (m, m, m/s, m/s²).
    """
    direction = move_direction(series)
    first = PAPER_FIRST_FIGURE[direction]
    figure, axes = panels(len(PAPER_PANELS), title or f"The paper's Figs. {first}-{first + 3} "
                          f"(move {direction})", height=2.1)
    time = _column(series, "time")
    for index, (axis, (name, what, label)) in enumerate(zip(axes, PAPER_PANELS, strict=True)):
        if name == "platform_height":
            _plot_height_on(axis, series)
            axis.legend(loc="lower right" if direction == "up" else "upper right",
                        fontsize="x-small")
        else:
            plot_readable(axis, time, _column(series, name))
        axis.set_ylabel(label)
        axis.set_title(f"({'abcd'[index]}) {what}, as the paper's Fig. {first + index}",
                       fontsize="small", loc="left")
    fit_panels(figure, axes)
    return figure


def plot_speed_limits(series: Series, *, speed_limit: float | None = None,
                      lowering_limit: float | None = None, max_speed: float | None = None,
                      max_acceleration: float | None = None,
                      peak: tuple[float, float] | None = None,
                      title: str | None = "Platform speed and acceleration") -> Figure:
    """Platform velocity and acceleration against the limits that apply.

    Parameters
    ----------
    series
        Columns ``time``, ``platform_velocity`` (m/s), ``platform_acceleration`` (m/s²).
    speed_limit
        A vertical speed limit (m/s), drawn at plus and minus (EN 1570-1's 0.15 m/s for a
        lifting table), or ``None``.
    lowering_limit
        A limit on the average lowering speed (m/s; UL 2344: 0.1016 m/s), drawn at minus,
        or ``None``.
    max_speed, max_acceleration
        The scenario's reference limits (m/s, m/s²), drawn dashed, or ``None``.
    peak
        (time s, speed m/s) of the peak speed of the continuous solution (the summary's),
        marked: the output samples may step over it.
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure
        Two axes (m/s, m/s²).
    """
    figure, (speed, acceleration) = panels(2, title, height=2.4)
    time = _column(series, "time")
    plot_readable(speed, time, _column(series, "platform_velocity"), label="platform")
    if speed_limit is not None:
        speed.axhline(speed_limit, label=f"±{speed_limit:g} m/s (EN 1570-1)", **_LIMIT)
        speed.axhline(-speed_limit, **_LIMIT)
    if lowering_limit is not None:
        speed.axhline(-lowering_limit, label=f"-{lowering_limit:g} m/s average lowering "
                      "(UL 2344)", **{**_LIMIT, "color": "tab:purple"})
    if max_speed is not None:
        speed.axhline(max_speed, label=f"±{max_speed:g} m/s (reference limit)", **_REFERENCE)
        speed.axhline(-max_speed, **_REFERENCE)
    if peak is not None:
        speed.plot([peak[0]], [peak[1]], "v", color="tab:purple", ms=6,
                   label=f"peak {peak[1]:.3g} m/s at t = {peak[0]:.3g} s (continuous)")
    speed.set_ylabel("platform velocity (m/s)")
    speed.legend(loc="lower left", fontsize="x-small")
    plot_readable(acceleration, time, _column(series, "platform_acceleration"))
    if max_acceleration is not None:
        acceleration.axhline(max_acceleration, **_REFERENCE)
        acceleration.axhline(-max_acceleration, **_REFERENCE)
    acceleration.set_ylabel("platform accel. (m/s²)")
    fit_panels(figure, [speed, acceleration])
    return figure


def _joint_style(index: int) -> dict:
    # ten colours, then the same colours dashed, then dotted
    return {"color": colormaps["tab10"](index % 10), "ls": ("-", "--", ":")[(index // 10) % 3],
            **_LINE}


def plot_pin_forces(series: Series, title: str | None = "Pin forces") -> Figure | None:
    """Pin (joint) forces: x components, y components and magnitude, one colour per joint.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure or None
        Three axes (F_x, F_y, |F|, all in N) and one legend beside them; ``None`` when
        ``series`` has no ``pin_force_*`` columns.
    """
    joints = pin_force_groups(series)
    if not joints:
        return None
    time = _column(series, "time")
    figure, axes = panels(3, title, width=8.6)
    handles = []
    for index, (joint, axes_of_joint) in enumerate(joints.items()):
        style = _joint_style(index)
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
    fit_panels(figure, axes, rect=(0.0, 0.0, 0.8, 1.0))
    figure.legend(handles=handles, title="joint", loc="center left",
                  bbox_to_anchor=(0.8, 0.5), fontsize="small", frameon=False,
                  ncols=1 if len(handles) <= 16 else 2)
    return figure


def plot_pin_force_envelope(series: Series, peaks: Mapping[str, Mapping] | None = None,
                            title: str | None = "Pin-force envelope") -> Figure | None:
    """The largest resultant force of every joint (a bar each, base at the bottom).

    Each bar is labelled with the peak (kN), when it occurs and the platform height
    then; a thin bar behind it spans the smallest to the largest resultant over the
    output samples.

    Parameters
    ----------
    series
        The time series with ``pin_force_*`` columns (N).
    peaks
        ``{joint: {"max_force": N, "time": s, "platform_height": m}}``, the peaks of the
        continuous solution (the summary's ``structure.pin_forces``); default: the peaks
        of the output samples.
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure or None
        One axis (kN); ``None`` without pin-force columns.
    """
    rows = pin_force_envelope(series)
    if not rows:
        return None
    source = "output samples"
    if peaks:
        source = "continuous solution"
        for row in rows:
            peak = peaks.get(str(row["joint"]))
            if peak is not None:
                row.update(peak=float(peak["max_force"]), time=float(peak["time"]),
                           height=float(peak["platform_height"]))
    figure = new_figure(8.0, 0.34 * len(rows) + 1.5)
    axis = figure.subplots()
    positions = np.arange(len(rows))
    peaks_kn = np.array([row["peak"] for row in rows]) / 1e3
    lows = np.array([row["minimum"] for row in rows]) / 1e3
    tops = np.array([max(r["peak"], r["minimum"]) for r in pin_force_envelope(series)]) / 1e3
    axis.barh(positions, tops - lows, left=lows, height=0.8, color="0.85",
              label="range over the output samples")
    axis.barh(positions, peaks_kn, height=0.35, color="tab:blue",
              label=f"peak resultant |F| ({source})")
    for position, row, peak in zip(positions, rows, peaks_kn, strict=True):
        axis.text(peak, float(position), f" {peak:.3g} kN at t = {row['time']:.3g} s, "
                  f"H = {row['height']:.3g} m", va="center", fontsize="x-small")
    axis.set_yticks(positions, [str(row["joint"]) for row in rows], fontsize="small")
    axis.set_xlim(0.0, 1.55 * float(peaks_kn.max()) if peaks_kn.max() > 0 else 1.0)
    axis.set_xlabel("pin force, resultant (kN)")
    axis.grid(True, axis="x", alpha=0.3)
    # the legend in a band of its own above the bars: over them it hid a bar's label
    axis.set_ylim(-0.6, len(rows) + 0.5)
    axis.legend(loc="upper center", ncols=2, fontsize="x-small")
    if title:
        axis.set_title(title)
    fit_panels(figure, [axis])
    return figure


def plot_comparison(runs: Mapping[str, Series],
                    title: str | None = "Comparison of runs") -> Figure:
    """Several runs overlaid: platform height (reference dashed) and the slider panels.

    Parameters
    ----------
    runs
        ``{label: series}``, e.g. ``{"up 5->6 m": up, "down 5->4 m": down}``.
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure
        Four axes: height (m), slider position (m), velocity (m/s), acceleration (m/s²).
    """
    if not runs:
        raise ValueError("plot_comparison needs at least one run")
    figure, axes = panels(1 + len(SLIDER_PANELS), title)
    colours = colormaps["tab10"]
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
    fit_panels(figure, axes)
    return figure


def ringing_joint(runs: Mapping[str, Series]) -> str | None:
    """The joint whose resultant differs most between the runs (N), or ``None``.

    Parameters
    ----------
    runs
        ``{label: series}`` of runs with the same joints.
    """
    magnitudes = [pin_force_magnitudes(series) for series in runs.values()]
    common = [j for j in magnitudes[0] if all(j in m for m in magnitudes[1:])]
    if len(magnitudes) < 2 or not common:
        return None
    def spread(joint: str) -> float:
        return float(np.nanmax(np.abs(magnitudes[0][joint] - magnitudes[1][joint])))
    return max(common, key=spread)


def plot_formulations(runs: Mapping[str, Series], *, window: float = 1.0,
                      joints: Sequence[str] | None = None,
                      title: str | None = "Exact and parasitic pins") -> Figure:
    """Runs of one move in several formulations, over its first ``window`` seconds.

    Panels: platform height, slider acceleration, and the resultant force of ``joints``
    (default: the one that differs most, :func:`ringing_joint`): where ideal pins give
    one smooth curve, stiff spring-damper pins ring.

    Parameters
    ----------
    runs
        ``{label: series}``, one run per formulation.
    window
        Length of the start of the move shown (s).
    joints
        Joints whose resultant is drawn; default the one that differs most between the runs.
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure
        Three axes (m, m/s², kN).
    """
    if not runs:
        raise ValueError("plot_formulations needs at least one run")
    if joints is None:
        joint = ringing_joint(runs)
        joints = [joint] if joint is not None else []
    figure, axes = panels(3, title, height=2.2)
    colours = colormaps["tab10"]
    for index, (label, series) in enumerate(runs.items()):
        time = _column(series, "time")
        shown = time <= time[0] + window
        style: dict[str, Any] = {"color": colours(index), "label": label, "lw": 1.3,
                                 "ls": ("-", "--", ":")[index % 3]}
        axes[0].plot(time[shown], _column(series, "platform_height")[shown], **style)
        axes[1].plot(time[shown], _column(series, "slider_acceleration")[shown], **style)
        magnitudes = pin_force_magnitudes(series)
        for joint in joints:
            if joint in magnitudes:
                axes[2].plot(time[shown], magnitudes[joint][shown] / 1e3,
                             **{**style, "label": f"{label}: {joint}"})
    axes[0].set_ylabel(HEIGHT_LABEL)
    axes[1].set_ylabel("slider accel. (m/s²)")
    axes[2].set_ylabel(f"|F| {', '.join(joints)} (kN)" if joints else "pin force (kN)")
    for axis in axes:
        axis.legend(loc="best", fontsize="x-small")
    fit_panels(figure, axes)
    return figure


def _port_position(port: str, stages: int, length: float, angle: float) -> tuple[float, float]:
    """Where a port of :func:`~bondlift.scissor.model.joint_connections` is (m, m)."""
    s, h = length * np.cos(angle), length * np.sin(angle)
    fixed = {"base": (0.0, 0.0), "slider": (s, 0.0), "platform.pin": (0.0, stages * h),
             "platform.roller": (s, stages * h)}
    if port in fixed:
        return fixed[port]
    link, _, point = port.partition(".")
    stage = int(link[1:])
    bottom, top = (stage - 1) * h, stage * h
    ends = {"A": ((0.0, bottom), (s, top)), "B": ((s, bottom), (0.0, top))}[link[0]]
    if point == "C":
        return s / 2, (stage - 0.5) * h
    return ends[0] if point == "A" else ends[1]


def plot_schematic(stages: int, length: float, height: float,
                   joints: Sequence[tuple[str, str, str]], *,
                   load_position: float | None = None, actuator: Any = None,
                   title: str | None = "The lift and its pins") -> Figure:
    """The lift at platform height ``height`` (m), every joint labelled by its columns.

    The lift drawn at platform height ``height`` (m), every joint labelled with the name its
    ``pin_force_<joint>_x``/``_y`` columns carry.

    Parameters
    ----------
    stages, length
        n and the link length L (m).
    height
        Platform height H (m), ``0 < H < n L``.
    joints
        ``(name, first port, second port)`` of every joint
        (:func:`~bondlift.scissor.model.joint_connections`).
    load_position
        Where the platform's load acts (m from the top pin), marked with an arrow.
    actuator
        A :class:`~bondlift.scissor.actuators.Placement`: its line is drawn.
    title
        Figure title.
    title
        The figure title, or ``None`` for none.

    Returns
    -------
    matplotlib.figure.Figure
        One axis in metres, equal scales.
    """
    angle = float(np.arcsin(height / (stages * length)))
    s, h = length * np.cos(angle), length * np.sin(angle)
    figure = new_figure(7.0, max(3.5, 1.3 + 1.7 * stages))
    axis = figure.add_subplot(1, 1, 1)
    for i in range(1, stages + 1):
        for name in (f"A{i}", f"B{i}"):
            (x0, y0), (x1, y1) = (_port_position(f"{name}.{end}", stages, length, angle)
                                  for end in "AB")
            axis.plot([x0, x1], [y0, y1], color="#446", lw=3, solid_capstyle="round")
            axis.annotate(name, (x0 + 0.27 * (x1 - x0), y0 + 0.27 * (y1 - y0)), color="#446",
                          fontsize=8, ha="center", va="center",
                          bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none"})
    top = stages * h
    margin = 0.25 * s
    axis.plot([-margin, s + margin], [top, top], color="#a60", lw=5, solid_capstyle="butt")
    axis.plot([-margin, s + 2 * margin], [0, 0], color="#777", lw=2)
    axis.add_patch(_slider_box(s, 0.06 * length))
    if load_position is not None:
        axis.annotate("load", (load_position, top), (load_position, top + 0.18 * length),
                      ha="center", fontsize=8,
                      arrowprops={"arrowstyle": "-|>", "color": "#a60"})
    if actuator is not None:
        ends = [end.position(stages, length, angle)[:2] for end in (actuator.start,
                                                                    actuator.end)]
        (x0, z0), (x1, z1) = ((float(x), float(z)) for x, z in ends)
        axis.plot([x0, x1], [z0, z1], color="#1f77b4", lw=6, alpha=0.7,
                  solid_capstyle="round", zorder=2.5)
        axis.annotate("actuator", ((x0 + x1) / 2, (z0 + z1) / 2), color="#1f77b4",
                      fontsize=8, xytext=(6, -10), textcoords="offset points")
    for name, first, _ in joints:
        x, y = _port_position(first, stages, length, angle)
        axis.plot([x], [y], "o", color="white", mec="#c22", mew=1.5, ms=7, zorder=3)
        if first.endswith(".C"):  # a cross pin: its label beside it, clear of the links
            axis.annotate(name, (x, y), (x + 0.07 * length, y), fontsize=8, color="#c22",
                          ha="left", va="center", zorder=4)
            continue
        dx = -0.06 * length if x < s / 4 else 0.06 * length
        axis.annotate(name, (x, y), (x + dx, y + 0.035 * length), fontsize=8, color="#c22",
                      ha="right" if dx < 0 else "left", va="bottom", zorder=4)
    axis.set_aspect("equal")
    axis.set_xlim(-0.45 * length, s + 0.45 * length)
    axis.set_ylim(-0.12 * length, top + 0.3 * length)
    axis.set_xlabel("x (m), along the base from the fixed pin")
    axis.set_ylabel("height (m)")
    if title:
        axis.set_title(f"{title} (H = {height:.3g} m)")
    axis.grid(True, alpha=0.3)
    figure.tight_layout()
    return figure


def _slider_box(s: float, size: float) -> Rectangle:
    return Rectangle((s - size, -size / 2), 2 * size, size, fc="#ddd", ec="#777", zorder=2)


def plot_link_loads(links: Mapping[str, Mapping]) -> Figure | None:
    """Axial force, shear force and bending moment along every link, at its worst instant.

    Axial force, shear force and bending moment along every link at the instant of its
    largest bending moment (the summary's ``structure["links"][name]["at_max_bending"]``).

    Parameters
    ----------
    links
        The summary's ``structure["links"]``: per link, its loads ``at_max_bending`` (the
        instant of its largest bending moment).

    Returns
    -------
    matplotlib.figure.Figure or None
        Three axes against the station along the link (m from its centre towards its
        top end): kN, kN, kN·m; ``None`` without link loads.
    """
    shown = {name: link["at_max_bending"] for name, link in links.items()
             if link.get("at_max_bending")}
    if not shown:
        return None
    figure, axes = panels(3, "Loads along the links, each at its worst instant", height=2.0)
    colours = colormaps["tab10"]
    for index, (name, at) in enumerate(shown.items()):
        stations = np.asarray(at["stations"])
        style: dict[str, Any] = {"color": colours(index % 10), "lw": 1.4,
                                 "ls": "-" if name.startswith("A") else "--",
                 "label": f"{name} (t = {at['time']:.3g} s)"}
        for axis, key in zip(axes, ("axial_force", "shear_force", "bending_moment"),
                             strict=True):
            axis.plot(stations, np.asarray(at[key]) / 1e3, **style)
    for axis, label in zip(axes, ("axial N (kN, tension +)", "shear V (kN)",
                                  "bending M (kN·m)"), strict=True):
        axis.set_ylabel(label)
        axis.axhline(0.0, color="#888", lw=0.8)
        axis.axvline(0.0, color="#bbb", lw=0.8, ls=":")
    axes[-1].set_xlabel("station along the link (m from its centre; cross pin at 0)")
    axes[0].legend(loc="best", fontsize="small", ncol=2)
    fit_panels(figure, axes)
    return figure
