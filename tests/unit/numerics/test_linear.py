"""Linearisation of compiled models (bondlift.numerics.linear) against closed forms.

A mass-spring-damper and a DC motor are linear already: their Jacobians are the
textbook matrices and their poles the roots of the characteristic polynomials, to
rounding (asserted to 1e-9 relative).
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations
from bondlift.errors import ModelError
from bondlift.numerics.linear import LinearInput, LinearSystem, linearize

EXACT = 1e-9


def msd_model(m=2.0, k=50.0, c=1.5, F0=10.0, t0=0.5):
    """Mass-spring-damper on one 1-junction, pushed by ``F0*step(t0)``."""
    bg = BondGraph("msd")
    for name, value in dict(m=m, k=k, c=c, F0=F0, t0=t0).items():
        bg.parameter(name, value)
    bg.add("force", "Se", effort="F0*step(t0)")
    bg.add("j", "1")
    bg.add("mass", "I", inertia="m")
    bg.add("spring", "C", stiffness="k")
    bg.add("damper", "R", resistance="c")
    bg.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        bg.connect("j", element)
    return compile_system(derive_equations(bg))


def dc_motor_model(Va=24.0, Ra=1.0, La=0.01, K=0.05, J=1e-3, b=1e-4):
    """Voltage source, armature R and L, gyrator K, rotor J with viscous friction b."""
    bg = BondGraph("dc_motor")
    for name, value in dict(Va=Va, Ra=Ra, La=La, K=K, J=J, b=b).items():
        bg.parameter(name, value)
    bg.add("supply", "Se", effort="Va*step(0)")
    bg.add("circuit", "1")
    bg.add("winding", "R", resistance="Ra")
    bg.add("coil", "I", inertia="La")
    bg.add("motor", "GY", modulus="K")
    bg.add("shaft", "1")
    bg.add("rotor", "I", inertia="J")
    bg.add("friction", "R", resistance="b")
    for a, b_ in (("supply", "circuit"), ("circuit", "winding"), ("circuit", "coil"),
                  ("circuit", "motor"), ("motor", "shaft"), ("shaft", "rotor"),
                  ("shaft", "friction")):
        bg.connect(a, b_)
    return compile_system(derive_equations(bg))


MSD = dict(m=2.0, k=50.0, c=1.5)  # wn = 5 rad/s, zeta = 0.075


def msd_linear(**overrides) -> LinearSystem:
    model = msd_model(**{**MSD, **overrides})
    return linearize(model, time=1.0, inputs=["F0"], outputs=["spring.q", "mass.f"])


# ------------------------------------------------------------------ mass-spring-damper
@pytest.mark.parametrize("c", [1.5, 2 * math.sqrt(50.0 * 2.0) * 0.999, 0.0])
def test_msd_poles_are_the_closed_form(c):
    system = msd_linear(c=c)
    m, k = MSD["m"], MSD["k"]
    wn, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    wd = wn * math.sqrt(1 - zeta**2)
    expected = np.array([-zeta * wn - 1j * wd, -zeta * wn + 1j * wd])
    np.testing.assert_allclose(system.eigenvalues, expected, rtol=EXACT, atol=0)
    np.testing.assert_allclose(system.natural_frequencies_hz, wn / (2 * np.pi), rtol=EXACT)
    np.testing.assert_allclose(system.damping_ratios, zeta, rtol=EXACT, atol=EXACT)


def test_msd_matrices_are_the_textbook_ones():
    system = msd_linear()
    m, k, c = MSD["m"], MSD["k"], MSD["c"]
    assert system.states == ("mass.p", "spring.q")  # momentum p = m v, displacement q
    np.testing.assert_allclose(system.A, [[-c / m, -k], [1 / m, 0.0]], rtol=EXACT)
    np.testing.assert_allclose(system.B, [[1.0], [0.0]], rtol=EXACT)  # the force on p'
    np.testing.assert_allclose(system.C, [[0.0, 1.0], [1 / m, 0.0]], rtol=EXACT)
    np.testing.assert_allclose(system.D, [[0.0], [0.0]])
    assert system.dc_gain("F0", "spring.q") == pytest.approx(1 / k, rel=EXACT)


def test_msd_frequency_and_step_response_are_the_closed_forms():
    system = msd_linear()
    m, k, c = MSD["m"], MSD["k"], MSD["c"]
    f = np.array([0.1, 0.79, 3.0])
    w = 2 * np.pi * f
    np.testing.assert_allclose(system.frequency_response("F0", "spring.q", f),
                               1 / (k - m * w**2 + 1j * c * w), rtol=EXACT)
    t = np.linspace(0.0, 6.0, 61)
    wn, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    wd = wn * math.sqrt(1 - zeta**2)
    x = (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t))) / k
    np.testing.assert_allclose(system.step_response("F0", t)[0], x, rtol=0,
                               atol=EXACT / k)


def test_before_the_switching_time_a_source_amplitude_has_no_effect():
    model = msd_model()
    system = linearize(model, time=0.0, inputs=["F0"])  # the force switches on at 0.5 s
    assert np.all(system.B == 0)


# ---------------------------------------------------------------------------- DC motor
def test_dc_motor_electrical_and_mechanical_poles():
    values = dict(Ra=1.0, La=0.01, K=0.05, J=1e-3, b=1e-4)
    system = linearize(dc_motor_model(**values), time=1.0, inputs=["Va"],
                       outputs=["coil.f", "rotor.f"])
    Ra, La, K, J, b = values.values()
    # s^2 + (Ra/La + b/J) s + (Ra b + K^2)/(La J) = 0: two real roots here
    trace, det = Ra / La + b / J, (Ra * b + K**2) / (La * J)
    root = math.sqrt(trace**2 - 4 * det)
    mechanical, electrical = (-trace + root) / 2, (-trace - root) / 2
    np.testing.assert_allclose(system.eigenvalues.real, [mechanical, electrical], rtol=EXACT)
    assert np.all(system.eigenvalues.imag == 0)
    np.testing.assert_allclose(system.damping_ratios, [1.0, 1.0], rtol=EXACT)
    # the electrical pole near -Ra/La, the mechanical one near -(Ra b + K^2)/(Ra J)
    assert electrical == pytest.approx(-Ra / La, rel=0.05)
    assert mechanical == pytest.approx(-(Ra * b + K**2) / (Ra * J), rel=0.05)
    # in current and speed: the steady state of a 1 V step
    assert system.dc_gain("Va", "rotor.f") == pytest.approx(K / (Ra * b + K**2), rel=EXACT)
    assert system.dc_gain("Va", "coil.f") == pytest.approx(b / (Ra * b + K**2), rel=EXACT)


def test_a_rate_perturbation_input_is_a_unit_column():
    model = dc_motor_model()
    voltage = LinearInput("disturbance_voltage", state="coil.p", unit="V")
    torque = LinearInput("load_torque", state="rotor.p", scale=-1.0, unit="N*m")
    system = linearize(model, time=1.0, inputs=[voltage, torque, "Va"])
    np.testing.assert_allclose(system.B[:, 0], system.B[:, 2], rtol=EXACT)  # the same volt
    np.testing.assert_allclose(system.B[:, 1], [0.0, -1.0])
    assert np.all(system.D[:, :2] == 0)


def test_several_parameters_moved_together_sum_their_columns():
    model = msd_model()
    both = linearize(model, time=1.0, inputs=[LinearInput("u", parameter=("F0", "k"))])
    apart = linearize(model, time=1.0, inputs=["F0", "k"])
    np.testing.assert_allclose(both.B[:, 0], apart.B.sum(axis=1), rtol=EXACT)


# ------------------------------------------------------------------- conversions, json
def test_to_scipy_round_trips_the_matrices():
    system = msd_linear()
    converted = system.to_scipy()
    for name in "ABCD":
        np.testing.assert_array_equal(getattr(converted, name), getattr(system, name))


def test_to_control_round_trips_the_matrices_and_names():
    control = pytest.importorskip("control")
    system = linearize(dc_motor_model(), time=1.0, inputs=["Va"],
                       outputs=["coil.f", "rotor.f"])
    converted = system.to_control()
    assert isinstance(converted, control.StateSpace)
    for name in "ABCD":
        np.testing.assert_array_equal(np.asarray(getattr(converted, name)),
                                      getattr(system, name))
    assert converted.state_labels == ["coil_p", "rotor_p"]  # python-control allows no '.'
    assert converted.input_labels == ["Va"]
    assert converted.output_labels == ["coil_f", "rotor_f"]
    np.testing.assert_allclose(np.sort_complex(control.poles(converted)),
                               np.sort_complex(system.eigenvalues), rtol=EXACT)


def test_to_dict_is_json_with_the_documented_keys():
    model = msd_model()
    system = linearize(model, time=1.0, inputs=["F0"], outputs=["spring.q"])
    data = json.loads(json.dumps(system.to_dict(), allow_nan=False))
    for key in ("states", "inputs", "outputs", "A", "B", "C", "D", "eigenvalues",
                "natural_frequencies_hz", "damping_ratios", "operating_point"):
        assert key in data
    assert data["eigenvalues"][0].keys() == {"real", "imag"}
    assert data["operating_point"]["time"] == 1.0
    assert data["operating_point"]["state"] == {"mass.p": 0.0, "spring.q": 0.0}


def test_an_integrator_has_a_zero_pole_and_no_damping_ratio():
    system = msd_linear(k=0.0, c=1.5)
    assert abs(system.eigenvalues[0]) == 0
    assert math.isnan(system.damping_ratios[0])
    assert json.loads(json.dumps(system.to_dict()))["damping_ratios"][0] is None
    assert not system.stable


def test_the_operating_point_state_is_used():
    model = msd_model()
    system = linearize(model, {"spring.q": 0.1}, time=0.0)
    assert system.operating_point.state["spring.q"] == 0.1
    assert system.operating_point.rates["mass.p"] == pytest.approx(-50.0 * 0.1)


@pytest.mark.parametrize("call, message", [
    (dict(inputs=["F00"]), "did you mean 'F0'"),
    (dict(outputs=["spring.qq"]), "did you mean 'spring.q'"),
    (dict(inputs=[LinearInput("u", state="mass.pp")]), "did you mean 'mass.p'"),
    (dict(inputs=["F0", "F0"]), "named twice"),
    (dict(state=np.zeros(3)), "expected 2 values"),
])
def test_bad_names_raise_model_errors_that_say_what_to_do(call, message):
    with pytest.raises(ModelError, match=message):
        linearize(msd_model(), **call)


def test_an_input_needs_exactly_one_kind():
    with pytest.raises(ModelError, match="exactly one"):
        LinearInput("u")
    with pytest.raises(ModelError, match="exactly one"):
        LinearInput("u", parameter="F0", state="mass.p")


# ------------------------------------------------------------ command-line inputs, state
@pytest.mark.parametrize("text, expected", [
    ("F0", LinearInput("F0", parameter="F0")),
    ("u=F0", LinearInput("u", parameter="F0")),
    ("u = F0 + k", LinearInput("u", parameter=("F0", "k"))),
    ("push=rate:mass.p", LinearInput("push", state="mass.p")),
])
def test_inputs_parse_from_command_line_text(text, expected):
    assert LinearInput.parse(text) == expected


def test_operating_state_runs_and_rests():
    from bondlift.numerics.linear import operating_state

    model = msd_model(t0=0.0)  # the force acts from t = 0
    np.testing.assert_array_equal(operating_state(model), [0.0, 0.0])
    moving = operating_state(model, time=0.3)
    assert moving[1] > 0  # pushed: the spring is compressed
    rest = operating_state(model, time=0.3, rest=True)
    np.testing.assert_allclose(rest, [0.0, 10.0 / 50.0], atol=1e-12)  # q = F0/k, p = 0
