"""The implicit solves by a static-pivot LU (``compile_system(pivoting=True)``, the default)
against the sparse QR (``pivoting=False``) on the exact lifts.

Notes
-----
References and tolerances, test by test:

- pointwise agreement: the right-hand side and every output of the two compiles, at the
  states of the paper's 5 -> 6 m move (30 s, 3001 output points) and of the 3-stage
  preset's run: relative to each row's largest magnitude, within 1e-9 for the rates
  (measured <= 2e-12 at this commit), and within 1e-9 for every output row whose
  magnitude exceeds 1e-6 of the largest output (measured <= 5e-11; the rows below are
  round-off zeros, e.g. the horizontal force on the top pin, ~1e-18 N, where both
  compiles give noise). Both are backward-stable solves of the same well-conditioned
  systems, so they agree to about cond * eps.
- growth: the largest LU multiplier along those runs, as the run reports it
  (``statistics["pivot_growth"]``), is above 1 (the elimination has multipliers) and
  below 100 (measured 3.2 and 4.4): the order chosen at the initial configuration stays
  a sound one over the whole motion, far from ``GROWTH_LIMIT``.
- a run whose pivot order no longer holds (its growth check made to read 1e9) raises
  :class:`~bondlift.errors.SimulationError` naming the remedy, with the run attached.
- a pickled model (the model store) keeps its pivots, and chooses the same again for
  its own parameters; a QR compile reports no pivots and a growth of 0.
- a lift run whose pivots do not hold (growth made to read 1e9) is solved again by the
  QR compile of the same lift, with a warning: every series equal to the bit to a run
  of ``prepare(spec, pivoting=False)``.
"""

import pickle

import casadi as ca
import numpy as np
import pytest

from bondlift import compile_system, derive_equations, simulate
from bondlift.errors import SimulationError
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import build_lift_graph, prepare, run


def _functions(model, count):
    return ca.Function("parts", [model.t, model.x, model.p],
                       [model.rhs_expression, model._outputs_expression]).map(count)


@pytest.fixture(scope="module", params=["paper-2stage", "simscape-3stage"])
def both(request):
    """A preset's run with the LU compile, and the QR compile of the same lift."""
    spec = load_preset(request.param)
    prepared = prepare(spec, jit=False)
    lift_run = run(prepared)
    qr = compile_system(derive_equations(build_lift_graph(spec)), jit=False, pivoting=False)
    return prepared.model, qr, lift_run


def test_the_lu_and_the_qr_agree_pointwise(both):
    lu, qr, lift_run = both
    assert lu.state_names == qr.state_names and lu.output_names == qr.output_names
    result = lift_run.result
    count = len(result.time)
    arguments = (result.time[None, :], result.states.T,
                 np.repeat(result.parameters[:, None], count, axis=1))
    found = [np.array(v) for v in _functions(lu, count)(*arguments)]
    expected = [np.array(v) for v in _functions(qr, count)(*arguments)]
    for pivoted, reference, rows in zip(found, expected, ("rates", "outputs"), strict=True):
        size = np.abs(reference).max(axis=1)
        significant = size > 1e-6 * size.max()
        difference = np.abs(pivoted - reference).max(axis=1)
        worst = np.max(difference[significant] / size[significant])
        assert worst < 1e-9, f"{rows}: {worst:.3g}"


def test_the_pivot_order_holds_over_the_motion(both):
    lu, _, lift_run = both
    assert all(order is not None for order in lu.pivots)
    growth = lift_run.result.statistics["pivot_growth"]
    assert 1.0 < growth < 100.0


def test_a_pivot_order_that_no_longer_holds_stops_the_run(both, monkeypatch):
    lu, _, lift_run = both
    result = lift_run.result
    monkeypatch.setattr(lu, "pivot_growth", lambda times, *_: np.full(len(times), 1e9))
    with pytest.raises(SimulationError, match="pivoting=False") as raised:
        simulate(lu, 1.0, 0.01, parameters=dict(zip(lu.parameter_names, result.parameters,
                                                     strict=True)),
                 initial=result.states[0], max_order=3)
    assert raised.value.partial is not None


def test_a_pickled_model_keeps_its_pivots(both):
    lu, qr, _ = both
    again = pickle.loads(pickle.dumps(lu))
    assert again.pivots == lu.pivots
    assert again.choose_pivots(lu.defaults) == lu.pivots
    assert qr.pivots == (None, None)
    start = np.atleast_2d(qr.initial_state())
    assert np.all(qr.pivot_growth(np.zeros(1), start, qr.defaults) == 0.0)


def test_a_lift_whose_pivots_do_not_hold_is_solved_again_by_the_qr(monkeypatch):
    spec = load_preset("paper-2stage")
    prepared = prepare(spec, jit=False)
    reference = run(prepare(spec, jit=False, pivoting=False))
    monkeypatch.setattr(type(prepared.model), "pivot_growth",
                        lambda self, times, *_: np.full(len(times), 1e9))
    lift_run = run(prepared)
    assert lift_run.result.model.pivots == (None, None)
    assert any("solved again by the sparse QR" in w and "LU multipliers up to 1e+09" in w
               for w in lift_run.summary["warnings"])
    for column in reference.series:
        assert np.array_equal(lift_run.series[column], reference.series[column],
                              equal_nan=True), column
