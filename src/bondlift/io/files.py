"""Atomic file output: a file is either complete or absent, never half-written."""

from __future__ import annotations

import os
import re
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


DEFAULT_OUTPUT = Path("bondlift-out")
"""Where a command writes when no ``--out`` is given: ``bondlift-out/NAME``."""


def default_output(name: str, suffix: str = "") -> Path:
    """``bondlift-out/NAME[-SUFFIX]`` with ``name`` made safe as one folder name.

    A model's name comes from its file: ``../../x`` or ``/etc`` must not take a command
    outside the working folder. Anything but letters, digits, ``.``, ``_`` and ``-``
    becomes ``_``, and leading dots are dropped.

    Parameters
    ----------
    name
        The lift's or netlist's name.
    suffix
        A suffix such as ``size`` (a study's kind).

    Returns
    -------
    Path
        Below :data:`DEFAULT_OUTPUT`.
    """
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", str(name)).lstrip(".")[:80] or "model"
    return DEFAULT_OUTPUT / (f"{safe}-{suffix}" if suffix else safe)
