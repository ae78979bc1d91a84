"""Printing (core/printing.py), beyond test_printing.py: every function of the grammar,
numbers to the last bit, the constraint and algebraic-loop comments of the system text,
and the LaTeX names of dotted symbols.

References: ``parse_expression(to_text(e)) == e`` exactly (structural equality, not
``simplify``); floats compared bit for bit.
"""

import pytest
import sympy as sp

from bondlift import BondGraph, derive_equations
from bondlift.core.expressions import FUNCTIONS, TIME, parse_expression, symbol
from bondlift.core.printing import system_latex, system_text, to_text

CALLS = {"atan2": "atan2(y, x)", "min": "min(x, y, 2)", "max": "max(x, y)",
         "clip": "clip(x, -1, 1)", "step": "step(0.25)"}


@pytest.mark.parametrize("function", sorted(FUNCTIONS))
def test_every_function_of_the_grammar_prints_back_to_itself(function):
    text = CALLS.get(function, f"{function}(x)")
    expression = parse_expression(f"3*{text} + 1", "test")
    assert parse_expression(to_text(expression), "test") == expression


@pytest.mark.parametrize("value", [1 / 3, 0.1, 2.0**-1074, 1.7976931348623157e308, -5e-324,
                                   6.02214076e23, 9.80665])
def test_numbers_print_to_the_last_bit(value):
    expression = parse_expression(f"{value!r}*x", "test")
    (number,) = (a for a in expression.args if a.is_Number)
    printed = parse_expression(to_text(expression), "test")
    (back,) = (a for a in printed.args if a.is_Number)
    assert float(back) == float(number) == value


def test_a_step_at_a_parameter_prints_as_the_step_it_is():
    expression = parse_expression("2*step(t0 + 1) - step(t)", "test")
    text = to_text(expression)
    assert "step(t0 + 1)" in text
    assert parse_expression(text, "test") == expression
    assert sp.Heaviside(TIME - symbol("t0") - 1, 1) in expression.atoms(sp.Heaviside)


def test_pi_and_powers_read_back():
    expression = parse_expression("pi*x^2 - sqrt(y)/x", "test")
    assert parse_expression(to_text(expression), "test") == expression


def held_mass() -> BondGraph:
    """A pushed mass held at zero velocity by an ideal constraint (its multiplier is the
    holding force)."""
    bg = BondGraph("held")
    bg.add("push", "Se", effort="sin(t)")
    bg.add("j", "1")
    bg.add("mass", "I", inertia=2.0)
    bg.add("hold", "Sf", flow=0, constraint=True)
    bg.connect("push", "j")
    bg.connect("j", "mass")
    bg.connect("hold", "j")
    return bg


def test_system_text_names_an_ideal_constraint_and_its_multiplier():
    system = derive_equations(held_mass())
    text = system_text(system)
    assert "# hold (ideal constraint): multiplier" in text
    assert text.splitlines()[1].startswith("d(mass.p)/dt = ")


def test_system_text_names_a_solved_algebraic_loop():
    bg = BondGraph("divider")
    bg.add("source", "Se", effort=10.0)
    bg.add("series", "1")
    bg.add("node", "0")
    bg.add("r1", "R", resistance=1.0)
    bg.add("r2", "R", resistance=2.0)
    bg.add("last", "1")
    bg.add("r3", "R", resistance=0.5)
    bg.add("cap", "C", compliance=0.1)
    for tail, head in (("source", "series"), ("series", "r1"), ("series", "node"),
                       ("node", "r2"), ("node", "last"), ("last", "r3"), ("last", "cap")):
        bg.connect(tail, head)
    text = system_text(derive_equations(bg))
    (loop,) = [line for line in text.splitlines() if line.startswith("# algebraic loop")]
    assert "r1" in loop


def test_latex_names_dotted_symbols_by_their_element():
    bg = BondGraph("msd")
    bg.parameter("spring_rate", 50.0)
    bg.add("force", "Se", effort=1.0)
    bg.add("j", "1")
    bg.add("mass", "I", inertia=2.0)
    bg.add("spring", "C", stiffness="spring_rate")
    bg.connect("force", "j")
    bg.connect("j", "mass")
    bg.connect("j", "spring")
    latex = system_latex(derive_equations(bg))
    assert r"\frac{d p_{\mathrm{mass}}}{dt}" in latex
    assert r"q_{\mathrm{spring}}" in latex and r"spring\_rate" in latex
