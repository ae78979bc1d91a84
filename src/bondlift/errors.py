"""Exceptions of bondlift.

Every error a user can cause derives from :class:`BondliftError`. Each carries
``where`` (the file, element, bond, key or parameter at fault) and a message
that says what to do; ``str(err)`` is the one line the command line prints.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterable
from typing import Any


class BondliftError(Exception):
    """Base class of all errors raised for bad input or failed analysis.

    Parameters
    ----------
    message
        What is wrong and what to do about it.
    where
        The element, bond, key, parameter or file at fault (may be empty).
    """

    def __init__(self, message: str, where: str = "") -> None:
        self.message = message
        self.where = where = _shortened(where)
        super().__init__(f"{where}: {message}" if where else message)

    def located(self, prefix: str) -> BondliftError:
        """Return a copy of this error with ``prefix`` (e.g. a file name) in front of ``where``."""
        where = f"{prefix}: {self.where}" if self.where else prefix
        clone = type(self).__new__(type(self))
        BondliftError.__init__(clone, self.message, where)
        for key, value in self.__dict__.items():
            if key not in ("message", "where", "args"):
                setattr(clone, key, value)
        return clone


WHERE_LIMIT = 200
"""Characters of an error's ``where`` at the most; a longer one (a name thousands of
characters long, from hostile input) keeps its start and its end, so the message stays
one short line."""


def _shortened(where: str) -> str:
    if len(where) <= WHERE_LIMIT:
        return where
    return f"{where[:WHERE_LIMIT - 61]}\u2026{where[-60:]}"


class ModelError(BondliftError):
    """A bond graph description is invalid (unknown element, bad bond, missing parameter)."""


class ExpressionError(BondliftError):
    """An expression is malformed, unsafe or refers to an unknown name."""


class UnitError(BondliftError):
    """A quantity has unknown or incompatible units."""


class CausalityError(BondliftError):
    """Causality cannot be assigned consistently (a causal conflict).

    Attributes
    ----------
    diagnostics
        The :class:`~bondlift.core.causality.Diagnostic` records that caused the error.
    """

    diagnostics: list = []


class AlgebraicLoopError(BondliftError):
    """An algebraic loop could not be solved symbolically (e.g. it is nonlinear)."""


class SimulationError(BondliftError):
    """The numerical solver failed; the partial result is attached as ``partial``.

    An application may attach its own view of it too (the lift's ``partial_run``).
    """

    # a numerics Result and an application's partial run: typed Any because errors sit
    # below every layer that defines them
    partial: Any = None
    partial_run: Any = None


class PivotGrowthError(SimulationError):
    """A run where the implicit solves' static pivots no longer hold.

    The pivot order, chosen at the model's initial configuration, let the LU's
    multipliers grow too large on the way: compile the model with the sparse QR instead
    (``compile_system(pivoting=False)``).
    """


class NetlistError(BondliftError):
    """A netlist (YAML) file is malformed."""


def closest(name: str, candidates: Iterable[str]) -> str | None:
    """The candidate closest to ``name`` (difflib), or ``None``.

    The one look-up every "unknown name" message uses.

    Parameters
    ----------
    name
        The name given.
    candidates
        The valid names.
    """
    match = difflib.get_close_matches(str(name), [str(c) for c in candidates], n=1)
    return match[0] if match else None


def did_you_mean(name: str, candidates: Iterable[str]) -> str:
    """``" (did you mean 'x'?)"`` for the :func:`closest` candidate to ``name``, or ``""``.

    Parameters
    ----------
    name
        The name given.
    candidates
        The valid names.
    """
    match = closest(name, candidates)
    return f" (did you mean {match!r}?)" if match is not None and match != name else ""


def check_bound(value: float, minimum: float, strict: bool, where: str) -> None:
    """Raise ModelError if ``value`` is below ``minimum`` (or equal to it when ``strict``).

    Parameters
    ----------
    value, minimum
        The number and its bound, in one unit.
    strict
        Whether ``value == minimum`` is out of bounds too.
    where
        The parameter, for the message.
    """
    if value < minimum or (strict and value == minimum):
        relation = ">" if strict else ">="
        raise ModelError(f"must be {relation} {minimum:g}, got {value:g}", where)
