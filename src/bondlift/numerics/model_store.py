"""Compiled models kept on disk between processes, so a command need not compile again.

Deriving and compiling a model takes most of a short command's time (sympy alone takes
0.3 s to import). A :class:`~bondlift.numerics.compiled.CompiledModel` pickles to plain
data (its expressions in one CasADi serialization, its native code by file) and unpickles
in ~20 ms without sympy. :func:`load` and :func:`save` keep such objects under
``<cache>/models`` (:func:`~bondlift.numerics.native.cache_directory`), named by a hash of
the caller's key together with everything that could change what a compile gives: the
source of this package, and the versions of Python, CasADi and sympy. An edited
``bondlift`` or an upgraded library therefore never reads a model compiled by another.

Writes are atomic (a concurrent process reads a whole file or none) and each file
carries the SHA-256 of its content: a file that cannot be read or does not match (a bit
flipped, truncated, of another format, its native library removed) counts as missing and
is compiled again. ``BONDLIFT_MODEL_STORE=0`` turns the store off.

Every edit of the package or upgrade of a library leaves the models stored before it
behind (1 to 12 MB a lift structure): after each save the store is kept within
``BONDLIFT_CACHE_LIMIT`` megabytes (default :data:`DEFAULT_LIMIT_MB`), the least
recently used models removed first (a model taken from the store counts as used: its
file's time is renewed), down to :data:`EVICTED_TO` of the limit.
"""

from __future__ import annotations

import contextlib
import hashlib
import math
import os
import pickle
import sys
from functools import cache
from importlib import metadata
from pathlib import Path
from typing import Any

from bondlift.io.files import atomic_write
from bondlift.numerics.native import cache_directory

STORE_ENVIRONMENT = "BONDLIFT_MODEL_STORE"
FORMAT = 2  # of the stored files; raise it when what is stored changes meaning
DIGEST_SIZE = 32  # a stored file: the SHA-256 of its pickle, then the pickle
LIMIT_ENVIRONMENT = "BONDLIFT_CACHE_LIMIT"
DEFAULT_LIMIT_MB = 500.0  # stored models kept at the most (MB), unless the environment says
EVICTED_TO = 0.8  # an over-full store is cut to this fraction of its limit (not one a save)


def enabled() -> bool:
    """Whether models are stored and taken from the store (``BONDLIFT_MODEL_STORE``)."""
    return os.environ.get(STORE_ENVIRONMENT, "1").strip().lower() not in {"0", "no", "off",
                                                                            "false"}


def cache_limit() -> float:
    """The most the stored models may take (bytes): ``BONDLIFT_CACHE_LIMIT`` megabytes.

    Raises
    ------
    ModelError
        The variable is not a positive number of megabytes.
    """
    from bondlift.errors import ModelError

    text = os.environ.get(LIMIT_ENVIRONMENT, "").strip()
    if not text:
        return DEFAULT_LIMIT_MB * 1e6
    try:
        megabytes = float(text)
    except ValueError:
        megabytes = math.nan
    if not (math.isfinite(megabytes) and megabytes > 0):
        shown = text if len(text) <= 40 else f"{text[:37]}..."
        raise ModelError(f"must be a positive number of megabytes, got {shown!r}",
                         f"environment variable {LIMIT_ENVIRONMENT}")
    return megabytes * 1e6


def store_path(key: object) -> Path:
    """The file a model stored under ``key`` is kept in.

    Parameters
    ----------
    key
        What the caller's model is made of (its ``repr`` is hashed): equal keys, in the
        same package source and library versions, name the same file.
    """
    digest = hashlib.sha256(repr((FORMAT, key, _fingerprint())).encode()).hexdigest()
    return cache_directory() / "models" / f"{digest[:32]}.pickle"


def load(key: object) -> Any | None:
    """The object stored under ``key``, or ``None`` (not stored, unreadable, store off).

    Parameters
    ----------
    key
        As for :func:`store_path`.
    """
    if not enabled():
        return None
    path = store_path(key)
    try:
        content = path.read_bytes()
    except OSError:
        return None
    digest, body = content[:DIGEST_SIZE], content[DIGEST_SIZE:]
    if hashlib.sha256(body).digest() != digest:  # damaged (a bit flipped, truncated)
        return None
    try:
        value = pickle.loads(body)
    except Exception:  # noqa: BLE001 - any unreadable file is compiled again, not an error
        return None
    with contextlib.suppress(OSError):
        os.utime(path)  # used now: the last to be evicted
    return value


