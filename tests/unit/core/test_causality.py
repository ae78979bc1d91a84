import numpy as np
import pytest

from bondlift import BondGraph, assign_causality, compile_system, derive_equations, simulate
from bondlift.errors import CausalityError


def junction_with(kind: str, *leaves: tuple[str, str, dict]) -> BondGraph:
    bg = BondGraph("case")
    bg.add("j", kind)
    for name, element, laws in leaves:
        bg.add(name, element, **laws)
        if element in ("Se", "Sf", "MSe", "MSf"):
            bg.connect(name, "j")
        else:
            bg.connect("j", name)
    return bg


def test_two_effort_sources_on_a_zero_junction_conflict_names_both():
    bg = junction_with("0", ("s1", "Se", {"effort": 1}), ("s2", "Se", {"effort": 2}))
    with pytest.raises(CausalityError) as info:
        assign_causality(bg)
    message = str(info.value)
    assert "s1" in message and "s2" in message
    assert info.value.diagnostics[0].kind == "conflict"


def test_two_flow_sources_on_a_one_junction_conflict():
    bg = junction_with("1", ("v1", "Sf", {"flow": 1}), ("v2", "Sf", {"flow": 2}))
    with pytest.raises(CausalityError, match="v1|v2"):
        assign_causality(bg)


def test_rigidly_coupled_inertias_derivative_causality_is_reported_not_patched():
    bg = junction_with("1", ("force", "Se", {"effort": 1}), ("m1", "I", {"inertia": 1}),
                       ("m2", "I", {"inertia": 2}))
    causal = assign_causality(bg)
    assert causal.storage_causality("m1") == "integral"
    assert causal.derivative_storage == ["m2"]
    (note,) = [d for d in causal.diagnostics if d.kind == "derivative"]
    assert note.elements == ("m2",)
    system = derive_equations(causal)
    assert [s.name for s in system.states] == ["m1.p"]
    assert [d.element for d in system.dependent] == ["m2"]
    # eliminated exactly: the pair moves as one mass of 3 kg under 1 N
    result = simulate(compile_system(system), 2.0, 0.5, rtol=1e-10, atol=1e-12)
    assert np.allclose(result["m1.f"], result.time / 3.0, rtol=1e-9)
    assert np.allclose(result["m2.e"], 2.0 / 3.0, rtol=1e-9)  # the force that drags m2
    assert np.allclose(result["m2.p"], 2.0 * result.time / 3.0, rtol=1e-9)


def test_flow_source_forces_inertia_into_derivative_causality():
    bg = junction_with("1", ("v", "Sf", {"flow": 1}), ("m", "I", {"inertia": 1}))
    assert assign_causality(bg).derivative_storage == ["m"]


DIVIDER_ELEMENTS = (("source", "Se", {"effort": "E"}), ("series1", "1", {}),
                    ("node", "0", {}), ("series3", "1", {}), ("r1", "R", {"resistance": "R1"}),
                    ("r2", "R", {"resistance": "R2"}), ("r3", "R", {"resistance": "R3"}),
                    ("cap", "C", {"compliance": "Cap"}))
DIVIDER_BONDS = (("source", "series1"), ("series1", "r1"), ("series1", "node"),
                 ("node", "r2"), ("node", "series3"), ("series3", "r3"), ("series3", "cap"))


def resistive_divider(element_order=None, bond_order=None) -> BondGraph:
    """E -- R1 -- node(R2 to ground) -- R3 -- C: resistors in an algebraic loop.

    ``element_order`` and ``bond_order`` permute the order elements and bonds are added.
    """
    bg = BondGraph("divider")
    for name, value in (("E", 10.0), ("R1", 1.0), ("R2", 2.0), ("R3", 0.5), ("Cap", 0.1)):
        bg.parameter(name, value)
    for index in element_order or range(len(DIVIDER_ELEMENTS)):
        name, kind, laws = DIVIDER_ELEMENTS[index]
        bg.add(name, kind, **laws)
    for index in bond_order or range(len(DIVIDER_BONDS)):
        bg.connect(*DIVIDER_BONDS[index])
    return bg


