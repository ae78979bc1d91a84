"""Switching times of inputs of time alone: where an integrator must restart.

``step()``, ``min``/``max``/``clip``, ``abs`` and ``sign`` of expressions that depend on
time but not on the state (set-point profiles, timed loads) switch at times known
before the run; the integrator restarts there instead of stepping over them.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import casadi as ca
import numpy as np

from bondlift.numerics.evaluation import at_points, over_points

if TYPE_CHECKING:  # sympy loads where a model is compiled, not where a stored one runs
    import sympy as sp

    from bondlift.numerics.codegen import CasadiTranslator


def switching_function(expressions: Sequence[sp.Expr], translator: CasadiTranslator,
                       t: ca.SX, x: ca.SX, p: ca.SX, unknowns: ca.SX) -> ca.Function | None:
    """The switching functions of ``expressions``, zero where an input of time switches.

    Parameters
    ----------
    expressions
        The model's expressions (definitions and rates) to search for switches.
    translator
        Sympy to CasADi translation in the full-state symbols.
    t, x, p
        Symbols of time (s), the full state and the parameters.
    unknowns
        Symbols of the implicit unknowns: a switch that depends on them, or on ``x``,
        is not an input of time alone and is left out.

    Returns
    -------
    casadi.Function or None
        A function of ``(t, p)``, or ``None`` where nothing switches.
    """
    import sympy as sp

    candidates = set()
    for expression in expressions:
        for atom in expression.atoms(sp.Heaviside, sp.Abs, sp.sign):
            candidates.add(atom.args[0])
        for atom in expression.atoms(sp.Min, sp.Max):
            arguments = atom.args
            candidates |= {a - b for a, b in zip(arguments[:-1], arguments[1:], strict=True)}
    functions = []
    for candidate in candidates:
        value = translator(candidate)
        independent = not ca.depends_on(value, x) and not (
            unknowns.numel() and ca.depends_on(value, unknowns))
        if independent and ca.depends_on(value, t):
            functions.append(value)
    if not functions:
        return None
    return ca.Function("switching", [t, p], [ca.vertcat(*functions)])


EXPANSION_LIMIT = 400_000
"""Instructions of an expanded map at the most (about 0.2 s to build, a few MB)."""


class PointMaps:
    """A function of one point ``f(t, ..., p)`` mapped over N points, for any N.

    A map evaluates its function point by point (a fixed cost of about 0.1 us a point
    in CasADi's virtual machine, more than a small function itself costs). The second
    time a count is asked for, an SX function's map is expanded into one function of
    all the points (the same operations in the same order, so the same numbers, 10-15
    times faster); a count used once, as in a single run from the command line, never
    pays for building the expansion. MX functions, and maps larger than
    :data:`EXPANSION_LIMIT` instructions, stay point by point.

    Parameters
    ----------
    function
        A CasADi function whose last input is the parameter vector (shared).
    """

    def __init__(self, function: ca.Function) -> None:
        self.function = function
        self._maps: dict[int, tuple[ca.Function, bool]] = {}

    def __call__(self, count: int) -> ca.Function:
        """The function mapped over ``count`` points (see :func:`over_points`)."""
        cached = self._maps.get(count)
        if cached is None:
            mapped = over_points(self.function, count)
            self._maps[count] = (mapped, False)
            return mapped
        mapped, final = cached
        if not final:
            expandable = self.function.is_a("SXFunction") and \
                count * self.function.n_instructions() <= EXPANSION_LIMIT
            mapped = mapped.expand() if expandable else mapped
            self._maps[count] = (mapped, True)
        return mapped


class Breakpoints:
    """The switching times of one model, found on any grid (mapped functions cached).

    Parameters
    ----------
    function
        ``switching(t, p)``: every input of time alone that switches, as one column
        (:func:`switching_function`); ``None`` where nothing switches.
    """

    def __init__(self, function: ca.Function | None) -> None:
        self.function = function
        self._maps = PointMaps(function) if function is not None else None

    def __call__(self, parameters: np.ndarray, grid: np.ndarray) -> np.ndarray:
        """Times (s) in ``grid``'s span where an input of time alone switches.

        Found as sign changes of the switching functions between grid points, refined by
        bisection; two switches within one output interval are not resolved.
        """
        if self._maps is None:
            return np.zeros(0)
        values = at_points(self._maps(len(grid)), grid, parameters)
        times: list[float] = []
        for row, series in enumerate(values):
            sign = np.sign(series)
            zero = sign == 0
            # a run of exact zeros (a function at rest, e.g. max(0, t - t0)) switches where
            # it starts and where it ends
            times += [float(grid[k]) for k in np.nonzero(zero[1:] & ~zero[:-1])[0] + 1]
            times += [float(grid[k]) for k in np.nonzero(zero[:-1] & ~zero[1:])[0]]
            for k in np.nonzero(sign[:-1] * sign[1:] < 0)[0]:
                times.append(self._bisect(row, float(grid[k]), float(grid[k + 1]), sign[k],
                                          parameters))
        return np.unique(np.array(times))

    def _bisect(self, row: int, low: float, high: float, sign: float,
                parameters: np.ndarray) -> float:
        function = self.function
        if function is None:
            return high  # nothing switches: no bisection was asked for
        for _ in range(60):
            middle = 0.5 * (low + high)
            value = float(function(middle, parameters)[row])
            if np.sign(value) == sign:
                low = middle
            else:
                high = middle
            if high - low <= 1e-13 * max(1.0, abs(high)):
                break
        return high
