"""The content of a lift's bond-graph diagram, kept in the model store by structure.

What :func:`~bondlift.reporting.diagram_model.diagram_content` finds in a lift's bond
graph (its components, bonds, causal strokes and signals) depends on the lift's
:func:`~bondlift.scissor.simulation.lift_structure` only, never on its numbers (the
diagram names parameters, it shows no values). So it is kept in the model store
(:mod:`bondlift.numerics.model_store`) beside the compiled model, and a later process
draws the ``bond_graph`` figure of any lift of that structure without building the
graph (and without sympy).
"""

from __future__ import annotations

from bondlift.numerics import model_store
from bondlift.reporting.diagram_data import DiagramContent
from bondlift.scissor.simulation import lift_structure
from bondlift.scissor.spec import LiftSpec


def lift_diagram(spec: LiftSpec) -> DiagramContent:
    """The diagram content of ``spec``'s bond graph at component level, stored or built.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    DiagramContent
        As :func:`~bondlift.reporting.diagram_model.diagram_content` of
        :func:`~bondlift.scissor.assembly.build_lift_graph` gives it.
    """
    key = ("scissor-lift diagram", lift_structure(spec))
    stored = model_store.load(key)
    if isinstance(stored, DiagramContent):
        return stored
    from bondlift.reporting.diagram import graph_of
    from bondlift.reporting.diagram_model import diagram_content

    content = diagram_content(graph_of(spec))
    model_store.save(key, content)
    return content
