"""CompiledModel.states_of_kind: states chosen by their energy variable, not their name."""

import pytest

from bondlift import BondGraph, compile_system, derive_equations
from bondlift.errors import ModelError


def oscillator() -> BondGraph:
    bg = BondGraph("oscillator")
    bg.add("mass", "I", inertia=2.0)
    bg.add("spring", "C", stiffness=50.0)
    bg.add("node", "1")
    bg.connect("node", "mass")
    bg.connect("node", "spring")
    bg.integrator("travel", "node.f", 0.0)
    return bg


def test_states_are_sorted_by_kind():
    model = compile_system(derive_equations(oscillator()))
    assert model.states_of_kind("momentum") == ["mass.p"]
    assert model.states_of_kind("displacement") == ["spring.q"]
    assert model.states_of_kind("integrator") == ["travel"]


def test_unknown_kind_is_refused():
    model = compile_system(derive_equations(oscillator()))
    with pytest.raises(ModelError, match="momentum, displacement or integrator"):
        model.states_of_kind("flux")
