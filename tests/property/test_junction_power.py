"""Properties of junction structures drawn by Hypothesis: power balance and order.

A structure is a tree of 0- and 1-junctions (types alternate along direct bonds and TFs
and repeat across GYs, so every storage element is integral), each junction carrying an
I and a C, optionally an R and a source, every bond drawn either way. Hypothesis draws
each of these choices (the number of junctions, the tree, the links, the directions, the
moduli and laws, the state and time the powers are evaluated at) from its own strategy,
so a failing structure shrinks to a smallest one: fewer junctions, plain bonds, no R or
source, bonds drawn tail to head.

- At any state, every junction's powers sum to zero and every TF and GY passes power
  through unchanged.
- Adding the same elements and bonds in another order changes neither the causality
  (which element sets the effort on each bond) nor the state equations.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp
from hypothesis import find, given, settings
from hypothesis import strategies as st

from bondlift import BondGraph, assign_causality, derive_equations
from bondlift.core.expressions import TIME, symbol

OPPOSITE = {"0": "1", "1": "0"}
POSITIVE = st.floats(0.5, 2.0)
MODULI = st.floats(0.2, 3.0)
UNIT = st.floats(-1.0, 1.0)


@dataclass(frozen=True)
class Structure:
    """Elements ``(name, type, laws)`` and bonds ``(tail, head)``, in insertion order."""

    elements: tuple[tuple[str, str, tuple[tuple[str, float | str], ...]], ...]
    bonds: tuple[tuple[str, str], ...]

    def graph(self, name: str = "drawn") -> BondGraph:
        bg = BondGraph(name)
        for element, kind, laws in self.elements:
            bg.add(element, kind, **dict(laws))
        for tail, head in self.bonds:
            bg.connect(tail, head)
        return bg


# One junction's storage, optional resistor and source, and which of their bonds are
# drawn towards the junction instead of away from it. ``None`` and ``False`` come first,
# so a failing structure shrinks to storage only, bonds drawn away from the junction.
LEAVES = st.fixed_dictionaries({
    "inertia": POSITIVE,
    "stiffness": POSITIVE,
    "resistance": st.none() | POSITIVE,
    "source": st.booleans(),
    "towards": st.tuples(st.booleans(), st.booleans(), st.booleans(), st.booleans()),
})
# A junction joined to an earlier one (``parent`` modulo the junctions so far) by a bond
# or a two-port. A list of these, so shrinking can drop any junction, not only the last.
LINKS = st.fixed_dictionaries({
    "parent": st.integers(0, 10),
    "link": st.sampled_from(["bond", "TF", "GY"]),
    "modulus": MODULI,
    "towards_parent": st.booleans(),
    "leaves": LEAVES,
})


@st.composite
def structures(draw, max_junctions: int = 6) -> Structure:
    return structure_of(draw(st.sampled_from("10")), draw(LEAVES),
                        draw(st.lists(LINKS, max_size=max_junctions - 1)))


def structure_of(first_kind: str, first_leaves: dict, links: list[dict]) -> Structure:
    """The structure a drawing describes (a plain function: Hypothesis draws only data)."""
    elements: list[tuple[str, str, tuple]] = [("j0", first_kind, ())]
    bonds: list[tuple[str, str]] = []
    kinds = [first_kind]
    leaves = [first_leaves]
    for index, spec in enumerate(links, start=1):
        parent = spec["parent"] % index
        kinds.append(kinds[parent] if spec["link"] == "GY" else OPPOSITE[kinds[parent]])
        leaves.append(spec["leaves"])
        junction, parent_name = f"j{index}", f"j{parent}"
        elements.append((junction, kinds[-1], ()))
        first, second = (junction, parent_name) if spec["towards_parent"] else \
            (parent_name, junction)
        if spec["link"] == "bond":
            bonds.append((first, second))
        else:  # power passes through a two-port: into it on one side, out on the other
            two_port = f"{spec['link'].lower()}{index}"
            elements.append((two_port, spec["link"], (("modulus", spec["modulus"]),)))
            bonds += [(first, two_port), (two_port, second)]
    for index, (kind, leaf) in enumerate(zip(kinds, leaves, strict=True)):
        junction = f"j{index}"
        attached = [(f"i{index}", "I", (("inertia", leaf["inertia"]),)),
                    (f"c{index}", "C", (("stiffness", leaf["stiffness"]),))]
        if leaf["resistance"] is not None:
            attached.append((f"r{index}", "R", (("resistance", leaf["resistance"]),)))
        if leaf["source"]:  # a source the junction's storage does not fight
            law = ("effort", "sin(t)") if kind == "1" else ("flow", "cos(t)")
            attached.append((f"s{index}", "Se" if kind == "1" else "Sf", (law,)))
        for (name, element, laws), towards in zip(attached, leaf["towards"], strict=False):
            elements.append((name, element, laws))
            bonds.append((name, junction) if towards else (junction, name))
    return Structure(tuple(elements), tuple(bonds))


@st.composite
def structures_at_a_state(draw):
    """A structure, a time (s) and a value of each storage element's state."""
    structure = draw(structures())
    storage = [name for name, kind, _ in structure.elements if kind in ("I", "C")]
    states = {name: draw(UNIT) for name in storage}
    return structure, draw(st.floats(0.0, 3.0)), states


