"""Quantities with units, converted to SI numbers with pint.

Model files give numbers in SI or strings with units (``"50 N/m"``, ``"0.5 mH"``).
Everything inside bondlift is a plain float in SI base units.
"""

from __future__ import annotations

import math
import re
from functools import lru_cache

import pint

from bondlift.errors import UnitError

STANDARD_GRAVITY = 9.80665
"""Standard gravity g_n (m/s^2)."""

_REGISTRY: pint.UnitRegistry = pint.UnitRegistry(autoconvert_offset_to_baseunit=True)
_REGISTRY.define("rpm = revolution / minute")


def registry() -> pint.UnitRegistry:
    """The shared pint registry."""
    return _REGISTRY


@lru_cache(maxsize=1024)
def _parse(text: str) -> pint.Quantity:
    return _REGISTRY.Quantity(text)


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
        raise UnitError(f"{value!r} is not a quantity", where)
    if isinstance(value, int | float):
        return float(value)
    if not isinstance(value, str) or not (_QUANTITY_TEXT.match(value) or _NUMBER_TEXT.match(value)):
        raise UnitError(f"{value!r} is not a number or a quantity with units "
                        "(write e.g. '4 m' or '50 N/m')", where)
    if _NUMBER_TEXT.match(value):  # a bare number (YAML reads 1e8 as text) is SI
        number = float(value)
        if not math.isfinite(number):
            raise UnitError(f"{_excerpt(value)} overflows double precision", where)
        return number
    if len(value.strip()) > MAX_QUANTITY_LENGTH or _LARGE_POWER.search(value):
        # pint evaluates powers exactly: '9**9**9' would never finish
        raise UnitError(f"{_excerpt(value)} is not a quantity bondlift reads: at most "
                        f"{MAX_QUANTITY_LENGTH} characters, unit powers of at most two digits",
                        where)
    try:
        quantity = _parse(value.strip())
    except pint.errors.DimensionalityError as exc:
        raise UnitError(f"unit mismatch in {value!r}: {exc}", where) from None
    except Exception:
        raise UnitError(f"{value!r} is not a number or a quantity with known units "
                        "(e.g. '4 m', '50 N/m')", where) from None
    if not isinstance(quantity, pint.Quantity):
        return _finite(float(quantity), value, where)
    if dimension is not None:
        expected = _parse(f"1 {dimension}") if dimension else _parse("1")
        if quantity.dimensionality != expected.dimensionality:
            raise UnitError(f"{value!r} has units of {quantity.dimensionality}, expected "
                            f"{dimension} ({expected.dimensionality})", where)
    return _finite(float(quantity.to_base_units().magnitude), value, where)


def _finite(number: float, value: str, where: str) -> float:
    if not math.isfinite(number):
        raise UnitError(f"{_excerpt(value)} is not a finite number", where)
    return number


def _excerpt(text: str) -> str:
    return repr(text) if len(text) <= 60 else repr(text[:60]) + f"... ({len(text)} characters)"
