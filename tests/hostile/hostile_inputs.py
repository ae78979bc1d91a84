"""Hostile inputs for the corpus of ``tests/hostile``: Hypothesis strategies and helpers.

Strategies draw the structure of a bad input (which key of a valid document is replaced,
deleted or added, with what; how an expression nests; how an alias flood or a nesting
is built), never a seed, so a failure shrinks to a smallest document.

The number of examples per property is ``BONDLIFT_FUZZ_EXAMPLES`` (default a few dozen,
for the suite); ``make fuzz`` (``benchmarks/fuzz.py``) runs the same properties with
hundreds of examples per round for ``FUZZ_MINUTES``.
"""

from __future__ import annotations

import copy
import os
from collections.abc import Callable
from typing import Any

from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from bondlift.errors import BondliftError

EXAMPLES = int(os.environ.get("BONDLIFT_FUZZ_EXAMPLES") or 25)
FUZZING = "BONDLIFT_FUZZ_EXAMPLES" in os.environ
HOSTILE = settings(max_examples=EXAMPLES, deadline=None if FUZZING else 5000,
                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                                          HealthCheck.filter_too_much,
                                          HealthCheck.function_scoped_fixture],
                   database=None)
"""Settings of every property of the corpus (few examples in the suite, many when fuzzing;
no example database: nothing is written into the working tree)."""

MAX_MESSAGE = 1000  # characters of one refusal, at the most: a short excerpt, not the input


def assert_one_line(error: BaseException) -> None:
    """The refusal is a BondliftError whose text is one short line."""
    assert isinstance(error, BondliftError), f"{type(error).__name__}: {error}"
    text = str(error)
    assert text.strip() and "\n" not in text.strip(), repr(text[:300])
    assert len(text) <= MAX_MESSAGE, f"{len(text)} characters: {text[:200]}..."


def refused_or_accepted(action: Callable[[], Any]) -> Any:
    """Run ``action``: its value, or ``None`` when it was refused in one line."""
    try:
        return action()
    except BondliftError as exc:
        assert_one_line(exc)
        return None


# ------------------------------------------------------------------ values
UNITS = ("N/m", "kg", "m", "s", "N*s/m", "kg*m^2", "rad/s", "V", "A", "ohm", "H", "F", "Pa",
         "m^3/s", "N*m/rad", "1/s", "degC", "percent", "furlong", "m**99", "m^-1", "kN/mm",
         "N*m", "bananas", "m^9^9", "m**(1/0)")
NAMES = ("t", "pi", "m", "k", "c", "mass.p", "mass.f", "spring.q", "force.e", "x", "j.f",
         "__import__", "os.system", "mass", "nan", "inf", "step", "lambda", "e", "time")
FUNCTIONS = ("sin", "cos", "exp", "log", "sqrt", "abs", "step", "max", "min", "clip", "tanh",
             "sign", "atan2", "eval", "open", "getattr", "pow")
OPERATORS = ("+", "-", "*", "/", "**", "%", "//", "<", ">", "==", " and ", " or ", "^", "@")

finite_floats = st.floats(allow_nan=False, allow_infinity=False)
numbers = st.one_of(st.floats(), st.integers(min_value=-(10**400), max_value=10**400),
                    st.sampled_from([0, -1, 1e-320, 1e308, -1e308, 2**63, float("nan")]))
quantities = st.builds(lambda x, unit: f"{x} {unit}", numbers, st.sampled_from(UNITS))
leaves = st.one_of(st.sampled_from(NAMES), st.integers(-10**6, 10**6).map(str),
                   finite_floats.map(repr), quantities)


def _compound(children: st.SearchStrategy[str]) -> st.SearchStrategy[str]:
    return st.one_of(
        st.tuples(children, st.sampled_from(OPERATORS), children).map(
            lambda t: f"({t[0]}{t[1]}{t[2]})"),
        st.tuples(st.sampled_from(FUNCTIONS), st.lists(children, max_size=4)).map(
            lambda t: f"{t[0]}({', '.join(t[1])})"),
        children.map(lambda c: f"-{c}"),
        children.map(lambda c: f"{c}.real"),
        children.map(lambda c: f"[{c}]"),
    )


