"""Attacks on the static-pivot LU of the implicit solves (``compile_system(pivoting=True)``).

The pivot rows are chosen once, at the initial configuration of the compile's defaults,
and a run checks the largest LU multiplier at 9 output points. These tests drive
mechanisms far from where the pivots were chosen and through configurations where a
chosen pivot vanishes, and compare the LU with the sparse QR (``pivoting=False``) of the
same equations evaluated pointwise at the same states, and with closed forms.

Notes
-----
References and tolerances, test by test (measured values at this commit in brackets):

- slider-crank over about six revolutions (crank towards 6.3 rad/s, 6 s): the static
  pivot of the recovery passes through zero at crank angles 0 and pi (the LU multiplier
  at the output points reaches > 1e3 [5.9e3], while the 9 checked points read below
  ``GROWTH_LIMIT`` [361]); still the LU and the QR agree pointwise, relative to each
  row's largest magnitude, within 1e-9 for rates and significant outputs (rows above
  1e-6 of the largest) [7e-15, 3e-14], and both runs follow the closed-form slider-crank
  kinematics ``x = r cos th + sqrt(l^2 - r^2 sin^2 th)``, ``v = dx/dth * w`` within 1e-7 m
  and 1e-6 m/s (the tolerance of tests/integration/test_exact_loops.py).
- the exact crossing: at consistent configurations th = pi + d and th = d
  (d = 1e-6 ... 1e-13 rad, crank moving), where the multiplier reads up to 1/d
  (above ``GROWTH_LIMIT`` for d <= 1e-9), the LU still agrees with the QR within 1e-12
  of the largest rate and output [<= 3e-15]: the vanishing pivot multiplies momenta
  consistent with it.
- a crank servoed to rest at th = pi (gravity compensated, so the rest is exactly pi,
  where the recovery's static pivot is zero and its matrix has condition ~500):
  the run's growth check reads > 1e8 [2e14 at the 9 checks, 8e15 at the output
  points] and stops the run, although the LU and the QR agree
  pointwise within 1e-12 over the whole partial run [1.3e-14] and the QR compile's rest
  matches closed-form statics (pin forces (m_c + m_r/2) g, m_r g / 2, m_r g / 2, motor
  torque -(m_c r/2 + m_r r/2) g) within 1e-8 relative. The run completes: the growth
  check counts the multipliers only where the solve's backward error shows lost
  precision (it reads 5e-16 there), so it raises no false alarm.
- a run started exactly at th = 0, where a static pivot of the compile (chosen at
  th = 0.3) is exactly zero: the LU's rates are NaN (the QR's finite) and the run fails
  loudly, and (the growth check runs on a failed run's states too) as a pivot-growth
  error naming the remedy (pivoting=False), which the lift's QR fallback catches.
- the four-bar (5 revolutions, reduce=False: only the implicit inertia, symmetric
  positive definite, kept in its own row order): multipliers at every output point
  below 2 [1.15]; LU vs QR within 1e-9 [3e-14].
- dependent storage without constraints (three inertias behind two time-varying
  levers, derivative causality): against the hand-derived equation
  ``M(t) v' = F - c mu^2 v - (m23 mu1 mu1' + m4 mu mu') v``, ``M = m1 + m23 mu1^2 +
  m4 mu^2``, ``mu = mu1 mu2``, solved by scipy's Radau at rtol 1e-11: the velocity
  within 1e-8 m/s [1.2e-9 of 0.17 m/s]; LU vs QR within 1e-9 [7e-15].
- lifts moving over a large angle range (paper-2stage 0.5 -> 7.8 m and 7.9 -> 0.4 m,
  3.6 .. 81 deg; their pivots differ from the 5 m design's) and the hydraulic-table and
  electric-actuator presets: the reported growth below 100 [<= 22], LU vs QR within
  1e-9 as in tests/integration/test_pivoted_solves.py [<= 1.1e-10].
- a design far from the compiled one through ``PreparedLift.for_design`` (which does not
  re-choose pivots: 5 m -> a 0.6 m start, whose own compile would choose other pivots):
  growth below 100 [27], LU vs QR within 1e-9 [5e-11].
- the model store: a stored 5 m lift is not served to the 0.6 m design (other pivots,
  same partition); each is compiled once and stored apart, then served with the pivots
  of a fresh compile and the same numbers to the bit.
- linearization at the dead centre (the held crank compiled at rest at theta0 = pi):
  reference, central differences of the right-hand side's values (step 1e-6, error
  ~1e-10; the LU's and the QR's rates there agree within 1e-12, their differences
  within 1e-8). The LU's exact Jacobian (``linearize``) within 1e-6 of the largest
  entry [2.8e-12]; the QR's within 1e-6 is a strict xfail [3.5e-2 off: a defect of
  the QR fallback, not of the LU].
"""

