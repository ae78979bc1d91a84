"""Switching times of inputs of time alone (numerics/switching.py), beyond the basic cases
of test_switching.py: a switch on a grid point, a switching time that is a parameter,
switches outside the grid, several inputs, and the integration across a switch.

References: switching times set by construction; the mass-damper's response to a force
step F at t0 is v = (F/b)(1 - exp(-b (t - t0)/m)) after t0 and zero before.
"""

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.numerics.simulate import output_grid
from bondlift.numerics.switching import Breakpoints


def pushed_mass(effort: str, mass: float = 1.0, damping: float = 1.0) -> BondGraph:
    bg = BondGraph("switching")
    bg.parameter("t0", 0.37)
    bg.add("force", "Se", effort=effort)
    bg.add("j", "1")
    bg.add("mass", "I", inertia=mass)
    bg.add("damper", "R", resistance=damping)
    bg.connect("force", "j")
    bg.connect("j", "mass")
    bg.connect("j", "damper")
    return bg


def breakpoints_of(effort: str, grid: np.ndarray, **parameters: float) -> np.ndarray:
    compiled = compile_system(derive_equations(pushed_mass(effort)))
    return compiled.breakpoints(compiled.parameter_vector(parameters), grid)


def test_a_step_on_a_grid_point_is_found_once():
    found = breakpoints_of("step(0.5)", output_grid(1.0, 0.1))
    assert found == pytest.approx([0.5], abs=1e-12)


def test_a_switching_time_given_by_a_parameter_follows_the_parameter():
    grid = output_grid(1.0, 0.1)
    assert breakpoints_of("step(t0)", grid) == pytest.approx([0.37], abs=1e-12)
    assert breakpoints_of("step(t0)", grid, t0=0.81) == pytest.approx([0.81], abs=1e-12)


def test_switches_outside_the_grid_are_not_reported():
    assert len(breakpoints_of("step(1.5) - step(-0.5)", output_grid(1.0, 0.1))) == 0


def test_several_inputs_switch_at_their_own_times_in_order():
    found = breakpoints_of("step(0.73) + 2*step(0.21) - abs(t - 0.44)", output_grid(1.0, 0.1))
    assert found == pytest.approx([0.21, 0.44, 0.73], abs=1e-12)


def test_two_switches_in_one_output_interval_are_both_found_when_separate_inputs():
    found = breakpoints_of("step(0.31) - step(0.33)", output_grid(1.0, 0.1))
    assert found == pytest.approx([0.31, 0.33], abs=1e-12)


def test_no_switching_function_gives_no_breakpoints():
    assert Breakpoints(None)(np.zeros(0), output_grid(1.0, 0.1)).size == 0


def test_the_integration_restarts_at_a_switch_between_output_points():
    # the step at 0.37 s falls between output points 0.3 and 0.4: integrated across
    # without stopping there, the first interval would smear the kink
    mass, damping, force = 2.0, 0.5, 3.0
    model = compile_system(derive_equations(pushed_mass(f"{force}*step(t0)", mass, damping)))
    result = simulate(model, 2.0, 0.1, rtol=1e-10, atol=1e-12)
    time = result.time
    expected = np.where(time > 0.37,
                        force / damping * (1 - np.exp(-damping * (time - 0.37) / mass)), 0.0)
    np.testing.assert_allclose(result["mass.f"], expected, rtol=0, atol=1e-8)
