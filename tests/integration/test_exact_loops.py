"""Exact closed kinematic loops (ideal joints, no parasitic springs), issue 5.

References: an independent reduced 1-DOF model of the closed-loop lift written here
(Lagrange's equation in theta with the motor, screw and 20-sim PID), closed-form
slider-crank and four-bar kinematics, and energy conservation.
"""


import numpy as np
import pytest
from loop_cases import exact_four_bar, exact_slider_crank, four_bar_rocker, scenario

from bondlift import compile_system, derive_equations, simulate
from bondlift.scissor.geometry import angle_at_height, static_slider_force
from bondlift.scissor.model import LiftDesign, build_lift
from bondlift.scissor.reduced import ReducedClosedLoop
from bondlift.scissor.simulation import prepare, run


def reduced_closed_loop(spec, times):
    """Platform height of the reduced closed-loop model (Lagrange in theta, rtol 1e-11)."""
    theta0 = angle_at_height(spec.scenario.initial_height, spec.stages, spec.link.length)
    return ReducedClosedLoop.of(spec).simulate(theta0, spec.scenario.target_height, times)


@pytest.mark.parametrize("stages, up, duration", [
    (2, True, 30.0), (2, False, 30.0), (1, True, 10.0), (3, True, 10.0), (5, True, 10.0)])
def test_exact_lift_matches_the_reduced_model(stages, up, duration):
    # the paper's closed-loop moves (5 -> 6 m and 5 -> 4 m for two stages); both models at
    # tight tolerance, so the difference is the formulation's: within 1e-7 m
    spec = scenario(stages, up, duration)
    lift_run = run(prepare(spec), rtol=1e-10, atol=1e-12)
    expected = reduced_closed_loop(spec, lift_run.series["time"])
    moved = abs(expected[-1] - expected[0])
    assert moved > 0.1 * abs(spec.scenario.target_height - spec.scenario.initial_height)
    assert np.abs(lift_run.series["platform_height"] - expected).max() < 1e-7


def test_exact_lift_has_no_parasitic_states_and_reports_pin_forces():
    prepared = prepare(scenario(2, True, 1.0))
    states = prepared.model.state_names
    assert not [s for s in states if s.endswith(".q")]  # no pin springs
    assert "lift_angle" in states
    # 7 ideal pins, x and y, and the roller (y): the rigid platform's rotation makes it
    # a real constraint (issue 12 s. 3)
    assert len(prepared.model.system.constraints) == 15
    lift_run = run(prepared)
    # statics at t = 0: the fixed pin and the slider pin carry links and platform. A pin
    # force acts +F on its second body (A1 at the fixed pin) and -F on its first (B1 at
    # the slider pin)
    spec = prepared.spec
    weight = (spec.platform.mass + 4 * spec.link.mass) * spec.gravity
    series = lift_run.series
    support = series["pin_force_fixed_y"][0] - series["pin_force_slide_y"][0]
    assert support == pytest.approx(weight, rel=1e-6)
    # the rigid platform (centre of mass at L/2 by default) shares its weight between
    # the top pin and the roller by the lever rule (issue 12 s. 3); before, all on the pin
    s = spec.link.length * np.cos(angle_at_height(spec.scenario.initial_height, 2,
                                                  spec.link.length))
    platform_weight = spec.platform.mass * spec.gravity
    assert series["pin_force_roller_y"][0] == pytest.approx(
        platform_weight * spec.link.length / 2 / s, rel=1e-6)
    assert series["pin_force_top_pin_y"][0] + series["pin_force_roller_y"][0] == \
        pytest.approx(platform_weight, rel=1e-6)


def passive_lift(formulation, stiffness=1e8):
    design = LiftDesign(2, 4.0, 45.0, 550.0, 15.0, joint_stiffness=stiffness,
                        joint_damping=5e4 * np.sqrt(stiffness / 1e8))
    theta = angle_at_height(5.0, 2, 4.0)
    holding = static_slider_force(theta, 2, design.platform_weight, design.links_weight)
    graph = build_lift(design, 5.0, "F_hold*(1 - 0.1*step(0))", formulation)
    graph.parameter("F_hold", holding)  # held until t = 0, then 90 %
    return compile_system(derive_equations(graph))


def test_parasitic_results_converge_to_exact_as_one_over_k():
    from bondlift.numerics.equilibrium import equilibrium

    exact = simulate(passive_lift("exact"), 0.5, 0.01, rtol=1e-10, atol=1e-12)
    errors = []
    for stiffness in (1e7, 1e8, 1e9):
        model = passive_lift("parasitic", stiffness)
        gaps = [s for s in model.state_names if s.endswith(".q")]
        momenta = [s for s in model.state_names if s.endswith(".p")]
        # pins preloaded by the weight: released at t = 0 from the same rest state
        held = equilibrium(model, model.initial_state(), gaps, momenta, t=-1.0)
        start = simulate(model, 0.5, 0.01, initial=held, rtol=1e-10, atol=1e-12)
        errors.append(np.abs(start["platform_height"] - exact["platform_height"]).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 5) & (ratios < 20)), errors


def test_energy_is_conserved_without_dissipation_or_drive():
    design = LiftDesign(2, 4.0, 45.0, 550.0, 15.0)
    graph = build_lift(design, 5.0, 0.0, "exact")
    model = compile_system(derive_equations(graph))
    result = simulate(model, 0.4, 0.005, rtol=1e-12, atol=1e-14)
    flat = graph.flatten()
    inertias = [n for n, e in flat.elements.items() if e.kind.value == "I"]
    kinetic = sum(0.5 * result[f"{n}.p"] * result[f"{n}.f"] for n in inertias)
    potential = design.gravity * (
        design.link_mass * sum(result[f"{link}{i}.y"] for link in "AB" for i in (1, 2))
        + design.platform_mass * result["platform.y"])  # rigid platform: its centre's y
    total = kinetic + potential
    assert kinetic[-1] > 100.0  # it really falls
    assert np.abs(total - total[0]).max() < 1e-8 * kinetic.max()


def test_exact_slider_crank_follows_closed_form_kinematics():
    crank, rod = 0.1, 0.3
    result = simulate(compile_system(derive_equations(exact_slider_crank(crank, rod))), 3.0,
                      0.005, rtol=1e-10, atol=1e-12)
    theta, omega = result["crank.theta"], result["crank.w.f"]
    assert theta[-1] - theta[0] > 2 * np.pi  # more than a full revolution
    root = np.sqrt(rod**2 - (crank * np.sin(theta)) ** 2)
    position = crank * np.cos(theta) + root
    velocity = -crank * np.sin(theta) * omega * (1 + crank * np.cos(theta) / root)
    assert np.abs(result["block.position"] - position).max() < 1e-7
    assert np.abs(result["block.velocity"] - velocity).max() < 1e-6


def test_exact_four_bar_follows_closed_form_kinematics():
    d, r2, r3, r4 = 0.4, 0.1, 0.35, 0.3
    graph = exact_four_bar(d, r2, r3, r4, theta2=0.5)
    result = simulate(compile_system(derive_equations(graph)), 2.0, 0.005, rtol=1e-10,
                      atol=1e-12)
    crank_angle = result["crank.theta"]
    assert crank_angle[-1] - crank_angle[0] > 2 * np.pi
    expected, _, _ = four_bar_rocker(crank_angle, d, r2, r3, r4)
    rocker = np.unwrap(result["rocker.theta"] - np.pi)
    assert np.abs(np.angle(np.exp(1j * (rocker - expected)))).max() < 1e-6