from __future__ import annotations

from dataclasses import replace

import casadi as ca
import numpy as np
import pytest
from loop_cases import exact_four_bar, exact_slider_crank
from scipy.integrate import solve_ivp

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import SimulationError
from bondlift.library.planar import applied_effort
from bondlift.library.planar.mechanisms import slider_crank
from bondlift.numerics import model_store
from bondlift.numerics.linear import linearize
from bondlift.numerics.pivoting import GROWTH_LIMIT
from bondlift.scissor.assembly import build_lift_graph
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, prepare_stored, run, store_prepared
from bondlift.units import STANDARD_GRAVITY

CRANK, ROD = 0.1, 0.3  # slider_crank's default lengths (m)


# ------------------------------------------------------------------ helpers
def _pointwise(model, count):
    return ca.Function("parts", [model.t, model.x, model.p],
                       [model.rhs_expression, model._outputs_expression,
                        model._pivot_growth]).map(count)


def lu_against_qr(lu, qr, result):
    """Worst relative LU-QR difference of the rates and the significant outputs at the
    states of ``result`` (relative to each row's largest magnitude), and the LU
    multiplier at every one of those states."""
    count = len(result.time)
    arguments = (result.time[None, :], result.states.T,
                 np.repeat(result.parameters[:, None], count, axis=1))
    found = [np.array(v) for v in _pointwise(lu, count)(*arguments)]
    expected = [np.array(v) for v in _pointwise(qr, count)(*arguments)]
    worst = []
    for pivoted, reference in zip(found[:2], expected[:2], strict=True):
        size = np.abs(reference).max(axis=1)
        significant = size > 1e-6 * size.max()
        difference = np.abs(pivoted - reference).max(axis=1)
        worst.append(float(np.max(difference[significant] / size[significant])))
    return worst[0], worst[1], found[2].ravel()


def recovery_multiplier(model, state):
    """The largest multiplier of Gaussian elimination of the recovery matrix ``C_D`` at
    ``state`` in the model's static row order (numpy, written out here)."""
    full = np.array(ca.Function("full", [model.t, model.x, model.p], [model.full_state])(
        0.0, state, model.defaults)).ravel()
    work = model._jacobian_at(full, model.defaults)[:, list(model.partition.dependent)]
    work = work[list(model.pivots[0])].copy()
    largest = 0.0
    for k in range(len(work)):
        for i in range(k + 1, len(work)):
            factor = work[i, k] / work[k, k]
            largest = max(largest, abs(factor))
            work[i] -= factor * work[k]
    return largest


def both_compiles(graph, reduce=True):
    system = derive_equations(graph)
    return (compile_system(system, reduce=reduce),
            compile_system(system, reduce=reduce, pivoting=False))


