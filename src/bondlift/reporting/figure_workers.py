"""Figures drawn by forked processes, started before the data they draw exist.

A lift run's figures take several times longer to draw than the run takes to simulate,
nearly all of it matplotlib's own Python code. :class:`FigureWorkers` forks a process
as soon as the lift is known; while this process compiles and solves, that process
imports matplotlib and draws the figures that need only the lift (its schematic, its
bond graph). When the run is done, :meth:`FigureWorkers.submit` hands its series to the
workers, which share the figures that need them (and the animation), one per processor,
while this process writes the data files. This process never imports matplotlib itself
unless a worker fails, in which case it draws what that worker left.

Nothing is written before :meth:`~FigureWorkers.submit`: the early figures are rendered
to memory and written only once the run succeeded, so a failed run leaves no figure
behind. This module imports no matplotlib (the workers do).
"""

from __future__ import annotations

import contextlib
import gc
import multiprocessing
import os
import pickle
import signal
import sys
import threading
from collections.abc import Callable, Mapping, Sequence
from multiprocessing.connection import Connection
from pathlib import Path
from types import TracebackType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure

Drawing = Callable[[], "Figure | Path | None"]
"""Draws one figure: returns it (to be saved in each format), the path of a file it wrote
itself (the animation), or ``None`` where it does not apply."""
Drawings = Mapping[str, Drawing]
MAX_FIGURE_PROCESSES = 4  # processes drawing the figures of one run at the most


def figure_processes() -> int:
    """How many processes draw a run's figures: one per processor this process may use.

    At most :data:`MAX_FIGURE_PROCESSES`; 1 (this process alone, no fork) where processes
    cannot be forked. ``BONDLIFT_FIGURE_PROCESSES`` overrides it (1 draws in this process
    only).
    """
    given = os.environ.get("BONDLIFT_FIGURE_PROCESSES", "").strip()
    if given.isdigit() and int(given) >= 1:
        return min(int(given), MAX_FIGURE_PROCESSES)
    if sys.platform != "linux" or "fork" not in multiprocessing.get_all_start_methods():
        return 1
    return max(1, min(len(os.sched_getaffinity(0)), MAX_FIGURE_PROCESSES))


def warm_plotting() -> None:
    """Import what a lift's figures draw with, and read the fonts (a first text drawn).

    The ``warm`` of a lift's workers: the first calls it before forking the others, so
    that each starts with matplotlib loaded.
    """
    from bondlift.reporting import animation, diagram, drive_plots, lift_plots  # noqa: F401
    from bondlift.reporting.plots import new_figure, render_figure

    figure = new_figure(1.0, 0.5)
    figure.text(0.5, 0.5, "0.1 m/s\u00b2")
    render_figure(figure, ("png",))
    # what is loaded now lives as long as the workers: out of the collector's sight, so
    # that a full collection during a figure (0.03-0.09 s, with a run's data held) does
    # not walk it
    gc.freeze()


