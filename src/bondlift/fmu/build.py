"""Compile an FMU's sources with the machine's C compiler and pack the archive.

The compiler is the one of bondlift's native code (:func:`bondlift.numerics.native.compiler`:
``$CC``, else ``gcc`` or ``cc``), and compiled libraries are cached the same way: in
``<cache>/fmu`` (:func:`bondlift.numerics.native.cache_directory`), named by a hash of
the sources, the compiler and its flags, written under a temporary name and renamed into
place. Nothing is downloaded.
"""

from __future__ import annotations

import hashlib
import os
import platform
import subprocess
import sys
import tempfile
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path

from bondlift.errors import BondliftError
from bondlift.io.files import atomic_write
from bondlift.numerics.native import cache_directory, compiler

FLAGS = ("-fPIC", "-fvisibility=hidden", "-std=c99", "-D_POSIX_C_SOURCE=200809L")
"""Flags of every object, besides its optimisation (:func:`bondlift.fmu.csource.optimisation`)."""
PARALLEL = 2  # compiler processes at once (the generated files are independent)
NO_COMPILER = ("no C compiler found: install gcc (or clang), or set CC to one; an FMU's "
               "binary is compiled on this machine")


class FmuError(BondliftError):
    """An FMU cannot be built here (no C compiler, unsupported platform, failed build)."""


def platform_folder() -> tuple[str, str]:
    """The FMI 2.0 ``binaries/`` folder of this platform and its library suffix.

    Raises
    ------
    FmuError
        A platform FMI 2.0 names no folder for (32-bit, or not Linux, macOS, Windows).
    """
    bits = "64" if sys.maxsize > 2**32 else "32"
    system = platform.system()
    if bits == "64" and system == "Linux":
        return "linux64", ".so"
    if bits == "64" and system == "Darwin":
        return "darwin64", ".dylib"
    if system == "Windows":
        return f"win{bits}", ".dll"
    raise FmuError(f"no FMI 2.0 binary folder for {system} {bits}-bit", "FMU export")


def compiled_library(identifier: str, sources: Mapping[str, str],
                     flags: Mapping[str, Sequence[str]]) -> Path:
    """The shared library of ``sources`` (name to C text), from the cache or compiled.

    Parameters
    ----------
    identifier
        The FMU's model identifier (the library's name).
    sources
        The ``.c`` and ``.h`` files.
    flags
        Optimisation flags of each ``.c`` file (default ``-O1``); :data:`FLAGS` are added.

    Raises
    ------
    FmuError
        No C compiler is found, or compiling fails.
    """
    tool = compiler()
    if tool is None:
        raise FmuError(NO_COMPILER, "FMU export")
    _, suffix = platform_folder()
    commands = {name: [tool, *flags.get(name, ("-O1",)), *FLAGS]
                for name in sorted(sources) if name.endswith(".c")}
    digest = hashlib.sha256(repr((tool, _version(tool), commands, sorted(sources.items())))
                            .encode()).hexdigest()[:24]
    directory = cache_directory() / "fmu"
    target = directory / f"{identifier}-{digest}{suffix}"
    if target.exists():
        return target
    try:
        directory.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix="bondlift-fmu-") as work:
            folder = Path(work)
            for name, text in sources.items():
                (folder / name).write_text(text)
            objects = [str(folder / f"{name[:-2]}.o") for name in commands]
            _run_all([[*command, "-c", str(folder / name), "-o", str(folder / f"{name[:-2]}.o")]
                      for name, command in commands.items()])
            partial = directory / f".{target.name}.{os.getpid()}.part"
            _run_all([[tool, "-shared", *objects, "-o", str(partial), "-lm"]])
            os.replace(partial, target)  # atomic: a concurrent build wins or loses whole
    except OSError as exc:
        raise FmuError(f"cannot compile into {directory}: {exc.strerror or exc}; set "
                       "BONDLIFT_CACHE to a writable folder", "FMU export") from None
    return target


def pack(path: str | Path, description: bytes, library: Path, folder: str,
         identifier: str, suffix: str, sources: Mapping[str, str],
         documentation: str = "") -> Path:
    """Write the FMU archive at ``path`` (atomically).

    Parameters
    ----------
    path
        The ``.fmu`` file.
    description
        ``modelDescription.xml``.
    library
        The compiled shared library.
    folder, identifier, suffix
        ``binaries/<folder>/<identifier><suffix>`` is where the library goes.
    sources
        Files for ``sources/``.
    documentation
        Text of ``documentation/index.html`` (none if empty).
    """
    target = Path(path)
    with atomic_write(target, "wb") as handle, \
            zipfile.ZipFile(handle, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("modelDescription.xml", description)
        archive.write(library, f"binaries/{folder}/{identifier}{suffix}")
        for name, text in sources.items():
            archive.writestr(f"sources/{name}", text)
        if documentation:
            archive.writestr("documentation/index.html", documentation)
    return target


def _run_all(commands: Sequence[Sequence[str]]) -> None:
    """Run the compiler commands, at most :data:`PARALLEL` at once."""
    pending = list(commands)
    running: list[tuple[Sequence[str], subprocess.Popen]] = []
    while pending or running:
        while pending and len(running) < PARALLEL:
            command = pending.pop(0)
            running.append((command, subprocess.Popen(command, stdout=subprocess.PIPE,
                                                      stderr=subprocess.PIPE, text=True)))
        command, process = running.pop(0)
        _, errors = process.communicate()
        if process.returncode != 0:
            for _, other in running:
                other.kill()
                other.wait()
            raise FmuError(f"{Path(command[0]).name} failed: {errors.strip()[:400]}",
                           "FMU export")


def _version(tool: str) -> str:
    try:
        return subprocess.run([tool, "--version"], capture_output=True, text=True,
                              timeout=30).stdout
    except (OSError, subprocess.SubprocessError):
        return ""