def crank_state(model, theta, rod_momentum=0.0):
    """The slider-crank's integrated state at crank angle ``theta`` (consistent pose)."""
    bx, by = CRANK * np.cos(theta), CRANK * np.sin(theta)
    phi = -np.arcsin(by / ROD)
    pose = {"rod.py.p": rod_momentum, "crank.theta": theta, "crank.x": bx / 2,
            "crank.y": by / 2, "rod.theta": phi, "rod.x": bx + ROD / 2 * np.cos(phi),
            "rod.y": by + ROD / 2 * np.sin(phi), "block.position": bx + ROD * np.cos(phi)}
    assert sorted(pose) == sorted(model.state_names)  # the partition this assumes
    return np.array([pose[name] for name in model.state_names])


def held_crank(target="pi", theta0=0.3):
    """Slider-crank (masses 1, 2, 3 kg) from ``theta0`` servoed to ``target`` with its
    gravity torque at pi compensated, so that it comes to rest exactly at pi."""
    graph = slider_crank(CRANK, ROD, theta0)
    compensation = (1.0 * CRANK / 2 + 2.0 * CRANK / 2) * STANDARD_GRAVITY
    graph.instantiate("motor", applied_effort(), inputs={
        "value": f"40*({target} - crank.theta) - 4*crank.w.f - {compensation!r}"})
    graph.connect("motor.port", "crank.w")
    return graph


@pytest.fixture(scope="module")
def crank_compiles():
    return both_compiles(exact_slider_crank())


@pytest.fixture(scope="module")
def held():
    return both_compiles(held_crank())


# ------------------------------------------------------------------ slider-crank
def test_a_slider_crank_over_revolutions_crosses_its_pivot_zeros_and_stays_exact(
        crank_compiles):
    lu, qr = crank_compiles
    assert all(order is not None for order in lu.pivots)
    runs = [simulate(model, 6.0, 0.002, rtol=1e-10, atol=1e-12) for model in (lu, qr)]
    theta = runs[0]["crank.theta"]
    assert theta[-1] - theta[0] > 5 * 2 * np.pi
    rates, outputs, growth = lu_against_qr(lu, qr, runs[0])
    assert rates < 1e-9 and outputs < 1e-9, (rates, outputs)
    # the static pivot passes near zero (crank angles 0 and pi) between the 9 checks
    assert growth.max() > 1e3
    assert runs[0].statistics["pivot_growth"] < GROWTH_LIMIT
    for result in runs:
        theta, omega = result["crank.theta"], result["crank.w.f"]
        root = np.sqrt(ROD**2 - (CRANK * np.sin(theta)) ** 2)
        position = CRANK * np.cos(theta) + root
        velocity = -CRANK * np.sin(theta) * omega * (1 + CRANK * np.cos(theta) / root)
        assert np.abs(result["block.position"] - position).max() < 1e-7
        assert np.abs(result["block.velocity"] - velocity).max() < 1e-6


@pytest.mark.parametrize("crossing", [0.0, np.pi])
@pytest.mark.parametrize("offset", [1e-6, 1e-9, 1e-11, -1e-13])
def test_the_lu_stays_exact_where_its_static_pivot_vanishes(crank_compiles, crossing,
                                                            offset):
    lu, qr = crank_compiles
    state = crank_state(lu, crossing + offset, rod_momentum=1.0)
    # the static order's multiplier is ~ 1/offset (3/offset at pi)
    assert recovery_multiplier(lu, state) > 0.1 / abs(offset)
    for function in ("rhs", "output_function"):
        found = np.array(getattr(lu, function)(0.0, state, lu.defaults)).ravel()
        expected = np.array(getattr(qr, function)(0.0, state, qr.defaults)).ravel()
        assert np.abs(found - expected).max() < 1e-12 * np.abs(expected).max(), function


