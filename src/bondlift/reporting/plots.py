"""Plots of results. Functions return matplotlib figures; saving is separate.

Figures are :class:`matplotlib.figure.Figure` objects on an Agg canvas of their own, not
pyplot figures: drawing them needs no display, and importing bondlift never changes the
pyplot backend of the program that imports it.
"""

from __future__ import annotations

import copy
import io
import struct
import sys
import zlib
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar

import matplotlib
import numpy as np
from matplotlib import rcParams
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg, RendererAgg
from matplotlib.cbook import CallbackRegistry
from matplotlib.figure import Figure
from matplotlib.font_manager import FontProperties, fontManager, get_font
from matplotlib.layout_engine import PlaceHolderLayoutEngine
from matplotlib.ticker import FixedFormatter, FixedLocator, ScalarFormatter
from PIL import Image

from bondlift.io.files import atomic_write
from bondlift.numerics.result import Result
from bondlift.reporting.figure_workers import (  # noqa: F401 - figure_processes re-exported
    MAX_FIGURE_PROCESSES,
    FigureWorkers,
    figure_processes,
)

DPI = 120
PNG_COMPRESSION = 3  # zlib level: half the time of level 6, files ~20 % larger


def new_figure(width: float, height: float, **kwargs) -> Figure:
    """An empty figure of ``width`` x ``height`` inches on its own Agg canvas.

    Parameters
    ----------
    width, height
        Size of the figure (inches).
    """
    # drawn at the resolution it is saved at: text laid out (tight_layout, fit_panels)
    # is measured once and the measures are reused when the file is rendered
    figure = Figure(figsize=(width, height), **{"dpi": DPI, **kwargs})
    _Canvas(figure)
    return figure


_FontKey = tuple  # what selects a font and its size: FontProperties' own hash fields
_KEPT_MEASURES = 50_000  # strings measured, kept at the most (a lift's figures: ~500)


def _font_key(prop: FontProperties) -> _FontKey:
    return (tuple(prop.get_family()), prop.get_slant(), prop.get_variant(), prop.get_weight(),
            prop.get_stretch(), prop.get_size_in_points(), prop.get_file(),
            prop.get_math_fontfamily())


class _Renderer(RendererAgg):
    """Agg's renderer, keeping what it measures of text for the whole process.

    matplotlib measures a string once per renderer (a figure's) and looks up its font's
    ascent, descent and line gap in the font file at every layout of every text (50 µs,
    a few thousand times in a lift's figures); here both are kept across figures, as
    computed by matplotlib. A text's glyphs are drawn with the font size set once, not
    again for every glyph. The pixels drawn are the same. (The shaped glyphs of a string
    are not kept across figures: reused in another figure they drew some tick labels
    differently, depending on which figures a process had drawn before.)
    """

    _metrics: ClassVar[dict[tuple, tuple[float, float, float]]] = {}
    _heights: ClassVar[dict[tuple, tuple]] = {}

    def get_text_width_height_descent(self, s, prop, ismath):  # noqa: D102 - matplotlib's
        if ismath is not False:
            return super().get_text_width_height_descent(s, prop, ismath)
        key = (s, _font_key(prop), self.dpi, rcParams["text.hinting"],
               rcParams["text.hinting_factor"], rcParams["text.kerning_factor"])
        measured = self._metrics.get(key)
        if measured is None:
            if len(self._metrics) >= _KEPT_MEASURES:  # a long session: start afresh
                self._metrics.clear()
            measured = self._metrics[key] = super().get_text_width_height_descent(
                s, prop, ismath)
        return measured

    def _draw_text_glyphs_and_boxes(self, gc, x, y, angle, glyphs, boxes):
        # matplotlib's loop (3.11) sets each glyph's font size again, which makes FreeType
        # run the font's hinting program for every glyph (7 % of the instructions of a
        # lift's figures, callgrind); set once per font and size in a text, the glyphs are
        # the same
        fonts: dict[int, _SizedOnce] = {}

        def sized_once(glyphs):
            for font, *rest in glyphs:
                once = fonts.get(id(font))
                if once is None:
                    once = fonts[id(font)] = _SizedOnce(font)
                yield (once, *rest)

        super()._draw_text_glyphs_and_boxes(  # matplotlib >= 3.11 (else not defined here)
            gc, x, y, angle, sized_once(glyphs), boxes)

    def _get_font_height_metrics(self, prop):
        # the hook matplotlib's Text layout asks a renderer first (backend_pdf_ps has
        # one); the same numbers as its own look-up in the font's OS/2 or hhea table
        key = (_font_key(prop), self.dpi)
        heights = self._heights.get(key)
        if heights is None:
            heights = self._heights[key] = _font_heights(prop, self.dpi)
        return heights


class _SizedOnce:
    """A font whose size is set again only when it changes (else as the font)."""

    __slots__ = ("font", "size")

    def __init__(self, font: Any) -> None:
        self.font: Any = font
        self.size: tuple[float, float] | None = None

    def set_size(self, size: float, dpi: float) -> None:  # noqa: D102 - FT2Font's
        if self.size != (size, dpi):
            self.font.set_size(size, dpi)
            self.size = (size, dpi)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.font, name)


