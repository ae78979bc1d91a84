"""Quantities with units, converted to SI numbers with pint.

Model files give numbers in SI or strings with units (``"50 N/m"``, ``"0.5 mH"``).
Everything inside bondlift is a plain float in SI base units.
"""

from __future__ import annotations

import math
import os
import re
import sys
from functools import cache, lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

from bondlift.errors import UnitError

if TYPE_CHECKING:
    import pint

STANDARD_GRAVITY = 9.80665
"""Standard gravity g_n (m/s^2)."""


@cache
def registry() -> pint.UnitRegistry:
    """The shared pint registry, made on first use.

    pint takes about 0.3 s to import and set up, so it is loaded only when a quantity
    with units is read (plain numbers are SI and need none). Its parsed unit definitions
    are cached beside the native code (``$BONDLIFT_CACHE/../pint``, default
    ``~/.cache/bondlift/pint``).
    """
    pint = _import_pint()
    options = {"autoconvert_offset_to_baseunit": True}
    folder = _pint_cache()
    try:
        made = pint.UnitRegistry(**options, cache_folder=folder) if folder else None
    except (OSError, ValueError):  # an unusable cache: parse the definitions afresh
        made = None
    made = made if made is not None else pint.UnitRegistry(**options)
    made.define("rpm = revolution / minute")
    return made


def _import_pint():
    import importlib

    if "pint" in sys.modules or "dask" in sys.modules:
        return importlib.import_module("pint")
    # pint.compat imports dask (0.1 s) only to recognise dask arrays, which bondlift never
    # gives it: hide dask while pint is imported (a module set to None is "not installed")
    sys.modules["dask"] = None
    try:
        return importlib.import_module("pint")
    finally:
        if sys.modules.get("dask", ...) is None:
            del sys.modules["dask"]


def _pint_cache() -> Path | None:
    native = os.environ.get("BONDLIFT_CACHE")
    folder = (Path(native).parent if native else Path.home() / ".cache" / "bondlift") / "pint"
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    return folder if os.access(folder, os.W_OK) else None


@lru_cache(maxsize=1024)
def _parse(text: str) -> pint.Quantity:
    return registry().Quantity(text)


MAX_QUANTITY_LENGTH = 200  # characters of a quantity text
_LARGE_POWER = re.compile(r"(\*\*|\^)\s*[-+(]?\s*(\d{3,}|\d*\.\d*\s*(\*\*|\^)|\d+\s*(\*\*|\^))")
_NUMBER = r"^\s*[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?"
_QUANTITY_TEXT = re.compile(_NUMBER + r"\s+[A-Za-z]")
_NUMBER_TEXT = re.compile(_NUMBER + r"\s*$")


def is_quantity_text(text: str) -> bool:
    """True for text like ``"50 N/m"``: a number, a space, then units (not an expression).

    Parameters
    ----------
    text
        The text of a value.
    """
    return bool(_QUANTITY_TEXT.match(text))


def unit_of(text: str) -> str | None:
    """The unit part of a quantity text (``"50 N/m"`` -> ``"N/m"``), ``None`` for others.

    Parameters
    ----------
    text
        The text of a value.
    """
    found = _QUANTITY_TEXT.match(text) if isinstance(text, str) else None
    return text[found.end() - 1:].strip() if found else None


def to_si(value: float | int | str, where: str, dimension: str | None = None) -> float:
    """Convert ``value`` to a float in SI base units.

    Parameters
    ----------
    value
        A number (taken as SI) or a string such as ``"4 m"`` or ``"1e8 N/m"``.
    where
        The key or parameter the value belongs to, for error messages.
    dimension
        Expected unit (e.g. ``"m"``, ``"kg"``, ``"N/m"``); a string value whose units
        do not match raises :class:`UnitError`. ``None`` accepts any units.

    Returns
    -------
    float
        The magnitude in SI base units (radians for angles).
    """
    if isinstance(value, bool):
        raise UnitError(f"{_excerpt(value)} is not a quantity", where)
    if isinstance(value, int | float):
        try:  # NaN and inf pass: the caller says what they mean there (none, no limit)
            return float(value)
        except OverflowError:  # an integer beyond double precision
            raise UnitError(f"{_excerpt(value)} overflows double precision", where) from None
    if not isinstance(value, str) or not (_QUANTITY_TEXT.match(value) or _NUMBER_TEXT.match(value)):
        raise UnitError(f"{_excerpt(value)} is not a number or a quantity with units "
                        "(write e.g. '4 m' or '50 N/m')", where)
    if _NUMBER_TEXT.match(value):  # a bare number (YAML reads 1e8 as text) is SI
        try:  # (the pattern's whitespace is Unicode's, wider than float's: '0\x1f')
            number = float(value)
        except ValueError:
            raise UnitError(f"{_excerpt(value)} is not a number or a quantity with units "
                            "(write e.g. '4 m' or '50 N/m')", where) from None
        if not math.isfinite(number):
            raise UnitError(f"{_excerpt(value)} overflows double precision", where)
        return number
    quantity = parsed_quantity(value, where)
    pint = _import_pint()
    if not isinstance(quantity, pint.Quantity):
        return _finite(float(quantity), value, where)
    if dimension is not None:
        expected = _parse(f"1 {dimension}") if dimension else _parse("1")
        if quantity.dimensionality != expected.dimensionality:
            raise UnitError(f"{_excerpt(value)} has units of {quantity.dimensionality}, expected "
                            f"{dimension} ({expected.dimensionality})", where)
    return _finite(float(quantity.to_base_units().magnitude), value, where)


def parsed_quantity(text: str, where: str) -> Any:
    """``text`` as pint reads it, after the screening every quantity text passes.

    Parameters
    ----------
    text
        The text of a value, e.g. ``"5 mm/turn"``.
    where
        The key or parameter the value belongs to, for error messages.

    Raises
    ------
    UnitError
        Longer than :data:`MAX_QUANTITY_LENGTH`, a unit power of three digits or more (pint
        evaluates powers exactly: ``'9**9**9'`` would never finish), or not a quantity
        with known units.
    """
    if len(text.strip()) > MAX_QUANTITY_LENGTH or _LARGE_POWER.search(text):
        raise UnitError(f"{_excerpt(text)} is not a quantity bondlift reads: at most "
                        f"{MAX_QUANTITY_LENGTH} characters, unit powers of at most two digits",
                        where)
    pint = _import_pint()
    try:
        return _parse(text.strip())
    except pint.errors.DimensionalityError as exc:
        raise UnitError(f"unit mismatch in {_excerpt(text)}: {str(exc)[:200]}", where) from None
    except Exception:
        raise UnitError(f"{_excerpt(text)} is not a number or a quantity with known units "
                        "(e.g. '4 m', '50 N/m')", where) from None


def _finite(number: float, value: object, where: str) -> float:
    if not math.isfinite(number):
        raise UnitError(f"{_excerpt(value)} is not a finite number", where)
    return number


def _excerpt(value: object) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:60] + f"... ({len(text)} characters)"
