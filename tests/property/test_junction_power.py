"""Property: random valid junction structures conserve power, and causality is repeatable.

Structures are random trees of 0- and 1-junctions (types alternate along direct
bonds and TFs, and repeat across GYs, so every storage element is integral),
each junction carrying an I and a C, optionally an R and a source, with bond
directions drawn at random. At random states every junction's powers sum to
zero and every TF and GY passes power through unchanged.
"""

import random

import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from bondlift import BondGraph, assign_causality, derive_equations
from bondlift.core.expressions import TIME, symbol


@st.composite
def structures(draw):
    count = draw(st.integers(1, 6))
    seed = draw(st.integers(0, 2**31 - 1))
    rng = random.Random(seed)
    bg = BondGraph("random")
    kinds = {}

    def bond(a, b):
        if rng.random() < 0.5:
            bg.connect(a, b)
        else:
            bg.connect(b, a)

    for index in range(count):
        name = f"j{index}"
        if index == 0:
            kinds[name] = rng.choice("01")
            bg.add(name, kinds[name])
        else:
            parent = f"j{rng.randrange(index)}"
            link = rng.choice(["bond", "TF", "GY"])
            same = link == "GY"
            kinds[name] = kinds[parent] if same else ("1" if kinds[parent] == "0" else "0")
            bg.add(name, kinds[name])
            if link == "bond":
                bond(parent, name)
            else:
                two_port = f"{link.lower()}{index}"
                bg.add(two_port, link, modulus=round(rng.uniform(0.2, 3.0), 3))
                bg.connect(parent, two_port) if rng.random() < 0.5 else bg.connect(name, two_port)
                tail = bg.bonds[-1].tail
                bg.connect(two_port, name if tail == parent else parent)
        for element, laws in (("I", {"inertia": rng.uniform(0.5, 2)}),
                              ("C", {"stiffness": rng.uniform(0.5, 2)})):
            bg.add(f"{element.lower()}{index}", element, **laws)
            bond(name, f"{element.lower()}{index}")
        if rng.random() < 0.6:
            bg.add(f"r{index}", "R", resistance=rng.uniform(0.1, 2))
            bond(name, f"r{index}")
        if rng.random() < 0.5:
            source = "Se" if kinds[name] == "1" else "Sf"
            law = {"effort": "sin(t)"} if source == "Se" else {"flow": "cos(t)"}
            bg.add(f"s{index}", source, **law)
            bond(name, f"s{index}")
    return bg, seed


def numeric_values(system, rng) -> dict:
    values = {TIME: rng.uniform(0, 3)}
    values.update({state.symbol: rng.uniform(-1, 1) for state in system.states})
    values.update({symbol(n): v for n, v in system.parameters.items()})
    for variable, expression in system.definitions:
        values[variable] = sp.Float(float(expression.xreplace(values)))
    return values


@settings(max_examples=40, deadline=None)
@given(structures())
def test_junctions_and_two_ports_conserve_power(case):
    graph, seed = case
    causal = assign_causality(graph)
    assert causal.derivative_storage == []
    system = derive_equations(causal)
    values = numeric_values(system, random.Random(seed))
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
            inward, outward = (i for i in bonds if flat.bonds[i].head == name), \
                (i for i in bonds if flat.bonds[i].tail == name)
            p_in, p_out = power(next(inward)), power(next(outward))
            assert abs(p_in - p_out) <= 1e-9 * (abs(p_in) + 1e-12), name


@settings(max_examples=25, deadline=None)
@given(structures())
def test_causality_assignment_is_repeatable(case):
    graph, _ = case
    assert assign_causality(graph).effort_setter == assign_causality(graph).effort_setter
