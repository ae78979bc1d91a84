"""Plots of results. Functions return matplotlib figures; saving is separate.

Figures are :class:`matplotlib.figure.Figure` objects on an Agg canvas of their own, not
pyplot figures: drawing them needs no display, and importing bondlift never changes the
pyplot backend of the program that imports it.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from bondlift.io.files import atomic_write
from bondlift.numerics.result import Result

DPI = 120


def new_figure(width: float, height: float, **kwargs) -> Figure:
    """An empty figure of ``width`` x ``height`` inches on its own Agg canvas.

    Parameters
    ----------
    width, height
        Size of the figure (inches).
    """
    figure = Figure(figsize=(width, height), **kwargs)
    FigureCanvasAgg(figure)
    return figure


def plot_result(result: Result, columns: Sequence[str], title: str | None = None) -> Figure:
    """One panel per column against time.

    Parameters
    ----------
    result
        A simulation result.
    columns
        Names to plot (efforts, flows, states, signals).
    title
        Figure title (default: the model name).

    Returns
    -------
    matplotlib.figure.Figure
    """
    count = max(len(columns), 1)
    figure = new_figure(7, 1.9 * count + 0.8)
    axes = figure.subplots(count, 1, sharex=True, squeeze=False)
    for axis, name in zip(axes[:, 0], columns, strict=False):
        axis.plot(result.time, result[name], lw=1.4)
        axis.set_ylabel(name)
        axis.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    figure.suptitle(title or result.model.system.name)
    figure.tight_layout()
    return figure


def save_figure(figure: Figure, stem: str | Path,
                formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Save ``figure`` as ``stem.png`` and ``stem.svg`` (atomically).

    Parameters
    ----------
    figure
        The figure to save.
    stem
        Path without extension; each format adds its own.
    formats
        File formats, as matplotlib names them (``png``, ``svg``, ...).

    Returns
    -------
    list of Path
        The files, in the order of ``formats``.
    """
    paths = []
    for extension in formats:
        path = Path(f"{stem}.{extension}")
        with atomic_write(path, "wb") as handle:
            figure.savefig(handle, format=extension, dpi=DPI)
        paths.append(path)
    _release(figure)
    return paths


def _release(figure: Figure) -> None:
    # a figure made with pyplot (e.g. by a caller) stays registered until closed; ours
    # are not registered, and without pyplot imported there are no pyplot figures
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:
        pyplot.close(figure)
