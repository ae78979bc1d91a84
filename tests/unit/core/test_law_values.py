"""BondGraph.add refuses constant laws that make a model unphysical, naming element and key
(the netlist loader checks the same through core.elements.check_law_value)."""

import pytest

from bondlift import BondGraph
from bondlift.errors import ModelError


@pytest.mark.parametrize(("kind", "law", "value", "message"), [
    ("I", "inertia", -2.0, "inertia must be > 0"),
    ("I", "inertia", 0.0, "inertia must be > 0"),
    ("C", "compliance", 0.0, "compliance must be > 0"),
    ("C", "stiffness", -1.0, "stiffness must be >= 0"),
    ("R", "resistance", -0.5, "resistance must be >= 0"),
    ("C", "stiffness", float("inf"), "finite"),
])
def test_unphysical_constant_law_is_refused(kind, law, value, message):
    graph = BondGraph("model")
    with pytest.raises(ModelError, match=message) as caught:
        graph.add("element", kind, **{law: value})
    assert "element 'element'" in str(caught.value) and law in str(caught.value)


def test_laws_in_parameters_are_checked_later():
    graph = BondGraph("model")
    graph.parameter("mass", 2.0)
    graph.add("body", "I", inertia="mass")   # a symbol: bounded where it is bound
    graph.add("free", "R", resistance=0.0)   # zero resistance is allowed
    assert set(graph.elements) == {"body", "free"}
