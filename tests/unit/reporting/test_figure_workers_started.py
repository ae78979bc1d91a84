"""FigureWorkers forked before their figures are known (:meth:`FigureWorkers.started`).

Reference: the same figures drawn by this process in turn (``processes=1``): the PNG
files must be byte-identical, whichever process drew them.
"""

from __future__ import annotations

import functools

import numpy as np
import pytest

from bondlift.reporting.figure_workers import FigureWorkers
from bondlift.reporting.plots import new_figure


def line_figure(slope: float):
    figure = new_figure(3, 2)
    axis = figure.subplots()
    axis.plot(np.linspace(0, 1, 50), slope * np.linspace(0, 1, 50))
    axis.set_title(f"slope {slope:g}")
    return figure


def late_drawings(data: dict) -> dict:
    return {"late": functools.partial(line_figure, data["slope"])}


def early_drawings() -> dict:
    return {"early": functools.partial(line_figure, 1.0)}


def draw(folder, processes: int) -> dict:
    with FigureWorkers.started(processes=processes) as workers:
        workers.plan(early_drawings(), folder, late_names=["late"], late=late_drawings)
        workers.submit({"slope": 3.0})
        return workers.finish()


@pytest.mark.parametrize("processes", [2, 3])
def test_planned_workers_draw_what_this_process_draws(tmp_path, processes):
    files = draw(tmp_path / "shared", processes)
    serial = draw(tmp_path / "serial", 1)
    assert list(files) == ["early", "late"]
    for name in files:
        assert files[name][0].read_bytes() == serial[name][0].read_bytes()


def test_workers_never_planned_leave_and_write_nothing(tmp_path):
    with FigureWorkers.started(processes=2) as workers:
        pass
    assert workers._pid is None
    assert not list(tmp_path.iterdir())


def test_workers_stop_when_the_command_fails_before_planning(tmp_path):
    with pytest.raises(RuntimeError, match="bad lift"), \
            FigureWorkers.started(processes=2) as workers:
        raise RuntimeError("bad lift")
    assert workers._pid is None


def test_drawings_that_cannot_be_pickled_are_drawn_here(tmp_path):
    with FigureWorkers.started(processes=2) as workers:
        workers.plan({"early": lambda: line_figure(1.0)}, tmp_path, late_names=["late"],
                     late=lambda data: {"late": lambda: line_figure(data)})
        workers.submit(2.0)
        files = workers.finish()
    assert list(files) == ["early", "late"]
    assert all(paths[0].stat().st_size > 1000 for paths in files.values())


def test_planning_twice_is_refused(tmp_path):
    with FigureWorkers.started(processes=1) as workers:
        workers.plan(early_drawings(), tmp_path)
        with pytest.raises(RuntimeError, match="already"):
            workers.plan(early_drawings(), tmp_path)
        workers.submit(None)
        workers.finish()
