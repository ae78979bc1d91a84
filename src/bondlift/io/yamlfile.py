"""Reading YAML input files defensively: one place for lift files and netlists.

A file is read only if it is a regular file of at most :data:`MAX_FILE_BYTES`, in UTF-8
without NUL characters; its YAML is parsed by a safe loader that refuses duplicate keys
(YAML silently keeps the last one), more than :data:`MAX_ALIASES` aliases (a few hundred
bytes of nested aliases expand to billions of strings) and nesting deeper than
:data:`MAX_DEPTH`. Every error is one :class:`~bondlift.errors.ModelError` line that says
where and quotes at most a short excerpt.
"""

from __future__ import annotations

import stat
from pathlib import Path
from typing import Any

import yaml

from bondlift.errors import ModelError

MAX_FILE_BYTES = 5_000_000  # bytes of one input file
MAX_ALIASES = 100  # YAML aliases (*name) in one file
MAX_DEPTH = 50  # nesting of mappings and lists


def read_text(path: str | Path) -> str:
    """The text of the input file ``path``, checked.

    Parameters
    ----------
    path
        A lift file or netlist.

    Raises
    ------
    ModelError
        Not a regular file (a folder, a device such as /dev/zero, missing), larger than
        :data:`MAX_FILE_BYTES`, not UTF-8 text or containing NUL characters.
    """
    path = Path(path)
    try:
        info = path.stat()
    except OSError as exc:
        raise ModelError(f"cannot read it: {exc.strerror or exc}", str(path)) from None
    if not stat.S_ISREG(info.st_mode):
        raise ModelError("is not a regular file; give a .yaml lift file or netlist", str(path))
    if info.st_size > MAX_FILE_BYTES:
        raise ModelError(f"is {info.st_size} bytes, more than the limit of {MAX_FILE_BYTES}",
                         str(path))
    try:
        with path.open("rb") as handle:
            data = handle.read(MAX_FILE_BYTES + 1)
    except OSError as exc:
        raise ModelError(f"cannot read it: {exc.strerror or exc}", str(path)) from None
    if len(data) > MAX_FILE_BYTES:
        raise ModelError(f"is more than {MAX_FILE_BYTES} bytes", str(path))
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ModelError(f"is not UTF-8 text (byte {exc.start}); give a YAML text file",
                         str(path)) from None
    if "\x00" in text:
        raise ModelError(f"contains a NUL character (byte {text.index(chr(0))}): not a text "
                         "file", str(path))
    return text


class _StrictLoader(yaml.SafeLoader):
    """A safe loader that refuses duplicate keys, alias floods and deep nesting."""

    def __init__(self, stream: str) -> None:
        super().__init__(stream)
        self._aliases = 0
        self._depth = 0

    def compose_node(self, parent: Any, index: Any) -> Any:
        if self.check_event(yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_ALIASES:
                mark = self.peek_event().start_mark
                raise _RefusedError(f"more than {MAX_ALIASES} YAML aliases (*name) at line "
                               f"{mark.line + 1}: aliases can expand without bound; write the "
                               "values out")
        self._depth += 1
        if self._depth > MAX_DEPTH:
            mark = self.peek_event().start_mark
            raise _RefusedError(f"nested more than {MAX_DEPTH} levels deep at line {mark.line + 1}")
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node: Any, deep: bool = False) -> Any:
        seen: dict[Any, int] = {}
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                hash(key)
            except TypeError:  # an unhashable key: the base class says so
                continue
            line = key_node.start_mark.line + 1
            if key in seen:
                raise _RefusedError(f"duplicate key {str(key)[:40]!r} at line {line} (first at "
                               f"line {seen[key]}): YAML would keep only the last; remove "
                               "one")
            seen[key] = line
        return super().construct_mapping(node, deep=deep)


class _RefusedError(Exception):
    pass


def load_yaml(text: str, where: str = "") -> Any:
    """YAML text as Python data, through :class:`_StrictLoader`.

    Parameters
    ----------
    text
        The YAML.
    where
        What it is, for messages (a file name).

    Raises
    ------
    ModelError
        A syntax error (with its line), a duplicate key, too many aliases, nesting too
        deep: one line.
    """
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 - a SafeLoader subclass
    except _RefusedError as exc:
        raise ModelError(str(exc), where) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = f" at line {mark.line + 1}" if mark is not None else ""
        problem = " ".join(str(getattr(exc, "problem", None) or exc).split())[:120]
        raise ModelError(f"not valid YAML{line}: {problem}", where) from None
    except RecursionError:
        raise ModelError(f"nested too deeply (more than {MAX_DEPTH} levels)", where) from None
