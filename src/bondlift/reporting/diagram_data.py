"""What a bond-graph diagram shows, as plain data: nodes, power bonds, signals.

:func:`~bondlift.reporting.diagram_model.diagram_content` fills a :class:`DiagramContent`
from a bond graph; :mod:`bondlift.reporting.diagram` lays it out and draws it. Kept apart
from both so that a stored content (of a lift, in the model store) is read and drawn
without the bond-graph engine (and sympy).
"""

from __future__ import annotations

from dataclasses import dataclass, field

DERIVATIVE = "eliminated (derivative causality, solved from the motion)"
CONSTRAINT = "ideal constraint (Lagrange multiplier)"
"""The words of ``bondlift causality`` for the two highlighted kinds of element."""


@dataclass(frozen=True)
class Node:
    """One thing drawn with a label.

    Attributes
    ----------
    name
        Full (flat, dotted) name: ``A1.px``; for an instance its path ``A1``.
    kind
        Element type (``"I"``, ``"MTF"``, ``"1"``, ...), ``"component"``,
        ``"integrator"`` or ``"input"``.
    label
        The text drawn: ``TYPE:name`` (``I:px``), ``0``/``1`` for junctions, the
        instance name for a component.
    detail
        A second line: the modulus of TF/GY/MTF/MGY, the component type of an instance.
    derivative, constraint
        Storage in derivative causality; an ideal constraint (its effort a multiplier).
        For a component: how many of its elements are.
    ports
        Exposed port names of this element (inside-component view), for the port tags.
    """

    name: str
    kind: str
    label: str
    detail: str = ""
    derivative: int = 0
    constraint: int = 0
    ports: tuple[str, ...] = ()

    @property
    def is_junction(self) -> bool:
        return self.kind in ("0", "1")

    @property
    def is_signal(self) -> bool:
        return self.kind in ("integrator", "input")


@dataclass(frozen=True)
class PowerBond:
    """A power bond as drawn: half-arrow at ``head``, causal stroke at ``stroke``.

    Attributes
    ----------
    tail, head
        Node names; power positive from tail to head.
    stroke
        The node at the stroked end, the one the effort acts on (``""`` if causality
        could not be assigned).
    index
        Index of the bond in the flat graph (``CausalGraph.effort_setter``).
    ports
        ``(tail port, head port)`` for a bond that ends on a component's port, else ``""``.
    """

    tail: str
    head: str
    stroke: str
    index: int
    ports: tuple[str, str] = ("", "")


@dataclass(frozen=True)
class SignalBond:
    """A signal from ``source`` to ``target`` (a full arrow); ``names`` carry it."""

    source: str
    target: str
    names: tuple[str, ...]


@dataclass
class DiagramContent:
    """Everything a diagram shows.

    Attributes
    ----------
    title
        Model name and view.
    nodes
        By name, in drawing order.
    bonds, signals
        Power and signal bonds.
    causality_note
        Why the strokes are missing, if they are (a causal conflict).
    """

    title: str
    nodes: dict[str, Node] = field(default_factory=dict)
    bonds: list[PowerBond] = field(default_factory=list)
    signals: list[SignalBond] = field(default_factory=list)
    causality_note: str = ""