def test_a_crank_held_at_a_pivot_zero_has_exact_lu_numbers(held):
    lu, qr = held
    try:
        states = simulate(lu, 10.0, 0.01, rtol=1e-10, atol=1e-12)
    except SimulationError as stopped:  # (the growth check no longer stops it: see below)
        states = stopped.partial
    assert states.time[-1] == pytest.approx(10.0)
    assert recovery_multiplier(lu, states.states[-1]) > GROWTH_LIMIT
    rates, outputs, _ = lu_against_qr(lu, qr, states)
    assert rates < 1e-12 and outputs < 1e-12, (rates, outputs)
    # the QR compile comes to rest at pi with the statics of a horizontal crank and rod
    result = simulate(qr, 10.0, 0.01, rtol=1e-10, atol=1e-12)
    g = STANDARD_GRAVITY
    assert result["crank.theta"][-1] == pytest.approx(np.pi, abs=1e-8)
    for name, expected in (("p0.force_y", (1.0 + 2.0 / 2) * g), ("p1.force_y", 2.0 / 2 * g),
                           ("p2.force_y", 2.0 / 2 * g),
                           ("motor.source.e", -(1.0 + 2.0) * CRANK / 2 * g)):
        assert abs(result[name][-1]) == pytest.approx(abs(expected), rel=1e-8), name
    assert result["motor.source.e"][-1] < 0


def test_a_crank_held_at_a_pivot_zero_runs_to_the_end(held):
    lu, _ = held
    result = simulate(lu, 10.0, 0.01, rtol=1e-10, atol=1e-12)
    assert result["crank.theta"][-1] == pytest.approx(np.pi, abs=1e-8)


def test_a_run_started_on_an_exactly_zero_pivot_fails_loudly(crank_compiles):
    lu, qr = crank_compiles
    start = crank_state(lu, 0.0)  # outer dead centre; the pivots were chosen at 0.3 rad
    assert np.isnan(np.array(lu.rhs(0.0, start, lu.defaults))).any()
    assert np.all(np.isfinite(np.array(qr.rhs(0.0, start, qr.defaults))))
    with pytest.raises(SimulationError):
        simulate(lu, 0.5, 0.01, initial=start, rtol=1e-10, atol=1e-12)
    assert simulate(qr, 0.5, 0.01, initial=start, rtol=1e-10, atol=1e-12).status == "complete"


def test_a_run_started_on_an_exactly_zero_pivot_names_the_qr(crank_compiles):
    lu, _ = crank_compiles
    with pytest.raises(SimulationError, match="pivoting=False"):
        simulate(lu, 0.5, 0.01, initial=crank_state(lu, 0.0), rtol=1e-10, atol=1e-12)


# ------------------------------------------------------------------ other mechanisms
def test_an_unreduced_four_bar_keeps_its_row_order_over_revolutions():
    lu, qr = both_compiles(exact_four_bar(), reduce=False)
    assert lu.pivots[0] is None and lu.pivots[1] is not None
    result = simulate(lu, 5.0, 0.002, rtol=1e-10, atol=1e-12)
    assert result["crank.theta"][-1] - result["crank.theta"][0] > 4 * 2 * np.pi
    rates, outputs, growth = lu_against_qr(lu, qr, result)
    assert growth.max() < 2.0
    assert rates < 1e-9 and outputs < 1e-9, (rates, outputs)


M1, M2, M3, M4, C = 2.0, 0.5, 3.0, 1e-3, 0.3  # kg and N s/m of the levers below


def levers():
    """Inertia m1 driven by sin(3 t) N; behind lever mu1 = cos(t), m2 and m3 on one
    junction (derivative causality); behind lever mu2 = 2 + sin(2 t), m4 and a damper."""
    graph = BondGraph("levers")
    graph.add("drive", "Se", effort="sin(3*t)")
    for name, kind, law in (("j1", "1", {}), ("m1", "I", {"inertia": M1}),
                            ("lever", "MTF", {"modulus": "cos(t)"}), ("j2", "1", {}),
                            ("m2", "I", {"inertia": M2}), ("m3", "I", {"inertia": M3}),
                            ("lever2", "MTF", {"modulus": "2 + sin(2*t)"}), ("j3", "1", {}),
                            ("m4", "I", {"inertia": M4}), ("damp", "R", {"resistance": C})):
        graph.add(name, kind, **law)
    for tail, head in (("drive", "j1"), ("j1", "m1"), ("j1", "lever"), ("lever", "j2"),
                       ("j2", "m2"), ("j2", "m3"), ("j2", "lever2"), ("lever2", "j3"),
                       ("j3", "m4"), ("j3", "damp")):
        graph.connect(tail, head)
    return graph


