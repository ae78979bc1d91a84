"""The lift file: parsing with units, defaults, validation, round trip, overrides, presets."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from bondlift.errors import ModelError, UnitError
from bondlift.scissor.presets import PRESETS, load_preset, preset_names
from bondlift.scissor.spec import (
    DEFAULT_FORMULATION,
    LiftSpec,
    lift_from_dict,
    lift_to_dict,
    load_lift,
    parse_lift,
    save_lift,
    with_overrides,
)

EXAMPLE = """
scissor_lift:
  name: paper-2stage
  description: free text
  sources: [assumed, "paper Fig. 9"]
  stages: 2
  gravity: 9.81 m/s^2
  link: {length: 4 m, mass: 45 kg}
  platform: {mass: 550 kg}
  slider: {mass: 15 kg, friction: 0 N*s/m}
  joints: {stiffness: 1e8 N/m, damping: 5e4 N*s/m}
  drive:
    type: motor
    motor: {resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
            rotor_inertia: 5e-4 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}
    gear_ratio: 10
    screw_lead: 10 mm
  controller: {kp: 200 V/m, ti: 5 s, td: 0.5 s, tameness: 0.1, voltage_limit: 48 V,
               anti_windup: false}
scenario:
  initial_height: 5 m
  target_height: 6 m
  reference: step
  max_speed: 0.1 m/s
  max_acceleration: 0.05 m/s^2
  duration: 30 s
  output_step: 0.01 s
  formulation: parasitic
"""

MINIMAL = """
scissor_lift:
  name: bare
  stages: 2
  link: {length: 4, mass: 45}
  platform: {mass: 550}
  slider: {mass: 15}
  joints: {stiffness: 1e8, damping: 5e4}
  drive: {type: force, force: "-2e4*step(1)"}
