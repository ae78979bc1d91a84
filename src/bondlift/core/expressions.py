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
import math
from collections.abc import Callable
from functools import lru_cache

import sympy as sp

from bondlift.errors import ExpressionError

TIME = sp.Symbol("t", real=True)
"""The time symbol ``t`` (s)."""

RESERVED = frozenset({"t", "pi"})

MAX_LENGTH = 20_000  # characters of one expression
MAX_NODES = 5_000  # syntax-tree nodes of one expression
MAX_DEPTH = 60  # nesting of parentheses and calls
MAX_ARGUMENTS = 64  # arguments of min() / max()
EXCERPT = 60  # characters of a bad expression quoted in a message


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
    # unevaluated: sympy's pairwise simplification of many arguments takes seconds
    "min": (None, lambda args: sp.Min(*args, evaluate=False)),
    "max": (None, lambda args: sp.Max(*args, evaluate=False)),
    "clip": (3, _clip),
    "step": (1, _step),
}

def _power(base: sp.Expr, exponent: sp.Expr) -> sp.Expr:
    # powers of numbers in floating point: an exact 10**10**10 would never finish
    if base.is_Number and exponent.is_Number:
        try:
            value = float(base) ** float(exponent)
        except (OverflowError, ZeroDivisionError):
            value = math.inf
        if isinstance(value, complex) or not math.isfinite(value):
            raise ValueError(f"{base}**{exponent} is not a finite real number")
        return sp.Float(value) if not (base.is_Integer and exponent.is_Integer
                                       and 0 <= exponent <= 64 and abs(value) < 2**53) \
            else sp.Integer(int(base) ** int(exponent))
    return base**exponent


_BINARY = {
    ast.Add: lambda a, b: a + b,
    ast.Sub: lambda a, b: a - b,
    ast.Mult: lambda a, b: a * b,
    ast.Div: lambda a, b: a / b,
    ast.Pow: _power,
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
        return ExpressionError(f"{what} in expression {excerpt(self.text)}", self.where)

    def __call__(self, node: ast.expr) -> sp.Expr:
        if isinstance(node, ast.Constant):
            if isinstance(node.value, bool) or not isinstance(node.value, int | float):
                raise self.fail(f"constant {excerpt(repr(node.value))} is not a number")
            if isinstance(node.value, float) and not math.isfinite(node.value):
                raise self.fail("a constant overflows double precision")
            return sp.Integer(node.value) if isinstance(node.value, int) else sp.Float(node.value)
        if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Add | ast.Sub | ast.Mult):
            return self.chain(node)
        if isinstance(node, ast.BinOp) and type(node.op) in _BINARY:
            try:
                return _BINARY[type(node.op)](self(node.left), self(node.right))
            except ValueError as exc:
                raise self.fail(str(exc)) from None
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

    def chain(self, node: ast.BinOp) -> sp.Expr:
        """A chain of + and - (or of *) built at once, without recursion along it: a sum
        of a thousand terms is a thousand-deep tree."""
        additive = isinstance(node.op, ast.Add | ast.Sub)
        kinds = (ast.Add, ast.Sub) if additive else (ast.Mult,)
        terms: list[tuple[int, ast.expr]] = []
        pending: list[tuple[int, ast.expr]] = [(1, node)]
        while pending:
            sign, item = pending.pop()
            if isinstance(item, ast.BinOp) and isinstance(item.op, kinds):
                right_sign = -sign if isinstance(item.op, ast.Sub) else sign
                pending.append((sign, item.left))
                pending.append((right_sign, item.right))
            else:
                terms.append((sign, item))
        terms.reverse()
        if additive:
            return sp.Add(*[self(item) if sign > 0 else -self(item) for sign, item in terms])
        return sp.Mul(*[self(item) for _, item in terms])

    def call(self, node: ast.Call) -> sp.Expr:
        if not isinstance(node.func, ast.Name) or node.func.id not in FUNCTIONS:
            name = ast.unparse(node.func)
            raise self.fail(f"unknown function {name!r} (allowed: {', '.join(sorted(FUNCTIONS))})")
        if node.keywords:
            raise self.fail(f"keyword arguments in call of {node.func.id!r}")
        arity, build = FUNCTIONS[node.func.id]
        if arity is None and len(node.args) > MAX_ARGUMENTS:
            raise self.fail(f"{node.func.id}() of {len(node.args)} arguments, more than the "
                            f"limit of {MAX_ARGUMENTS}")
        args = [self(arg) for arg in node.args]
        if (arity is None and len(args) < 2) or (arity is not None and len(args) != arity):
            wanted = "at least 2" if arity is None else str(arity)
            raise self.fail(f"{node.func.id}() takes {wanted} argument(s), got {len(args)}")
        return build(args)


def excerpt(text: str) -> str:
    """``text`` quoted, cut to :data:`EXCERPT` characters for a message.

    Parameters
    ----------
    text
        The text of a bad value or expression.
    """
    return repr(text) if len(text) <= EXCERPT else repr(text[:EXCERPT]) + \
        f"... ({len(text)} characters)"


def _depth(tree: ast.AST) -> tuple[int, int]:
    """``(nodes, nesting depth)`` of a syntax tree, counted without recursion; chains of
    the same associative operator count as one level."""
    nodes, deepest = 0, 0
    pending: list[tuple[ast.AST, int, type | None]] = [(tree, 0, None)]
    while pending:
        node, depth, parent = pending.pop()
        nodes += 1
        chained = isinstance(node, ast.BinOp) and parent is type(node.op) and \
            isinstance(node.op, ast.Add | ast.Sub | ast.Mult)
        level = depth if chained else depth + 1
        deepest = max(deepest, level)
        kind = type(node.op) if isinstance(node, ast.BinOp) else None
        if kind is ast.Sub:
            kind = ast.Add
        pending += [(child, level, kind) for child in ast.iter_child_nodes(node)]
    return nodes, deepest


@lru_cache(maxsize=4096)
def _parse_cached(text: str, where: str) -> sp.Expr:
    if len(text) > MAX_LENGTH:
        raise ExpressionError(f"expression of {len(text)} characters, more than the limit of "
                              f"{MAX_LENGTH}", where)
    if "\x00" in text:
        raise ExpressionError(f"expression {excerpt(text)} contains a NUL character", where)
    source = text.replace("^", "**")
    try:
        tree = ast.parse(source, mode="eval")
    except SyntaxError as exc:
        raise ExpressionError(f"malformed expression {excerpt(text)}: {exc.msg}",
                              where) from None
    except (RecursionError, MemoryError, ValueError):
        raise ExpressionError(f"expression {excerpt(text)} is nested too deeply or has a "
                              "number too long to read", where) from None
    nodes, depth = _depth(tree)
    if nodes > MAX_NODES or depth > MAX_DEPTH:
        raise ExpressionError(f"expression {excerpt(text)} has {nodes} terms nested {depth} "
                              f"deep, more than the limits of {MAX_NODES} and {MAX_DEPTH}",
                              where)
    translator = _Translator(text, where)
    try:
        expression = translator(tree.body)
    except RecursionError:
        raise translator.fail("nesting too deep") from None
    if expression.has(sp.zoo, sp.oo, -sp.oo, sp.nan):
        raise translator.fail("a division by zero or an infinite value")
    return expression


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