class FigureWorkers:
    """Context manager: processes drawing ``early`` at once and ``late`` once data come.

    Parameters
    ----------
    early
        Name -> drawing that needs nothing more than it holds (started at once).
    folder
        Folder of the files, ``<folder>/<name>.<format>``.
    late_names
        Names of the drawings that need the data given to :meth:`submit`.
    late
        Makes those drawings from that data (called in each worker, and here if a
        worker fails).
    formats
        File formats of a figure, as matplotlib names them (``png``, ``svg``).
    processes
        Processes drawing; default :func:`figure_processes`. With 1 nothing is forked:
        :meth:`finish` draws everything in this process.
    warm
        Called once by the first worker before the others are forked from it (imports,
        so that each worker has them loaded).
    early_workers
        How many workers start on ``early`` before the data come (the others wait for
        the data, leaving the processors to this process meanwhile).
    """

    def __init__(self, early: Drawings, folder: str | Path, *,
                 late_names: Sequence[str] = (),
                 late: Callable[[Any], Drawings] | None = None,
                 formats: Sequence[str] = ("png",), processes: int | None = None,
                 warm: Callable[[], object] | None = None, early_workers: int = 1) -> None:
        self.warm = warm
        self._plan(early, folder, late_names, late, formats, early_workers)
        self.count = min(processes or figure_processes(), max(len(self.names), 1))
        self.written: dict[str, list[Path] | None] = {}  # name -> files, None: not applies
        self._data: Any = None
        self._submitted = False
        self._planned = True  # the workers know what to draw when forked
        self._entered = False
        self._pid: int | None = None
        self._feeds: list[Connection] = []
        self._senders: list[threading.Thread] = []

    def _plan(self, early: Drawings, folder: str | Path, late_names: Sequence[str],
              late: Callable[[Any], Drawings] | None, formats: Sequence[str],
              early_workers: int) -> None:
        self.early, self.late, self.folder = dict(early), late, Path(folder)
        self.names = [*self.early, *late_names]
        self.formats, self.early_workers = tuple(formats), early_workers

    @classmethod
    def started(cls, warm: Callable[[], object] | None = None,
                processes: int | None = None) -> FigureWorkers:
        """Workers forked now, before what they will draw is known (:meth:`plan` says).

        A command forks them first thing, so that they import matplotlib (``warm``)
        while it reads its input; use the result as a context manager around the
        command, and :meth:`plan` it once the figures are known.

        Parameters
        ----------
        warm
            As for the class: called by the first worker before it forks the others.
        processes
            Processes drawing; default :func:`figure_processes`.
        """
        workers = cls({}, ".", processes=processes, warm=warm)
        workers.count = processes or figure_processes()
        workers._planned = False
        return workers

    def plan(self, early: Drawings, folder: str | Path, *, late_names: Sequence[str] = (),
             late: Callable[[Any], Drawings] | None = None,
             formats: Sequence[str] = ("png",), early_workers: int = 1) -> FigureWorkers:
        """Tell workers of :meth:`started` what to draw (arguments as for the class).

        The drawings are pickled to the workers (forked before they existed): functions
        of a module, or partials of them. Drawings that cannot be pickled (a lambda) are
        all drawn by this process, in :meth:`finish`.

        Returns
        -------
        FigureWorkers
            This object, now drawing ``early`` (a context manager that does nothing
            more: the one of :meth:`started` stops the workers).
        """
        if self._planned:
            raise RuntimeError("these workers were given their figures already")
        self._plan(early, folder, late_names, late, formats, early_workers)
        self._planned = True
        try:
            plan = pickle.dumps((self.early, self.folder, self.names, self.late,
                                 self.formats, self.early_workers),
                                protocol=pickle.HIGHEST_PROTOCOL)
        except (pickle.PicklingError, AttributeError, TypeError):  # e.g. a lambda
            if self._pid is not None:
                self._stop()  # (they leave unplanned); finish() draws everything here
            self.count = 1
            return self
        for feed in self._feeds:
            _send(feed, plan)  # (each worker is waiting for it: nothing blocks)
        return self

    # ------------------------------------------------------------------ this process
    def __enter__(self) -> FigureWorkers:
        if self._entered:  # (a planned object of started(): its context forked already)
            return self
        self._entered = True
        if self.count > 1 and "fork" in multiprocessing.get_all_start_methods():
            self._fork()
        else:
            self.count = 1
        return self

    def _fork(self) -> None:
        context = multiprocessing.get_context("fork")
        self._taken = context.Value("i", 0)  # index of the next drawing nobody has taken
        self._report_lock = context.Lock()
        self._reports, report_writer = context.Pipe(duplex=False)
        feeds = [context.Pipe(duplex=False) for _ in range(self.count)]
        try:
            pid = os.fork()
        except OSError:  # no process to be had: draw everything here
            for reader, writer in [*feeds, (self._reports, report_writer)]:
                reader.close()
                writer.close()
            self.count = 1
            return
        if pid == 0:  # the first worker; it never returns
            self._reports.close()
            for _, writer in feeds:
                writer.close()
            self._first_worker(report_writer, [reader for reader, _ in feeds])
        self._pid = pid
        report_writer.close()
        for reader, _ in feeds:
            reader.close()
        self._feeds = [writer for _, writer in feeds]

    def submit(self, data: Any) -> None:
        """Give the workers the data of the late drawings; the files are written from now.

        Parameters
        ----------
        data
            Passed to ``late`` in each worker (pickled: plain arrays and dicts).
        """
        self._data, self._submitted = data, True
        if not self._feeds:
            return
        payload = pickle.dumps(data, protocol=pickle.HIGHEST_PROTOCOL)
        # larger than a pipe holds: a thread per worker, so that this process goes on
        # while a worker still drawing an early figure has not read its copy yet
        waiting_first = self._feeds[1:] + self._feeds[:1]
        self._senders = [threading.Thread(target=_send, args=(feed, payload), daemon=True)
                         for feed in waiting_first]
        for sender in self._senders:
            sender.start()

    def finish(self, step: Callable[[int, int], None] | None = None) -> dict[str, list[Path]]:
        """Wait for the workers; draw here whatever they did not; the files by name.

        Parameters
        ----------
        step
            Called with (drawings finished, drawings in all) as they finish.

        Returns
        -------
        dict
            Name -> its files (in the order of ``formats``), for the drawings that apply,
            early names first, each group in the order given.
        """
        if not self._submitted:
            raise RuntimeError("submit() the data before finish()")
        total = len(self.names)
        if self._pid is not None:
            self._collect(step, total)
        missing = [name for name in self.names if name not in self.written]
        if missing:  # no workers, or a worker failed: draw them here, in turn
            drawings = self._drawings(missing)
            for name in missing:
                self.written[name] = _draw(drawings[name], self.folder / name, self.formats)
                if step is not None:
                    step(len(self.written), total)
        return {name: files for name in self.names
                if (files := self.written.get(name)) is not None}

    def _drawings(self, names: Sequence[str]) -> Drawings:
        late = self.late(self._data) if self.late is not None and \
            any(name not in self.early for name in names) else {}
        return {name: self.early[name] if name in self.early else late[name]
                for name in names}

    def _collect(self, step: Callable[[int, int], None] | None, total: int) -> None:
        assert self._pid is not None
        done = False
        while not done:
            try:
                if not self._reports.poll(0.1):
                    finished, _ = os.waitpid(self._pid, os.WNOHANG)
                    if finished:  # it left without saying it was done: read what it said
                        self._pid = None
                        while self._reports.poll(0):
                            done = self._report(self._reports.recv(), step, total)
                        break
                    continue
                done = self._report(self._reports.recv(), step, total)
            except (EOFError, OSError):
                break
        self._stop()

    def _report(self, message: tuple, step: Callable[[int, int], None] | None,
                total: int) -> bool:
        if message[0] == "done":
            return True
        _, name, files = message
        self.written[name] = files
        if step is not None:
            step(len(self.written), total)
        return False

    def _stop(self) -> None:
        for sender in self._senders:  # each worker reads its copy (or has left)
            sender.join()
        self._senders = []
        for feed in self._feeds:
            feed.close()  # a worker still waiting for the data reads the end: it leaves
        self._feeds = []
        if self._pid is not None:
            os.waitpid(self._pid, 0)
            self._pid = None
        self._reports.close()

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        if self._pid is not None:  # not finished (a failed run): the workers write nothing
            if kind is not None:  # nor make the error wait for an early figure's drawing
                with contextlib.suppress(OSError):
                    os.kill(self._pid, signal.SIGTERM)
            self._stop()

    # ------------------------------------------------------------------ the workers
    def _first_worker(self, reports: Connection, feeds: list[Connection]) -> None:
        # forked from the caller; forks the others once warm; leaves with os._exit, never
        # running the caller's atexit handlers or flushing streams whose locks a thread
        # of the caller may have held when it was forked
        code = 1
        try:
            if self.warm is not None:
                self.warm()
            children = []
            for index in range(1, len(feeds)):
                try:
                    pid = os.fork()
                except OSError:
                    break
                if pid == 0:
                    for other, feed in enumerate(feeds):
                        if other != index:
                            feed.close()
                    code = 1
                    try:
                        self._work(index, reports, feeds[index])
                        code = 0
                    finally:
                        os._exit(code)
                children.append(pid)
            for feed in feeds[1:]:
                feed.close()
            try:
                self._work(0, reports, feeds[0])
            finally:
                for pid in children:
                    os.waitpid(pid, 0)
            self._send_report(reports, ("done",))
            code = 0
        finally:
            os._exit(code)

    def _work(self, index: int, reports: Connection, feed: Connection) -> None:
        # take the next drawing nobody has taken until none is left; report each
        from bondlift.reporting.plots import render_figure

        held: dict[str, dict[str, bytes] | Path | None] = {}  # early, written once data come
        data: Any = _NOT_YET
        drawings: Drawings | None = None
        if not self._planned:  # forked by started(): wait to be told what to draw
            try:
                (self.early, self.folder, self.names, self.late, self.formats,
                 self.early_workers) = pickle.loads(feed.recv_bytes())
            except (EOFError, OSError):  # the command drew nothing (or failed): leave
                return
            self._planned = True
        if index >= self.early_workers:
            data = self._receive(feed, held, reports)
        while data is not _ABORT:
            with self._taken.get_lock():
                taken = self._taken.value
                self._taken.value += 1
            if taken >= len(self.names):
                break
            name = self.names[taken]
            if name in self.early:
                try:
                    outcome = self.early[name]()
                    held[name] = outcome if outcome is None or isinstance(outcome, Path) \
                        else render_figure(outcome, self.formats)
                except Exception:  # noqa: BLE001 - not reported: the caller draws it
                    continue
                if data is not _NOT_YET:
                    self._write_held(held, reports)
                continue
            if data is _NOT_YET:
                data = self._receive(feed, held, reports)
                if data is _ABORT:
                    return
            try:
                if drawings is None:
                    assert self.late is not None
                    drawings = self.late(data)
                files = _draw(drawings[name], self.folder / name, self.formats)
            except Exception:  # noqa: BLE001 - not reported: the caller draws it
                continue
            self._send_report(reports, ("figure", name, files))
        if data is _NOT_YET:
            self._receive(feed, held, reports)

    def _receive(self, feed: Connection, held: dict, reports: Connection) -> Any:
        # wait for the data; then the run succeeded: write the early figures drawn so far
        try:
            data = pickle.loads(feed.recv_bytes())
        except (EOFError, OSError):  # the caller gave up (the run failed) or left
            held.clear()
            return _ABORT
        self._write_held(held, reports)
        return data

    def _write_held(self, held: dict, reports: Connection) -> None:
        from bondlift.reporting.plots import write_rendered

        for name, rendered in list(held.items()):
            del held[name]
            try:
                files = None if rendered is None else [rendered] \
                    if isinstance(rendered, Path) else \
                    write_rendered(rendered, self.folder / name)
            except Exception:  # noqa: BLE001 - not reported: the caller draws it
                continue
            self._send_report(reports, ("figure", name, files))

    def _send_report(self, reports: Connection, message: tuple) -> None:
        with self._report_lock:
            reports.send(message)


_NOT_YET = object()
_ABORT = object()


def _send(feed: Connection, payload: bytes) -> None:
    with contextlib.suppress(OSError):  # a worker that left (failed): finish() draws its share
        feed.send_bytes(payload)


def _draw(drawing: Drawing, stem: Path, formats: Sequence[str]) -> list[Path] | None:
    from bondlift.reporting.plots import save_figure

    outcome = drawing()
    if outcome is None:
        return None
    if isinstance(outcome, Path):
        return [outcome]
    return save_figure(outcome, stem, formats)
