"""Coordinate partitioning of ideal closed kinematic loops (``compile_system(reduce=True)``).

With ideal pins the momenta the constraints determine are recovered exactly in the
right-hand side; only the independent ones are integrated.

Notes
-----
References and tolerances, test by test:

- state counts: the mechanism has one degree of freedom whatever the number of stages,
  so exactly one mechanical momentum, the armature momentum, ``lift_angle`` and the two
  PID states are integrated; every other momentum (as many as there are constraints) is
  dependent. Exact counts and names.
- constraint errors over the paper's 5 -> 6 m move (30 s, :func:`run`, default
  tolerances rtol 1e-6): ``c(x) - r`` of every ideal constraint, evaluated from the full
  state (integrated states and recovered momenta), and the flows of the constraint
  elements, below 1e-12 m/s (round-off; the Baumgarte multipliers alone leave ~1e-9 at
  these tolerances).
- kinematic consistency of the recovered momenta, same run: the platform and slider
  velocity outputs against central finite differences of the platform height and
  slider position (10 ms output step) after the first 0.1 s (a 30 ms start transient is
  not resolved by the output grid), within 5e-5 m/s (peak velocities ~0.1 m/s platform,
  ~0.04 m/s slider; the largest difference, ~6e-6 m/s, is at a kink of the drive).
- reduced against unreduced (``reduce=False``, Baumgarte multipliers only) lift, both
  simulated with :func:`simulate` from :func:`starting_state` with ``max_order=3`` as
  :func:`run` does, at rtol 1e-10, atol 1e-12: platform heights within 1e-7 m.
- slider-crank, default partition and ``prefer=["block.inertia.p"]``: closed-form
  kinematics over almost three revolutions, block position within 1e-7 m and velocity
  within 1e-6 m/s (rtol 1e-10, atol 1e-12), as in ``test_exact_loops``.
- errors: a dependent momentum as an initial override, and an unknown preferred state,
  raise :class:`~bondlift.errors.ModelError` naming the state.
"""

import re

import casadi as ca
import numpy as np
import pytest
import sympy as sp
from loop_cases import exact_slider_crank, scenario

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.scissor.simulation import build_lift_graph, prepare, run, starting_state

ARMATURE = "motor.armature_inductance.p"


def slider_crank_kinematics(theta, omega, crank, rod):
    """Closed-form block position and velocity at crank angle ``theta``, rate ``omega``."""
    root = np.sqrt(rod**2 - (crank * np.sin(theta)) ** 2)
    position = crank * np.cos(theta) + root
    velocity = -crank * np.sin(theta) * omega * (1 + crank * np.cos(theta) / root)
    return position, velocity


@pytest.fixture(scope="module")
def paper_move():
    """The prepared 2-stage exact lift and its 30 s, 5 -> 6 m run (default tolerances)."""
    prepared = prepare(scenario(2, True, 30.0))
    return prepared, run(prepared)


@pytest.fixture(scope="module")
def slider_crank_system():
    return derive_equations(exact_slider_crank())


@pytest.mark.parametrize("stages", [1, 2, 3, 5])
def test_exact_lift_integrates_one_mechanical_momentum(stages):
    model = prepare(scenario(stages, True, 10.0)).model
    states = model.state_names
    assert len(states) == 5, states
    momenta = [s for s in states if s.endswith(".p")]
    assert ARMATURE in momenta and len(momenta) == 2
    mechanical = next(s for s in momenta if s != ARMATURE)
    assert "lift_angle" in states
    controller = [s for s in states if s.startswith("controller.")]
    assert len(controller) == 2
    assert set(states) == {mechanical, ARMATURE, "lift_angle", *controller}
    # every other momentum is recovered: one per ideal constraint (2 per pin, 3n + 1 pins,
    # plus the roller, a real constraint on the rigid platform since issue 12 s. 3)
    dependent = model.dependent_state_names
    assert len(dependent) == len(model.system.constraints) == 2 * (3 * stages + 1) + 1
    assert all(s.endswith(".p") for s in dependent)
    assert not set(dependent) & set(states)
    assert set(model.full_state_names) == set(states) | set(dependent)
    assert model.full_state_names == model.system.state_names
    partition = model.partition
    assert [model.full_state_names[i] for i in partition.dependent] == dependent
    assert [model.full_state_names[i] for i in partition.independent] == states
    assert np.isfinite(partition.condition) and partition.condition >= 1.0


def test_constraints_hold_to_round_off_over_the_paper_move(paper_move):
    prepared, lift_run = paper_move
    model, result = prepared.model, lift_run.result
    assert result.status == "complete"
    assert lift_run.series["platform_height"][-1] > 5.9  # it really moves 5 -> 6 m
    # the full state along the run: integrated states and the recovered momenta
    full = np.column_stack([result[name] for name in model.full_state_names])
    assert np.abs(result["A1.px.p"]).max() > 0.1  # recovered momenta are readable outputs
    # c(x) - r of every ideal constraint (the model's own constraint expressions)
    t, x, p = model._sx
    errors = ca.Function("constraint_errors", [t, x, p],
                         [model._constraint_errors]).map(len(result.time))
    values = np.array(errors(result.time.reshape(1, -1), full.T, result.parameters))
    assert values.shape == (len(model.system.constraints), len(result.time))
    assert np.abs(values).max() < 1e-12
    # the same through the public outputs: the constraint elements' flows (targets 0)
    assert all(sp.sympify(c.target) == 0 for c in model.system.constraints)
    flows = result.select([f"{c.element}.f" for c in model.system.constraints])
    for name, flow in flows.items():
        assert np.abs(flow).max() < 1e-12, name


