"""Linear analysis of the lift (bondlift.scissor.linear) and ``bondlift linearize``.

Checked against independent references:

- the poles of the exact formulation against the eigenvalues of a finite-difference
  Jacobian of the reduced 1-DOF model with motor and PID
  (:class:`~bondlift.scissor.reduced.ReducedClosedLoop`, paper-notes s. 6), to 1e-6
  relative (they agree to about 1e-10);
- the linear response to a 1 mm reference step against the nonlinear simulation of the
  same step, within 1% of the step (they agree to about 1e-4);
- physics of the inputs: unit static gain from the reference to the height, none from a
  constant payload or voltage disturbance (the PID's integral action rejects them).
"""

from __future__ import annotations

import json
from importlib.resources import files

import numpy as np
import pytest

from bondlift.cli import main
from bondlift.scissor.linear import (
    linearize_heights,
    linearize_lift,
    rest_state,
    step_comparison,
)
from bondlift.scissor.presets import load_preset
from bondlift.scissor.reduced import ReducedClosedLoop
from bondlift.scissor.simulation import prepare
from bondlift.scissor.spec import parse_lift

PRESET = "paper-2stage"
DOCUMENTED_KEYS = ("states", "inputs", "outputs", "A", "B", "C", "D", "eigenvalues",
                   "natural_frequencies_hz", "damping_ratios", "operating_point")


@pytest.fixture(scope="module")
def exact():
    return prepare(load_preset(PRESET))


@pytest.fixture(scope="module")
def parasitic():
    text = files("bondlift.presets").joinpath(f"{PRESET}.yaml").read_text()
    assert "formulation: exact" in text
    return prepare(parse_lift(text.replace("formulation: exact", "formulation: parasitic")))


def reduced_poles(spec, height: float) -> np.ndarray:
    """Eigenvalues of the central-difference Jacobian of the reduced closed loop at rest."""
    loop = ReducedClosedLoop.of(spec)
    theta = np.arcsin(height / (spec.stages * spec.link.length))
    rest = np.array(loop.holding_state(theta), float)
    rates = loop.rhs(height)
    assert np.max(np.abs(rates(0.0, rest))) < 1e-9  # an equilibrium of the reference too
    jacobian = np.empty((len(rest), len(rest)))
    for j in range(len(rest)):
        h = 1e-6 * max(abs(rest[j]), 1.0)
        up, down = rest.copy(), rest.copy()
        up[j] += h
        down[j] -= h
        jacobian[:, j] = (np.asarray(rates(0.0, up)) - np.asarray(rates(0.0, down))) / (2 * h)
    poles = np.linalg.eigvals(jacobian)
    return poles[np.lexsort((poles.imag, np.abs(poles)))]


@pytest.mark.parametrize("height", [5.0, 4.0, 6.5])
def test_exact_lift_poles_match_the_reduced_model(exact, height):
    system = linearize_lift(exact, height=height)
    assert len(system.states) == 5  # the minimal state: the exact formulation's partition
    assert system.operating_point.largest_rate < 1e-6
    assert system.operating_point.extra["platform_height"] == pytest.approx(height, abs=1e-9)
    expected = reduced_poles(exact.spec, height)
    np.testing.assert_allclose(system.eigenvalues, expected, rtol=1e-6)
    assert system.stable


@pytest.mark.parametrize("preset", ["simscape-3stage", "en1570-table"])
def test_other_presets_poles_and_small_step(preset):
    """A 3-stage lift with a ramp reference and a lifting table with an S-curve one."""
    lift = prepare(load_preset(preset))
    system = linearize_lift(lift)
    height = lift.spec.scenario.initial_height
    np.testing.assert_allclose(system.eigenvalues, reduced_poles(lift.spec, height), rtol=1e-6)
    # the reference input shifts the whole profile: one for one, also for an S-curve
    assert system.D[system.output_index("reference_height"),
                    system.input_index("reference_height")] == pytest.approx(1, rel=1e-12)
    assert step_comparison(lift, system).largest_difference < 0.01