def lever_velocity(times):
    """m1's velocity from the hand-derived equation of the levers (Radau, rtol 1e-11)."""
    def rate(t, v):
        mu1, dmu1 = np.cos(t), -np.sin(t)
        mu2, dmu2 = 2 + np.sin(2 * t), 2 * np.cos(2 * t)
        mu, dmu = mu1 * mu2, dmu1 * mu2 + mu1 * dmu2
        inertia = M1 + (M2 + M3) * mu1**2 + M4 * mu**2
        force = np.sin(3 * t) - C * mu**2 * v - ((M2 + M3) * mu1 * dmu1 + M4 * mu * dmu) * v
        return force / inertia
    solution = solve_ivp(rate, (times[0], times[-1]), [0.0], method="Radau", t_eval=times,
                         rtol=1e-11, atol=1e-13)
    return solution.y[0]


def test_dependent_storage_without_constraints_matches_its_equation():
    lu, qr = both_compiles(levers())
    assert lu.partition is None and lu.pivots[1] is not None
    assert [s.element for s in lu.system.dependent] == ["m2", "m3", "m4"]
    result = simulate(lu, 20.0, 0.01, rtol=1e-10, atol=1e-12)
    rates, outputs, _ = lu_against_qr(lu, qr, result)
    assert rates < 1e-9 and outputs < 1e-9, (rates, outputs)
    assert np.abs(result["m1.f"] - lever_velocity(result.time)).max() < 1e-8


# ------------------------------------------------------------------ lifts
def paper_move(initial_height, target_height, duration=90.0):
    base = load_preset("paper-2stage")
    return replace(base, scenario=replace(base.scenario, initial_height=initial_height,
                                          target_height=target_height, duration=duration))


def lift_against_qr(spec, prepared, lift_run):
    qr = compile_system(derive_equations(build_lift_graph(spec)), jit=False,
                        pivoting=False)
    return lu_against_qr(prepared.model, qr, lift_run.result)


@pytest.mark.parametrize("spec", [
    pytest.param(paper_move(0.5, 7.8), id="paper-2stage-0.5-to-7.8m"),
    pytest.param(paper_move(7.9, 0.4), id="paper-2stage-7.9-to-0.4m"),
    pytest.param(load_preset("hydraulic-table"), id="hydraulic-table"),
    pytest.param(load_preset("electric-actuator"), id="electric-actuator")])
def test_a_lift_over_a_large_angle_range_keeps_its_pivots(spec):
    prepared = prepare(spec, jit=False)
    lift_run = run(prepared)
    angles = np.degrees(lift_run.series["link_angle"])
    assert all(order is not None for order in prepared.model.pivots)
    assert lift_run.result.statistics["pivot_growth"] < 100.0
    rates, outputs, _ = lift_against_qr(spec, prepared, lift_run)
    assert rates < 1e-9 and outputs < 1e-9, (rates, outputs, angles[[0, -1]])


def test_a_design_far_from_the_compiled_one_runs_on_its_pivots():
    prepared = prepare(load_preset("paper-2stage"), jit=False)
    low = paper_move(0.6, 1.2, duration=20.0)
    other = prepared.for_design(low)
    vector = prepared.model.parameter_vector({**other.hold_parameters, **other.parameters})
    assert prepared.model.choose_pivots(vector) != prepared.model.pivots  # not re-chosen
    lift_run = run(other)
    assert lift_run.series["platform_height"][-1] == pytest.approx(1.2, abs=0.01)
    assert lift_run.result.statistics["pivot_growth"] < 100.0
    rates, outputs, _ = lift_against_qr(low, other, lift_run)
    assert rates < 1e-9 and outputs < 1e-9, (rates, outputs)


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("BONDLIFT_CACHE", str(tmp_path))
    monkeypatch.delenv(model_store.STORE_ENVIRONMENT, raising=False)
    return tmp_path


