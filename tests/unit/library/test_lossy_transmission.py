"""Lossy gearbox and lead screw against hand calculations.

A screw of lead l (m = l/(2 pi)) carries a constant axial load F on its nut. Driven at a
prescribed shaft speed w (|w| >> transition_flow, so tanh(w/w_s) = +-1 to rounding):
- motoring (F w m > 0, the shaft lifts the load): shaft torque = m F / eta_f;
- back-driven (F w m < 0): shaft torque = eta_b m F, reversed for eta_b < 0;
- at rest: the ideal m F (the regularised friction vanishes at zero speed).
The power balance is checked from the component's own signals, and a load hanging on a
free shaft either accelerates (reversible) or creeps at the speed the regularisation
predicts (self-locking).
"""

from __future__ import annotations

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.library.rotational import Efficiency, gearbox, lead_screw, lossy_transformer

LEAD, LOAD = 0.01, 2000.0  # m per turn, N pushing the nut towards -x
M = LEAD / (2 * np.pi)


def driven_screw(speed: str, efficiency: Efficiency) -> BondGraph:
    bg = BondGraph("screw_test")
    bg.add("drive", "MSf", flow=speed)
    bg.add("shaft", "1")
    bg.connect("drive", "shaft")
    bg.instantiate("screw", lead_screw(LEAD, efficiency=efficiency))
    bg.connect("shaft", "screw.shaft")
    bg.add("load", "Se", effort=repr(-LOAD))
    bg.add("nut", "1")
    bg.connect("screw.nut", "nut")
    bg.connect("load", "nut")
    return bg


def run(bg: BondGraph, t_end: float, step: float = 0.1):
    return simulate(compile_system(derive_equations(bg)), t_end, step, rtol=1e-10, atol=1e-12)


@pytest.mark.parametrize("eta_f, eta_b", [(0.4, -0.2), (0.9, 0.8), (0.35, 0.0), (1.0, 1.0)])
def test_torque_raising_lowering_and_at_rest(eta_f, eta_b):
    # the nut force the shaft works against is +LOAD (the load pushes it to -x)
    efficiency = Efficiency(eta_f, eta_b, transition_flow=0.01, load0=LOAD)
    ideal = M * LOAD
    for speed, expected in (("5", ideal / eta_f), ("-5", eta_b * ideal), ("0", ideal)):
        result = run(driven_screw(speed, efficiency), 1.0)
        torque = result["screw.torque"][-1]
        assert torque == pytest.approx(expected, rel=1e-9, abs=1e-12), speed
        assert result["screw.force"][-1] == pytest.approx(LOAD, rel=1e-12)
        # power in = power out + friction loss, and the loss is never negative
        power_in = torque * result["screw.speed"][-1]
        power_out = result["screw.force"][-1] * result["screw.velocity"][-1]
        assert power_in - power_out == pytest.approx(result["screw.loss_power"][-1],
                                                     abs=1e-9 * max(abs(power_in), 1))
        assert result["screw.loss_power"][-1] >= 0


def test_loss_is_never_negative_while_the_speed_reverses():
    efficiency = Efficiency(0.4, -0.3, transition_flow=0.5, load0=LOAD)
    result = run(driven_screw("3*sin(2*t)", efficiency), 6.0, 0.01)
    assert np.min(result["screw.loss_power"]) >= -1e-12
    regime = result["screw.regime"]
    assert regime.max() > 0.9999 and regime.min() < -0.9999  # tanh(3/0.5) = 0.99999


def hanging_load(efficiency: Efficiency, rotor: float = 1e-4, mass: float = 50.0) -> BondGraph:
    """A free screw shaft (rotor inertia only) with a mass hanging on the nut, g = 10."""
    bg = BondGraph("hanging")
    bg.add("shaft", "1")
    bg.add("rotor", "I", inertia=rotor)
    bg.connect("shaft", "rotor")
    bg.instantiate("screw", lead_screw(LEAD, efficiency=efficiency))
    bg.connect("shaft", "screw.shaft")
    bg.add("nut", "1")
    bg.add("mass", "I", inertia=mass)
    bg.add("weight", "Se", effort=repr(-10.0 * mass))
    bg.connect("screw.nut", "nut")
    bg.connect("nut", "mass")
    bg.connect("weight", "nut")
    return bg


