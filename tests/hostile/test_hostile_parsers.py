"""Hostile documents for the parsers (issue 14): netlists, lift files, expressions, quantities.

Each property feeds a parser documents drawn by :mod:`hostile_inputs` (a valid document
with keys replaced, deleted, added or nested; YAML alias floods and deep nesting;
expressions long, deep, huge or ungrammatical) and checks that it either accepts the
document or refuses it with a :class:`~bondlift.errors.BondliftError` of one short line:
never another exception, never a hang (a deadline per example in the suite). With
``BONDLIFT_FUZZ_EXAMPLES`` set (``make fuzz``) an accepted netlist is also derived,
compiled and run for a moment.
"""

from __future__ import annotations

import importlib.resources
import math

import yaml
from hostile_inputs import (
    FUZZING,
    HOSTILE,
    NETLIST,
    assert_one_line,
    expressions,
    mutated,
    quantities,
    refused_or_accepted,
    values,
    yaml_floods,
)
from hypothesis import given
from hypothesis import strategies as st

from bondlift.core.expressions import parse_expression
from bondlift.errors import BondliftError
from bondlift.io.netlist import parse_netlist
from bondlift.library.registry import COMPONENTS
from bondlift.scissor.spec import parse_lift
from bondlift.units import to_si

PRESETS = {item.name: item.read_text(encoding="utf-8")
           for item in importlib.resources.files("bondlift.presets").iterdir()
           if item.name.endswith(".yaml")}


def dump(document: object) -> str:
    return yaml.safe_dump(document, sort_keys=False, allow_unicode=True)


def run_briefly(netlist) -> None:
    """Derive, compile and run an accepted netlist for a moment (fuzzing only)."""
    from bondlift.core.equations import derive_equations
    from bondlift.numerics.compiled import compile_system
    from bondlift.numerics.simulate import simulate

    def run() -> None:
        model = compile_system(derive_equations(netlist.graph))
        simulate(model, 0.01, 0.005, max_steps=2000)

    refused_or_accepted(run)


@HOSTILE
@given(mutated(NETLIST))
def test_a_damaged_netlist_is_accepted_or_refused_in_one_line(document):
    netlist = refused_or_accepted(lambda: parse_netlist(dump(document), COMPONENTS))
    if netlist is not None:
        refused_or_accepted(netlist.graph.validate)
        if FUZZING:
            run_briefly(netlist)


@HOSTILE
@given(yaml_floods())
def test_yaml_floods_and_deep_nesting_are_refused_in_one_line(text):
    refused_or_accepted(lambda: parse_netlist(text, COMPONENTS))


@HOSTILE
@given(st.text(max_size=300))
def test_any_text_as_a_netlist_is_accepted_or_refused_in_one_line(text):
    refused_or_accepted(lambda: parse_netlist(text, COMPONENTS))


@HOSTILE
@given(st.sampled_from(sorted(PRESETS)), st.data())
def test_a_damaged_lift_file_is_accepted_or_refused_in_one_line(name, data):
    document = data.draw(mutated(yaml.safe_load(PRESETS[name])))
    spec = refused_or_accepted(lambda: parse_lift(dump(document), name))
    if spec is not None and FUZZING:  # the accepted lift is built and checked too
        from bondlift.scissor.simulation import build_lift_graph

        refused_or_accepted(lambda: build_lift_graph(spec).validate())


@HOSTILE
@given(expressions)
def test_any_expression_is_parsed_or_refused_in_one_line(text):
    refused_or_accepted(lambda: parse_expression(text, "element 'x', effort"))


@HOSTILE
@given(expressions)
def test_any_expression_as_an_element_law_is_accepted_or_refused_in_one_line(text):
    document = {**NETLIST, "elements": {**NETLIST["elements"],
                                         "force": {"type": "Se", "effort": text}}}
    netlist = refused_or_accepted(lambda: parse_netlist(dump(document), COMPONENTS))
    if netlist is not None:
        refused_or_accepted(netlist.graph.validate)


@HOSTILE
@given(st.one_of(quantities, values), st.sampled_from(["N/m", "kg", "m", "", None]))
def test_a_quantity_is_a_finite_number_or_refused_in_one_line(value, unit):
    number = refused_or_accepted(lambda: to_si(value, "parameter 'k'", unit))
    if number is not None and not (isinstance(value, float) and not math.isfinite(value)):
        # a non-finite float passes through: its caller says what it means (no limit)
        assert isinstance(number, float) and math.isfinite(number), repr(number)


def test_the_properties_see_refusals_of_each_kind():
    # the strategies reach the checks (not only accepted documents)
    for text, match in [(dump({**NETLIST, "parameters": {"m": float("nan")}}), "finite"),
                        (dump({**NETLIST, "elements": {"s": {"type": "C",
                                                             "stiffness": "5 kg"}}}),
                         "N/m (translational)")]:
        try:
            parse_netlist(text, COMPONENTS)
        except BondliftError as exc:
            assert_one_line(exc)
            assert match in str(exc)
        else:
            raise AssertionError(f"accepted: {text[:80]}")


@HOSTILE
@given(st.sampled_from(sorted(COMPONENTS)), st.data())
def test_a_library_component_with_any_arguments_is_built_or_refused_in_one_line(kind, data):
    import inspect

    from bondlift.library.registry import component

    names = [n for n, p in inspect.signature(COMPONENTS[kind]).parameters.items()
             if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    arguments = data.draw(st.dictionaries(st.sampled_from([*names, "mas", "x", "type"]),
                                          values, max_size=len(names) + 1))
    refused_or_accepted(lambda: component(kind, **arguments))
