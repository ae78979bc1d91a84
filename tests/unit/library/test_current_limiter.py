"""The current-limited amplifier against the armature's closed-form step response.

A locked rotor (rotor inertia 1e9 kg m^2: the speed stays below 1e-8 rad/s, so the
back-EMF is negligible) and a voltage step: without a limit the current rises to u/R
with the time constant L/R; with the limit the amplifier applies the upper bound
``K w + R I_max + (L/tau_c)(I_max - i)`` from the start (the command is beyond it by more
than the rounding width), so ``i = I_max (1 - exp(-t (R/L + 1/tau_c)))`` exactly.
"""

from __future__ import annotations

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.library.control import current_limiter, soft_maximum, soft_minimum
from bondlift.library.electrical import dc_motor, voltage_source

R, L, K, J_LOCKED = 0.1, 0.5e-3, 0.2, 1e9
I_MAX, TAU_C = 40.0, 1e-3


def locked_motor(command: float, limit: float | None) -> BondGraph:
    bg = BondGraph("locked")
    bg.instantiate("motor", dc_motor(R, L, K, J_LOCKED))
    if limit is None:
        bg.instantiate("supply", voltage_source(), inputs={"u": repr(command)})
    else:
        bg.instantiate("amplifier", current_limiter(limit, R, L, TAU_C),
                       inputs={"command": repr(command), "current": "motor.current",
                               "back_emf": "motor.back_emf"})
        bg.instantiate("supply", voltage_source(), inputs={"u": "amplifier.output"})
    bg.connect("supply.electrical", "motor.electrical")
    return bg


def run(bg: BondGraph, t_end: float = 0.05):
    return simulate(compile_system(derive_equations(bg)), t_end, 1e-4, rtol=1e-10,
                    atol=1e-12)


@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_current_settles_at_the_limit_with_the_loop_time_constant(sign):
    result = run(locked_motor(sign * 48.0, I_MAX))
    current = result["motor.current"]
    rate = R / L + 1 / TAU_C
    expected = sign * I_MAX * (1 - np.exp(-rate * result.time))
    np.testing.assert_allclose(current, expected, rtol=0, atol=1e-6 * I_MAX)
    assert np.max(np.abs(current)) <= I_MAX * (1 + 1e-9)
    assert abs(current[-1] - sign * I_MAX) < 1e-9 * I_MAX
    assert abs(result["motor.speed"][-1]) < 1e-8


def test_without_the_limit_the_current_goes_to_u_over_r():
    result = run(locked_motor(48.0, None), t_end=0.1)
    expected = 48.0 / R * (1 - np.exp(-R / L * result.time))
    np.testing.assert_allclose(result["motor.current"], expected, rtol=0, atol=1e-6 * 480)
    assert result["motor.current"][-1] == pytest.approx(480.0, rel=1e-6)


def test_a_command_inside_the_bounds_passes_exactly():
    result = run(locked_motor(2.0, I_MAX), t_end=0.1)  # u/R = 20 A < 40 A
    np.testing.assert_array_equal(result["amplifier.output"], 2.0)
    expected = 20.0 * (1 - np.exp(-R / L * result.time))
    np.testing.assert_allclose(result["motor.current"], expected, rtol=0, atol=1e-8 * 20)


def test_soft_minimum_is_exact_outside_its_band_and_c1_inside():
    from bondlift.core.expressions import parse_expression, symbol
    expression = parse_expression(soft_minimum("a", "b", "w"), "test")
    a, b, w = symbol("a"), symbol("b"), symbol("w")
    value = lambda x: float(expression.subs({a: x, b: 1.0, w: 0.1}))  # noqa: E731
    assert value(0.8) == 0.8 and value(1.2) == 1.0
    assert value(0.9) == pytest.approx(0.9) and value(1.1) == pytest.approx(1.0)
    assert value(1.0) == pytest.approx(1.0 - 0.1 / 4)
    slope = (value(0.9 + 1e-7) - value(0.9 - 1e-7)) / 2e-7
    assert slope == pytest.approx(1.0, abs=1e-5)
    maximum = parse_expression(soft_maximum("a", "b", "w"), "test")
    assert float(maximum.subs({a: 0.5, b: 1.0, w: 0.1})) == 1.0


def test_bad_limits_name_the_parameter():
    with pytest.raises(ModelError, match="current_limit"):
        current_limiter(0.0, R, L)
    with pytest.raises(ModelError, match="loop_time"):
        current_limiter(10.0, R, L, loop_time=-1)
