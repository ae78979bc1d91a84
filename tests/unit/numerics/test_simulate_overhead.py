"""The per-run machinery of ``simulate`` (numerics/simulate.py, numerics/switching.py).

References: a mass-spring-damper driven by a force step, whose displacement has the
closed form of an underdamped second-order step response; the expanded maps must give
the numbers of the maps they replace bit for bit, and a repeated run the same result.
"""

import math

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations
from bondlift.errors import SimulationError
from bondlift.numerics.compiled import StopEvent
from bondlift.numerics.evaluation import at_points, over_points
from bondlift.numerics.simulate import simulate
from bondlift.numerics.switching import EXPANSION_LIMIT, PointMaps

M, K, C, F0, T0 = 1.0, 40.0, 1.2, 2.0, 0.3  # kg, N/m, N s/m, N, s


def msd():
    bg = BondGraph("msd")
    bg.add("force", "Se", effort=f"{F0}*step({T0})")
    bg.add("j", "1")
    bg.add("mass", "I", inertia=M)
    bg.add("spring", "C", compliance=1 / K)
    bg.add("damper", "R", resistance=C)
    bg.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        bg.connect("j", element)
    return compile_system(derive_equations(bg))


def displacement(t: np.ndarray) -> np.ndarray:
    """Closed-form step response of the spring's displacement (m)."""
    wn, zeta = math.sqrt(K / M), C / (2 * math.sqrt(K * M))
    wd = wn * math.sqrt(1 - zeta**2)
    tau = np.clip(t - T0, 0.0, None)
    decay = np.exp(-zeta * wn * tau) * (np.cos(wd * tau) + zeta * wn / wd * np.sin(wd * tau))
    return np.where(t >= T0, F0 / K * (1 - decay), 0.0)


def test_a_repeated_run_is_the_same_run_and_matches_the_closed_form():
    model = msd()
    event = StopEvent("far", "spring.q - 1", 1)  # never fires: the maps are evaluated
    first = simulate(model, 3.0, 0.01, rtol=1e-9, atol=1e-11, events=[event])
    # the second and third runs use the expanded maps of the events and the switches
    for _ in range(2):
        again = simulate(model, 3.0, 0.01, rtol=1e-9, atol=1e-11, events=[event])
        assert np.array_equal(again.time, first.time)
        assert np.array_equal(again.states, first.states)
        assert again.statistics["steps"] == first.statistics["steps"] > 0
    assert first["spring.q"] == pytest.approx(displacement(first.time), abs=1e-8)


def test_an_event_found_with_an_expanded_map_is_the_same_event():
    model = msd()
    event = StopEvent("reached", f"spring.q - {0.6 * F0 / K}", 1)
    runs = [simulate(model, 3.0, 0.01, rtol=1e-9, atol=1e-11, events=[event])
            for _ in range(3)]
    assert all(r.status == "event" and r.event == "reached" for r in runs)
    assert runs[2].time[-1] == runs[0].time[-1]
    assert np.array_equal(runs[2].states, runs[0].states)


def test_expanded_map_gives_the_numbers_of_the_serial_map():
    model = msd()
    function = model.event_function([StopEvent("e", "spring.q*mass.p - sin(t)", 0)])
    maps = PointMaps(function)
    count = 301
    times = np.linspace(0.0, 3.0, count)
    states = np.column_stack([np.cos(times), np.sin(3 * times)])
    p = model.parameter_vector()
    serial = maps(count)
    expanded = maps(count)  # the second request for a count is expanded
    assert expanded.is_a("SXFunction") and not serial.is_a("SXFunction")
    reference = at_points(over_points(function, count), times, p, states)
    assert np.array_equal(at_points(expanded, times, p, states), reference)
    assert maps(count) is expanded  # kept


def test_a_map_too_large_to_expand_stays_point_by_point():
    model = msd()
    function = model.event_function([StopEvent("e", "spring.q", 0)])
    count = EXPANSION_LIMIT // function.n_instructions() + 1
    maps = PointMaps(function)
    first, second = maps(count), maps(count)
    assert first is second and not second.is_a("SXFunction")


def test_a_solver_failure_keeps_its_reason_and_partial_result():
    with pytest.raises(SimulationError, match="too many internal steps") as caught:
        simulate(msd(), 3.0, 0.01, rtol=1e-9, atol=1e-11, max_steps=3)
    partial = caught.value.partial
    assert partial.status == "failed"
    assert len(partial.time) >= 1
