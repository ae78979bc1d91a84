"""The continuous solution between output points (numerics/dense.py), against closed forms.

The model: a mass-spring-damper pushed by a force step at t0 = 0.5 s (a switching time
inside an output interval). Its step response is known in closed form; the output grid
(0.3 s) is coarser than half its period (0.89 s), so the samples alone miss the peaks.
"""

import numpy as np
import pytest
from scipy.integrate import quad

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.numerics.dense import _quintic, dense_solution

M, K, C, F0, T0 = 2.0, 50.0, 1.5, 10.0, 0.5
T_END = 14.0  # s: settled within 2 % by then
WN, ZETA = np.sqrt(K / M), C / (2 * np.sqrt(K * M))
WD = WN * np.sqrt(1 - ZETA**2)


def displacement(t):
    tau = np.clip(np.asarray(t, float) - T0, 0.0, None)
    decay = np.exp(-ZETA * WN * tau)
    return F0 / K * (1 - decay * (np.cos(WD * tau) + ZETA * WN / WD * np.sin(WD * tau)))


def velocity(t):
    tau = np.clip(np.asarray(t, float) - T0, 0.0, None)
    return F0 / K * np.exp(-ZETA * WN * tau) * WN**2 / WD * np.sin(WD * tau)


@pytest.fixture(scope="module")
def msd():
    bg = BondGraph("msd")
    bg.add("force", "Se", effort=f"{F0}*step({T0})")
    bg.add("j", "1")
    bg.add("mass", "I", inertia=M)
    bg.add("spring", "C", stiffness=K)
    bg.add("damper", "R", resistance=C)
    bg.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        bg.connect("j", element)
    model = compile_system(derive_equations(bg))
    result = simulate(model, T_END, 0.3, rtol=1e-10, atol=1e-12)
    dense = dense_solution(model, result.time, result.states, result.parameters,
                           {"x": "spring.q", "v": "mass.f", "power": "force.e*mass.f"},
                           rtol=1e-7, solver_rtol=1e-10, solver_atol=1e-12)
    return result, dense


def test_quintic_basis_reproduces_a_quintic():
    coefficients = np.array([0.3, -1.2, 2.0, 0.7, -0.4, 1.1])
    y = np.polynomial.Polynomial(coefficients)
    a, b = 0.4, 1.7
    h, s = b - a, np.linspace(0, 1, 11)
    basis = _quintic(s)
    d, dd = y.deriv(), y.deriv(2)
    values = (y(a) * basis[0] + h * d(a) * basis[1] + h * h * dd(a) * basis[2]
              + h * h * dd(b) * basis[3] + h * d(b) * basis[4] + y(b) * basis[5])
    assert np.allclose(values, y(a + h * s), rtol=0, atol=1e-12)


def test_first_overshoot_is_found_between_coarse_samples(msd):
    result, dense = msd
    t_peak = T0 + np.pi / WD
    expected = displacement(t_peak)
    extreme = dense.maximum("x")
    assert extreme.value == pytest.approx(expected, rel=1e-7)
    assert extreme.time == pytest.approx(t_peak, abs=1e-5)
    assert np.max(result["spring.q"]) < expected * (1 - 1e-3)  # the samples miss it


def test_velocity_extremes_and_their_times(msd):
    _, dense = msd
    # v peaks where the acceleration vanishes: tan(wd tau) = wd / (zeta wn)
    tau = np.arctan2(WD, ZETA * WN) / WD
    assert dense.maximum("v").value == pytest.approx(velocity(T0 + tau), rel=1e-7)
    assert dense.maximum("v").time == pytest.approx(T0 + tau, abs=1e-5)
    tau_min = tau + np.pi / WD
    assert dense.minimum("v").value == pytest.approx(velocity(T0 + tau_min), rel=1e-6)
    assert dense.peak("v").value == pytest.approx(velocity(T0 + tau), rel=1e-7)


def test_integrals_and_rms(msd):
    _, dense = msd
    work, _ = quad(lambda t: F0 * velocity(t), T0, T_END, limit=200)
    assert dense.integral("power") == pytest.approx(work, rel=1e-7)
    mean_square, _ = quad(lambda t: velocity(t) ** 2, 0.0, T_END, limit=200, points=[T0])
    assert dense.rms("v") == pytest.approx(np.sqrt(mean_square / T_END), rel=1e-7)


def test_interpolant_between_nodes(msd):
    _, dense = msd
    times = np.linspace(0.0, T_END, 997)
    assert np.allclose(dense.at("x", times), displacement(times), rtol=0, atol=1e-8 * F0 / K)


def test_spans_and_last_time_outside_a_band(msd):
    _, dense = msd
    final = F0 / K
    spans = dense.spans("x", final)  # the overshoots above the final value
    # x first reaches x_ss where tan(wd tau) = -wd / (zeta wn)
    first_up = T0 + (np.pi - np.arctan(WD / (ZETA * WN))) / WD
    assert spans[0][0] == pytest.approx(first_up, abs=1e-6)
    for start, end in spans:  # each span starts and ends where x crosses x_ss
        assert displacement(start) == pytest.approx(final, rel=1e-6)
        if end < T_END:  # (or at the end of the run)
            assert displacement(end) == pytest.approx(final, rel=1e-6)
    band = 0.02 * final
    settled = dense.last_outside("x", final - band, final + band)
    assert abs(displacement(settled) - final) == pytest.approx(band, rel=1e-5)
    later = np.linspace(settled + 1e-6, T_END, 4000)
    assert np.all(np.abs(displacement(later) - final) <= band * (1 + 1e-6))


def test_unknown_quantity_is_named(msd):
    _, dense = msd
    with pytest.raises(ModelError, match="'torque'"):
        dense.maximum("torque")
