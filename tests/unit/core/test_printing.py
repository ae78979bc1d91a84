"""Printing expressions and equation systems (core/printing.py).

Expressions printed by :func:`to_text` must parse back to the same expression; the
system text names every state rate, eliminated storage and constraint.
"""

import sympy as sp

from bondlift import BondGraph, derive_equations
from bondlift.core.expressions import parse_expression
from bondlift.core.printing import system_latex, system_text, to_text


def test_expressions_round_trip_through_the_grammar():
    for text in ("3*step(0.5) + min(x, 2)", "max(a, b) - abs(c)", "2.5e-3*sin(pi*t)",
                 "step(t - (t0 + 1))", "step(2*t)"):
        expression = parse_expression(text, "test")
        assert sp.simplify(parse_expression(to_text(expression), "test") - expression) == 0


def test_system_text_lists_states_and_eliminated_storage():
    bg = BondGraph("rigid")
    bg.add("force", "Se", effort=1.0)
    bg.add("j", "1")
    bg.add("first", "I", inertia=2.0)
    bg.add("second", "I", inertia=3.0)  # rigidly joined: derivative causality
    bg.connect("force", "j")
    bg.connect("j", "first")
    bg.connect("j", "second")
    system = derive_equations(bg)
    text = system_text(system)
    assert text.splitlines()[0] == "model 'rigid': 1 states, 0 parameters"
    assert "(derivative causality, eliminated)" in text
    assert system.to_text() == text
    latex = system_latex(system)
    assert latex.startswith("\\begin{align}") and latex.rstrip().endswith("\\end{align}")
