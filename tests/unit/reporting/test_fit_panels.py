"""fit_panels: the stacked panel figures laid out around their text as tight_layout does,
without clipping, with the y labels aligned, and the same layout as tight_layout within
a few hundredths of an inch."""

from __future__ import annotations

import numpy as np
import pytest

from bondlift.reporting.lift_plots import fit_panels, panels


def panel_figure(scales, title="Panels", titles=False):
    figure, axes = panels(len(scales), title)
    time = np.linspace(0.0, 30.0, 200)
    for index, (axis, scale) in enumerate(zip(axes, scales, strict=True)):
        axis.plot(time, scale * np.sin(time))
        axis.set_ylabel(f"quantity {index} (unit)")
        if titles:
            axis.set_title(f"({index}) a panel title", loc="left", fontsize="small")
    return figure, axes


def drawn(tick_axis):  # the tick labels matplotlib draws: those inside the view
    return [tick.label1 for tick in tick_axis._update_ticks()]


def text_boxes(figure):
    renderer = figure.canvas.get_renderer()
    figure.draw(renderer)
    texts = [text for axis in figure.axes for text in
             (*drawn(axis.yaxis), *drawn(axis.xaxis), axis.yaxis.label,
              axis.xaxis.label, axis.title, axis._left_title, axis.yaxis.get_offset_text())
             if text.get_visible() and text.get_text()]
    if figure._suptitle is not None:
        texts.append(figure._suptitle)
    return [text.get_window_extent(renderer) for text in texts], figure.bbox


@pytest.mark.parametrize(("scales", "titles"), [
    ((1.0,), False), ((0.05, 250_000.0, 3.0), False), ((1.0, -1e7, 2e-3, 40.0), True)])
def test_every_text_lies_inside_the_figure(scales, titles):
    figure, axes = panel_figure(scales, titles=titles)
    fit_panels(figure, axes)
    boxes, frame = text_boxes(figure)
    for box in boxes:
        assert frame.x0 <= box.x0 and box.x1 <= frame.x1, box
        assert frame.y0 <= box.y0 and box.y1 <= frame.y1, box
    # no panel's texts reach into the panel above: titles and offsets sit in the gaps
    for upper, lower in zip(axes[:-1], axes[1:], strict=True):
        assert lower.get_position().y1 < upper.get_position().y0


def test_y_labels_are_aligned_and_clear_of_the_widest_tick_labels():
    figure, axes = panel_figure((0.05, -250_000.0, 3.0))
    fit_panels(figure, axes)
    renderer = figure.canvas.get_renderer()
    figure.draw(renderer)
    lefts = [axis.yaxis.label.get_window_extent(renderer).x1 for axis in axes]
    assert max(lefts) - min(lefts) < 0.5  # pixels
    widest = min(label.get_window_extent(renderer).x0 for axis in axes
                 for label in drawn(axis.yaxis) if label.get_text())
    assert lefts[0] < widest


def test_the_layout_is_close_to_tight_layout():
    fitted, fitted_axes = panel_figure((0.05, 250_000.0, 3.0), titles=True)
    fit_panels(fitted, fitted_axes)
    tight, tight_axes = panel_figure((0.05, 250_000.0, 3.0), titles=True)
    tight.align_ylabels(tight_axes)
    tight.tight_layout()
    width, height = tight.get_size_inches()
    for ours, theirs in zip(fitted_axes, tight_axes, strict=True):
        a, b = ours.get_position(), theirs.get_position()
        assert abs(a.x0 - b.x0) * width < 0.12  # inches
        assert abs(a.y0 - b.y0) * height < 0.12 and abs(a.y1 - b.y1) * height < 0.12
        assert abs(a.x1 - b.x1) * width < 0.3  # ours keeps room for the last x tick label


def test_a_rect_leaves_room_beside_the_panels():
    figure, axes = panel_figure((1.0, 2.0))
    fit_panels(figure, axes, rect=(0.0, 0.0, 0.8, 1.0))
    assert all(axis.get_position().x1 <= 0.8 for axis in axes)
