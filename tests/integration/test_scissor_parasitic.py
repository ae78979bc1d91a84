"""The generated n-stage parasitic lift against the reduced 1-DOF model and the statics."""

import numpy as np
import pytest

from bondlift import compile_system, derive_equations, simulate
from bondlift.numerics.equilibrium import equilibrium
from bondlift.scissor.geometry import angle_at_height, static_slider_force
from bondlift.scissor.model import LiftDesign, build_lift
from bondlift.scissor.reduced import ReducedLift


def compiled_lift(stages: int, height: float, length: float = 4.0):
    design = LiftDesign(stages, length, 45.0, 550.0, 15.0)
    theta = angle_at_height(height, stages, length)
    holding = static_slider_force(theta, stages, design.platform_weight, design.links_weight)
    graph = build_lift(design, height, slider_force="F_hold*(1 - 0.1*step(0))")
    graph.parameter("F_hold", holding)
    return design, theta, holding, compile_system(derive_equations(graph))


def at_rest(model, parameters=None):
    """Pin gaps deflected under the full holding force (t < 0), everything at rest."""
    gaps = [s for s in model.state_names if s.endswith(".q")]
    momenta = [s for s in model.state_names if s.endswith(".p")]
    return equilibrium(model, model.initial_state(parameters), gaps, momenta,
                       parameters=parameters, t=-1.0)


def reduced_height(design, theta, force, times):
    reduced = ReducedLift(design.stages, design.length, design.link_mass,
                          design.platform_mass, design.slider_mass, design.gravity)
    return design.stages * design.length * np.sin(reduced.simulate(theta, lambda t: force, times))


@pytest.mark.parametrize("stages, height", [(1, 2.4), (2, 5.0), (3, 7.2)])
def test_released_lift_follows_the_reduced_model(stages, height):
    # at 90 % of the holding force the lift sinks ~0.13 m in 0.5 s; with k = 1e8 N/m the
    # parasitic pins add a compliance error of order F/k ~ 1e-5 m
    design, theta, holding, model = compiled_lift(stages, height)
    result = simulate(model, 0.5, 0.01, initial=at_rest(model), rtol=1e-9, atol=1e-11)
    expected = reduced_height(design, theta, 0.9 * holding, result.time)
    assert expected[-1] < height - 0.05  # it really moves
    assert np.abs(result["platform_height"] - expected).max() < 5e-5
    assert result["link_angle"][0] == pytest.approx(theta)
    assert result["slider_position"][0] == pytest.approx(design.length * np.cos(theta))


def test_parasitic_error_is_proportional_to_compliance():
    design, theta, holding, model = compiled_lift(2, 5.0)
    errors = []
    for stiffness in (1e7, 1e8, 1e9):
        parameters = {p: stiffness for p in model.parameter_names if p.endswith("stiffness")}
        parameters.update({p: 5e4 * np.sqrt(stiffness / 1e8)
                           for p in model.parameter_names if p.endswith("damping")})
        result = simulate(model, 0.5, 0.01, initial=at_rest(model, parameters),
                          parameters=parameters, rtol=1e-9, atol=1e-11)
        expected = reduced_height(design, theta, 0.9 * holding, result.time)
        errors.append(np.abs(result["platform_height"] - expected).max())
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert np.all((ratios > 7) & (ratios < 14)), errors  # ~10x per decade of stiffness


def test_closed_form_holding_force_keeps_the_lift_still():
    # parameters: the same compiled model with the force held at 100 % (no step)
    design, theta, holding, model = compiled_lift(2, 5.0)
    graph = build_lift(design, 5.0, slider_force=holding)
    still = compile_system(derive_equations(graph))
    result = simulate(still, 1.0, 0.01, initial=at_rest(still), rtol=1e-10, atol=1e-12)
    assert np.abs(result["platform_height"] - 5.0).max() < 1e-8


def test_unreachable_height_names_the_range():
    from bondlift.errors import ModelError

    with pytest.raises(ModelError, match="0 < H < 8 m"):
        build_lift(LiftDesign(2, 4.0, 45.0, 550.0, 15.0), 8.5)
