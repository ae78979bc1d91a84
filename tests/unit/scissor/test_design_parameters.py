"""One compiled lift serves every design of its structure: parameters, not rebuilds."""

from dataclasses import replace

import numpy as np
import pytest

from bondlift.errors import ModelError
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import (
    build_lift_graph,
    design_parameters,
    lift_structure,
    prepare,
    run,
)
from bondlift.scissor.spec import with_overrides

PAPER = load_preset("paper-2stage")
SHORT = with_overrides(PAPER, {"scenario.duration": 3.0, "scenario.output_step": 0.02,
                               "scenario.target_height": 5.2})
OTHER = {"link_length": 4.6, "platform.mass": 700.0, "link_mass": 50.0,
         "slider.mass": 20.0, "joints.stiffness": 2e9, "drive.motor.resistance": 0.12,
         "drive.gear_ratio": 12.0, "drive.screw_lead": 0.012, "controller.kp": 500.0,
         "controller.ti": 4.0, "controller.td": 0.2, "scenario.initial_height": 5.5,
         "scenario.target_height": 5.8}


def variants():
    exact = replace(SHORT, scenario=replace(SHORT.scenario, formulation="exact"))
    scurve = with_overrides(SHORT, {"scenario.reference": "scurve", "scenario.max_speed": 0.1,
                                    "scenario.max_acceleration": 0.1})
    force = with_overrides(SHORT, {"drive.type": "force", "drive.force": "-3e4"})
    return {"parasitic": SHORT, "exact": exact, "scurve": scurve, "force": force}


@pytest.mark.parametrize("name", sorted(variants()))
def test_the_graph_declares_exactly_the_design_parameters(name):
    spec = variants()[name]
    graph = build_lift_graph(spec)
    declared = set(graph.parameters) - {"drive_hold"}
    assert declared == set(design_parameters(spec))
    for key, value in design_parameters(spec).items():
        assert graph.parameters[key] == value


@pytest.mark.parametrize("name", ["parasitic", "exact", "scurve"])
def test_a_compiled_lift_takes_another_design_by_its_parameters_alone(name):
    base = variants()[name]
    other = with_overrides(base, OTHER)
    assert lift_structure(other) == lift_structure(base)
    shared = prepare(base).for_design(other)
    own = prepare(other)
    # the parameter vector is the one a compile of the other design has as defaults
    assert np.array_equal(shared.model.parameter_vector(shared.parameters),
                          own.model.defaults)
    assert shared.model.parameter_names == own.model.parameter_names
    assert np.array_equal(shared.initial_state, own.initial_state)
    first, second = run(shared), run(own)
    for metric in ("peak_motor_torque", "rms_motor_torque", "peak_platform_speed"):
        assert first.summary[metric] == second.summary[metric]  # the same numbers exactly


def test_the_holding_preload_follows_the_design():
    # a heavier platform starts at rest too: the PID preload and holding force are
    # expressions of the parameters, so the equilibrium exists for every design
    shared = prepare(SHORT).for_design(with_overrides(SHORT, {"platform.mass": 900.0}))
    model = shared.model
    rates = np.array(model.rhs(-1.0, shared.initial_state,
                               model.parameter_vector(shared.parameters))).ravel()
    momenta = [i for i, s in enumerate(model.state_names) if s.endswith(".p")]
    assert np.abs(rates[momenta]).max() < 1e-6


def test_a_design_of_another_structure_needs_its_own_compile():
    prepared = prepare(SHORT)
    with pytest.raises(ModelError, match="structure"):
        prepared.for_design(with_overrides(SHORT, {"stages": 3}))
    with pytest.raises(ModelError, match="structure"):
        prepared.for_design(with_overrides(SHORT, {"controller.anti_windup": "clamping"}))