def test_each_pivot_order_of_a_structure_is_stored_apart(store):
    designs = {"base": paper_move(5.0, 6.0, 2.0), "low": paper_move(0.6, 0.8, 2.0)}
    fresh = {name: prepare(spec, jit=False) for name, spec in designs.items()}
    assert fresh["base"].model.partition.dependent == fresh["low"].model.partition.dependent
    assert fresh["base"].model.pivots != fresh["low"].model.pivots
    for spec in designs.values():  # each compiled once, then stored
        compiled = prepare_stored(spec, jit=False)
        assert compiled.store_key is not None
        run(compiled)
        assert store_prepared(compiled)
    assert prepare_stored(designs["low"], jit=False).store_key is None
    for name in ("base", "low", "base"):
        served = prepare_stored(designs[name], jit=False)
        assert served.store_key is None, name  # from the store, no recompile
        assert served.model.pivots == fresh[name].model.pivots, name
        served_run, fresh_run = run(served), run(fresh[name])
        for column in fresh_run.series:
            assert np.array_equal(served_run.series[column], fresh_run.series[column],
                                  equal_nan=True), (name, column)


# ------------------------------------------------------------------ linearization
def central_differences(model, state):
    """d(rates)/d(state) by central differences of the right-hand side's values."""
    columns = []
    for j in range(len(state)):
        step = 1e-6 * max(1.0, abs(state[j]))
        ahead, behind = state.copy(), state.copy()
        ahead[j] += step
        behind[j] -= step
        columns.append((np.array(model.rhs(0.0, ahead, model.defaults)).ravel()
                        - np.array(model.rhs(0.0, behind, model.defaults)).ravel())
                       / (2 * step))
    return np.column_stack(columns)


@pytest.fixture(scope="module")
def dead_centre():
    """The held crank compiled at rest at its inner dead centre (theta0 = pi), both ways,
    and the LU's central differences there (the QR's rates are the same: checked)."""
    lu, qr = both_compiles(held_crank(theta0=np.pi))
    start = np.array(lu.initial_state()).ravel()
    assert np.array_equal(start, np.array(qr.initial_state()).ravel())
    rates = [np.array(model.rhs(0.0, start, model.defaults)).ravel() for model in (lu, qr)]
    assert np.abs(rates[0] - rates[1]).max() < 1e-12 * max(np.abs(rates[1]).max(), 1.0)
    reference = central_differences(lu, start)
    assert np.abs(central_differences(qr, start) - reference).max() < \
        1e-8 * np.abs(reference).max()
    return lu, qr, start, reference


def test_the_lu_linearizes_a_dead_centre_to_its_central_differences(dead_centre):
    lu, _, start, reference = dead_centre
    found = np.asarray(linearize(lu, start).A)
    assert np.abs(found - reference).max() < 1e-6 * np.abs(reference).max()


@pytest.mark.xfail(strict=True, reason=(
    "the sparse QR's exact Jacobian (AD through the symbolic Householder QR) is wrong "
    "at the slider-crank's dead centre theta = pi: linearize's A is 3.5e-2 off the "
    "central differences of the same rates (poles -390.82, -9.18 instead of -389.74, "
    "-10.26; the LU: 2.8e-12), 1.2e-7 at theta = pi + 1e-9; the QR is the fallback of "
    "the pivot-growth check and of 'implicit_solve: qr'"))
def test_the_qr_linearizes_a_dead_centre_to_its_central_differences(dead_centre):
    _, qr, start, reference = dead_centre
    found = np.asarray(linearize(qr, start).A)
    assert np.abs(found - reference).max() < 1e-6 * np.abs(reference).max()
