"""The output grid of a run (numerics/simulate.py: ``output_grid``).

Uniform from the start to ``t_end`` inclusive; ``t_end`` is appended where the step does
not land on it, and a last point within round-off of ``t_end`` is not doubled.
"""

import numpy as np
import pytest

from bondlift.errors import ModelError
from bondlift.numerics.simulate import output_grid


@pytest.mark.parametrize(("t_end", "dt", "count"), [(3.0, 0.1, 31), (1.0, 0.25, 5),
                                                     (0.3, 0.1, 4), (30.0, 0.01, 3001)])
def test_a_step_that_divides_the_span_ends_on_t_end_once(t_end, dt, count):
    # 0.1 * 30 is 3.0000000000000004 and 0.3 / 0.1 is 2.9999999999999996: neither
    # adds a second point next to t_end nor loses the last one
    grid = output_grid(t_end, dt)
    assert len(grid) == count
    assert grid[-1] == pytest.approx(t_end, abs=1e-12)
    np.testing.assert_allclose(np.diff(grid), dt, rtol=1e-9)


def test_a_step_that_does_not_divide_the_span_appends_t_end():
    grid = output_grid(1.0, 0.3)
    np.testing.assert_allclose(grid, [0.0, 0.3, 0.6, 0.9, 1.0], atol=1e-15)
    assert grid[-1] == 1.0


def test_a_step_longer_than_the_span_gives_its_two_ends():
    assert output_grid(1.0, 5.0).tolist() == [0.0, 1.0]


def test_the_grid_starts_at_t_start():
    grid = output_grid(1000.3, 0.1, t_start=1000.0)
    assert grid[0] == 1000.0 and len(grid) == 4
    assert grid[-1] == pytest.approx(1000.3, abs=1e-9)


def test_the_grid_is_increasing_for_any_step():
    for dt in (1e-3, 0.007, 0.3333, 0.5):
        grid = output_grid(2.0, dt)
        assert np.all(np.diff(grid) > 0) and grid[0] == 0.0 and grid[-1] == 2.0


@pytest.mark.parametrize(("t_end", "dt", "key"), [
    (np.inf, 0.1, "t_end"), (np.nan, 0.1, "t_end"), (-1.0, 0.1, "t_end"),
    (1.0, np.inf, "dt_out"), (1.0, np.nan, "dt_out"), (1.0, -0.1, "dt_out"),
])
def test_non_finite_or_backward_values_are_refused_by_name(t_end, dt, key):
    with pytest.raises(ModelError, match=key):
        output_grid(t_end, dt)


def test_output_times_closer_than_a_nanosecond_and_illegal_orders_are_refused():
    # CVODES takes a time within 1e-9 s of the last as reached (through CasADi and the
    # native driver alike): a finer grid never left its start
    from tests.graph_cases import msd

    from bondlift import compile_system, derive_equations, simulate

    model = compile_system(derive_equations(msd()))
    with pytest.raises(ModelError, match="closer than 1e-09 s") as refused:
        simulate(model, None, t_eval=[0.0, 0.5, 0.5 + 4e-10, 1.0])
    assert refused.value.where == "t_eval"
    with pytest.raises(ModelError, match="closer than"):
        simulate(model, 1e-6, 1e-10)
    for order, method in [(0, "cvodes"), (6, "cvodes"), (13, "adams"), (2.5, "cvodes")]:
        with pytest.raises(ModelError, match="max_order"):
            simulate(model, 1.0, 0.1, method=method, max_order=order)
    assert simulate(model, 1.0, 0.1, max_order=5).status == "complete"
