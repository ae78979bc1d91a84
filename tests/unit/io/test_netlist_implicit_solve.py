"""The netlist's ``simulate: {implicit_solve: lu | qr}``: which solve the compile uses.

Reference: the key's documented values; the exact 2-stage lift (ideal loops) compiled
both ways, whose right-hand sides agree at its start to 1e-12 relative (the same system
solved by two backward-stable factorisations).
"""

import casadi as ca
import numpy as np
import pytest

from bondlift import compile_system, derive_equations
from bondlift.errors import NetlistError
from bondlift.io.netlist import SimulationOptions


def test_the_lu_is_the_default_and_qr_can_be_asked_for():
    assert SimulationOptions.from_mapping({}).pivoting
    chosen = SimulationOptions.from_mapping({"implicit_solve": "qr"})
    assert not chosen.pivoting
    assert chosen.to_mapping()["implicit_solve"] == "qr"
    assert "implicit_solve" not in SimulationOptions.from_mapping({}).to_mapping()
    assert SimulationOptions.from_mapping(chosen.to_mapping()).implicit_solve == "qr"


@pytest.mark.parametrize("value", ["QR", "cholesky", 1, None])
def test_another_value_is_refused_naming_the_key(value):
    with pytest.raises(NetlistError, match="simulate.implicit_solve") as raised:
        SimulationOptions.from_mapping({"implicit_solve": value})
    assert "lu, qr" in str(raised.value)


def test_both_solves_give_the_same_rates():
    from bondlift.scissor.assembly import build_lift_graph
    from bondlift.scissor.presets import load_preset

    system = derive_equations(build_lift_graph(load_preset("paper-2stage")))
    lu = compile_system(system, pivoting=SimulationOptions.from_mapping({}).pivoting)
    qr = compile_system(system, pivoting=SimulationOptions.from_mapping(
        {"implicit_solve": "qr"}).pivoting)
    assert lu.pivots != (None, None) and qr.pivots == (None, None)
    start = lu.initial_state()
    found, expected = (np.array(ca.Function("rates", [m.t, m.x, m.p], [m.rhs_expression])(
        0.0, start, m.defaults)).ravel() for m in (lu, qr))
    assert np.allclose(found, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