if not hasattr(RendererAgg, "_draw_text_glyphs_and_boxes"):  # matplotlib < 3.11: its own
    del _Renderer._draw_text_glyphs_and_boxes


def _font_heights(prop: FontProperties, dpi: float) -> tuple:
    # matplotlib.text.Text._get_layout's own look-up, step for step
    font: Any = get_font(fontManager._find_fonts_by_props(prop))
    for table_name, gap_key, ascent_key, descent_key in (
            ("OS/2", "sTypoLineGap", "sTypoAscender", "sTypoDescender"),
            ("hhea", "lineGap", "ascent", "descent")):
        table = font.get_sfnt_table(table_name)
        if table is None:
            continue
        scale = 1 / font.get_sfnt_table("head")["unitsPerEm"] * \
            prop.get_size_in_points() * dpi / 72
        return table[ascent_key] * scale, -table[descent_key] * scale, table[gap_key] * scale
    return None, None, None


class _Canvas(FigureCanvasAgg):
    """The Agg canvas of :func:`new_figure`: draws with :class:`_Renderer`."""

    def get_renderer(self) -> RendererAgg:  # noqa: D102 - matplotlib's
        width, height = self.get_width_height(physical=True)
        key = width, height, self.figure.dpi
        if self._lastKey != key:
            self.renderer = _Renderer(width, height, self.figure.dpi)
            self._lastKey = key  # type: ignore[assignment]  # matplotlib's own cache key
        return self.renderer


def freeze_ticks(axes: Sequence[Axes]) -> None:
    """Fix the ticks of ``axes`` (and of their insets) to those drawn at their limits now.

    Each linear axis with a plain number formatter gets a fixed locator of the tick
    locations its locator gives inside the view, labelled as its formatter labels them
    among all of its locations (the same labels, offset and precision). What is drawn
    does not change; matplotlib then no longer makes (0.4 ms each) the ticks a locator
    gives outside the view, one or two each side of every axis, a third of all ticks,
    nor locates and formats the ticks again at every measure and draw. Call it once the
    limits are final: the ticks no longer follow them.

    Parameters
    ----------
    axes
        Axes whose data and limits are final.
    """
    pending: list[Any] = list(axes)
    while pending:
        axis = pending.pop()
        pending.extend(axis.child_axes)
        for tick_axis in (axis.xaxis, axis.yaxis):
            formatter = tick_axis.get_major_formatter()
            if tick_axis.get_scale() != "linear" or not isinstance(formatter, ScalarFormatter):
                continue
            locations = [float(location) for location in tick_axis.get_majorticklocs()]
            labels = formatter.format_ticks(locations)
            offset = formatter.get_offset()
            low, high = sorted(tick_axis.get_view_interval())
            slack = 1e-10 * (high - low)  # matplotlib's test of a tick drawn
            inside = [index for index, location in enumerate(locations)
                      if low - slack <= location <= high + slack]
            fixed = FixedFormatter([labels[index] for index in inside])
            fixed.set_offset_string(offset)
            tick_axis.set_major_locator(FixedLocator([locations[index] for index in inside]))
            tick_axis.set_major_formatter(fixed)
            _add_ticks(tick_axis, len(inside))


_TICK_ARTISTS = ("tick1line", "tick2line", "gridline", "label1", "label2")


def _add_ticks(tick_axis, count: int) -> None:
    # matplotlib makes every further tick anew from the axis' tick settings (0.4 ms,
    # five artists) and then copies the first tick's properties onto it; a copy of the
    # first tick with artists of their own (0.02 ms) is that tick, placed and labelled at
    # the draw as any other. Not where a label has a box (it would be shared)
    ticks = tick_axis.majorTicks
    template = ticks[0]
    if template.label1.get_bbox_patch() is not None or \
            template.label2.get_bbox_patch() is not None:
        return
    while len(ticks) < count:
        tick = copy.copy(template)
        tick._callbacks = CallbackRegistry(signals=["pchanged"])
        for name in _TICK_ARTISTS:
            artist = copy.copy(getattr(template, name))
            artist._callbacks = CallbackRegistry(signals=["pchanged"])
            if name.startswith("label"):  # a text's font is changed in place
                artist.set_fontproperties(artist.get_fontproperties().copy())
            setattr(tick, name, artist)
        ticks.append(tick)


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