def save(key: object, value: object) -> Path | None:
    """Store ``value`` under ``key`` (atomically); the file, or ``None`` if not stored.

    A store that cannot be written (read-only cache, full disk) or a value that cannot
    be pickled is not an error: the next process compiles again.

    Parameters
    ----------
    key
        As for :func:`store_path`.
    value
        A picklable object (a compiled model and what goes with it).
    """
    if not enabled():
        return None
    path = store_path(key)
    try:
        content = pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL)
        path.parent.mkdir(parents=True, exist_ok=True)
        with atomic_write(path, "wb") as handle:
            handle.write(hashlib.sha256(content).digest() + content)
    except Exception:  # noqa: BLE001 - see above: storing is an optimisation only
        return None
    # nor is tidying up (a bad limit: `bondlift cache` names it)
    with contextlib.suppress(Exception):
        evict(cache_limit(), keep=path)
    return path


def evict(limit: float, keep: Path | None = None) -> tuple[int, int]:
    """Remove the least recently used stored models while they take more than ``limit``.

    Down to :data:`EVICTED_TO` of it, so that not every save evicts; the models stored
    by an earlier package source or library version, never used again, go first.

    Parameters
    ----------
    limit
        Bytes the stored models may take (:func:`cache_limit`).
    keep
        A file never removed (the one just stored).

    Returns
    -------
    tuple
        (files, bytes) removed.
    """
    stored = []
    for path in (cache_directory() / "models").glob("*.pickle"):
        try:
            status = path.stat()
        except OSError:  # removed meanwhile by another process
            continue
        stored.append((status.st_mtime, status.st_size, path))
    total = sum(size for _, size, _ in stored)
    if total <= limit:
        return 0, 0
    files = removed = 0
    for _, size, path in sorted(stored):
        if total - removed <= EVICTED_TO * limit:
            break
        if path == keep:
            continue
        try:
            path.unlink()
        except OSError:
            continue
        files, removed = files + 1, removed + size
    return files, removed


def cache_usage() -> dict[str, tuple[int, int]]:
    """What the cache folder holds: kind -> (files, bytes).

    Kinds: ``"native"`` (compiled libraries, :mod:`bondlift.numerics.native`),
    ``"models"`` (this store), ``"fmu"`` (exported FMU builds), ``"other"``.
    """
    root = cache_directory()
    usage = {kind: (0, 0) for kind in ("native", "models", "fmu", "other")}
    if not root.is_dir():
        return usage
    for path in root.rglob("*"):
        if not path.is_file():
            continue
        top = path.relative_to(root).parts[0]
        kind = top if top in ("models", "fmu") else "native" if path.suffix == ".so" \
            else "other"
        files, size = usage[kind]
        usage[kind] = (files + 1, size + path.stat().st_size)
    return usage


def clear_cache() -> tuple[int, int]:
    """Remove what bondlift wrote to the cache folder; the next run compiles again.

    That is the compiled libraries (``*.so``), the stored models (``models/``) and the
    FMU builds (``fmu/``); any other file is left alone (the folder may be one the user
    named).

    Returns
    -------
    tuple
        (files, bytes) removed.
    """
    root = cache_directory()
    if not root.is_dir():
        return 0, 0
    ours = [*root.glob("*.so"), *root.glob(".*.part")]
    for folder in ("models", "fmu"):
        ours += [path for path in (root / folder).rglob("*") if path.is_file()]
    files = size = 0
    for path in ours:
        size += path.stat().st_size
        path.unlink()
        files += 1
    for folder in ("models", "fmu"):  # their emptied sub-folders, deepest first
        inner = sorted((p for p in (root / folder).rglob("*") if p.is_dir()),
                       key=lambda p: len(p.parts), reverse=True)
        for path in [*inner, root / folder]:
            if path.is_dir() and not any(path.iterdir()):
                path.rmdir()
    return files, size


@cache
def _fingerprint() -> tuple[str, ...]:
    """The package's source (hashed) and the versions a compiled model depends on."""
    package = Path(__file__).resolve().parent.parent
    digest = hashlib.sha256()
    for source in sorted(package.rglob("*.py")):
        digest.update(str(source.relative_to(package)).encode())
        digest.update(source.read_bytes())
    versions = []
    for distribution in ("casadi", "sympy", "numpy"):
        try:
            versions.append(metadata.version(distribution))
        except metadata.PackageNotFoundError:
            versions.append("")
    return (digest.hexdigest(), sys.version, *versions)


# hashed as this module loads, with the code this process runs: a long-lived process
# (an explorer) whose package is edited or upgraded later still stores under its own
_fingerprint()
