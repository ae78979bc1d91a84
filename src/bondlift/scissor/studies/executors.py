"""Where the designs run: a local process pool (default) or a Dask distributed cluster.

Both take the same tasks (``key -> (base, design, task)``) and yield ``(key, row)`` as
designs finish, in any order; the study code above them does not know which one runs.
Each worker process compiles the lift once (on its first design) and then only
changes parameters.
"""

from __future__ import annotations

import logging
import multiprocessing
import os
import re
import signal
import time
import uuid
from collections.abc import Collection, Iterator, Mapping
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from bondlift.errors import BondliftError
from bondlift.scissor.studies.evaluate import evaluate_many, warm

WORKER_DEATHS = 3  # a design in flight when its worker died this often is recorded failed
MAX_WORKERS_PER_CORE = 4  # local worker processes per core, at the most (docs/limits.md)


class ExecutorError(BondliftError):
    """The workers cannot be reached or started."""


def _died(count: int) -> dict:
    return {"metrics": {}, "warnings": [], "seconds": 0.0,
            "status": f"failed: the worker process died {count} times while running this "
                      "design (out of memory, killed, or a crash in the solver)"}


class LocalPool:
    """A pool of ``workers`` local processes (default: every core).

    Processes are started with ``spawn`` (no state inherited from the caller); each
    compiles a lift on its first design of that structure. A worker that dies (killed,
    out of memory) is replaced and its designs are run again; a design whose worker
    dies :data:`WORKER_DEATHS` times is recorded as failed.

    Parameters
    ----------
    workers
        Number of processes; None for every core.
    """

    def __init__(self, workers: int | None = None) -> None:
        cores = os.cpu_count() or 1
        if workers is not None and not 1 <= workers <= MAX_WORKERS_PER_CORE * cores:
            # each worker compiles the lift and holds it (about 100 MB): thousands of
            # them would exhaust memory long before they ran faster
            raise ExecutorError(f"give 1 to {MAX_WORKERS_PER_CORE * cores} local worker "
                                f"processes ({MAX_WORKERS_PER_CORE} per core of the {cores} "
                                f"here), got {workers}", "--workers")
        self.workers = int(workers or cores)
        self._pool: ProcessPoolExecutor | None = None

    def __enter__(self) -> LocalPool:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def _start(self) -> ProcessPoolExecutor:
        if self._pool is None:
            self._pool = ProcessPoolExecutor(self.workers,
                                             mp_context=multiprocessing.get_context("spawn"),
                                             initializer=_ignore_interrupts)
        return self._pool

    def warm(self, base) -> None:
        """Start every worker and compile ``base``'s lift in each (before timing)."""
        pool = self._start()
        futures = [pool.submit(_warm_slowly, base) for _ in range(self.workers)]
        for future in futures:
            future.result()

    def run(self, tasks: Mapping[str, tuple]) -> Iterator[tuple[str, dict]]:
        """Yield ``(key, row)`` for every task as it finishes.

        Designs travel in small batches (:func:`next_batch`): one round trip per batch.
        A batch whose worker dies is run again one design at a time, so that only the
        design that kills its worker is charged for it.
        """
        queue = list(tasks)
        deaths: dict[str, int] = {}
        alone: set[str] = set()  # designs to run one at a time (their batch died)
        running: dict[Future, list[str]] = {}
        while queue or running:
            pool = self._start()
            # keep only as many batches in flight as there are workers: when one dies,
            # the designs it may have been running are known
            while queue and len(running) < self.workers:
                keys = next_batch(queue, tasks, self.workers, alone=alone)
                base, _, task = tasks[keys[0]]
                try:
                    future = pool.submit(evaluate_many, base,
                                         [(key, tasks[key][1]) for key in keys], task)
                except BrokenProcessPool:  # a worker died since the last wait
                    queue[:0] = keys
                    break
                running[future] = keys
            if not running:
                self._discard()
                continue
            done, _ = wait(running, return_when=FIRST_COMPLETED)
            broken = False
            for future in done:
                keys = running.pop(future)
                try:
                    yield from future.result()
                except BrokenProcessPool:
                    broken = True
                    yield from _requeue(keys, deaths, queue, alone)
            if broken:
                for future, keys in list(running.items()):
                    running.pop(future)
                    if future.done() and future.exception() is None:
                        yield from future.result()  # finished before the pool broke
                    else:
                        yield from _requeue(keys, deaths, queue, alone)
                self._discard()

    def _discard(self) -> None:
        pool, self._pool = self._pool, None
        if pool is not None:
            _terminate(pool)

    def close(self) -> None:
        """Stop the workers now (designs in flight are dropped, not recorded)."""
        self._discard()