def numeric_values(system, time: float, states: dict[str, float]) -> dict:
    values = {TIME: sp.Float(time)}
    values.update({s.symbol: sp.Float(states[s.name.split(".")[0]]) for s in system.states})
    values.update({symbol(n): v for n, v in system.parameters.items()})
    for variable, expression in system.definitions:
        values[variable] = sp.Float(float(expression.xreplace(values)))
    return values


@settings(max_examples=40, deadline=None)
@given(structures_at_a_state())
def test_junctions_and_two_ports_conserve_power(case):
    structure, time, states = case
    causal = assign_causality(structure.graph())
    assert causal.derivative_storage == []
    system = derive_equations(causal)
    values = numeric_values(system, time, states)
    flat = causal.graph

    def power(index):
        return float(values[symbol(f"e_{index + 1}")] * values[symbol(f"f_{index + 1}")])

    for name, element in flat.elements.items():
        bonds = flat.bonds_of(name)
        if element.kind.is_junction:
            balance = sum(power(i) if flat.bonds[i].head == name else -power(i) for i in bonds)
            scale = sum(abs(power(i)) for i in bonds) + 1e-12
            assert abs(balance) <= 1e-9 * scale, name
        if element.kind.is_two_port:
            (inward,) = (i for i in bonds if flat.bonds[i].head == name)
            (outward,) = (i for i in bonds if flat.bonds[i].tail == name)
            p_in, p_out = power(inward), power(outward)
            assert abs(p_in - p_out) <= 1e-9 * (abs(p_in) + 1e-12), name


def causality_by_bond(structure: Structure) -> dict[tuple[str, str], str]:
    causal = assign_causality(structure.graph())
    return {(b.tail, b.head): setter
            for b, setter in zip(causal.graph.bonds, causal.effort_setter, strict=True)}


def rates_at(structure: Structure, time: float, states: dict[str, float]) -> dict:
    system = derive_equations(assign_causality(structure.graph()))
    rates, _ = system.explicit()
    values = numeric_values(system, time, states)
    return {s.name: float(rate.xreplace(values)) for s, rate in zip(system.states, rates,
                                                                     strict=True)}


@st.composite
def reordered(draw):
    """A structure at a state, and the same structure with its elements and bonds added
    in other orders (shrinking towards the original order)."""
    structure, time, states = draw(structures_at_a_state())
    other = Structure(tuple(draw(st.permutations(structure.elements))),
                      tuple(draw(st.permutations(structure.bonds))))
    return structure, other, time, states


@settings(max_examples=25, deadline=None)
@given(reordered())
def test_insertion_order_changes_neither_causality_nor_equations(case):
    structure, other, time, states = case
    assert causality_by_bond(other) == causality_by_bond(structure)
    first, second = rates_at(structure, time, states), rates_at(other, time, states)
    assert first.keys() == second.keys()
    for name, rate in first.items():
        assert abs(second[name] - rate) <= 1e-12 * (1 + abs(rate)), name


def test_a_failing_structure_shrinks_to_the_smallest():
    # a property that fails wherever there is a gyrator: Hypothesis reports a smallest
    # such structure, junctions (two, or three where the shrinker stops early) joined by
    # the gyrator, storage only, every law 1.0, every bond drawn tail to head
    smallest = find(structures(), lambda s: any(kind == "GY" for _, kind, _ in s.elements),
                    settings=settings(database=None, max_examples=1000, derandomize=True))
    kinds = [kind for _, kind, _ in smallest.elements]
    assert kinds.count("GY") == 1 and set(kinds) <= {"0", "1", "GY", "I", "C"}
    assert 2 <= kinds.count("0") + kinds.count("1") <= 3
    assert {value for _, _, laws in smallest.elements for _, value in laws} == {1.0}
    assert all(not tail.startswith(("i", "c")) for tail, _ in smallest.bonds)
