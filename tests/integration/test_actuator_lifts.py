"""Lifts driven along an actuator line (issue 13) and the drive's exported forces.

References: the static actuator force by virtual work (scissor/actuators.py, itself
checked against an explicit construction in tests/unit/scissor/test_actuators.py) and
the bottom-actuator closed form F = -n (W + W_a/2) cot(theta) of paper-notes s. 2; the
reduced Lagrange model for the motion under an inclined force.
"""

import numpy as np
import pytest

from bondlift.cli import main
from bondlift.errors import ModelError
from bondlift.scissor.actuators import static_actuator_force
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run
from bondlift.scissor.spec import lift_to_dict, parse_lift

LIFT = """\
scissor_lift:
  name: inclined-force-lift
  stages: 2
  link: {{length: 4 m, mass: 45 kg}}
  platform: {{mass: 550 kg}}
  slider: {{mass: 15 kg}}
  drive:
    type: force
    force: "{force}"
    from: {start}
    to: {end}
scenario: {{initial_height: 5 m, target_height: 5 m, duration: 0.3 s, output_step: 0.01 s}}
"""


def lift(force="26000", start="{ground: [1.5 m, 0.15 m]}", end="{link: A1, at: 0.5}"):
    return parse_lift(LIFT.format(force=force, start=start, end=end))


def test_the_start_holds_the_lift_with_the_virtual_work_force():
    spec = lift()
    lift_run = run(prepare(spec))
    placement = spec.drive.placement
    theta0 = np.arcsin(5.0 / 8.0)
    expected = static_actuator_force(placement, 2, 4.0, 45.0, 550.0, spec.gravity, theta0)
    assert lift_run.result["actuator_hold_force"][0] == pytest.approx(expected, rel=1e-12)
    # a force of exactly the holding value keeps the platform at rest
    held = run(prepare(lift(force=repr(float(expected)))))
    assert np.abs(held.series["platform_height"] - 5.0).max() < 1e-9
    assert held.series["actuator_force"] == pytest.approx(expected)
    assert np.abs(held.series["actuator_velocity"]).max() < 1e-9


def test_a_stronger_force_raises_and_the_outputs_follow_the_geometry():
    spec = lift(force="30000")
    series = run(prepare(spec)).series
    assert series["platform_height"][-1] > 5.0 + 0.01
    # the actuator shortens... or lengthens, as dl/dH says: here pinned below A1's middle
    theta = series["link_angle"]
    from bondlift.scissor.actuators import actuator_length

    length, rate = actuator_length(spec.drive.placement, 2, 4.0, theta)
    assert np.allclose(series["actuator_length"], length, rtol=1e-9)
    assert series["slider_drive_force"] == pytest.approx(0.0, abs=1e-6)


def test_the_slider_drive_force_and_guide_reaction_at_rest_are_the_statics():
    spec = load_preset("paper-2stage")
    series = run(prepare(spec)).series
    theta = np.arcsin(spec.scenario.initial_height / spec.max_height)
    weight, links = spec.platform.mass * spec.gravity, 4 * spec.link.mass * spec.gravity
    classic = -2 * (weight + links / 2) / np.tan(theta)
    assert series["slider_drive_force"][0] == pytest.approx(classic, rel=1e-9)
    # the fixed pin and the guide carry everything: links, platform and slider
    total = weight + links + spec.slider.mass * spec.gravity
    assert series["pin_force_fixed_y"][0] + series["guide_reaction"][0] == \
        pytest.approx(total, rel=1e-9)


def test_placements_round_trip_through_the_lift_file():
    spec = lift(start="{slider: [-0.2 m, 0.1 m]}", end="{link: B1, at: 0.7, offset: 50 mm}")
    data = lift_to_dict(spec)["scissor_lift"]["drive"]
    assert data["from"] == {"slider": [-0.2, 0.1]}
    assert data["to"] == {"link": "B1", "at": 0.7, "offset": pytest.approx(0.05)}


