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


def pixels(figure) -> np.ndarray:
    figure.canvas.draw()
    return np.asarray(figure.canvas.buffer_rgba()).copy()


def matplotlib_placed(figure, axes):
    # undo what fit_panels fixed: ticks made, located and formatted, x labels and titles
    # placed by matplotlib itself at the draw, as without fit_panels' shortcuts
    from matplotlib.ticker import AutoLocator, ScalarFormatter
    from matplotlib.transforms import IdentityTransform, blended_transform_factory

    for axis in axes:
        for inner in (axis, *axis.child_axes):
            for tick_axis in (inner.xaxis, inner.yaxis):
                tick_axis.set_major_locator(AutoLocator())
                tick_axis.set_major_formatter(ScalarFormatter())
                tick_axis.reset_ticks()  # ticks made afresh by matplotlib, not copies
            inner._autotitlepos = True
        axis.xaxis.label.set_transform(blended_transform_factory(axis.transAxes,
                                                                 IdentityTransform()))
        axis.xaxis._autolabelpos = True
    return figure


@pytest.mark.parametrize(("scales", "titles"), [
    ((1.0,), True), ((0.05, 250_000.0, 3.0), False), ((1.0, 5000.0, 2e-3, 40.0), True)])
def test_what_fit_panels_fixes_is_drawn_as_matplotlib_places_it(scales, titles):
    figure, axes = panel_figure(scales, titles=titles)
    # an inset with an offset text and a panel whose y axis has an offset
    inset = axes[0].inset_axes((0.5, 0.5, 0.4, 0.35))
    inset.plot([0.0, 1.0], [1000.0, 1000.001])
    axes[-1].plot([0.0, 30.0], [1e4, 1e4 + 0.01]) if len(axes) > 1 else None
    fit_panels(figure, axes)
    if titles and len(axes) > 1:  # titles clear of offsets and insets are left in place
        assert not axes[1]._autotitlepos and axes[0]._autotitlepos
    copied = sum(len(axis.yaxis.majorTicks) for axis in axes)
    fixed = pixels(figure)
    assert sum(len(axis.yaxis.majorTicks) for axis in axes) == copied  # none made at draw
    placed = pixels(matplotlib_placed(figure, axes))
    rows = np.flatnonzero((fixed != placed).any(axis=(1, 2)))
    assert rows.size == 0, (rows.min(), rows.max(), fixed.shape)


def test_fixed_ticks_are_those_drawn_inside_the_view_with_the_same_labels():
    figure, axes = panel_figure((0.05, 250_000.0, 3.0))
    fit_panels(figure, axes)
    _, fresh = panel_figure((0.05, 250_000.0, 3.0))
    for ours, theirs in zip(axes, fresh, strict=True):  # laid out alike, ticks not fixed
        theirs.set_position(ours.get_position())
    for ours, theirs in zip(axes, fresh, strict=True):
        drawn_here = [(tick.get_loc(), tick.label1.get_text()) for tick in
                      ours.yaxis._update_ticks()]
        drawn_there = [(tick.get_loc(), tick.label1.get_text()) for tick in
                       theirs.yaxis._update_ticks()]
        assert drawn_here == drawn_there
        assert len(ours.yaxis.get_majorticklocs()) == len(drawn_here)  # none outside


def test_copied_ticks_are_ticks_of_their_own():
    figure, axes = panel_figure((3.0,))
    fit_panels(figure, axes)
    first, *others = axes[0].yaxis.get_major_ticks()
    assert others
    others[0].label1.set_fontsize(20)
    others[0].gridline.set_color("red")
    others[0].tick1line.set_markersize(9)
    assert all(tick.label1.get_fontsize() != 20 for tick in (first, *others[1:]))
    assert first.gridline.get_color() != "red"
    assert first.tick1line.get_markersize() != 9
    events = []
    first.label1.add_callback(lambda artist: events.append(artist))
    others[0].label1.pchanged()
    assert not events
