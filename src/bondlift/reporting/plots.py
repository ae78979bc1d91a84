"""Plots of results. Functions return matplotlib figures; saving is separate.

Figures are :class:`matplotlib.figure.Figure` objects on an Agg canvas of their own, not
pyplot figures: drawing them needs no display, and importing bondlift never changes the
pyplot backend of the program that imports it.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from bondlift.io.files import atomic_write
from bondlift.numerics.result import Result

DPI = 120
PNG_COMPRESSION = 3  # zlib level: a third less time than Pillow's 6, files ~10 % larger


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
    if isinstance(figure.get_layout_engine(), PlaceHolderLayoutEngine):
        # tight_layout() has run and left a placeholder engine behind, for which savefig
        # draws the whole figure once more before each file, changing nothing (same PNG
        # bytes): a third of the time a figure takes to save
        figure.set_layout_engine(None)
    paths = []
    for extension in formats:
        path = Path(f"{stem}.{extension}")
        options: dict[str, Any] = {"pil_kwargs": {"compress_level": PNG_COMPRESSION}} \
            if extension == "png" else {}
        with atomic_write(path, "wb") as handle:
            figure.savefig(handle, format=extension, dpi=DPI, **options)
        paths.append(path)
    _release(figure)
    return paths


def _release(figure: Figure) -> None:
    # a figure made with pyplot (e.g. by a caller) stays registered until closed; ours
    # are not registered, and without pyplot imported there are no pyplot figures
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:
        pyplot.close(figure)


FigureMakers = Mapping[str, Callable[[], "Figure | None"]]
MAX_FIGURE_PROCESSES = 4  # processes drawing the figures of one run at the most


def figure_processes() -> int:
    """How many processes draw a run's figures: one per processor this process may use.

    At most :data:`MAX_FIGURE_PROCESSES`; 1 (this process alone) where processes cannot
    be forked. ``BONDLIFT_FIGURE_PROCESSES`` overrides it (1 draws in this process only).
    """
    given = os.environ.get("BONDLIFT_FIGURE_PROCESSES", "").strip()
    if given.isdigit() and int(given) >= 1:
        return min(int(given), MAX_FIGURE_PROCESSES)
    if sys.platform != "linux" or "fork" not in multiprocessing.get_all_start_methods() \
            or multiprocessing.current_process().daemon:  # a pool's worker has no children
        return 1
    return max(1, min(len(os.sched_getaffinity(0)), MAX_FIGURE_PROCESSES))


def save_figures(makers: FigureMakers, folder: str | Path, *,
                 formats: Sequence[str] = ("png", "svg"),
                 processes: int | None = None,
                 meanwhile: Callable[[], object] | None = None) -> dict[str, list[Path]]:
    """Make and save every figure of ``makers``, drawn by several processes at once.

    A figure takes 0.1-0.5 s to lay out and render, nearly all of it in matplotlib's
    Python code, so the figures of a run are shared among forked processes (each takes
    the next figure not yet taken) rather than drawn one after another. The files are
    the same as :func:`save_figure` of each figure in turn writes; a process that fails
    leaves its figures to this one, which draws them itself.

    Parameters
    ----------
    makers
        Name -> a function of no arguments returning the figure, or ``None`` where the
        figure does not apply.
    folder
        Folder of the files, ``<folder>/<name>.<format>``.
    formats
        File formats, as for :func:`save_figure`.
    processes
        Processes drawing, this one included; default :func:`figure_processes`.
    meanwhile
        Other work for this process (e.g. the animation), done while the helpers start
        on the figures; this process then joins them. Alone, it is done first.

    Returns
    -------
    dict
        Name -> its files (in the order of ``formats``), for the figures that apply, in
        the order of ``makers``.
    """
    names = list(makers)
    count = min(processes or figure_processes(), len(names))
    folder = Path(folder)
    if count <= 1:
        if meanwhile is not None:
            meanwhile()
        return _save_in_turn(makers, names, folder, formats)
    context = multiprocessing.get_context("fork")
    taken = context.Value("i", 0)  # index of the next figure nobody has taken yet
    done = context.SimpleQueue()  # (name, made) from the helpers
    helpers = [context.Process(target=_helper, args=(makers, names, folder, formats, taken,
                                                     done), daemon=True)
               for _ in range(count - 1)]
    started = []
    for helper in helpers:
        try:
            helper.start()
        except (OSError, AssertionError):  # no process to be had: draw the rest here
            break
        started.append(helper)
    try:
        if meanwhile is not None:
            meanwhile()
        made = _draw_taken(makers, names, folder, formats, taken, None)
    finally:  # the helpers finish what they took, also when this process failed
        for helper in started:
            helper.join()
    while not done.empty():
        name, applies = done.get()
        made[name] = applies
    missing = [name for name in names if name not in made]  # a helper failed: draw here
    written = _save_in_turn(makers, missing, folder, formats)
    return {name: written[name] if name in written else
            [folder / f"{name}.{extension}" for extension in formats]
            for name in names if made.get(name) or name in written}


def _helper(makers: FigureMakers, names: list[str], folder: Path, formats: Sequence[str],
            taken, done) -> None:
    # a forked helper leaves at once, without the parent's atexit handlers and without
    # flushing (or printing to) streams whose locks a thread of the parent may have held
    # when it was forked; the parent draws whatever it did not report
    code = 1
    try:
        _draw_taken(makers, names, folder, formats, taken, done)
        code = 0
    finally:
        os._exit(code)


def _draw_taken(makers: FigureMakers, names: list[str], folder: Path,
                formats: Sequence[str], taken, done) -> dict[str, bool]:
    # draw the next figure nobody has taken until none is left; a helper reports each
    made: dict[str, bool] = {}
    while True:
        with taken.get_lock():
            index = taken.value
            taken.value += 1
        if index >= len(names):
            return made
        name = names[index]
        figure = makers[name]()
        if figure is not None:
            save_figure(figure, folder / name, formats)
        made[name] = figure is not None
        if done is not None:
            done.put((name, made[name]))


def _save_in_turn(makers: FigureMakers, names: list[str], folder: Path,
                  formats: Sequence[str]) -> dict[str, list[Path]]:
    written = {}
    for name in names:
        figure = makers[name]()
        if figure is not None:
            written[name] = save_figure(figure, folder / name, formats)
    return written
