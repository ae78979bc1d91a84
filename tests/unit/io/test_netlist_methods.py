"""The netlist's list of integration methods is the solver's (io sits below numerics in
the layers, so it keeps its own copy for load-time messages; this keeps them equal)."""

from bondlift.io import netlist
from bondlift.numerics import methods


def test_netlist_accepts_exactly_the_solver_methods():
    assert netlist.METHODS == methods.METHODS
