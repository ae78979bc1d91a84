"""The lift data model: one field per leaf, and everything else generated from its
metadata (schema, parser, writer, overrides, compiled-model parameters)."""

from __future__ import annotations

from dataclasses import fields

import pytest

from bondlift.errors import ModelError
from bondlift.io.liftfile import key_of, record_fields
from bondlift.scissor.presets import PRESETS, load_preset
from bondlift.scissor.simulation import build_lift_graph
from bondlift.scissor.spec import (
    ALIASES,
    DERIVED_PARAMETERS,
    ROOT,
    SCHEMA,
    LiftSpec,
    design_parameters,
    lift_from_dict,
    lift_to_dict,
    override_keys,
    with_overrides,
)

LEAVES = list(record_fields(LiftSpec, ROOT))


def test_every_leaf_has_its_metadata():
    for path, item in LEAVES:
        key = key_of(item)
        assert key.doc.strip(), path
        assert key.example.strip(), path
        if key.kind == "quantity":
            assert key.unit, path


def test_the_schema_is_the_leaves_in_file_order():
    assert list(SCHEMA) == [path for path, _ in LEAVES]
    assert SCHEMA["scissor_lift.link.length"] == ("m", "4 m")
    assert SCHEMA["scissor_lift.drive.motor.rated_speed"] == ("rad/s", "2200 rpm")
    assert SCHEMA["scenario.formulation"] == (None, "exact")
    assert list(SCHEMA)[-3:] == ["scenario.formulation", "scenario.rtol", "scenario.atol"]


def test_parameter_names_are_unique_and_derived_ones_are_no_leaves():
    named = [key_of(item).parameter for _, item in LEAVES if key_of(item).parameter]
    assert len(named) == len(set(named))
    assert not {name for name, _, _ in DERIVED_PARAMETERS} & set(named)


def test_aliases_come_from_the_fields():
    assert ALIASES == {"stages": "stages", "link_length": "link.length",
                       "link_mass": "link.mass", "platform_mass": "platform.mass"}
    assert override_keys()[:2] == ["name", "description"]
    assert override_keys()[-3:] == ["link_length", "link_mass", "platform_mass"]


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_design_parameters_are_the_graphs(name):
    spec = PRESETS[name]
    graph = build_lift_graph(spec)
    parameters = design_parameters(spec)
    declared = {k: v for k, v in graph.parameters.items() if k != "drive_hold"}
    assert declared == parameters


def test_a_misspelt_key_names_its_full_path():
    data = lift_to_dict(load_preset("paper-2stage"))
    data["scissor_lift"]["link"]["lenght"] = data["scissor_lift"]["link"].pop("length")
    with pytest.raises(ModelError) as info:
        lift_from_dict(data)
    assert str(info.value) == ("scissor_lift.link.lenght: unknown key 'lenght'; did you mean "
                               "'length'?")


def test_records_are_keyword_only():
    for path, item in LEAVES:
        assert item.kw_only, path
    assert all(item.kw_only for item in fields(LiftSpec))


def test_overrides_reach_every_quantity():
    spec = load_preset("paper-2stage")
    assert with_overrides(spec, {"drive.motor.inductance": "1 mH"}).drive.motor.inductance \
        == pytest.approx(1e-3)
    assert design_parameters(with_overrides(spec, {"slider.friction": 30}))[
        "slider_friction"] == 30.0


def test_platform_inertia_is_a_lift_parameter():
    spec = load_preset("paper-2stage")
    assert spec.platform.inertia is None
    assert design_parameters(spec)["platform_inertia"] == pytest.approx(550 * 16 / 12)
    given = with_overrides(spec, {"platform.inertia": "700 kg*m^2"})
    assert given.platform.inertia == 700.0
    assert design_parameters(given)["platform_inertia"] == 700.0
    assert lift_to_dict(given)["scissor_lift"]["platform"]["inertia"] == 700.0
    assert lift_from_dict(lift_to_dict(given)) == given
    assert SCHEMA["scissor_lift.platform.inertia"] == ("kg*m^2", "700 kg*m^2")
    graph = build_lift_graph(given)
    assert graph.parameters["platform_inertia"] == 700.0
    with pytest.raises(ModelError) as info:
        with_overrides(spec, {"platform.inertia": 0})
    assert info.value.where == "scissor_lift.platform.inertia"
    assert "positive" in info.value.message
