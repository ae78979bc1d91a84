"""Animated GIF of a scissor lift moving through a simulated run.

The mechanism is redrawn from the closed-form geometry (paper notes s.2) at the simulated
``link_angle``: fixed pin at (0, 0), slider at x = s = L cos(theta), links of stage i
A_i from (0, (i-1) h) to (s, i h) and B_i from (s, (i-1) h) to (0, i h) with
h = L sin(theta), cross pins at (s/2, (i-1/2) h), platform at H = n h on a pin at x = 0 and
a roller at x = s.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, cast

import numpy as np
from matplotlib.animation import PillowWriter
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.patches import Rectangle
from PIL import Image, ImageDraw, ImageFont  # a matplotlib dependency

from bondlift.io.files import FILE_MODE
from bondlift.reporting.plots import new_figure

Series = Mapping[str, np.ndarray]

LINK_A = "tab:blue"
LINK_B = "tab:orange"
STEEL = "0.2"


def frame_indices(count: int, max_frames: int) -> np.ndarray:
    """``min(max_frames, count)`` distinct sample indices spread evenly from first to last.

    Parameters
    ----------
    count
        Number of samples of the series, at least 1.
    max_frames
        Most frames to draw, at least 1.
    """
    if count < 1:
        raise ValueError("the series is empty")
    if max_frames < 1:
        raise ValueError(f"max_frames must be at least 1, got {max_frames}")
    frames = min(max_frames, count)
    if frames == 1:
        return np.zeros(1, dtype=int)
    # the step (count-1)/(frames-1) is >= 1, so rounding keeps the indices distinct
    return np.rint(np.linspace(0, count - 1, frames)).astype(int)


def mechanism_segments(theta: float, stages: int, length: float) -> dict[str, np.ndarray]:
    """Points of the lift at link angle ``theta`` (rad).

    Parameters
    ----------
    theta
        Link angle to the horizontal (rad).
    stages
        Number of scissor stages.
    length
        Pin-to-pin link length L (m).

    Returns
    -------
    dict
        ``"A"``, ``"B"``: arrays (stages, 2, 2) of link end points; ``"cross"``: (stages, 2)
        cross-pin positions; ``"knees"``: (2 (stages-1), 2) inter-stage joints;
        ``"s"``, ``"h"``, ``"H"``: slider position, stage height, platform height (m).
    """
    s, h = length * np.cos(theta), length * np.sin(theta)
    levels = np.arange(stages + 1) * h
    a = np.array([[[0.0, levels[i]], [s, levels[i + 1]]] for i in range(stages)])
    b = np.array([[[s, levels[i]], [0.0, levels[i + 1]]] for i in range(stages)])
    cross = np.array([[s / 2, (i + 0.5) * h] for i in range(stages)])
    knees = np.array([[x, levels[i]] for i in range(1, stages) for x in (0.0, s)])
    return {"A": a, "B": b, "cross": cross, "knees": knees.reshape(-1, 2), "s": s, "h": h,
            "H": stages * h}


def animate_lift(series: Series, stages: int, length: float, path: str | Path,
                 fps: int = 15, max_frames: int = 120, dpi: int = 80) -> Path:
    """Write an animated GIF of the lift at frames subsampled from ``series``.

    Parameters
    ----------
    series
        Columns ``time`` (s) and ``link_angle`` (rad); ``platform_height`` (m, for the
        label; the drawn height is n L sin(theta)) and ``reference_height`` (m) are used
        when present.
    stages, length
        Number of stages n and link length L (m).
    path
        Output ``.gif``; written to a temporary file in the same directory and renamed
        onto ``path`` only when complete.
    fps
        Frames per second of the GIF.
    max_frames
        At most this many frames (the GIF has ``min(max_frames, len(series))`` frames).
    dpi
        Resolution of the frames (the figure is 5.6 x 6.4 in).

    Returns
    -------
    Path
        ``path``.
    """
    if stages < 1 or not length > 0:
        raise ValueError(f"need stages >= 1 and length > 0, got {stages}, {length}")
    time = np.asarray(series["time"], dtype=float)
    theta = np.asarray(series["link_angle"], dtype=float)
    if time.shape != theta.shape:
        raise ValueError("time and link_angle differ in length")
    height = np.asarray(series.get("platform_height", stages * length * np.sin(theta)),
                        dtype=float)
    reference = series.get("reference_height")
    reference = None if reference is None else np.asarray(reference, dtype=float)
    indices = frame_indices(len(time), max_frames)

    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure = _Frame(stages, length, time, theta[indices], height, reference, dpi)
    temporary = None
    try:
        descriptor, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".gif",
                                                 dir=target.parent)
        os.close(descriptor)
        os.chmod(temporary, FILE_MODE)  # mkstemp makes it owner-only
        writer = _BlitPillowWriter(fps=fps)
        writer.caption = figure.caption
        with writer.saving(figure.figure, temporary, dpi):
            figure.draw_background()
            for angle, index in zip(theta[indices], indices, strict=True):
                figure.update(float(angle), int(index))
                writer.grab_frame()
        os.replace(temporary, target)
    except BaseException:
        if temporary is not None:
            Path(temporary).unlink(missing_ok=True)
        raise
    return target


class _BlitPillowWriter(PillowWriter):
    """PillowWriter that takes the canvas as drawn (by blitting) instead of re-saving the
    whole figure, and maps every frame onto the palette of the first one.

    Redrawing only the moving artists over a cached background, and one shared palette
    instead of a per-frame adaptive one, make a 120-frame GIF several times faster. The
    line of numbers above the mechanism is written on each frame by ``caption`` (Pillow
    renders a line of text in a fraction of the time matplotlib takes, which was half
    of all the GIF's time).
    """

    _palette: Image.Image | None = None
    caption: Callable[[Image.Image], None] | None = None

    def grab_frame(self, **savefig_kwargs) -> None:
        if savefig_kwargs:
            raise TypeError("savefig keywords do not apply to blitted frames")
        canvas = cast(FigureCanvasAgg, self.fig.canvas)  # figures here have their own Agg
        pixels = np.asarray(canvas.buffer_rgba())[..., :3]
        frame = Image.fromarray(np.ascontiguousarray(pixels), "RGB")
        if self.caption is not None:
            self.caption(frame)
        if self._palette is None:
            self._palette = frame.quantize(colors=96, method=Image.Quantize.MEDIANCUT,
                                           dither=Image.Dither.NONE)
            self._frames.append(self._palette)  # type: ignore[attr-defined]  # made in setup()
        else:
            self._frames.append(frame.quantize(  # type: ignore[attr-defined]  # from setup()
                palette=self._palette,
                                               dither=Image.Dither.NONE))


CAPTION_TOP = 0.065
"""Top of the line of numbers above the mechanism, a fraction of the frame's height."""
CAPTION_POINTS = 8.3  # matplotlib's "small" of its 10 pt default


def _caption_font(dpi: int) -> ImageFont.FreeTypeFont | ImageFont.ImageFont:
    # matplotlib's monospace font (DejaVu Sans Mono, shipped with it) at the frame's scale
    from matplotlib import font_manager

    path = font_manager.findfont(font_manager.FontProperties(family="monospace"))
    try:
        return ImageFont.truetype(path, size=max(round(CAPTION_POINTS * dpi / 72), 6))
    except OSError:  # not a font Pillow reads: its own
        return ImageFont.load_default()


class _Frame:
    """The figure and its artists; :meth:`update` moves them to one sample."""

    def __init__(self, stages: int, length: float, time: np.ndarray, angles: np.ndarray,
                 height: np.ndarray, reference: np.ndarray | None, dpi: int) -> None:
        self.stages, self.length = stages, length
        self.time, self.height = time, height
        L = length
        s_max = float(np.nanmax(L * np.cos(angles)))
        h_max = float(np.nanmax(stages * L * np.sin(angles)))
        block = 0.06 * L  # half size of the slider block and the pins' scale

        self.figure = new_figure(5.6, 6.4, dpi=dpi, facecolor="white")
        grid = self.figure.add_gridspec(2, 1, height_ratios=(4.2, 1.0), hspace=0.32,
                                        left=0.13, right=0.97, top=0.9, bottom=0.09)
        ax = self.figure.add_subplot(grid[0])
        self.axis = ax
        ax.set_aspect("equal", adjustable="box")
        ax.set_xlim(-0.35 * L, s_max + 0.35 * L)
        ax.set_ylim(-2.5 * block, h_max + 0.12 * L + 0.05 * h_max)
        ax.set_xlabel("x (m)")
        ax.set_ylabel("z (m)")
        ax.grid(True, alpha=0.25)
        self.figure.suptitle(f"Scissor lift, {stages} stage{'s' if stages > 1 else ''}, "
                             f"L = {L:g} m", fontsize="medium", y=0.985)

        ground = -block
        ax.axhline(ground, color=STEEL, lw=2.0)
        ax.fill_between([-0.5 * L, s_max + 0.5 * L], ground - 0.6 * block, ground,
                        color="0.85", lw=0)
        ax.plot([0.0], [0.0], marker="^", ms=13, color=STEEL, ls="none", zorder=4)
        self.slider = Rectangle((0.0, ground), 2 * block, 2 * block, facecolor="0.55",
                                edgecolor=STEEL, lw=1.2, zorder=3)
        ax.add_patch(self.slider)
        self.links_a = [ax.plot([], [], color=LINK_A, lw=3.0, solid_capstyle="round")[0]
                        for _ in range(stages)]
        self.links_b = [ax.plot([], [], color=LINK_B, lw=3.0, solid_capstyle="round")[0]
                        for _ in range(stages)]
        pin_style: dict[str, Any] = {"ls": "none", "marker": "o", "ms": 6, "mfc": "white",
                                     "mec": STEEL, "mew": 1.5, "zorder": 5}
        self.pins = ax.plot([], [], **pin_style)[0]
        self.cross = ax.plot([], [], **{**pin_style, "ms": 7, "mfc": "gold"})[0]
        self.platform_length = s_max + 0.3 * L
        self.platform = Rectangle((-0.15 * L, 0.0), self.platform_length, 0.6 * block,
                                  facecolor="tab:green", edgecolor=STEEL, lw=1.2, zorder=4)
        ax.add_patch(self.platform)
        self.top_pin = ax.plot([], [], **pin_style)[0]
        self.roller = ax.plot([], [], ls="none", marker="o", ms=9, mfc="0.4", mec=STEEL,
                              zorder=5)[0]
        self.label = ""  # written on each frame by caption(), the numbers of the frame
        self._font = _caption_font(dpi)
        self.block = block

        strip = self.figure.add_subplot(grid[1])
        strip.plot(time, height, color="tab:green", lw=1.3, label="H")
        if reference is not None and np.any(np.isfinite(reference)):
            strip.plot(time, reference, color="0.35", lw=1.0, ls="--", label="reference")
        strip.set_xlim(time[0], time[-1] if time[-1] > time[0] else time[0] + 1.0)
        strip.set_xlabel("time (s)")
        strip.set_ylabel("H (m)")
        strip.grid(True, alpha=0.3)
        strip.margins(x=0.0, y=0.15)
        self.cursor = strip.axvline(time[0], color="tab:red", lw=1.2)
        self.marker = strip.plot([], [], "o", color="tab:red", ms=5)[0]
        self.moving = [*self.links_a, *self.links_b, self.slider, self.pins, self.cross,
                       self.platform, self.top_pin, self.roller, self.cursor, self.marker]
        for artist in self.moving:
            artist.set_animated(True)  # left out of the background, drawn per frame
        self._background = None

    def draw_background(self) -> None:
        """Draw and cache everything that does not move (axes, ticks, ground, curves)."""
        canvas = cast(FigureCanvasAgg, self.figure.canvas)  # its own Agg (new_figure)
        canvas.draw()
        self._background = canvas.copy_from_bbox(self.figure.bbox)

    def caption(self, frame: Image.Image) -> None:
        """Write the numbers of the current frame centred above the mechanism.

        Parameters
        ----------
        frame
            The frame as drawn (RGB), written on in place.
        """
        width, height = frame.size
        ImageDraw.Draw(frame).text((width / 2, CAPTION_TOP * height), self.label,
                                   fill=(0, 0, 0), font=self._font, anchor="mt")

    def update(self, theta: float, index: int) -> None:
        points = mechanism_segments(theta, self.stages, self.length)
        s, top = float(points["s"]), float(points["H"])
        for line, (start, end) in zip(self.links_a, points["A"], strict=True):
            line.set_data([start[0], end[0]], [start[1], end[1]])
        for line, (start, end) in zip(self.links_b, points["B"], strict=True):
            line.set_data([start[0], end[0]], [start[1], end[1]])
        joints = np.vstack([[[0.0, 0.0], [s, 0.0]], points["knees"]])
        self.pins.set_data(joints[:, 0], joints[:, 1])
        self.cross.set_data(points["cross"][:, 0], points["cross"][:, 1])
        self.slider.set_x(s - self.block)
        self.platform.set_y(top)
        self.top_pin.set_data([0.0], [top])
        self.roller.set_data([s], [top])
        t, height = self.time[index], self.height[index]
        self.label = (f"t = {t:.3f} s   H = {height:.4f} m   s = {s:.4f} m   "
                      f"θ = {np.degrees(theta):.2f}°")
        self.cursor.set_xdata([t, t])
        self.marker.set_data([t], [height])
        if self._background is None:
            self.draw_background()
        cast(FigureCanvasAgg, self.figure.canvas).restore_region(self._background)
        for artist in self.moving:
            self.figure.draw_artist(artist)
