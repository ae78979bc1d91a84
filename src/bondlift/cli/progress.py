"""Progress on stderr that appears only for work longer than a second.

:class:`SimulationProgress` is a bar of simulated time; :class:`PhaseProgress` one line
naming the phase a command is in (build, compile, solve with the simulated time, plots,
animation, report) and how long it has run. rich is imported only when something is
shown, so a short command never loads it.
"""

from __future__ import annotations

import sys
import threading
import time
from types import TracebackType
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from rich.progress import Progress, TaskID


class SimulationProgress:
    """Context manager; call it with the simulated time reached (s).

    Parameters
    ----------
    label
        Text in front of the bar.
    total
        Final simulated time (s).
    quiet
        Show nothing.
    delay
        Wall time (s) before the bar appears.
    """

    def __init__(self, label: str, total: float, quiet: bool = False, delay: float = 1.0):
        self.label, self.total, self.quiet, self.delay = label, total, quiet, delay
        self.started = time.perf_counter()
        self.progress: Progress | None = None
        self.task: TaskID | None = None

    def __enter__(self) -> SimulationProgress:
        return self

    def __call__(self, reached: float) -> None:
        if self.quiet:
            return
        if self.progress is None:
            if time.perf_counter() - self.started < self.delay:
                return
            from rich.console import Console
            from rich.progress import BarColumn, Progress, TextColumn, TimeRemainingColumn

            self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                     TextColumn("t = {task.completed:.3g}/{task.total:.3g} s"),
                                     TimeRemainingColumn(),
                                     console=Console(file=sys.stderr), transient=True)
            self.progress.start()
            self.task = self.progress.add_task(self.label, total=self.total)
        if self.task is not None:
            self.progress.update(self.task, completed=reached)

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        if self.progress is not None:
            self.progress.stop()


class PhaseProgress:
    """Context manager: one line on stderr naming the current phase of a command.

    ``phase("compile")`` starts a phase; calling the object with the simulated time
    reached (s) shows it during ``solve`` (so it serves as a solver's progress callback);
    :meth:`step` counts items within a phase (figures drawn). The line appears once the
    command has run ``delay`` seconds, from a timer thread, so a phase that blocks this
    thread (the C compiler, a long solve) is shown too; it disappears at the end.

    Parameters
    ----------
    label
        What is being done, in front of the phase (e.g. ``"paper-2stage"``).
    total
        Final simulated time (s) of the solve phase, or ``None``.
    quiet
        Show nothing.
    delay
        Wall time (s) before the line appears.
    """

    def __init__(self, label: str, total: float | None = None, quiet: bool = False,
                 delay: float = 1.0) -> None:
        self.label, self.total, self.quiet, self.delay = label, total, quiet, delay
        self.name, self.detail = "starting", ""
        self.started = time.perf_counter()
        self.durations: dict[str, float] = {}
        self._phase_started = self.started
        self._lock = threading.Lock()
        self._progress: Any = None
        self._task: Any = None
        self._timer: threading.Timer | None = None

    def __enter__(self) -> PhaseProgress:
        if not self.quiet:
            self._timer = threading.Timer(self.delay, self._show)
            self._timer.daemon = True
            self._timer.start()
        return self

    def phase(self, name: str, detail: str = "") -> None:
        """Start phase ``name`` (``build``, ``compile``, ``solve``, ``plots``, ...).

        Parameters
        ----------
        name
            The phase.
        detail
            Text after it (e.g. ``"10 figures"``).
        """
        now = time.perf_counter()
        with self._lock:
            self.durations[self.name] = self.durations.get(self.name, 0.0) + \
                now - self._phase_started
            self.name, self.detail, self._phase_started = name, detail, now
        self._refresh()

    def step(self, done: int, total: int) -> None:
        """``done`` of ``total`` items of the current phase are finished.

        Parameters
        ----------
        done, total
            Items finished and items in all.
        """
        self.detail = f"{done}/{total}"
        self._refresh()

    def __call__(self, reached: float) -> None:
        total = f"/{self.total:.3g}" if self.total is not None else ""
        self.detail = f"t = {reached:.3g}{total} s"
        self._refresh()

    def __exit__(self, kind: type[BaseException] | None, value: BaseException | None,
                 traceback: TracebackType | None) -> None:
        now = time.perf_counter()
        with self._lock:
            self.durations[self.name] = self.durations.get(self.name, 0.0) + \
                now - self._phase_started
            self.name = "done"  # the line is not shown again
        if self._timer is not None:
            self._timer.cancel()
        with self._lock:
            if self._progress is not None:
                self._progress.stop()
            self._progress = None

    def _text(self) -> str:
        detail = f" {self.detail}" if self.detail else ""
        return f"{self.label}: {self.name}{detail}"

    def _show(self) -> None:  # on the timer's thread, once
        from rich.console import Console
        from rich.progress import Progress, SpinnerColumn, TextColumn, TimeElapsedColumn

        with self._lock:
            if self.name == "done":
                return
            self._progress = Progress(SpinnerColumn(), TextColumn("{task.description}"),
                                      TimeElapsedColumn(), console=Console(file=sys.stderr),
                                      transient=True)
            self._progress.start()
            self._task = self._progress.add_task(self._text(), total=None)

    def _refresh(self) -> None:
        with self._lock:
            if self._progress is not None:
                self._progress.update(self._task, description=self._text())