MAX_BATCH = 8  # designs per round trip to a local worker
MAX_DASK_BATCH = 32  # per Dask task: each task also costs the scheduler some work


def next_batch(queue: list[str], tasks: Mapping[str, tuple], workers: int,
               largest: int = MAX_BATCH, alone: Collection[str] = frozenset()) -> list[str]:
    """Take the next batch of keys off ``queue``: designs of one lift and one task.

    Batches are small enough that every worker stays busy to the end (at most an eighth
    of what is left per worker) and at most ``largest`` long; a key in ``alone`` goes
    by itself.

    Parameters
    ----------
    queue
        Design keys still to run (consumed).
    tasks
        Key to ``(base, design, task)``.
    workers
        Number of workers.
    largest
        Longest batch.
    alone
        Keys that run by themselves.

    Returns
    -------
    list of str
    """
    size = max(1, min(largest, len(queue) // (8 * max(workers, 1))))
    first = queue.pop(0)
    keys = [first]
    if first in alone:
        return keys
    base, _, task = tasks[first]
    while queue and len(keys) < size and queue[0] not in alone \
            and tasks[queue[0]][0] is base and tasks[queue[0]][2] == task:
        keys.append(queue.pop(0))
    return keys


def _requeue(keys: list[str], deaths: dict[str, int], queue: list[str], alone: set[str]
             ) -> Iterator[tuple[str, dict]]:
    """Designs whose worker died: run again alone, or recorded failed after many deaths.

    Only a design that was running alone is charged the death: in a batch, the one that
    killed the worker is not known.
    """
    charged = len(keys) == 1
    for key in reversed(keys):
        if charged:
            deaths[key] = deaths.get(key, 0) + 1
        if deaths.get(key, 0) >= WORKER_DEATHS:
            yield key, _died(deaths[key])
        else:
            alone.add(key)
            queue.insert(0, key)


def _ignore_interrupts() -> None:
    # Ctrl-C reaches the whole process group: the study (parent) handles it and stops
    # the workers, which must not die mid-design printing tracebacks of their own
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _warm_slowly(base) -> int:
    # long enough that each warm-up lands on its own process
    count = warm(base)
    time.sleep(0.2)
    return count


def _terminate(pool: ProcessPoolExecutor) -> None:
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)


class DaskCluster:
    """An existing Dask distributed cluster, by scheduler address or ``Client``.

    Parameters
    ----------
    scheduler
        ``tcp://HOST:PORT`` of a running scheduler, or a ``distributed.Client``.
    """

    def __init__(self, scheduler: Any) -> None:
        try:
            from distributed import Client
        except ImportError:  # pragma: no cover - a dependency of bondlift
            raise ExecutorError("--scheduler needs the 'distributed' package "
                                "(pip install 'dask[distributed]')", "--scheduler") from None
        self._own = not isinstance(scheduler, Client)
        self.address = str(scheduler) if self._own else \
            str(getattr(scheduler.scheduler, "address", "the Dask scheduler"))
        self._quiet = _quiet_dask_logs()
        if self._own:
            address = str(scheduler)
            if not re.fullmatch(r"(tcp|tls|ws|wss)://[^\s:/]+:\d{1,5}", address):
                # a malformed address made Client raise ValueError, then hang in __del__
                raise ExecutorError(f"not a scheduler address: {address[:80]!r}; give "
                                    "tcp://HOST:PORT (what 'dask scheduler' prints)",
                                    "--scheduler")
            try:
                self.client = Client(address, timeout="10s", set_as_default=False)
            except (OSError, TimeoutError, ValueError) as exc:
                _restore_logs(self._quiet)
                raise ExecutorError(f"cannot reach the Dask scheduler ({exc}); start one "
                                    "with 'dask scheduler' and workers with 'dask worker "
                                    "ADDRESS'", str(scheduler)) from None
        else:
            self.client = scheduler
        self._base = None

    def __enter__(self) -> DaskCluster:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    @property
    def workers(self) -> int:
        return max(1, sum(self.client.nthreads().values()))

    def warm(self, base) -> None:
        """Compile ``base``'s lift on the workers' threads (one warm-up task per thread)."""
        futures = [self.client.submit(_warm_slowly, base, pure=False)
                   for _ in range(self.workers)]
        self.client.gather(futures)

    def run(self, tasks: Mapping[str, tuple]) -> Iterator[tuple[str, dict]]:
        """Yield ``(key, row)`` for every task as it finishes."""
        from distributed import as_completed

        if not tasks:
            return
        futures: dict[Any, list[str]] = {}

        def submit(keys: list[str]):
            base, _, task = tasks[keys[0]]
            # the lift travels with each batch: a scattered copy would be lost with the
            # workers holding it, cancelling every design that needs it
            future = self.client.submit(evaluate_many, base,
                                        [(key, tasks[key][1]) for key in keys], task,
                                        key=f"bondlift-designs-{keys[0]}-{uuid.uuid4().hex[:8]}",
                                        pure=False)
            futures[future] = keys
            return future

        queue = list(tasks)
        while queue:
            submit(next_batch(queue, tasks, self.workers, MAX_DASK_BATCH))
        # this client's loop: it is not the default client (as_completed would look for
        # one and fail with "No clients found" on a scheduler started by hand)
        completed = as_completed(list(futures), loop=self.client.loop)
        try:
            for future in completed:
                keys = futures.pop(future)
                try:
                    rows = future.result()
                except (KeyboardInterrupt, SystemExit, GeneratorExit):
                    raise
                except BaseException as exc:  # noqa: BLE001 - dask's cancellations are
                    # BaseExceptions: every one of them must end here, not as a result
                    if not _killed_worker(exc):
                        # the cluster failed, not the design: nothing is recorded for it
                        # (a row "failed" would never be run again), the study stops
                        raise self._lost(exc) from None
                    if len(keys) > 1:  # which design it was is not known: one at a time
                        for key in keys:
                            completed.add(submit([key]))
                        continue
                    yield keys[0], _died(WORKER_DEATHS)
                    continue
                yield from rows
        finally:
            for future in list(futures):
                if not future.done():
                    future.cancel()

    def _lost(self, exc: BaseException) -> ExecutorError:
        reason = " ".join(f"{type(exc).__name__}: {exc}".split())[:160]
        return ExecutorError(f"the Dask cluster failed while the study ran ({reason}); the "
                             "designs finished so far are kept: start the scheduler and "
                             "workers again and run the same command to resume",
                             str(self.address))

    def close(self) -> None:
        """Disconnect (a cluster of our own making; a Client passed in stays open)."""
        try:
            if self._own:
                self.client.close(timeout=5)
        except Exception:  # noqa: BLE001 - a scheduler that went away cannot be told
            pass
        finally:
            _restore_logs(self._quiet)


def _killed_worker(exc: BaseException) -> bool:
    """True for dask's KilledWorker: the design's worker died (allowed-failures) times."""
    return type(exc).__name__ == "KilledWorker"


_DASK_LOGGERS = ("distributed.client", "distributed.comm", "distributed.core",
                 "distributed.batched", "distributed.utils")


def _quiet_dask_logs() -> dict[str, int]:
    # a lost scheduler makes distributed log tracebacks on stderr while it reconnects;
    # the study says it in one line instead
    levels = {}
    for name in _DASK_LOGGERS:
        logger = logging.getLogger(name)
        levels[name] = logger.level
        logger.setLevel(logging.CRITICAL + 1)
    return levels


def _restore_logs(levels: dict[str, int]) -> None:
    for name, level in levels.items():
        logging.getLogger(name).setLevel(level)


def open_executor(workers: int | None = None, scheduler: Any = None):
    """A :class:`DaskCluster` if ``scheduler`` is given, else a :class:`LocalPool`.

    Parameters
    ----------
    workers
        Local processes (LocalPool).
    scheduler
        A dask scheduler address or Client, or None.

    Returns
    -------
    LocalPool or DaskCluster
    """
    if scheduler is not None:
        return DaskCluster(scheduler)
    return LocalPool(workers)
