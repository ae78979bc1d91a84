"""Safe parsing of model expressions into sympy.

An expression is text such as ``"10*step(0.5)"`` or ``"L/2*sin(theta)"``. It is
*parsed* with :mod:`ast` and translated node by node into sympy; nothing is ever
evaluated as Python. Allowed: numbers, names (parameters, signals, integrators,
``t``, ``pi``), dotted names ``NAME.e``, ``NAME.f``, ``NAME.p``, ``NAME.q``
(and deeper paths into components, ``link1.omega.f``), ``+ - * / ^ **``,
parentheses and the functions in :data:`FUNCTIONS`.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from functools import lru_cache

import sympy as sp

from bondlift.errors import ExpressionError

TIME = sp.Symbol("t", real=True)
"""The time symbol ``t`` (s)."""

RESERVED = frozenset({"t", "pi"})


def symbol(name: str) -> sp.Symbol:
    """Return the sympy symbol bondlift uses for ``name`` (all symbols are real).

    Parameters
    ----------
    name
        A variable, parameter or state name, e.g. ``"mass.p"``.
    """
    return sp.Symbol(name, real=True)


def _step(args: list[sp.Expr]) -> sp.Expr:
    return sp.Heaviside(TIME - args[0], 1)


def _clip(args: list[sp.Expr]) -> sp.Expr:
    return sp.Min(sp.Max(args[0], args[1]), args[2])


def _unary(function: Callable[[sp.Expr], sp.Expr]) -> Callable[[list[sp.Expr]], sp.Expr]:
    return lambda args: function(args[0])


# name -> (number of arguments, or None for "two or more"; builder)
FUNCTIONS: dict[str, tuple[int | None, Callable[[list[sp.Expr]], sp.Expr]]] = {
    "sin": (1, _unary(sp.sin)),
    "cos": (1, _unary(sp.cos)),
    "tan": (1, _unary(sp.tan)),
    "asin": (1, _unary(sp.asin)),
    "acos": (1, _unary(sp.acos)),
    "atan": (1, _unary(sp.atan)),
    "atan2": (2, lambda args: sp.atan2(args[0], args[1])),
    "sinh": (1, _unary(sp.sinh)),
    "cosh": (1, _unary(sp.cosh)),
    "tanh": (1, _unary(sp.tanh)),
    "exp": (1, _unary(sp.exp)),
    "log": (1, _unary(sp.log)),
    "sqrt": (1, _unary(sp.sqrt)),
    "abs": (1, _unary(sp.Abs)),
    "sign": (1, _unary(sp.sign)),
    "min": (None, lambda args: sp.Min(*args)),
    "max": (None, lambda args: sp.Max(*args)),
    "clip": (3, _clip),
    "step": (1, _step),
}

_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: lambda a, b: a**b,
}


def _dotted_name(node: ast.expr) -> str | None:
    if isinstance(node, ast.Name):
        return node.id
    if isinstance(node, ast.Attribute):
        head = _dotted_name(node.value)
        return None if head is None else f"{head}.{node.attr}"
    return None


class _Translator:
    def __init__(self, text: str, where: str) -> None:
        self.text = text
        self.where = where

    def fail(self, what: str) -> ExpressionError:
        return ExpressionError(f"{what} in expression {self.text!r}", self.where)

    def __call__(self, node: ast.expr) -> sp.Expr:
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, int | float):
                raise self.fail(f"constant {node.value!r} is not a number")
            return sp.Integer(node.value) if isinstance(node.value, int) else sp.Float(node.value)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            return _BINARY[type(node.op)](self(node.left), self(node.right))
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub | ast.UAdd):
            operand = self(node.operand)
            return -operand if isinstance(node.op, ast.USub) else operand
        if isinstance(node, ast.Name | ast.Attribute):
            name = _dotted_name(node)
            if name is None:
                raise self.fail("attribute access on something that is not a name")
            if any(part.startswith("__") for part in name.split(".")):
                raise self.fail(f"name {name!r} is not allowed (no double underscores)")
            if name == "pi":
                return sp.pi
            if name == "t":
                return TIME
            if name in FUNCTIONS:
                raise self.fail(f"function {name!r} used without arguments")
            return symbol(name)
        if isinstance(node, ast.Call):
            return self.call(node)
        raise self.fail(f"'{ast.unparse(node)}' is not allowed (only numbers, names, "
                        "+ - * / ^ ** and the documented functions)")

    def call(self, node: ast.Call) -> sp.Expr:
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = ast.unparse(node.func)
            raise self.fail(f"unknown function {name!r} (allowed: {', '.join(sorted(FUNCTIONS))})")
        if node.keywords:
            raise self.fail(f"keyword arguments in call of {node.func.id!r}")
        arity, build = FUNCTIONS[node.func.id]
        args = [self(arg) for arg in node.args]
        if (arity is None and len(args) < 2) or (arity is not None and len(args) != arity):
            wanted = "at least 2" if arity is None else str(arity)
            raise self.fail(f"{node.func.id}() takes {wanted} argument(s), got {len(args)}")
        return build(args)


@lru_cache(maxsize=4096)
def _parse_cached(text: str, where: str) -> sp.Expr:
    source = text.replace("^", "**")
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"malformed expression {text!r}: {exc.msg}", where) from None
    return _Translator(text, where)(tree.body)


def parse_expression(value: str | float | int, where: str = "") -> sp.Expr:
    """Parse an expression (text or number) into a sympy expression.

    Parameters
    ----------
    value
        Expression text, or a plain number.
    where
        What the expression belongs to (element, attribute), for error messages.

    Returns
    -------
    sympy.Expr
        The expression; names become real :func:`symbol` s, ``t`` is :data:`TIME`.

    Raises
    ------
    ExpressionError
        The text is malformed or uses anything outside the documented grammar.
    """
    if isinstance(value, bool):
        raise ExpressionError(f"{value!r} is not a number or an expression", where)
    if isinstance(value, int | float):
        return sp.Integer(value) if isinstance(value, int) else sp.Float(value)
    if not isinstance(value, str):
        raise ExpressionError(f"{value!r} is not a number or an expression", where)
    if not value.strip():
        raise ExpressionError("empty expression", where)
    return _parse_cached(value.strip(), where)


def names_in(expression: sp.Expr) -> set[str]:
    """Return the names of the free symbols of ``expression`` (without ``t``).

    Parameters
    ----------
    expression
        A parsed expression.
    """
    return {s.name for s in expression.free_symbols if s != TIME}
