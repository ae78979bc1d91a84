import pytest
import sympy as sp

from bondlift.core.expressions import TIME, names_in, parse_expression, symbol
from bondlift.errors import ExpressionError


def test_arithmetic_and_caret_power():
    expression = parse_expression("2*x^2 + y**3 - z/4")
    x, y, z = symbol("x"), symbol("y"), symbol("z")
    assert sp.simplify(expression - (2 * x**2 + y**3 - z / 4)) == 0


def test_dotted_names_and_time():
    expression = parse_expression("mass.p / m + link1.omega.f * t")
    assert names_in(expression) == {"mass.p", "m", "link1.omega.f"}
    assert TIME in expression.free_symbols


@pytest.mark.parametrize("text, value", [
    ("clip(5, 0, 2)", 2.0), ("min(3, 1, 2)", 1.0), ("max(3, 1)", 3.0), ("abs(-2)", 2.0),
    ("sign(-3)", -1.0), ("atan2(1, 1)", 0.7853981633974483), ("sqrt(16)", 4.0),
    ("exp(0) + log(1)", 1.0), ("pi", 3.141592653589793),
])
def test_functions(text, value):
    assert float(parse_expression(text)) == pytest.approx(value)


def test_step_is_heaviside_of_time_with_value_one_at_the_step():
    expression = parse_expression("10*step(0.5)")
    assert float(expression.subs(TIME, 0.49)) == 0.0
    assert float(expression.subs(TIME, 0.5)) == 10.0


@pytest.mark.parametrize("text", [
    "__import__('os')", "x.__class__", "(lambda: 1)()", "[1, 2]", "x if y else z",
    "open('f')", "sin(x, y)", "x < 1", "'text'", "a[0]", "f(x=1)", "(1).real",
])
def test_unsafe_or_unknown_constructs_are_rejected(text):
    with pytest.raises(ExpressionError) as info:
        parse_expression(text, "element 'e'")
    assert "element 'e'" in str(info.value)


def test_malformed_expression_names_the_text():
    with pytest.raises(ExpressionError, match="malformed expression '1 \\+'"):
        parse_expression("1 +", "signal 's'")


def test_booleans_and_empty_rejected():
    with pytest.raises(ExpressionError):
        parse_expression(True)
    with pytest.raises(ExpressionError):
        parse_expression("  ")
