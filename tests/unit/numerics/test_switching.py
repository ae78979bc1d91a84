"""Switching times of inputs of time alone (numerics/switching.py) and the output grid.

References: the switching times are set by construction (a step at 0.37 s, a ramp
that starts at 0.2 s and saturates at 0.7 s); the bisection must find them to 1e-12 s.
"""

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations
from bondlift.errors import ModelError
from bondlift.numerics.simulate import output_grid


def model(effort: str, kind: str = "Se"):
    bg = BondGraph("switching")
    bg.add("force", kind, effort=effort)
    bg.add("j", "1")
    bg.add("mass", "I", inertia=1.0)
    bg.add("damper", "R", resistance=1.0)
    bg.connect("force", "j")
    bg.connect("j", "mass")
    bg.connect("j", "damper")
    return compile_system(derive_equations(bg))


def test_a_step_switches_where_it_steps():
    compiled = model("3*step(0.37)")
    grid = output_grid(1.0, 0.1)
    found = compiled.breakpoints(compiled.parameter_vector(), grid)
    assert found == pytest.approx([0.37], abs=1e-12)


def test_a_clipped_ramp_switches_at_both_corners():
    compiled = model("min(max(0, 2*(t - 0.2)), 1)")
    grid = output_grid(1.0, 0.25)
    found = compiled.breakpoints(compiled.parameter_vector(), grid)
    assert found == pytest.approx([0.2, 0.7], abs=1e-12)


def test_state_dependent_switches_are_not_breakpoints():
    # a limiter on the state switches where the motion says, not at a known time
    compiled = model("min(1, mass.p)", "MSe")
    assert compiled.switching_function is None
    assert len(compiled.breakpoints(compiled.parameter_vector(), output_grid(1.0, 0.1))) == 0


def test_output_grid_ends_at_t_end_and_keeps_the_step():
    grid = output_grid(1.05, 0.1)
    assert grid[0] == 0.0 and grid[-1] == pytest.approx(1.05)
    assert np.allclose(np.diff(grid[:-1]), 0.1)
    assert output_grid(1.0, 0.25).tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]


@pytest.mark.parametrize("t_end, dt, key", [(0.0, 0.1, "t_end"), (1.0, 0.0, "dt_out"),
                                            (1.0, -1.0, "dt_out")])
def test_output_grid_refuses_empty_or_backward_grids(t_end, dt, key):
    with pytest.raises(ModelError, match=key):
        output_grid(t_end, dt)