expressions = st.one_of(
    st.recursive(leaves, _compound, max_leaves=30),
    st.integers(1, 3000).map(lambda n: "+".join(["x"] * n)),  # long sums
    st.integers(1, 3000).map(lambda n: "(" * n + "1" + ")" * n),  # deep nesting
    st.integers(2, 12).map(lambda n: "**".join(["9"] * n)),  # towers of powers
    st.integers(1, 500).map(lambda n: f"max({', '.join(['t'] * n)})"),
    st.integers(1, 30000).map(lambda n: "2**" + str(n)),
    st.text(max_size=60),
)
"""Expression text: grammatical and not, long, deep, huge, or plain garbage."""

scalars = st.one_of(numbers, quantities, expressions, st.booleans(), st.none(),
                    st.text(max_size=40), st.binary(max_size=20).map(lambda b: b.decode("latin-1")))
values = st.one_of(scalars, st.lists(scalars, max_size=3),
                   st.dictionaries(st.text(max_size=8), scalars, max_size=3))
"""Anything a YAML value can be."""


# ------------------------------------------------------------------ documents
def _paths(node: Any, prefix: tuple = ()) -> list[tuple]:
    found = [prefix] if prefix else []
    if isinstance(node, dict):
        for key, item in node.items():
            found += _paths(item, (*prefix, key))
    elif isinstance(node, list):
        for index, item in enumerate(node):
            found += _paths(item, (*prefix, index))
    return found


@st.composite
def mutated(draw: st.DrawFn, document: dict, edits: int = 3) -> dict:
    """``document`` with up to ``edits`` keys replaced, deleted, added or retyped."""
    result = copy.deepcopy(document)
    for _ in range(draw(st.integers(1, edits))):
        paths = _paths(result)
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        *parents, last = path
        container = result
        for part in parents:
            container = container[part]
        action = draw(st.sampled_from(("replace", "replace", "delete", "add", "deepen")))
        if action == "replace":
            container[last] = draw(values)
        elif action == "delete":
            del container[last]
        elif action == "add" and isinstance(container, dict):
            container[draw(st.sampled_from(("type", "stiffness", "inertia", "mass", "x",
                                            "parameters", "ports", "inputs", "stages")))
                      ] = draw(values)
        elif action == "deepen":
            container[last] = {"nested": container[last]} if draw(st.booleans()) else \
                [container[last]] * draw(st.integers(0, 3))
    return result


NETLIST = {
    "bondgraph": "msd",
    "parameters": {"m": "2 kg", "k": "50 N/m", "c": "1.5 N*s/m"},
    "components": {"spring": {"parameters": {"k": "50 N/m"},
                              "elements": {"j": {"type": "0"},
                                           "c": {"type": "C", "stiffness": "k"}},
                              "ports": {"a": "j"}}},
    "elements": {"force": {"type": "Se", "effort": "10*step(0.5)"},
                 "j": {"type": "1"},
                 "mass": {"type": "I", "inertia": "m"},
                 "spring": {"type": "C", "stiffness": "k"},
                 "damper": {"type": "R", "resistance": "c"},
                 "s2": {"type": "spring", "k": "80 N/m"},
                 "body": {"type": "PointMass", "mass": "3 kg"}},
    "bonds": [["force", "j"], ["j", "mass"], ["j", "spring"], ["j", "damper"],
              {"from": "j", "to": "s2.a"}],
    "initial": {"mass": 0.0, "spring": 0.0},
    "outputs": ["mass.f", "spring.e"],
    "simulate": {"t_end": 1.0, "dt_out": 0.01},
}
"""A valid netlist using every section, a component and a library component."""


@st.composite
def yaml_floods(draw: st.DrawFn) -> str:
    """YAML that expands (aliases of aliases) or nests far beyond any model."""
    kind = draw(st.sampled_from(("aliases", "nesting", "flow-nesting", "long-key")))
    if kind == "aliases":
        width, levels = draw(st.integers(2, 12)), draw(st.integers(2, 12))
        lines = ["a0: &a0 [x, x]"]
        lines += [f"a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * width)}]"
                  for i in range(1, levels)]
        return "bondgraph: bomb\nparameters:\n" + "\n".join(f"  {line}" for line in lines)
    depth = draw(st.integers(10, 30000))
    if kind == "nesting":
        return "bondgraph: deep\nparameters: " + "[" * depth + "]" * depth + "\n"
    if kind == "flow-nesting":
        return "bondgraph: deep\nparameters: " + "{a: " * depth + "1" + "}" * depth + "\n"
    return "bondgraph: long\nparameters: {" + "k" * depth * 10 + ": 1}\n"