def test_recovered_momenta_are_kinematically_consistent(paper_move):
    _, lift_run = paper_move
    series = lift_run.series
    time = series["time"]
    settled = time > 0.1
    for position, velocity in (("platform_height", "platform_velocity"),
                               ("slider_position", "slider_velocity")):
        derivative = np.gradient(series[position], time)
        assert np.abs(series[velocity]).max() > 0.03, velocity
        assert np.abs(derivative - series[velocity])[settled].max() < 5e-5, velocity


def test_reduced_and_unreduced_lifts_agree():
    spec = scenario(2, True, 30.0)
    system = derive_equations(build_lift_graph(spec))
    reduced = compile_system(system)
    unreduced = compile_system(system, reduce=False)
    assert unreduced.partition is None and not unreduced.dependent_state_names
    assert unreduced.state_names == unreduced.full_state_names == reduced.full_state_names
    assert len(reduced.state_names) == 5 < len(unreduced.state_names)
    heights = []
    for model in (reduced, unreduced):
        result = simulate(model, spec.scenario.duration, spec.scenario.output_step,
                          initial=starting_state(model), rtol=1e-10, atol=1e-12,
                          max_order=3)
        assert result.status == "complete"
        heights.append(result["platform_height"])
    assert heights[0][-1] - heights[0][0] > 0.9
    assert np.abs(heights[0] - heights[1]).max() < 1e-7


@pytest.mark.parametrize("prefer", [(), ("block.inertia.p",)])
def test_partitioned_slider_crank_follows_closed_form_kinematics(slider_crank_system, prefer):
    crank, rod = 0.1, 0.3
    model = compile_system(slider_crank_system, prefer=prefer)
    assert len([s for s in model.state_names if s.endswith(".p")]) == 1  # one DOF
    assert len(model.dependent_state_names) == 6  # three pins, x and y
    assert set(prefer) <= set(model.state_names)
    result = simulate(model, 3.0, 0.005, rtol=1e-10, atol=1e-12)
    theta, omega = result["crank.theta"], result["crank.w.f"]
    assert theta[-1] - theta[0] > 2 * np.pi  # more than a full revolution
    position, velocity = slider_crank_kinematics(theta, omega, crank, rod)
    assert np.abs(result["block.position"] - position).max() < 1e-7
    assert np.abs(result["block.velocity"] - velocity).max() < 1e-6


def test_default_and_preferred_partitions_differ_on_the_slider_crank(slider_crank_system):
    default = compile_system(slider_crank_system)
    preferred = compile_system(slider_crank_system, prefer=["block.inertia.p"])
    assert "block.inertia.p" in default.dependent_state_names
    assert "block.inertia.p" in preferred.state_names
    assert default.full_state_names == preferred.full_state_names


def test_dependent_momentum_cannot_be_set_initially(paper_move):
    prepared, _ = paper_move
    model = prepared.model
    assert "A1.px.p" in model.dependent_state_names
    with pytest.raises(ModelError, match=re.escape("'A1.px.p'")):
        model.initial_state(overrides={"A1.px.p": 0.1})
    # an independent state can be set
    assert model.initial_state(overrides={"lift_angle": 0.8})[
        model.state_names.index("lift_angle")] == 0.8


def test_dependent_momentum_cannot_be_set_through_simulate(slider_crank_system):
    model = compile_system(slider_crank_system)
    dependent = model.dependent_state_names[0]
    with pytest.raises(ModelError, match=re.escape(repr(dependent))):
        simulate(model, 0.1, 0.01, initial={dependent: 1.0})


def test_unknown_preferred_state_is_rejected(slider_crank_system):
    with pytest.raises(ModelError, match=re.escape("'block.inertia.q'")):
        compile_system(slider_crank_system, prefer=["block.inertia.q"])


def test_a_momentum_given_an_initial_value_stays_independent():
    # the crank starts turning at 60 rad/s (J = m L^2 / 12 = 1/1200 kg m^2): kept as the
    # integrated momentum, its value is the one the run starts from; the rest follow it
    graph = exact_slider_crank()
    graph.set_initial("crank.pw", 0.05)
    model = compile_system(derive_equations(graph))
    assert "crank.pw.p" in model.state_names
    result = simulate(model, 0.01, 0.005)
    assert result["crank.w.f"][0] == pytest.approx(60.0, rel=1e-12)
    assert abs(result["block.velocity"][0]) > 1.0  # the block moves with it at once


def test_a_mechanism_with_no_freedom_keeps_its_multipliers():
    # an inertia whose flow an ideal constraint prescribes: partitioning would leave no
    # state, so the momentum is integrated and the multiplier holds it (F = m a = 1 N)
    graph = BondGraph("held")
    graph.add("mass", "I", inertia=2.0)
    graph.add("hold", "Sf", flow="0.5*t", constraint=True)
    graph.add("j", "1")
    graph.connect("hold", "j")
    graph.connect("j", "mass")
    model = compile_system(derive_equations(graph))
    assert model.partition is None and model.state_names == ["mass.p"]
    result = simulate(model, 1.0, 0.5, rtol=1e-10, atol=1e-12)
    assert np.allclose(result["mass.f"], 0.5 * result.time, atol=1e-9)
    assert np.allclose(result["hold.e"], 1.0, rtol=1e-9)
