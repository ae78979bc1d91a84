"""Component arguments: numbers in SI or strings with units, checked where they enter.

Every library factory converts its arguments with :func:`quantity`, so a value with the
wrong units, a non-finite value or one of the wrong sign is refused naming the component
and the argument (``"DCMotor: resistance"``) before any graph is built.
"""

from __future__ import annotations

import math

from bondlift.errors import ModelError
from bondlift.units import to_si


def quantity(value: float | str, where: str, dimension: str | None = None, *,
             positive: bool = False, non_negative: bool = False) -> float:
    """Convert a component argument to SI and check its sign.

    Parameters
    ----------
    value
        A number (SI) or a string with units (``"0.5 mH"``).
    where
        ``"Component: parameter"``, for the error message.
    dimension
        Expected units (``"ohm"``, ``"kg*m^2"``, ``""`` for dimensionless) or ``None``
        for any.
    positive, non_negative
        Require ``value > 0`` or ``value >= 0``.

    Returns
    -------
    float
        The value in SI base units.

    Raises
    ------
    ModelError
        The value is not finite or has the wrong sign.
    UnitError
        The units are unknown or do not match ``dimension``.
    """
    number = to_si(value, where, dimension)
    if not math.isfinite(number):
        raise ModelError(f"must be a finite number, got {number!r}", where)
    if positive and not number > 0:
        raise ModelError(f"must be positive, got {number:g}", where)
    if non_negative and number < 0:
        raise ModelError(f"must be non-negative, got {number:g}", where)
    return number


DEFAULT_LOAD_TIME = 0.03
"""Time constant (s) with which the friction of a lossy transmission follows its load:
long against the inertial transients of a drive, short against a move (see
:func:`~bondlift.library.rotational.components.lossy_transformer`)."""


ARMATURE_FLUX = "armature_inductance.p"
"""The state of a :func:`~bondlift.library.electrical.components.dc_motor` holding its
armature's flux linkage L_a i (V s)."""