def test_reference_column_at_rest_is_that_of_a_zero_length_move(exact):
    """The reference column is taken after a settled 1 um move (an S-curve's end points
    are singular at a zero-length move); for a step reference the zero-length move is
    regular, and the two columns agree."""
    from bondlift.numerics.linear import LinearInput, linearize

    system = linearize_lift(exact)
    state, parameters = rest_state(exact)
    shift = LinearInput("r", parameter=("initial_height", "target_height"))
    direct = linearize(exact.model, state, parameters=parameters, inputs=[shift],
                       outputs=system.outputs)
    column = system.input_index("reference_height")
    np.testing.assert_allclose(system.B[:, column], direct.B[:, 0], rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(system.D[:, column], direct.D[:, 0], rtol=1e-12, atol=1e-12)


def test_default_point_is_rest_at_the_initial_height(exact):
    system = linearize_lift(exact)
    assert system.operating_point.extra["platform_height"] == pytest.approx(
        exact.spec.scenario.initial_height, abs=1e-9)
    assert system.inputs == ("reference_height", "disturbance_voltage", "payload_force")
    assert {"platform_height", "platform_velocity", "motor_current", "motor_torque"} <= \
        set(system.outputs)
    assert any(name.startswith("pin_force_") for name in system.outputs)


def test_static_gains_of_the_inputs(exact):
    system = linearize_lift(exact)
    assert system.dc_gain("reference_height", "platform_height") == pytest.approx(1, rel=1e-9)
    # integral action rejects constant disturbances: no static change of height
    assert abs(system.dc_gain("payload_force", "platform_height")) < 1e-12
    assert abs(system.dc_gain("disturbance_voltage", "platform_height")) < 1e-12
    # but the motor carries the extra payload: current per newton of the lever ratio
    current = system.dc_gain("payload_force", "motor_current")
    assert current > 0


def test_payload_force_is_a_weight_at_rest(exact):
    """The payload input (platform_mass/g) acts at rest as a vertical force on the
    platform: statically its pins and the ground pins carry it all, and the motor current
    grows as the holding current does with the weight W + W_links/2 (paper-notes s. 2)."""
    system = linearize_lift(exact)

    def gain(output):
        return system.dc_gain("payload_force", output)

    # pin forces act on the second body of each joint: the slide pin pushes down on the
    # link, the fixed pin up
    assert gain("pin_force_top_pin_y") + gain("pin_force_roller_y") == pytest.approx(1, rel=1e-9)
    assert gain("pin_force_fixed_y") - gain("pin_force_slide_y") == pytest.approx(1, rel=1e-9)
    point = system.operating_point.outputs
    spec = exact.spec
    weight = spec.gravity * (spec.platform.mass + spec.stages * spec.link.mass)  # W + W_a/2
    assert gain("motor_current") == pytest.approx(point["motor_current"] / weight, rel=1e-9)


def test_linear_step_matches_the_nonlinear_small_step(exact):
    system = linearize_lift(exact)
    comparison = step_comparison(exact, system, amplitude=1e-3)
    assert comparison.largest_difference < 0.01
    assert np.max(np.abs(comparison.nonlinear)) > 0.9e-3  # it moved: the step took effect


def test_parasitic_lift_linearisation(parasitic, exact):
    system = linearize_lift(parasitic)
    assert len(system.states) == len(parasitic.model.state_names) > 5
    assert "slider_force" in system.inputs
    assert system.operating_point.largest_rate < 1e-6
    # the slow closed-loop poles barely move with the stiff pins (1e9 N/m)
    slow = system.eigenvalues[np.abs(system.eigenvalues) > 1e-9][:2]
    np.testing.assert_allclose(slow, linearize_lift(exact).eigenvalues[:2], rtol=1e-3)
    comparison = step_comparison(parasitic, system, amplitude=1e-3, duration=5.0)
    assert comparison.largest_difference < 0.01


def test_linearise_at_a_time_of_the_run(exact):
    system = linearize_lift(exact, time=1.0)
    point = system.operating_point
    assert point.time == 1.0
    assert point.largest_rate > 1e-3  # moving: not an equilibrium, and said so
    assert any("not an equilibrium" in note for note in point.notes)
    assert point.extra["platform_height"] > exact.spec.scenario.initial_height


def test_heights_sweep_and_bad_heights(exact):
    systems = linearize_heights(exact, [4.0, 6.0])
    assert [s.operating_point.extra["platform_height"] for s in systems] == \
        pytest.approx([4.0, 6.0])
    with pytest.raises(Exception, match="working range"):
        rest_state(exact, 9.0)


# ------------------------------------------------------------------------------ CLI
def test_cli_writes_linear_json_and_figures(tmp_path, capsys):
    out = tmp_path / "linear"
    assert main(["linearize", "--preset", PRESET, "--out", str(out)]) == 0
    data = json.loads((out / "linear.json").read_text())
    for key in DOCUMENTED_KEYS:
        assert key in data
    assert len(data["states"]) == 5
    assert all(set(e) == {"real", "imag"} for e in data["eigenvalues"])
    assert data["step_comparison"]["largest_difference_relative"] < 0.01
    for figure in ("poles.png", "bode.png", "step.png"):
        assert (out / figure).stat().st_size > 0
    assert "1 mm reference step" in capsys.readouterr().out


def test_cli_heights_sweep(tmp_path):
    out = tmp_path / "sweep"
    assert main(["linearize", "--preset", PRESET, "--heights", "4:6:3", "--no-step",
                 "--out", str(out)]) == 0
    data = json.loads((out / "linear.json").read_text())
    assert data["heights"] == [4.0, 5.0, 6.0]
    assert len(data["systems"]) == 3
    for key in DOCUMENTED_KEYS:
        assert key in data["systems"][0]
    assert (out / "poles_vs_height.png").stat().st_size > 0


@pytest.mark.parametrize("arguments, message", [
    (["--height", "9"], "working range"),
    (["--heights", "4:6"], "FROM:TO:N"),
    (["--time", "-1"], "scenario's duration"),
    (["--height", "5", "--time", "1"], "not allowed with"),
])
def test_cli_bad_input_is_one_line_and_exit_2(tmp_path, capsys, arguments, message):
    with pytest.raises(SystemExit) as stopped:
        code = main(["linearize", "--preset", PRESET, "--out", str(tmp_path), *arguments])
        raise SystemExit(code)
    assert stopped.value.code == 2
    error = capsys.readouterr().err
    assert message in error
    assert error.count("\n") == 1


def test_cli_linearizes_a_netlist(tmp_path, capsys):
    netlist = files("bondlift.examples").joinpath("msd.yaml")
    out = tmp_path / "msd"
    assert main(["linearize", str(netlist), "--time", "1", "--input", "push=rate:mass.p",
                 "--output", "spring.q", "--out", str(out)]) == 0
    data = json.loads((out / "linear.json").read_text())
    assert data["states"] == ["mass.p", "spring.q"]
    assert data["inputs"] == ["push"] and data["outputs"] == ["spring.q"]
    assert data["B"] == [[1.0], [0.0]]
    wn, zeta = 5.0, 0.075  # m = 2 kg, k = 50 N/m, c = 1.5 N s/m
    poles = sorted((complex(e["real"], e["imag"]) for e in data["eigenvalues"]),
                   key=lambda pole: pole.imag)
    np.testing.assert_allclose([p.imag for p in poles],
                               [-wn * np.sqrt(1 - zeta**2), wn * np.sqrt(1 - zeta**2)],
                               rtol=1e-9)
    assert (out / "bode.png").stat().st_size > 0
    with pytest.raises(SystemExit) as stopped:
        raise SystemExit(main(["linearize", str(netlist), "--heights", "1:2:3"]))
    assert stopped.value.code == 2
    assert "only for a lift" in capsys.readouterr().err