@pytest.mark.parametrize("start, end, match", [
    ("{ground: [1.0 m, 1.0 m]}", "{link: A1, at: 0.5}", "dead point at H"),
    ("{ground: [1.5 m, 0.15 m]}", "{link: A3, at: 0.5}", "no link 'A3'"),
    ("{floor: [1, 2]}", "{link: A1, at: 0.5}", "exactly one of"),
])
def test_impossible_placements_are_refused_at_load_time(start, end, match):
    text = LIFT.format(force="1", start=start, end=end).replace(
        "target_height: 5 m", "target_height: 6 m")
    with pytest.raises(ModelError, match=match):
        parse_lift(text)


def test_the_command_line_runs_an_actuator_lift(tmp_path, capsys):
    path = tmp_path / "lift.yaml"
    path.write_text(LIFT.format(force="26000", start="{ground: [1.5 m, 0.15 m]}",
                                end="{link: A1, at: 0.5}"))
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--out", str(out), "--quiet", "--no-animation"]) == 0
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert {"actuator_length", "actuator_velocity", "actuator_force"} <= set(header)
    assert main(["simulate", str(path).replace("lift.yaml", "missing.yaml")]) == 2
    assert "missing.yaml" in capsys.readouterr().err


def test_kinematics_adds_the_actuator_columns(capsys):
    from bondlift.scissor.kinematics import kinematics_table

    spec = load_preset("hydraulic-table")
    assert main(["kinematics", "--preset", "hydraulic-table", "--heights", "1.5:2.5:5"]) == 0
    header = capsys.readouterr().out.splitlines()[0]
    for column in ("actuator_length (m)", "dlength_dH (-)", "static_actuator_force (N)",
                   "static_pressure (Pa)"):
        assert column in header
    table = kinematics_table(spec, np.array([1.5, 2.0]))
    start = run(prepare(spec)).series["cylinder_pressure"][0]
    assert table["static_pressure"][0] == pytest.approx(start, rel=1e-9)
    assert np.isnan(table["static_slider_force"]).all()  # no drive on the slider


def test_an_electric_linear_actuator_starts_at_rest_and_follows_the_ramp():
    spec = load_preset("electric-actuator")
    lift_run = run(prepare(spec))
    series, summary = lift_run.series, lift_run.summary
    theta0 = np.arcsin(spec.scenario.initial_height / spec.max_height)
    force = static_actuator_force(spec.drive.placement, spec.stages, spec.link.length,
                                  spec.link.mass, spec.platform.mass, spec.gravity, theta0)
    assert series["actuator_force"][0] == pytest.approx(force, rel=1e-9)
    # the holding current of a right-hand screw jack: F lead / (2 pi N K)
    motor, drive = spec.drive.motor, spec.drive
    holding = force * drive.screw_lead / (2 * np.pi * drive.gear_ratio * motor.torque_constant)
    assert series["motor_current"][0] == pytest.approx(holding, rel=1e-9)
    assert series["motor_speed"][series["time"] < 5].max() > 0  # positive speed raises
    assert summary["settling_time_2pct"] is not None
    assert abs(summary["final_error"]) < 0.01


def test_studies_can_vary_the_attachment_points():
    from bondlift.scissor.spec import with_overrides

    spec = load_preset("hydraulic-table")
    moved = with_overrides(spec, {"drive.from.x": 2.3, "drive.to.at": 0.65})
    assert moved.drive.start.x == 2.3 and moved.drive.start.z == pytest.approx(0.1)
    assert moved.drive.end.at == 0.65
    with pytest.raises(ModelError, match="ground point: vary its x or z"):
        with_overrides(spec, {"drive.from.at": 0.5})
    with pytest.raises(ModelError, match="link point: vary its at or offset"):
        with_overrides(spec, {"drive.to.x": 1.0})
