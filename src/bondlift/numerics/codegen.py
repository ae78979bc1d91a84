"""Translation of sympy expressions into CasADi SX graphs.

CasADi builds the right-hand side and its exact (sparse) Jacobian as expression
graphs evaluated by its virtual machine, and hands both to SUNDIALS CVODES.
Definitions are translated in order, each once, so shared sub-expressions stay
shared (no expression swell).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping

import casadi as ca
import sympy as sp

from bondlift.errors import ModelError

_FUNCTIONS: dict[type[sp.Function], Callable[[ca.SX], ca.SX]] = {
    sp.sin: ca.sin,
    sp.cos: ca.cos,
    sp.tan: ca.tan,
    sp.asin: ca.asin,
    sp.acos: ca.acos,
    sp.atan: ca.atan,
    sp.sinh: ca.sinh,
    sp.cosh: ca.cosh,
    sp.tanh: ca.tanh,
    sp.exp: ca.exp,
    sp.log: ca.log,
    sp.Abs: ca.fabs,
    sp.sign: ca.sign,
}


class CasadiTranslator:
    """Translate sympy expressions to CasADi SX given values for the symbols.

    Parameters
    ----------
    environment
        Symbol to SX value (time, states, parameters, and definitions added as they
        are translated).
    """

    def __init__(self, environment: Mapping[sp.Symbol, ca.SX]) -> None:
        self.environment: dict[sp.Basic, ca.SX] = dict(environment)
        self.cache: dict[sp.Basic, ca.SX] = {}

    def define(self, variable: sp.Symbol, expression: sp.Expr) -> ca.SX:
        value = self(expression)
        self.environment[variable] = value
        return value

    def __call__(self, expression: sp.Basic) -> ca.SX:
        if expression in self.environment:
            return self.environment[expression]
        cached = self.cache.get(expression)
        if cached is not None:
            return cached
        value = self._translate(expression)
        self.cache[expression] = value
        return value

    def _translate(self, e: sp.Basic) -> ca.SX:
        if e.is_Number or isinstance(e, sp.NumberSymbol):
            return ca.SX(float(e))
        if e.is_Symbol:
            raise ModelError(f"symbol {e.name!r} has no value when compiling", "codegen")
        if e.is_Add:
            total = self(e.args[0])
            for term in e.args[1:]:
                total = total + self(term)
            return total
        if e.is_Mul:
            product = self(e.args[0])
            for factor in e.args[1:]:
                product = product * self(factor)
            return product
        if e.is_Pow:
            return self._power(e)
        if isinstance(e, sp.Heaviside):
            at_zero = e.args[1] if len(e.args) > 1 else sp.Rational(1, 2)
            x = self(e.args[0])
            return ca.if_else(x > 0, 1.0, ca.if_else(x < 0, 0.0, float(at_zero)))
        if isinstance(e, sp.Min | sp.Max):
            combine = ca.fmin if isinstance(e, sp.Min) else ca.fmax
            value = self(e.args[0])
            for arg in e.args[1:]:
                value = combine(value, self(arg))
            return value
        if isinstance(e, sp.atan2):
            return ca.atan2(self(e.args[0]), self(e.args[1]))
        for kind, function in _FUNCTIONS.items():
            if isinstance(e, kind):
                return function(self(e.args[0]))
        raise ModelError(f"cannot compile {type(e).__name__} in {e}", "codegen")

    def _power(self, e: sp.Pow) -> ca.SX:
        base, exponent = e.args
        b = self(base)
        if exponent == sp.Rational(1, 2):
            return ca.sqrt(b)
        if exponent == -1:
            return 1.0 / b
        if exponent.is_Integer:
            return b ** int(exponent)
        return b ** self(exponent)
