"""Signal sensors: a measurement of any expression of the parent, as a signal.

Blocks follow :mod:`bondlift.library.control.signals`.
"""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.errors import ModelError


def sensor(expression: str, name: str = "Sensor") -> BondGraph:
    """A measurement: exposes any expression of the parent as the signal ``value``.

    Parameters
    ----------
    expression
        An expression in the parent's names: an effort, flow or state
        (``"motor.speed"``, ``"carriage.f"``, ``"spring.q"``), a signal, or any
        formula of them.
    name
        Component name.

    Returns
    -------
    BondGraph
        A component with the declared input ``measured``, bound by default to
        ``expression`` (a binding ``inputs={"measured": ...}`` replaces it), and the
        signal ``value`` (units of the measured quantity).
    """
    if not isinstance(expression, str | int | float) or isinstance(expression, bool):
        raise ModelError(f"must be an expression, got {expression!r}", f"{name}: expression")
    block = BondGraph(name)
    block.declare_input("measured", expression)
    block.signal("value", "measured")
    return block
