"""Lift-file keys of the drive as built (issue 12 s. 2): current limit, motor ratings,
transmission efficiencies, and the application."""

from __future__ import annotations

import math

import pytest
import yaml

from bondlift.errors import ModelError
from bondlift.scissor.presets import PRESETS, load_preset
from bondlift.scissor.simulation import design_parameters, lift_structure, motor_drive_of
from bondlift.scissor.spec import lift_to_dict, parse_lift, with_overrides

FULL = {
    "drive.current_limit": "40 A",
    "drive.gear_efficiency": 0.95,
    "drive.screw_efficiency": 0.4,
    "drive.screw_back_efficiency": -0.2,
    "drive.motor.rated_torque": "2.9 N*m",
    "drive.motor.rated_speed": "2200 rpm",
    "drive.motor.max_speed": "3000 rpm",
    "application": "mewp",
}


def test_keys_parse_to_si_and_round_trip():
    spec = with_overrides(load_preset("paper-2stage"), FULL)
    drive, motor = spec.drive, spec.drive.motor
    assert (drive.current_limit, drive.gear_efficiency) == (40.0, 0.95)
    assert (drive.screw_efficiency, drive.screw_back_efficiency) == (0.4, -0.2)
    assert motor.rated_torque == 2.9
    assert motor.rated_speed == pytest.approx(2200 * 2 * math.pi / 60, rel=1e-12)
    assert motor.max_speed == pytest.approx(3000 * 2 * math.pi / 60, rel=1e-12)
    assert spec.application == "mewp"
    assert parse_lift(yaml.safe_dump(lift_to_dict(spec))) == spec


def test_absent_keys_keep_the_ideal_drive():
    for name in PRESETS:
        spec = PRESETS[name]
        assert spec.application == "lifting_table"
        if spec.drive.type != "motor":
            continue
        assert (spec.drive.current_limit, spec.drive.gear_efficiency,
                spec.drive.screw_efficiency, spec.drive.screw_back_efficiency) == (None,) * 4
        parameters = design_parameters(spec)
        for key in ("current_limit", "gear_efficiency", "screw_efficiency",
                    "screw_back_efficiency", "friction_speed"):
            assert key not in parameters


def test_new_numbers_are_model_parameters_and_presence_is_structure():
    base = load_preset("paper-2stage")
    spec = with_overrides(base, FULL)
    parameters = design_parameters(spec)
    assert parameters["current_limit"] == 40.0
    assert parameters["gear_efficiency"] == 0.95
    assert parameters["screw_efficiency"] == 0.4
    assert parameters["screw_back_efficiency"] == -0.2
    assert lift_structure(spec) != lift_structure(base)
    other = with_overrides(spec, {"drive.current_limit": 60, "drive.screw_efficiency": 0.3})
    assert lift_structure(other) == lift_structure(spec)
    only_forward = with_overrides(base, {"drive.screw_efficiency": 0.5})
    assert design_parameters(only_forward)["screw_back_efficiency"] == 1.0
    assert motor_drive_of(spec).rated_torque == 2.9


@pytest.mark.parametrize("key, value, allowed", [
    ("drive.screw_efficiency", 0.0, "0 < eta <= 1"),
    ("drive.screw_efficiency", 1.2, "0 < eta <= 1"),
    ("drive.gear_efficiency", -0.5, "0 < eta <= 1"),
    ("drive.screw_back_efficiency", 1.5, "-1 <= eta <= 1"),
    ("drive.screw_back_efficiency", -2, "-1 <= eta <= 1"),
    ("drive.current_limit", 0, "positive"),
    ("drive.current_limit", -3, "positive"),
    ("drive.current_limit", float("nan"), "finite"),
    ("drive.gear_efficiency", float("nan"), "finite"),
    ("drive.motor.rated_torque", 0, "positive"),
    ("drive.motor.max_speed", "1000 rpm", "rated_speed"),
])
def test_bad_values_name_the_key_and_the_range(key, value, allowed):
    base = with_overrides(load_preset("paper-2stage"), {"drive.motor.rated_speed": "2200 rpm"})
    with pytest.raises(ModelError) as error:
        with_overrides(base, {key: value})
    assert f"scissor_lift.{key}" in str(error.value)
    assert allowed in str(error.value)


def test_unknown_application_is_refused_with_the_choices():
    with pytest.raises(ModelError) as error:
        with_overrides(load_preset("paper-2stage"), {"application": "table"})
    assert "scissor_lift.application" in str(error.value)
    assert "lifting_table | mewp | other" in str(error.value)
