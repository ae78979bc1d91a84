"""The signal-domain convention of the control library, and expression helpers.

Blocks
------
A control block is a component :class:`~bondlift.core.graph.BondGraph` built from
signals and integrators only: no power bonds and no ports. What a block reads are its
*declared inputs*, bound by the parent when it places the block::

    bg.instantiate("pid", pid(kp=20, ti=2, td=0.1, limit=24),
                   inputs={"error": "reference.value - lift.height"})

and what it gives are its signals, ``pid.output``, ``pid.integral``, ... in the parent.
A controller's actuating signal is always ``output``; a block with an output limit
also gives the value before the limit as ``unlimited``.

Units
-----
Numbers may be given in SI or as strings with units (``"2 s"``); a value whose units
cannot be known in advance (a gain, a set-point) accepts any units and is converted to
SI base units. Signals carry SI values; a block's docstring gives the units of each.

Expressions
-----------
The functions available in expressions (``min``, ``max``, ``clip``, ``sign``, ``step``,
``sqrt``, ``abs``, ...) are those of :mod:`bondlift.core.expressions`; ``step(a)`` is the
unit step at time ``a`` (1 for ``t >= a``). :func:`piecewise_linear` writes a table
lookup (linear interpolation, held constant beyond the ends) as such an expression.
"""

from __future__ import annotations

from collections.abc import Sequence

from bondlift.errors import ModelError


def piecewise_linear(argument: str, points: Sequence[str], values: Sequence[str]) -> str:
    """Expression of the linear interpolation of a table, constant beyond its ends.

    ``values[0] + sum_j (values[j+1] - values[j]) clip((x - points[j]) /
    (points[j+1] - points[j]), 0, 1)``: exactly ``values[j]`` at ``points[j]``, linear
    between, continuous everywhere (its slope jumps at the points).

    Parameters
    ----------
    argument
        Expression of the abscissa x (any units).
    points
        Expressions (names or numbers) of the abscissae, increasing, at least one; units
        of ``argument``.
    values
        Expressions of the values at ``points`` (any units), as many as ``points``.

    Returns
    -------
    str
        The expression.

    Raises
    ------
    ModelError
        ``points`` and ``values`` differ in length or are empty.
    """
    if not points or len(points) != len(values):
        raise ModelError(f"needs as many values as points (at least one), got {len(points)} "
                         f"points and {len(values)} values", "piecewise_linear")
    terms = [f"({values[0]})"]
    for j in range(len(points) - 1):
        terms.append(f"(({values[j + 1]}) - ({values[j]}))*clip((({argument}) - ({points[j]}))"
                     f"/(({points[j + 1]}) - ({points[j]})), 0, 1)")
    return " + ".join(terms)
