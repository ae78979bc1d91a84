"""Atomic file output: a file is either complete or absent, never half-written."""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO

from bondlift.errors import BondliftError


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

    Raises
    ------
    OutputError
        ``path`` is a folder, or its folder cannot be made or written into (checked
        before anything is written).
    """
    target = Path(path)
    folder = output_file(target).parent
    try:
        descriptor, temporary = tempfile.mkstemp(prefix=f".{target.name[:100]}.",
                                                 suffix=".part", dir=folder)
    except OSError as exc:
        raise _output_error(exc, folder) from None
    try:
        with os.fdopen(descriptor, mode, **kwargs) as handle:
            os.fchmod(handle.fileno(), FILE_MODE)
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        try:
            os.replace(temporary, target)
        except OSError as exc:
            raise _output_error(exc, target) from None
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise


class OutputError(BondliftError):
    """An output path cannot be written: a file where a folder goes, read-only, full disk."""


def output_folder(path: str | Path, create: bool = True) -> Path:
    """Make sure ``path`` is a folder this process can write into (made if missing).

    Checked before a command computes anything, so a bad ``--out`` costs nothing.

    Parameters
    ----------
    path
        The output folder.
    create
        Make it (and its parents) now; ``False`` only checks that it could be made: the
        nearest existing folder on its path is writable (a command that is refused later
        then leaves nothing behind).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputError
        ``path`` (or a parent) is a file, cannot be created, or is not writable.
    """
    folder = Path(path)
    for parent in (folder, *folder.parents):
        if parent.exists() and not parent.is_dir():
            raise OutputError("is a file, not a folder; give a folder for the outputs "
                              "(a new or an existing one)", str(parent))
        if parent.exists():
            break
    if not create:
        existing = next((p for p in (folder, *folder.parents) if p.exists()), Path("."))
        if not os.access(existing, os.W_OK | os.X_OK):
            raise OutputError("is not writable; give another folder (--out DIR)",
                              str(existing))
        return folder
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise _output_error(exc, folder) from None
    if not os.access(folder, os.W_OK | os.X_OK):
        raise OutputError("is not writable; give another folder (--out DIR)", str(folder))
    return folder


def output_file(path: str | Path, create: bool = True) -> Path:
    """Make sure ``path`` can be written as a file (its folder made if missing).

    Parameters
    ----------
    path
        The file a command is asked to write (``export -o``, ``diagram -o``).
    create
        Make its folder now; ``False`` only checks (see :func:`output_folder`).

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    OutputError
        ``path`` is a folder, or its folder cannot be made or written into.
    """
    target = Path(path)
    if target.is_dir():
        raise OutputError("is a folder; give a file name to write", str(target))
    output_folder(target.parent, create=create)
    return target


def _output_error(exc: OSError, path: Path) -> OutputError:
    reason = exc.strerror or type(exc).__name__
    return OutputError(f"cannot write here ({reason}); give another path", str(path))


DEFAULT_OUTPUT = Path("bondlift-out")
"""Where a command writes when no ``--out`` is given: ``bondlift-out/NAME``."""


def default_output(name: str, suffix: str = "", root: str | Path = DEFAULT_OUTPUT) -> Path:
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
    root
        The folder the outputs go below (``bondlift-linear`` for ``linearize``).

    Returns
    -------
    Path
        Below ``root`` (:data:`DEFAULT_OUTPUT` by default).
    """
    safe = re.sub(r"[^A-Za-z0-9._-]+", "_", str(name)).lstrip(".")[:80] or "model"
    return Path(root) / (f"{safe}-{suffix}" if suffix else safe)
