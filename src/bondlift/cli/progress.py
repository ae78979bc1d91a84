"""A progress bar on stderr that appears only for runs longer than a second."""

from __future__ import annotations

import sys
import time
from types import TracebackType

from rich.console import Console
from rich.progress import BarColumn, Progress, TaskID, TextColumn, TimeRemainingColumn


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