def test_algebraic_loop_is_reported_with_resistors_and_solved_exactly():
    causal = assign_causality(resistive_divider())
    loops = causal.algebraic_loops
    assert loops and set(loops[0].elements) >= {"r1"}
    system = derive_equations(causal)
    assert system.loops, "the linear loop is solved symbolically"
    (rate,), _ = system.explicit()
    # Thevenin: q' = (E R2/(R1+R2) - q/C) / (R1 R2/(R1+R2) + R3)

    from bondlift.core.expressions import symbol

    values = {symbol("E"): 10, symbol("R1"): 1, symbol("R2"): 2, symbol("R3"): 0.5,
              symbol("Cap"): 0.1, symbol("cap.q"): 0.3}
    thevenin = (10 * 2 / 3 - 0.3 / 0.1) / (2 / 3 + 0.5)
    assert float(rate.xreplace(values)) == pytest.approx(thevenin, rel=1e-12)
    result = simulate(compile_system(system), 1.0, 0.1, rtol=1e-10, atol=1e-12)
    tau = (2 / 3 + 0.5) * 0.1
    expected = 0.1 * (20 / 3) * (1 - np.exp(-result.time / tau))
    assert np.allclose(result["cap.q"], expected, rtol=1e-7, atol=1e-10)


def test_user_fixed_stroke_is_honoured():
    bg = BondGraph("fixed")
    bg.add("v", "Sf", flow=1)
    bg.add("j", "0")
    bg.add("r", "R", resistance=2)
    bg.add("c", "C", stiffness=1)
    bg.connect("v", "j")
    bg.connect("j", "r", stroke="tail")  # effort acts on j: the resistor sets the effort
    bg.connect("j", "c")
    causal = assign_causality(bg)
    assert causal.resistor_causality("r") == "resistance"
    assert causal.storage_causality("c") == "derivative"


def test_fixed_stroke_against_a_source_is_a_conflict():
    bg = BondGraph("against")
    bg.add("s", "Se", effort=1)
    bg.add("r", "R", resistance=1)
    bg.connect("s", "r", stroke="tail")
    with pytest.raises(CausalityError, match="'s'"):
        assign_causality(bg)


@pytest.mark.parametrize(("element_order", "bond_order"), [
    ((7, 6, 5, 4, 3, 2, 1, 0), None),                   # elements last to first
    (None, (6, 5, 4, 3, 2, 1, 0)),                      # bonds last to first
    ((4, 0, 7, 2, 5, 1, 6, 3), (3, 6, 0, 4, 1, 5, 2)),  # both interleaved
])
def test_insertion_order_changes_neither_storage_causality_nor_equations(element_order,
                                                                        bond_order):
    # which resistor of the algebraic loop is solved for is a free choice (and may follow
    # the insertion order); the storage causality, the loop and the equations are not
    reference = assign_causality(resistive_divider())
    permuted = assign_causality(resistive_divider(element_order, bond_order))
    assert permuted.storage_causality("cap") == reference.storage_causality("cap")
    assert {d.kind for d in permuted.diagnostics} == {d.kind for d in reference.diagnostics}
    assert {frozenset(loop.elements) for loop in permuted.algebraic_loops} == \
        {frozenset(loop.elements) for loop in reference.algebraic_loops}
    from bondlift.core.expressions import symbol

    values = {symbol("E"): 10, symbol("R1"): 1, symbol("R2"): 2, symbol("R3"): 0.5,
              symbol("Cap"): 0.1, symbol("cap.q"): 0.3}
    (reference_rate,), _ = derive_equations(reference).explicit()
    (permuted_rate,), _ = derive_equations(permuted).explicit()
    assert float(permuted_rate.xreplace(values)) == \
        pytest.approx(float(reference_rate.xreplace(values)), rel=1e-14)


def test_describe_lists_storage_and_diagnostics():
    text = assign_causality(resistive_divider()).describe()
    assert "cap (C): integral" in text and "algebraic_loop" in text
