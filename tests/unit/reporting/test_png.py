"""render_figure's PNG: the pixels savefig writes, without the alpha channel of an opaque
figure, readable by an independent decoder (Pillow)."""

from __future__ import annotations

import io

import numpy as np
from PIL import Image

from bondlift.reporting.plots import DPI, new_figure, render_figure


def labelled_figure(**kwargs):
    figure = new_figure(3.2, 2.4, **kwargs)
    axis = figure.subplots()
    time = np.linspace(0.0, 3.0, 400)
    axis.plot(time, np.sin(7 * time), lw=1.4, label="sin 7t")
    axis.axhline(0.5, ls=":", color="tab:red", label="limit")
    axis.set_xlabel("time (s)")
    axis.set_ylabel("accel. (m/s²)")
    axis.set_title("a title")
    axis.legend(loc="lower left", fontsize="x-small")
    figure.tight_layout()
    return figure


def savefig_pixels(figure) -> np.ndarray:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=DPI)
    return np.asarray(Image.open(buffer))


def test_an_opaque_figure_is_written_with_the_pixels_of_savefig_without_alpha():
    png = render_figure(labelled_figure(), ("png",))["png"]
    image = Image.open(io.BytesIO(png))
    expected = savefig_pixels(labelled_figure())
    assert (expected[..., 3] == 255).all()
    assert image.mode == "RGB"
    assert np.array_equal(np.asarray(image), expected[..., :3])
    assert all(abs(resolution - DPI) < 0.02 for resolution in image.info["dpi"])


def test_a_transparent_figure_keeps_its_alpha_channel():
    png = render_figure(labelled_figure(facecolor="none"), ("png",))["png"]
    image = Image.open(io.BytesIO(png))
    expected = savefig_pixels(labelled_figure(facecolor="none"))
    assert image.mode == "RGBA"
    assert np.array_equal(np.asarray(image), expected)


def test_a_figure_at_another_resolution_is_written_by_savefig_at_120_dpi():
    figure = labelled_figure(dpi=72)
    png = render_figure(figure, ("png",))["png"]
    image = Image.open(io.BytesIO(png))
    assert image.size == (round(3.2 * DPI), round(2.4 * DPI))


def test_svg_and_png_both_rendered():
    rendered = render_figure(labelled_figure(), ("png", "svg"))
    assert rendered["png"].startswith(b"\x89PNG\r\n\x1a\n")
    assert b"<svg" in rendered["svg"][:1000]


def test_text_measured_once_per_process_is_drawn_as_by_matplotlibs_own_canvas():
    # new_figure's canvas keeps text measures and font heights across figures; the same
    # figure on matplotlib's plain Agg canvas (measuring everything itself) is the reference
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    def texts(figure):
        axis = figure.subplots()
        axis.plot([0.0, 1.0], [0.0, 1e4])
        axis.set_ylabel("rotated label (m/s²)")
        axis.set_title("bold title", fontweight="bold", fontsize="large")
        axis.text(0.1, 0.5, "two\nlines, small", fontsize="x-small")
        axis.text(0.5, 0.2, r"math $\omega^2 = k/m$", rotation=30)
        axis.legend(["a line"], loc="upper left", fontsize="x-small")
        figure.tight_layout()
        return figure

    for _ in range(2):  # the second time from what the first kept
        ours = texts(new_figure(3.0, 2.5))
        ours.canvas.draw()
        plain = Figure(figsize=(3.0, 2.5), dpi=DPI)
        FigureCanvasAgg(plain)  # laid out and drawn by matplotlib's renderer alone
        theirs = texts(plain)
        theirs.canvas.draw()
        assert np.array_equal(np.asarray(ours.canvas.buffer_rgba()),
                              np.asarray(theirs.canvas.buffer_rgba()))