def test_self_locking_screw_holds_a_hanging_load_up_to_a_slow_creep():
    """With no shaft torque, friction balances the load at the creep speed
    t = tanh(w/w_s) solving t (mu_f + mu_b)/2 - t^2 (mu_f - mu_b)/2 = 1 (a lowering speed):
    mu_f = 1/0.4 - 1 = 1.5, mu_b = 1 + 0.2 = 1.2: 1.35 t - 0.15 t^2 = 1, t = 0.7913."""
    w_s = 0.01
    efficiency = Efficiency(0.4, -0.2, transition_flow=w_s, load_time=0.03, load0=-500.0)
    bg = hanging_load(efficiency)
    system = derive_equations(bg)
    assert list(system.derivative_storage) == ["mass"]  # rigidly coupled: eliminated, still
    result = simulate(compile_system(system), 5.0, 0.1, rtol=1e-10, atol=1e-12)
    mu_f, mu_b = 1.5, 1.2
    t = ((mu_f + mu_b) / 2 - np.sqrt(((mu_f + mu_b) / 2) ** 2 - 4 * (mu_f - mu_b) / 2)) \
        / (mu_f - mu_b)
    creep = -w_s * np.arctanh(t)
    assert result["screw.speed"][-1] == pytest.approx(creep, rel=1e-6)
    assert abs(result["screw.velocity"][-1]) < 2e-5  # m/s: the load is held


def test_reversible_screw_lets_a_hanging_load_run_down():
    efficiency = Efficiency(0.9, 0.8, transition_flow=0.01, load0=-500.0)
    result = run(hanging_load(efficiency), 1.0)
    # back-driven, the weight accelerates mass and reflected rotor (J/m^2 = 39.5 kg):
    # a = 500/(50 + 39.5/0.8) = 5.0 m/s^2, so about -5 m/s after 1 s (the friction lag
    # softens the first 1 ms): it is not held
    assert result["screw.velocity"][-1] == pytest.approx(-500 / (50 + 1e-4 / M**2 / 0.8),
                                                         rel=1e-2)


def driven_box(box: BondGraph, speed: str) -> BondGraph:
    bg = BondGraph("gear_test")
    bg.add("drive", "MSf", flow=speed)
    bg.add("input", "1")
    bg.connect("drive", "input")
    bg.instantiate("box", box)
    bg.connect("input", "box.input")
    bg.add("load", "Se", effort="-20")
    bg.add("out", "1")
    bg.connect("box.output", "out")
    bg.connect("load", "out")
    return bg


@pytest.mark.parametrize("factory, signal", [
    (lambda e: gearbox(10, efficiency=e), "box.input_torque"),
    (lambda e: lossy_transformer(0.1, e), "box.input_effort"),
])
def test_lossy_gearbox_and_transformer_scale_the_torque_both_ways(factory, signal):
    """Output torque 20 N m, modulus 1/10, eta = 0.8 both ways: 2.5 N m motoring, 1.6
    N m back-driven."""
    efficiency = Efficiency(0.8, 0.8, load0=20.0)
    for speed, expected in (("50*tanh(10*t)", 0.1 * 20 / 0.8), ("-50*tanh(10*t)", 0.8 * 2)):
        result = run(driven_box(factory(efficiency), speed), 2.0)
        assert result[signal][-1] == pytest.approx(expected, rel=1e-9)


@pytest.mark.parametrize("forward, back, where", [
    (0.0, 1.0, "forward_efficiency"), (1.1, 1.0, "forward_efficiency"),
    (0.5, 1.5, "back_efficiency"), (0.5, -1.5, "back_efficiency"),
])
def test_bad_efficiencies_name_the_parameter(forward, back, where):
    with pytest.raises(ModelError, match=where):
        lead_screw(LEAD, efficiency=Efficiency(forward, back))