def render_figure(figure: Figure, formats: Sequence[str] = ("png",)) -> dict[str, bytes]:
    """The bytes of ``figure`` in each format, as :func:`save_figure` writes them.

    Parameters
    ----------
    figure
        The figure to render.
    formats
        File formats, as matplotlib names them (``png``, ``svg``, ...).

    Returns
    -------
    dict
        Format -> the file's bytes, in the order of ``formats``.
    """
    if isinstance(figure.get_layout_engine(), PlaceHolderLayoutEngine):
        # tight_layout() has run and left a placeholder engine behind, for which savefig
        # draws the whole figure once more before each file, changing nothing (same PNG
        # bytes): a third of the time a figure takes to save
        figure.set_layout_engine(None)
    rendered = {}
    for extension in formats:
        png = _opaque_png(figure) if extension == "png" else None
        if png is None:
            options: dict[str, Any] = {"pil_kwargs": {"compress_level": PNG_COMPRESSION}} \
                if extension == "png" else {}
            buffer = io.BytesIO()
            figure.savefig(buffer, format=extension, dpi=DPI, **options)
            png = buffer.getvalue()
        rendered[extension] = png
    _release(figure)
    return rendered


def _opaque_png(figure: Figure) -> bytes | None:
    """The PNG of ``figure`` drawn on its Agg canvas, as RGB; ``None`` where not opaque.

    The pixels savefig writes (the same draw at the same resolution), without the
    alpha channel of a figure that has no transparent pixel, the rows unfiltered and
    deflated by zlib: a third of the time Pillow's encoder takes (it tries five filters
    on every row), files ~5 % smaller. ``None`` (savefig writes it) for a figure at
    another resolution or with transparent pixels.
    """
    if figure.dpi != DPI:
        return None
    canvas = figure.canvas
    if not isinstance(canvas, FigureCanvasAgg):
        canvas = FigureCanvasAgg(figure)
    canvas.draw()
    pixels = np.asarray(canvas.buffer_rgba())
    if pixels[..., 3].min() < 255:
        return None
    height, width = pixels.shape[:2]
    # Pillow drops the alpha bytes faster than a strided numpy copy
    rgb = Image.frombuffer("RGBA", (width, height), pixels, "raw", "RGBA", 0, 1).convert("RGB")
    rows = np.empty((height, 1 + 3 * width), dtype=np.uint8)
    rows[:, 0] = 0  # each row's filter: none
    rows[:, 1:] = np.frombuffer(rgb.tobytes(), dtype=np.uint8).reshape(height, 3 * width)
    metres = round(DPI / 0.0254)  # pixels per metre, as savefig records the resolution
    software = f"Software\0Matplotlib version{matplotlib.__version__}, https://matplotlib.org/"
    return b"".join((
        b"\x89PNG\r\n\x1a\n",
        _png_chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)),
        _png_chunk(b"pHYs", struct.pack(">IIB", metres, metres, 1)),
        _png_chunk(b"tEXt", software.encode("latin-1")),
        _png_chunk(b"IDAT", zlib.compress(rows.data, PNG_COMPRESSION)),
        _png_chunk(b"IEND", b"")))


def _png_chunk(kind: bytes, content: bytes) -> bytes:
    return struct.pack(">I", len(content)) + kind + content + \
        struct.pack(">I", zlib.crc32(kind + content))


def write_rendered(rendered: Mapping[str, bytes], stem: str | Path) -> list[Path]:
    """Write the files of :func:`render_figure` as ``stem.<format>`` (atomically).

    Parameters
    ----------
    rendered
        Format -> bytes.
    stem
        Path without extension; each format adds its own.

    Returns
    -------
    list of Path
        The files, in the order of ``rendered``.
    """
    paths = []
    for extension, content in rendered.items():
        path = Path(f"{stem}.{extension}")
        with atomic_write(path, "wb") as handle:
            handle.write(content)
        paths.append(path)
    return paths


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
    return write_rendered(render_figure(figure, formats), stem)


def _release(figure: Figure) -> None:
    # a figure made with pyplot (e.g. by a caller) stays registered until closed; ours
    # are not registered, and without pyplot imported there are no pyplot figures
    pyplot = sys.modules.get("matplotlib.pyplot")
    if pyplot is not None:
        pyplot.close(figure)


FigureMakers = Mapping[str, Callable[[], "Figure | None"]]


def save_figures(makers: FigureMakers, folder: str | Path, *,
                 formats: Sequence[str] = ("png", "svg"),
                 processes: int | None = None,
                 meanwhile: Callable[[], object] | None = None) -> dict[str, list[Path]]:
    """Make and save every figure of ``makers``, drawn by several processes at once.

    A figure takes 0.1-0.5 s to lay out and render, nearly all of it in matplotlib's
    Python code, so the figures are shared among forked processes
    (:class:`~bondlift.reporting.figure_workers.FigureWorkers`, each taking the next
    figure not yet taken) rather than drawn one after another. The files are the same as
    :func:`save_figure` of each figure in turn writes; what a process fails to draw this
    one draws itself.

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
        Processes drawing; default :func:`figure_processes` (1: this one, in turn).
    meanwhile
        Other work for this process, done while the workers draw; the files are written
        only once it succeeded. Alone, it is done first.

    Returns
    -------
    dict
        Name -> its files (in the order of ``formats``), for the figures that apply, in
        the order of ``makers``.
    """
    with FigureWorkers(makers, folder, formats=formats, processes=processes,
                       early_workers=MAX_FIGURE_PROCESSES) as workers:
        if meanwhile is not None:
            meanwhile()
        workers.submit(None)
        return workers.finish()
