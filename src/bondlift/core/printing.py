"""Printing equation systems and expressions: text in bondlift's grammar, and LaTeX.

:func:`to_text` prints any expression so that the netlist parser reads it back;
:func:`system_text` and :func:`system_latex` print an
:class:`~bondlift.core.equations.EquationSystem` for people (``bondlift equations``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import sympy as sp

from bondlift.core.expressions import TIME, symbol

if TYPE_CHECKING:
    from bondlift.core.equations import EquationSystem


def system_text(system: EquationSystem) -> str:
    """The state equations as text, one line per state.

    The eliminated storage, the ideal constraints and the solved algebraic loops follow
    as comments.

    Parameters
    ----------
    system
        The equations to print.
    """
    rates, _ = system.explicit()
    lines = [f"model {system.name!r}: {len(system.states)} states, "
             f"{len(system.parameters)} parameters"]
    for state, rate in zip(system.states, rates, strict=True):
        lines.append(f"d({state.name})/dt = {to_text(rate)}")
    substitution = system.substitution()
    for storage in system.dependent:
        integral = storage.integral.xreplace(substitution)
        lines.append(f"# {storage.element} (derivative causality, eliminated): "
                     f"{storage.unknown} = d({to_text(integral)})/dt")
    for constraint in system.constraints:
        flow = constraint.flow.xreplace(substitution)
        lines.append(f"# {constraint.element} (ideal constraint): multiplier "
                     f"{constraint.unknown} holds {to_text(flow)} = "
                     f"{to_text(constraint.target)}")
    for loop in system.loops:
        lines.append(f"# algebraic loop solved symbolically: {', '.join(loop.elements)}")
    return "\n".join(lines)

def system_latex(system: EquationSystem) -> str:
    """The state equations as a LaTeX ``align`` environment.

    Parameters
    ----------
    system
        The equations to print.
    """
    rates, _ = system.explicit()
    names = _latex_names(system)
    rows = []
    for state, rate in zip(system.states, rates, strict=True):
        lhs = rf"\frac{{d {names[state.symbol]}}}{{dt}}"
        rows.append(f"{lhs} &= {sp.latex(rate, symbol_names=names)}")
    return "\\begin{align}\n" + " \\\\\n".join(rows) + "\n\\end{align}"



def to_text(expression: sp.Expr) -> str:
    """Print a sympy expression in bondlift's expression grammar (re-parseable).

    Parameters
    ----------
    expression
        The expression; ``parse_expression(to_text(expression))`` gives it back.
    """
    return _GrammarPrinter().doprint(expression)


class _GrammarPrinter(sp.printing.str.StrPrinter):
    def _print_Heaviside(self, expr):
        argument = expr.args[0]
        start = sp.solve(argument, TIME)
        if len(start) == 1 and sp.simplify(argument - (TIME - start[0])) == 0:
            return f"step({self._print(start[0])})"
        # step(a) is Heaviside(t - a): the switching time is a = t - argument
        return f"step({self._print(TIME - argument)})"

    def _print_Min(self, expr):
        return "min(" + ", ".join(self._print(a) for a in expr.args) + ")"

    def _print_Max(self, expr):
        return "max(" + ", ".join(self._print(a) for a in expr.args) + ")"

    def _print_Abs(self, expr):
        return f"abs({self._print(expr.args[0])})"

    def _print_Float(self, expr):
        return repr(float(expr))

    def _print_Pi(self, expr):
        return "pi"


def _latex_names(system: EquationSystem) -> dict[sp.Symbol, str]:
    names: dict[sp.Symbol, str] = {}
    symbols: set[sp.Symbol] = set()
    for _, expression in system.definitions:
        symbols |= expression.free_symbols
    symbols |= {s.symbol for s in system.states} | {symbol(p) for p in system.parameters}
    for sym in symbols:
        head, dot, tail = sym.name.rpartition(".")
        if dot:
            escaped = head.replace("_", r"\_")
            names[sym] = rf"{tail}_{{\mathrm{{{escaped}}}}}"
        else:
            names[sym] = sym.name.replace("_", r"\_") if len(sym.name) > 1 else sym.name
    return names