scenario: {initial_height: 5, target_height: 6, duration: 2}
"""


def base() -> dict:
    return yaml.safe_load(EXAMPLE)


def edited(path: str, value=None, *, delete: bool = False, data: dict | None = None) -> dict:
    """A copy of ``data`` (default: the example) with the leaf ``path`` set or deleted."""
    data = copy.deepcopy(data if data is not None else base())
    *parents, leaf = path.split(".")
    node = data
    for part in parents:
        node = node.setdefault(part, {})
    if delete:
        node.pop(leaf, None)
    else:
        node[leaf] = value
    return data


def fails(data, error=ModelError, where: str = "", match: str = ""):
    with pytest.raises(error) as info:
        lift_from_dict(data)
    if where:
        assert info.value.where == where, str(info.value)
    if match:
        assert match in info.value.message, str(info.value)
    return info.value


# ------------------------------------------------------------------ parsing
def test_example_in_si():
    spec = parse_lift(EXAMPLE)
    assert spec.name == "paper-2stage"
    assert spec.description == "free text"
    assert spec.sources == ("assumed", "paper Fig. 9")
    assert spec.stages == 2 and isinstance(spec.stages, int)
    assert spec.gravity == pytest.approx(9.81)
    assert spec.link.length == 4.0 and spec.link.mass == 45.0 and spec.link.inertia is None
    assert spec.link.centroidal_inertia == pytest.approx(45 * 16 / 12)
    assert spec.platform.mass == 550.0
    assert spec.slider.mass == 15.0 and spec.slider.friction == 0.0
    assert spec.joints.stiffness == pytest.approx(1e8)
    assert spec.joints.damping == pytest.approx(5e4)
    motor = spec.drive.motor
    assert spec.drive.type == "motor"
    assert motor.resistance == pytest.approx(0.1)
    assert motor.inductance == pytest.approx(5e-4)
    assert motor.torque_constant == pytest.approx(0.2)
    assert motor.rotor_inertia == pytest.approx(5e-4)
    assert motor.viscous_friction == pytest.approx(1e-4)
    assert spec.drive.gear_ratio == 10.0
    assert spec.drive.screw_lead == pytest.approx(0.01)
    assert spec.drive.force is None
    c = spec.controller
    assert (c.kp, c.ti, c.td, c.tameness, c.voltage_limit) == pytest.approx((200, 5, 0.5, 0.1,
                                                                            48))
    assert c.anti_windup is None
    s = spec.scenario
    assert (s.initial_height, s.target_height) == (5.0, 6.0)
    assert s.reference == "step" and s.formulation == "parasitic"
    assert s.max_speed == pytest.approx(0.1) and s.max_acceleration == pytest.approx(0.05)
    assert s.duration == 30.0 and s.output_step == pytest.approx(0.01)
    assert spec.max_height == 8.0


def test_other_units_convert():
    data = edited("scissor_lift.link.length", "400 cm")
    data = edited("scissor_lift.platform.mass", "0.55 t", data=data)
    data = edited("scenario.duration", "0.5 min", data=data)
    data = edited("scissor_lift.controller.voltage_limit", "0.048 kV", data=data)
    spec = lift_from_dict(data)
    assert spec.link.length == pytest.approx(4.0)
    assert spec.platform.mass == pytest.approx(550.0)
    assert spec.scenario.duration == pytest.approx(30.0)
    assert spec.controller.voltage_limit == pytest.approx(48.0)


def test_defaults():
    spec = parse_lift(MINIMAL)
    assert spec.gravity == 9.80665
    assert spec.link.inertia is None
    assert spec.slider.friction == 0.0
    assert spec.description == "" and spec.sources == ()
    assert spec.controller is None
    assert spec.drive.type == "force" and spec.drive.force == "-2e4*step(1)"
    assert spec.drive.motor is None
    assert spec.scenario.reference == "step"
    assert spec.scenario.formulation == DEFAULT_FORMULATION == "exact"
    assert spec.scenario.max_speed is None and spec.scenario.max_acceleration is None
    assert spec.scenario.output_step == pytest.approx(0.01)


def test_controller_defaults_and_disabled_integral():
    for ti in (None, "inf", float("inf")):
        data = edited("scissor_lift.controller", {"kp": "100 V/m", "ti": ti})
        c = lift_from_dict(data).controller
        assert c.ti is None and c.td == 0.0 and c.tameness == 0.1
        assert c.voltage_limit is None and c.anti_windup is None
    for mode in ("clamping", "back_calculation"):
        c = lift_from_dict(edited("scissor_lift.controller.anti_windup", mode)).controller
        assert c.anti_windup == mode


def test_motor_viscous_friction_default_and_given_inertia():
    data = edited("scissor_lift.drive.motor.viscous_friction", delete=True)
    data = edited("scissor_lift.link.inertia", "60 kg*m^2", data=data)
    spec = lift_from_dict(data)
    assert spec.drive.motor.viscous_friction == 0.0
    assert spec.link.inertia == 60.0 and spec.link.centroidal_inertia == 60.0


def test_force_given_as_number_or_quantity():
    data = yaml.safe_load(MINIMAL)
    assert lift_from_dict(edited("scissor_lift.drive.force", -1000, data=data)).drive.force \
        == "-1000.0"
    spec = lift_from_dict(edited("scissor_lift.drive.force", "-2 kN", data=data))
    assert float(spec.drive.force) == -2000.0


def test_load_lift_prefixes_file_name(tmp_path):
    path = tmp_path / "lift.yaml"
    path.write_text(EXAMPLE.replace("length: 4 m", "lenght: 4 m"))
    with pytest.raises(ModelError) as info:
        load_lift(path)
    assert info.value.where == f"{path}: scissor_lift.link.lenght"
    assert str(path) in str(info.value) and "'length'" in str(info.value)
    path.write_text(EXAMPLE)
    assert load_lift(path) == parse_lift(EXAMPLE)
    with pytest.raises(ModelError, match="cannot read"):
        load_lift(tmp_path / "missing.yaml")


def test_bad_yaml_and_not_a_mapping():
    with pytest.raises(ModelError, match="not valid YAML at line"):
        parse_lift("scissor_lift: {name: [x\n")
    with pytest.raises(ModelError, match="mapping"):
        parse_lift("- just a list")
    with pytest.raises(ModelError) as info:
        parse_lift("", source="f.yaml")
    assert info.value.where == "f.yaml"


# ------------------------------------------------------------------ validation
@pytest.mark.parametrize(("path", "wrong", "right"), [
    ("scissor_lift.link.lenght", "4 m", "length"),
    ("scissor_lift.platfrom", {"mass": 1}, "platform"),
    ("scenaro", {}, "scenario"),
    ("scissor_lift.drive.motor.torque_const", 0.2, "torque_constant"),
    ("scissor_lift.controller.tamenes", 1, "tameness"),
    ("scenario.target_hight", 6, "target_height"),
])
def test_unknown_keys_suggest_the_closest(path, wrong, right):
    error = fails(edited(path, wrong), where=path)
    assert f"did you mean {right!r}" in error.message


@pytest.mark.parametrize("path", [
    "scissor_lift.name",
    "scissor_lift.stages",
    "scissor_lift.link",
    "scissor_lift.link.length",
    "scissor_lift.link.mass",
    "scissor_lift.platform.mass",
    "scissor_lift.slider.mass",
    "scissor_lift.joints.stiffness",
    "scissor_lift.joints.damping",
    "scissor_lift.drive",
    "scissor_lift.drive.type",
    "scissor_lift.drive.motor.resistance",
    "scissor_lift.drive.motor.inductance",
    "scissor_lift.drive.motor.torque_constant",
    "scissor_lift.drive.motor.rotor_inertia",
    "scissor_lift.controller.kp",
    "scenario",
    "scenario.initial_height",
    "scenario.target_height",
    "scenario.duration",
])
def test_missing_required_keys(path):
    error = fails(edited(path, delete=True), where=path)
    assert "missing" in error.message or "needs" in error.message


@pytest.mark.parametrize("stages", [0, -1, 2.5, "two", True, None])
def test_stages_whole_number(stages):
    fails(edited("scissor_lift.stages", stages), where="scissor_lift.stages")


def test_stages_integral_float_and_numpy_accepted():
    assert lift_from_dict(edited("scissor_lift.stages", 2.0)).stages == 2
    assert lift_from_dict(edited("scissor_lift.stages", np.int64(2))).stages == 2


@pytest.mark.parametrize("path", [
    "scissor_lift.link.length", "scissor_lift.link.mass", "scissor_lift.link.inertia",
    "scissor_lift.platform.mass", "scissor_lift.slider.mass",
    "scissor_lift.joints.stiffness", "scissor_lift.drive.motor.resistance",
    "scissor_lift.drive.gear_ratio", "scissor_lift.drive.screw_lead",
    "scissor_lift.controller.kp", "scissor_lift.controller.voltage_limit",
])
@pytest.mark.parametrize("value", [0, -1.0])
def test_non_positive_rejected(path, value):
    error = fails(edited(path, value), where=path)
    assert "positive" in error.message


@pytest.mark.parametrize("path", [
    "scissor_lift.joints.damping", "scissor_lift.slider.friction",
    "scissor_lift.drive.motor.viscous_friction", "scissor_lift.controller.td",
])
def test_negative_damping_and_friction_rejected(path):
    error = fails(edited(path, -0.5), where=path)
    assert "negative" in error.message
    lift_from_dict(edited(path, 0))  # zero is fine


def test_length_in_kg_is_a_unit_error():
    error = fails(edited("scissor_lift.link.length", "4 kg"), UnitError,
                  where="scissor_lift.link.length")
    assert "expected m" in error.message
    fails(edited("scissor_lift.drive.screw_lead", "10 s"), UnitError,
          where="scissor_lift.drive.screw_lead")
    fails(edited("scenario.duration", "30 m"), UnitError, where="scenario.duration")
    fails(edited("scissor_lift.link.length", "four metres"), UnitError,
          where="scissor_lift.link.length")


@pytest.mark.parametrize("key", ["initial_height", "target_height"])
@pytest.mark.parametrize("height", [0, -1, 8, 9.5])
def test_heights_inside_the_range(key, height):
    error = fails(edited(f"scenario.{key}", height), where=f"scenario.{key}")
    assert "0 m < H < n L = 2 x 4 m = 8 m" in error.message


def test_reference_choices_and_limits():
    error = fails(edited("scenario.reference", "stpe"), where="scenario.reference")
    assert "step | ramp | scurve" in error.message and "'step'" in error.message
    ramp = edited("scenario.max_speed", delete=True, data=edited("scenario.reference", "ramp"))
    fails(ramp, where="scenario.max_speed", match="max_speed")
    scurve = edited("scenario.reference", "scurve")
    fails(edited("scenario.max_speed", delete=True, data=scurve), where="scenario.max_speed")
    fails(edited("scenario.max_acceleration", delete=True, data=scurve),
          where="scenario.max_acceleration", match="max_acceleration")
    assert lift_from_dict(scurve).scenario.reference == "scurve"
    fails(edited("scenario.max_speed", -0.1), where="scenario.max_speed")


def test_drive_type_and_requirements():
    # hydraulic became a drive type (issue 13): an unknown one is still named
    error = fails(edited("scissor_lift.drive.type", "pneumatic"), where="scissor_lift.drive.type")
    assert "motor | force | hydraulic" in error.message
    for key in ("motor", "gear_ratio", "screw_lead"):
        fails(edited(f"scissor_lift.drive.{key}", delete=True), where=f"scissor_lift.drive.{key}")
    fails(edited("scissor_lift.controller", delete=True), where="scissor_lift.controller",
          match="controller")
    force = edited("scissor_lift.drive", {"type": "force"})
    fails(force, where="scissor_lift.drive.force", match="force")
    bad = edited("scissor_lift.drive", {"type": "force", "force": "k*t"})
    fails(bad, where="scissor_lift.drive.force", match="only t")
    fails(edited("scissor_lift.drive", {"type": "force", "force": "3*(t"}),
          where="scissor_lift.drive.force")


def test_anti_windup_choices():
    error = fails(edited("scissor_lift.controller.anti_windup", "clamp"),
                  where="scissor_lift.controller.anti_windup")
    assert "clamping" in error.message and "back_calculation" in error.message
    # true means back-calculation (issue 14: it was refused with a confusing message)
    assert lift_from_dict(edited("scissor_lift.controller.anti_windup", True)) \
        .controller.anti_windup == "back_calculation"


def test_formulation_choices():
    assert lift_from_dict(edited("scenario.formulation", "exact")).scenario.formulation \
        == "exact"
    error = fails(edited("scenario.formulation", "rigid"), where="scenario.formulation")
    assert "parasitic | exact" in error.message


@pytest.mark.parametrize(("path", "value"), [
    ("scenario.duration", 0), ("scenario.duration", -3),
    ("scenario.output_step", 0), ("scenario.output_step", -0.1),
    ("scenario.output_step", 31),
])
def test_duration_and_output_step(path, value):
    fails(edited(path, value), where=path)


def test_section_not_a_mapping():
    fails(edited("scissor_lift.link", "4 m"), where="scissor_lift.link", match="mapping")


# ------------------------------------------------------------------ writing
@pytest.mark.parametrize("text", [EXAMPLE, MINIMAL])
def test_round_trip(text, tmp_path):
    spec = parse_lift(text)
    data = lift_to_dict(spec)
    assert parse_lift(yaml.safe_dump(data)) == spec
    assert lift_from_dict(data) == spec
    path = tmp_path / "out" / "lift.yaml"
    save_lift(spec, path)
    assert load_lift(path) == spec
    assert not list(path.parent.glob("*.part"))


def test_round_trip_of_optional_values():
    data = edited("scissor_lift.controller", {"kp": 50, "ti": None,
                                              "anti_windup": "back_calculation"})
    data = edited("scissor_lift.link.inertia", 61.5, data=data)
    spec = lift_from_dict(data)
    assert parse_lift(yaml.safe_dump(lift_to_dict(spec))) == spec


def test_to_dict_is_si_numbers():
    data = lift_to_dict(parse_lift(EXAMPLE))
    assert data["scissor_lift"]["drive"]["motor"]["inductance"] == pytest.approx(5e-4)
    assert data["scissor_lift"]["drive"]["screw_lead"] == pytest.approx(0.01)
    assert data["scissor_lift"]["controller"]["anti_windup"] is False
    assert list(data) == ["scissor_lift", "scenario"]


# ------------------------------------------------------------------ overrides
def test_overrides_dotted_paths():
    spec = parse_lift(EXAMPLE)
    new = with_overrides(spec, {"link.length": "5 m", "platform.mass": 600,
                                "drive.motor.torque_constant": "0.3 N*m/A",
                                "controller.kp": 150, "scenario.target_height": "7 m",
                                "scissor_lift.slider.mass": 20})
    assert new.link.length == 5.0 and new.platform.mass == 600.0
    assert new.drive.motor.torque_constant == pytest.approx(0.3)
    assert new.controller.kp == 150.0 and new.scenario.target_height == 7.0
    assert new.slider.mass == 20.0
    assert spec.link.length == 4.0  # the original is untouched
    assert with_overrides(spec, {}) == spec


def test_overrides_aliases():
    spec = parse_lift(EXAMPLE)
    new = with_overrides(spec, {"link_length": "4.5 m", "link_mass": np.float64(50.0),
                                "platform_mass": "0.6 t", "stages": np.int64(3)})
    assert new.link.length == 4.5 and new.link.mass == 50.0
    assert new.platform.mass == pytest.approx(600.0) and new.stages == 3


def test_overrides_add_absent_leaves():
    spec = parse_lift(MINIMAL)
    new = with_overrides(spec, {"controller.kp": 100, "scenario.reference": "ramp",
                                "scenario.max_speed": 0.2, "link.inertia": 70})
    assert new.controller.kp == 100.0 and new.controller.ti is None
    assert new.scenario.reference == "ramp" and new.link.inertia == 70.0


def test_overrides_errors():
    spec = parse_lift(EXAMPLE)
    with pytest.raises(ModelError) as info:
        with_overrides(spec, {"link.lenght": 5})
    assert info.value.where == "link.lenght" and "'link.length'" in info.value.message
    with pytest.raises(ModelError) as info:
        with_overrides(spec, {"platfrom_mass": 5})
    assert "'platform_mass'" in info.value.message
    with pytest.raises(ModelError) as info:
        with_overrides(spec, {"link_length": -1})
    assert info.value.where == "scissor_lift.link.length"
    with pytest.raises(UnitError):
        with_overrides(spec, {"link.length": "4 kg"})
    with pytest.raises(ModelError) as info:  # 2 x 3 m = 6 m is below the 6 m target
        with_overrides(spec, {"link_length": 3})
    assert info.value.where == "scenario.target_height"
    with pytest.raises(ModelError):
        with_overrides(spec, {"stages": 1.5})


# ------------------------------------------------------------------ presets
def test_preset_names():
    names = preset_names()
    assert {"paper-2stage", "simscape-3stage", "en1570-table"} <= set(names)
    assert names == sorted(names) == list(PRESETS)
    assert len(PRESETS) == len(names) and "paper-2stage" in PRESETS


@pytest.mark.parametrize("name", preset_names())
def test_every_preset_loads_and_says_where_its_numbers_come_from(name):
    spec = load_preset(name)
    assert isinstance(spec, LiftSpec) and spec.name == name
    assert spec.description.strip() and spec.sources
    assert all(source.strip() for source in spec.sources)
    assert parse_lift(yaml.safe_dump(lift_to_dict(spec))) == spec
    assert PRESETS[name] is spec


def test_preset_facts():
    paper = load_preset("paper-2stage")
    assert paper.stages == 2 and paper.link.length == 4.0
    assert (paper.scenario.initial_height, paper.scenario.target_height) == (5.0, 6.0)
    assert any("tuned by a grid search" in s for s in paper.sources)
    assert paper.controller.anti_windup == "back_calculation"
    simscape = load_preset("simscape-3stage")
    assert simscape.stages == 3 and simscape.link.length == pytest.approx(2.40)
    assert simscape.scenario.reference == "ramp"
    assert simscape.scenario.max_speed == pytest.approx(0.225)
    table = load_preset("en1570-table")
    assert table.stages == 1 and table.scenario.reference == "scurve"
    assert table.scenario.max_speed <= 0.15


def test_unknown_preset_lists_names():
    with pytest.raises(ModelError) as info:
        load_preset("paper2stage")
    message = info.value.message
    assert "did you mean 'paper-2stage'" in message
    for name in preset_names():
        assert name in message
    with pytest.raises(KeyError):
        PRESETS["nope"]
