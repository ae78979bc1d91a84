"""One test per fixed bug, named after what went wrong.

Each test states the bug, the version of bondlift it was found in, and the fix.
"""

import sympy as sp

from bondlift.core.expressions import TIME, parse_expression
from bondlift.core.printing import to_text


def test_step_whose_argument_is_not_t_minus_a_constant_prints_back_to_itself():
    # found in 0.1.0.dev0: a Heaviside whose argument is not ``t - a`` (``step(t - t0)``
    # read as a constant, ``step(2*t)``) was printed as ``step(t - (t - arg))``, which
    # reads back as Heaviside(t - arg): exported netlists switched at the wrong time.
    for text in ("step(t - (t0 + 1))", "step(2*t)"):  # Heaviside(t0 + 1), Heaviside(-t)
        expression = parse_expression(text, "regression")
        assert isinstance(expression, sp.Heaviside) and expression.args[0] != TIME
        assert parse_expression(to_text(expression), "regression") == expression
