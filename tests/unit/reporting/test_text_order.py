"""A figure's pixels do not depend on what its process drew before, nor on being forked.

Reference: the same figures drawn in turn by this process. The renderer keeps text
measures across figures (:mod:`bondlift.reporting.plots`) and the figure workers fork
with them; what is kept must never change what is drawn. (Keeping each string's shaped
glyphs too did: a forked worker drew some tick labels a pixel apart, in about one run
out of three; the rounds below make that show.)
"""

from __future__ import annotations

import numpy as np

from bondlift.reporting.plots import new_figure, save_figures


def figure(slope: float, title: str):
    fig = new_figure(3, 2)
    axis = fig.subplots()
    axis.plot(np.linspace(0, 1, 50), slope * np.linspace(0, 1, 50))
    axis.set_title(title)
    axis.set_xlabel("time (s)")
    return fig


def makers() -> dict:
    return {f"f{index}": (lambda s=slope, t=title: figure(s, t))
            for index, (slope, title) in enumerate([(1.0, "slope 1 (N m)"),
                                                     (2.5, "slope 2.5"), (0.25, "tiny"),
                                                     (3.0, "slope 3 (N m)")])}


def test_figures_drawn_by_forked_workers_are_those_drawn_in_turn(tmp_path):
    from PIL import Image

    serial = save_figures(makers(), tmp_path / "serial", formats=("png",), processes=1)
    for round_ in range(4):
        shared = save_figures(makers(), tmp_path / f"shared{round_}", formats=("png",),
                              processes=2)
        for name, paths in serial.items():
            expected = np.asarray(Image.open(paths[0]))
            drawn = np.asarray(Image.open(shared[name][0]))
            assert np.count_nonzero(np.any(expected != drawn, axis=-1)) == 0, \
                (round_, name)
