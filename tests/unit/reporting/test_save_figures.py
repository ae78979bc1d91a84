"""save_figures and FigureWorkers: figures shared among forked processes, the same files as
in turn, drawn before their data come and written only once they do."""

from __future__ import annotations

import os

import numpy as np
import pytest

from bondlift.reporting.figure_workers import FigureWorkers
from bondlift.reporting.plots import figure_processes, new_figure, save_figures


def line_figure(slope: float):
    figure = new_figure(3, 2)
    axis = figure.subplots()
    axis.plot(np.linspace(0, 1, 50), slope * np.linspace(0, 1, 50))
    axis.set_title(f"slope {slope:g}")
    return figure


def makers():
    return {"a": lambda: line_figure(1.0), "none": lambda: None,
            "b": lambda: line_figure(2.0), "c": lambda: line_figure(3.0)}


@pytest.mark.parametrize("processes", [1, 2, 3])
def test_every_figure_that_applies_is_written_in_order(tmp_path, processes):
    files = save_figures(makers(), tmp_path, processes=processes)
    assert list(files) == ["a", "b", "c"]
    for name, paths in files.items():
        assert paths == [tmp_path / f"{name}.png", tmp_path / f"{name}.svg"]
        assert all(path.stat().st_size > 1000 for path in paths)
    assert not (tmp_path / "none.png").exists()


def test_png_files_are_the_same_drawn_by_helpers_or_in_turn(tmp_path):
    serial = save_figures(makers(), tmp_path / "serial", formats=("png",), processes=1)
    shared = save_figures(makers(), tmp_path / "shared", formats=("png",), processes=2)
    for name in serial:
        assert serial[name][0].read_bytes() == shared[name][0].read_bytes(), name


def test_figures_a_failed_helper_took_are_drawn_by_the_caller(tmp_path):
    parent = os.getpid()

    def only_here():
        if os.getpid() != parent:
            raise RuntimeError("a helper failing")
        return line_figure(4.0)

    files = save_figures({"x": only_here, "y": only_here, "z": only_here}, tmp_path,
                         formats=("png",), processes=3)
    assert sorted(files) == ["x", "y", "z"]
    assert all(paths[0].exists() for paths in files.values())


def test_the_environment_sets_the_number_of_processes(monkeypatch):
    monkeypatch.setenv("BONDLIFT_FIGURE_PROCESSES", "1")
    assert figure_processes() == 1
    monkeypatch.setenv("BONDLIFT_FIGURE_PROCESSES", "99")
    assert figure_processes() == 4


def _in_a_pool_worker(folder: str) -> list[str]:
    return sorted(save_figures(makers(), folder, formats=("png",)))


def test_a_pool_worker_draws_the_figures_itself(tmp_path):
    import multiprocessing

    with multiprocessing.get_context("fork").Pool(1) as pool:  # daemonic workers
        assert pool.apply(_in_a_pool_worker, (str(tmp_path),)) == ["a", "b", "c"]


@pytest.mark.parametrize("processes", [1, 2])
def test_other_work_is_done_once_beside_the_figures(tmp_path, processes):
    calls = []
    files = save_figures(makers(), tmp_path, formats=("png",), processes=processes,
                         meanwhile=lambda: calls.append(os.getpid()))
    assert calls == [os.getpid()]  # in this process, once
    assert list(files) == ["a", "b", "c"]


def test_helpers_finish_when_the_other_work_fails(tmp_path):
    def failing():
        raise RuntimeError("the animation failed")

    with pytest.raises(RuntimeError, match="animation failed"):
        save_figures(makers(), tmp_path, formats=("png",), processes=2, meanwhile=failing)
    import multiprocessing

    assert not multiprocessing.active_children()


def _png_of(figure) -> bytes:
    from bondlift.reporting.plots import render_figure

    return render_figure(figure, ("png",))["png"]


@pytest.mark.parametrize("processes", [1, 2, 3])
def test_late_figures_are_drawn_from_the_submitted_data(tmp_path, processes):
    def late(data):
        return {"x": lambda: line_figure(data["slope"]), "never": lambda: None}

    with FigureWorkers(makers(), tmp_path, late_names=["x", "never"], late=late,
                       processes=processes) as workers:
        workers.submit({"slope": 5.0})
        files = workers.finish()
    assert list(files) == ["a", "b", "c", "x"]
    assert files["x"] == [tmp_path / "x.png"]
    assert (tmp_path / "x.png").read_bytes() == _png_of(line_figure(5.0))
    assert not (tmp_path / "never.png").exists()


@pytest.mark.parametrize("processes", [1, 2])
def test_no_figure_is_written_when_the_data_never_come(tmp_path, processes):
    with pytest.raises(RuntimeError, match="the run failed"), \
            FigureWorkers(makers(), tmp_path, late_names=["x"], late=lambda data: {},
                          processes=processes):
        raise RuntimeError("the run failed")
    assert list(tmp_path.iterdir()) == []


def test_finish_reports_progress_of_every_figure(tmp_path):
    steps = []
    with FigureWorkers(makers(), tmp_path, processes=2) as workers:
        workers.submit(None)
        workers.finish(step=lambda done, total: steps.append((done, total)))
    assert steps[-1] == (4, 4) and [done for done, _ in steps] == [1, 2, 3, 4]


def test_a_failed_run_stops_an_early_drawing_instead_of_waiting_for_it(tmp_path):
    marker = tmp_path / "drawn-to-the-end"

    def slow():  # an early figure still being drawn when the run fails
        import time
        time.sleep(20)
        marker.write_text("the worker was left to finish")
        return line_figure(1.0)

    with pytest.raises(RuntimeError, match="the run failed"), \
            FigureWorkers({"slow": slow}, tmp_path, late_names=["x"],
                          late=lambda data: {}, processes=2):
        raise RuntimeError("the run failed")
    assert not marker.exists() and list(tmp_path.iterdir()) == []
