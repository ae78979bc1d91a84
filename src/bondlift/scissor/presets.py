"""Ready-made lifts: YAML lift files shipped in ``bondlift/presets``, loaded on first use."""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from importlib import resources
from typing import Any

from bondlift.errors import ModelError, closest
from bondlift.scissor.spec import LiftSpec, parse_lift


class _PresetRegistry(Mapping[str, LiftSpec]):
    """Lifts shipped as YAML files in a package folder, parsed once each."""

    def __init__(self, package: str = "bondlift.presets") -> None:
        self._package = package
        self._cache: dict[str, LiftSpec] = {}

    def _files(self) -> dict[str, Any]:
        folder = resources.files(self._package)
        return {item.name[:-len(".yaml")]: item for item in folder.iterdir()
                if item.name.endswith(".yaml")}

    def __getitem__(self, name: str) -> LiftSpec:
        if name not in self._cache:
            files = self._files()
            if name not in files:
                raise KeyError(name)
            self._cache[name] = parse_lift(files[name].read_text(encoding="utf-8"),
                                           source=f"preset {name!r}")
        return self._cache[name]

    def __iter__(self) -> Iterator[str]:
        return iter(sorted(self._files()))

    def __len__(self) -> int:
        return len(self._files())

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self._files()


PRESETS: Mapping[str, LiftSpec] = _PresetRegistry()
"""Ready-made lifts by name (``paper-2stage``, ``simscape-3stage``, ``en1570-table``, ...)."""


def preset_names() -> list[str]:
    """The names of the presets, sorted."""
    return list(PRESETS)


def load_preset(name: str) -> LiftSpec:
    """The preset lift ``name``.

    Parameters
    ----------
    name
        One of :func:`preset_names`.

    Returns
    -------
    LiftSpec

    Raises
    ------
    ModelError
        No preset of that name (the message lists the presets and the closest match).
    """
    names = preset_names()
    if name not in names:
        close = closest(name, names)
        hint = f"; did you mean {close!r}?" if close else ""
        raise ModelError(f"unknown preset {name!r}{hint} (presets: {', '.join(names)})",
                         "preset")
    return PRESETS[name]
