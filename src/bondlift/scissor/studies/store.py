"""The result store of a study: one JSON line per finished design, written as it finishes.

``DIR/results.jsonl`` is append-only. Each line is one design's row
(``{"key", "design", "metrics", "status", "seconds"}``), written with a single
``write`` and made durable with ``fsync`` before the next design is recorded, so a study
killed at any moment (Ctrl-C, ``kill -9``, a power cut) keeps every design it reported
as finished. A line cut short by the kill is dropped when the store is opened again; a
design key is recorded at most once (later copies are ignored), so rerunning the same
study computes only what is missing. A lock file keeps two studies from writing to
the same folder at once (the operating system releases it when the process dies).
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import math
import os
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

from bondlift.errors import BondliftError

RESULTS = "results.jsonl"
LOCK = ".study.lock"


class StoreError(BondliftError):
    """The result store cannot be used (locked by another study, unreadable)."""


def _plain(value: Any) -> Any:
    """JSON-ready: NaN and infinities as None, numpy scalars as Python numbers."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


_CLUSTER_LOSSES = ("failed: FutureCancelledError", "failed: CancelledError",
                   "failed: CommClosedError", "failed: TimeoutError", "failed: OSError")


def lost_to_the_cluster(row: Mapping[str, Any]) -> bool:
    """True for a row that records the Dask cluster's failure, not the design's.

    bondlift before 0e77fc7 stored a design whose future was cancelled when the scheduler
    went away as ``failed: FutureCancelledError: ...``; such a row is no result, and the
    store drops it on loading so that the design is run again.

    Parameters
    ----------
    row
        A row of the store.
    """
    status = str(row.get("status", ""))
    return status.startswith(_CLUSTER_LOSSES) or "scheduler-connection-lost" in status


class ResultStore:
    """Rows of finished designs by design key, backed by ``folder/results.jsonl``.

    Parameters
    ----------
    folder
        The study's output folder (created if needed).

    Raises
    ------
    StoreError
        Another process holds the folder's lock.
    """

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.path = self.folder / RESULTS
        self._lock = os.open(self.folder / LOCK, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self._lock)
            raise StoreError("another bondlift study is writing to this folder; wait for it "
                             "to finish or give another --out", str(self.folder)) from None
        self.rows: dict[str, dict] = {}
        self.dropped = 0
        self._load()
        self._file = os.open(self.path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        _sync_folder(self.folder)

    def _load(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        complete = data.rfind(b"\n") + 1
        if complete < len(data):  # a line cut short by a kill: not a finished design
            with open(self.path, "r+b") as handle:
                handle.truncate(complete)
                handle.flush()
                os.fsync(handle.fileno())
            self.dropped += 1
        for line in data[:complete].splitlines():
            try:
                row = json.loads(line)
                key = row["key"]
            except (ValueError, KeyError, TypeError):
                self.dropped += 1
                continue
            if lost_to_the_cluster(row):  # not a result: run the design again
                self.dropped += 1
                continue
            self.rows.setdefault(key, row)

    def __contains__(self, key: object) -> bool:
        return key in self.rows

    def __len__(self) -> int:
        return len(self.rows)

    def __iter__(self) -> Iterator[str]:
        return iter(self.rows)

    def add(self, key: str, row: Mapping[str, Any]) -> bool:
        """Record a finished design durably; ``False`` (and nothing written) if it is there."""
        if key in self.rows:
            return False
        record = _plain({"key": key, **row})
        line = (json.dumps(record, allow_nan=False, separators=(",", ":")) + "\n").encode()
        written = os.write(self._file, line)
        while written < len(line):  # a regular file takes it whole; be safe anyway
            written += os.write(self._file, line[written:])
        os.fsync(self._file)
        self.rows[key] = record
        return True

    def close(self) -> None:
        """Release the file and the lock."""
        for descriptor in (self._file, self._lock):
            with contextlib.suppress(OSError):
                os.close(descriptor)

    def __enter__(self) -> ResultStore:
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()


class MemoryStore(dict):
    """A store that keeps rows in memory only (throughput runs, tuning refinements)."""

    def add(self, key: str, row: Mapping[str, Any]) -> bool:
        if key in self:
            return False
        self[key] = _plain({"key": key, **row})
        return True

    @property
    def rows(self) -> dict:
        return self

    def close(self) -> None:
        pass


def _sync_folder(folder: Path) -> None:
    """fsync the folder so that a newly created file's name is durable too."""
    try:
        descriptor = os.open(folder, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(descriptor)
    except OSError:
        pass
    finally:
        os.close(descriptor)
