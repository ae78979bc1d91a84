"""Atomic file output: a file is either complete or absent, never half-written."""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO


def _process_umask() -> int:
    # os.umask can only be read by setting it; done once, at import, before any threads
    # of ours write files
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


_UMASK = _process_umask()
FILE_MODE = 0o666 & ~_UMASK
"""Permissions of the files written (0644 under the usual umask 022), as ``open`` gives:
``tempfile.mkstemp`` alone creates them 0600, readable by their owner only."""


@contextmanager
def atomic_write(path: str | Path, mode: str = "w", **kwargs) -> Iterator[IO]:
    """Open a temporary file beside ``path``; rename it onto ``path`` only on success.

    The file gets the permissions an ordinary ``open`` would give it (:data:`FILE_MODE`,
    ``0666`` less the process umask), not the owner-only ``0600`` of the temporary file.

    Parameters
    ----------
    path
        Final file name.
    mode
        ``"w"`` (text) or ``"wb"`` (binary).
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    descriptor, temporary = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".part",
                                             dir=target.parent)
    try:
        with os.fdopen(descriptor, mode, **kwargs) as handle:
            os.fchmod(handle.fileno(), FILE_MODE)
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(temporary, target)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
