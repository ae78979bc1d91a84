"""End-to-end checks of the whole pipeline against analytic (closed-form) solutions.

Every model is built with the public Python API, taken through causality, equation
derivation, compilation and simulation, and compared with a reference that does not
use bondlift: a textbook closed form, a matrix exponential / eigen-decomposition of
the hand-written linear state equations, or :func:`scipy.integrate.solve_ivp` on the
hand-written ODE at a much tighter tolerance.

Unless stated otherwise the solvers run at ``rtol=1e-9, atol=1e-11`` and results are
asserted to ~1e-6 relative to the natural scale of the quantity (a steady state, an
amplitude), which leaves the solver error two to three decades of margin.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp, trapezoid
from scipy.interpolate import CubicHermiteSpline
from scipy.linalg import expm
from scipy.optimize import brentq
from scipy.special import ellipk

from bondlift import BondGraph, StopEvent, compile_system, derive_equations, simulate

RTOL, ATOL = 1e-9, 1e-11
TIGHT = 1e-6  # asserted relative error against a closed form


def run(bg: BondGraph, t_end: float, dt_out: float, **kwargs):
    """Derive, compile and simulate ``bg`` at the tight default tolerances."""
    kwargs.setdefault("rtol", RTOL)
    kwargs.setdefault("atol", ATOL)
    return simulate(compile_system(derive_equations(bg)), t_end, dt_out, **kwargs)


# --------------------------------------------------------------------------- references
def second_order_step(t, t0, wn, zeta):
    """Unit step response x/x_ss and its time derivative of x'' + 2 zeta wn x' + wn^2 x = wn^2 u.

    The step is applied at ``t0``; valid for under-, critically and over-damped cases.
    """
    tau = np.clip(np.asarray(t, float) - t0, 0.0, None)
    if np.isclose(zeta, 1.0, rtol=0, atol=1e-12):
        x = 1.0 - np.exp(-wn * tau) * (1.0 + wn * tau)
        v = wn**2 * tau * np.exp(-wn * tau)
    elif zeta < 1.0:
        wd = wn * np.sqrt(1.0 - zeta**2)
        decay = np.exp(-zeta * wn * tau)
        x = 1.0 - decay * (np.cos(wd * tau) + zeta * wn / wd * np.sin(wd * tau))
        v = decay * wn**2 / wd * np.sin(wd * tau)
    else:
        root = wn * np.sqrt(zeta**2 - 1.0)
        s1, s2 = -zeta * wn + root, -zeta * wn - root
        x = 1.0 + (s2 * np.exp(s1 * tau) - s1 * np.exp(s2 * tau)) / (s1 - s2)
        v = s1 * s2 * (np.exp(s1 * tau) - np.exp(s2 * tau)) / (s1 - s2)
    return x, v


def msd_graph(m=2.0, k=50.0, c=1.5, F0=10.0, t0=0.5) -> BondGraph:
    """Mass-spring-damper on one 1-junction, pushed by the force F0*step(t0)."""
    bg = BondGraph("msd")
    for name, value in dict(m=m, k=k, c=c, F0=F0, t0=t0).items():
        bg.parameter(name, value)
    bg.add("force", "Se", effort="F0*step(t0)")
    bg.add("j", "1")
    bg.add("mass", "I", inertia="m")
    bg.add("spring", "C", stiffness="k")
    bg.add("damper", "R", resistance="c")
    bg.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        bg.connect("j", element)
    return bg


def msd_reference(t, m, k, c, F0, t0):
    """Analytic displacement and velocity of :func:`msd_graph`."""
    wn = np.sqrt(k / m)
    zeta = c / (2.0 * np.sqrt(k * m))
    x, v = second_order_step(t, t0, wn, zeta)
    return F0 / k * x, F0 / k * v


MSD = dict(m=2.0, k=50.0, c=1.5, F0=10.0, t0=0.5)  # wn = 5 rad/s, zeta = 0.075


# ------------------------------------------------------------------ 1. mass-spring-damper
def test_msd_underdamped_step_response():
    result = run(msd_graph(**MSD), 8.0, 0.005)
    x, v = msd_reference(result.time, **MSD)
    scale = MSD["F0"] / MSD["k"]
    # displacement to 1e-6 of the static deflection F0/k
    np.testing.assert_allclose(result["spring.q"], x, rtol=0, atol=TIGHT * scale)
    # velocity (flow of the I and of the common 1-junction) to 1e-6 of wn*F0/k
    vscale = scale * np.sqrt(MSD["k"] / MSD["m"])
    np.testing.assert_allclose(result["mass.f"], v, rtol=0, atol=TIGHT * vscale)
    np.testing.assert_allclose(result["j.f"], v, rtol=0, atol=TIGHT * vscale)
    # momentum p = m v, spring force k x, damper force c v: exact relations of the outputs
    np.testing.assert_allclose(result["mass.p"], MSD["m"] * result["mass.f"], rtol=1e-12)
    np.testing.assert_allclose(result["spring.e"], MSD["k"] * result["spring.q"], rtol=1e-12)
    np.testing.assert_allclose(result["damper.e"], MSD["c"] * result["damper.f"], rtol=1e-12)
    # nothing moves before the step
    before = result.time < MSD["t0"]
    assert np.all(result["spring.q"][before] == 0.0)
    # the underdamped response overshoots: peak F0/k (1 + exp(-pi zeta / sqrt(1 - zeta^2)))
    zeta = MSD["c"] / (2 * np.sqrt(MSD["k"] * MSD["m"]))
    peak = scale * (1 + np.exp(-np.pi * zeta / np.sqrt(1 - zeta**2)))
    assert abs(result["spring.q"].max() - peak) < 1e-5 * scale  # sampled at dt = 5 ms


def test_msd_critically_damped_step_response():
    params = dict(MSD, c=2.0 * np.sqrt(MSD["k"] * MSD["m"]))  # zeta = 1 exactly
    result = run(msd_graph(**params), 5.0, 0.005)
    x, v = msd_reference(result.time, **params)
    scale = params["F0"] / params["k"]
    # displacement to 1e-6 of F0/k; no overshoot at critical damping
    np.testing.assert_allclose(result["spring.q"], x, rtol=0, atol=TIGHT * scale)
    np.testing.assert_allclose(result["mass.f"], v, rtol=0,
                               atol=TIGHT * scale * np.sqrt(params["k"] / params["m"]))
    assert result["spring.q"].max() <= scale * (1 + TIGHT)


def test_msd_steady_state_is_static_deflection():
    # e^(-zeta wn (t_end - t0)) = e^(-0.375 * 59.5) ~ 2e-10: the transient has died out
    result = run(msd_graph(**MSD), 60.0, 0.5)
    scale = MSD["F0"] / MSD["k"]
    # F0/k to 1e-8 relative; the spring carries the whole force, the damper nothing
    assert result["spring.q"][-1] == pytest.approx(scale, rel=1e-8)
    assert result["spring.e"][-1] == pytest.approx(MSD["F0"], rel=1e-8)
    assert abs(result["mass.f"][-1]) < 1e-8 * scale * np.sqrt(MSD["k"] / MSD["m"])
    assert abs(result["damper.power"][-1]) < 1e-12
    assert result.final(["spring.q"])["spring.q"] == result["spring.q"][-1]


# --------------------------------------------------------------------- 2. series RLC
def rlc_graph(V0, L, Cap, R) -> BondGraph:
    bg = BondGraph("rlc")
    bg.parameter("V0", V0)
    bg.parameter("L", L)
    bg.parameter("Cap", Cap)
    bg.parameter("R", R)
    bg.add("battery", "Se", effort="V0*step(0)")
    bg.add("loop", "1")  # series circuit: one current
    bg.add("inductor", "I", inertia="L")  # flux linkage p = L i
    bg.add("capacitor", "C", compliance="Cap")  # charge q, voltage q / C
    bg.add("resistor", "R", resistance="R")
    bg.connect("battery", "loop")
    for element in ("inductor", "capacitor", "resistor"):
        bg.connect("loop", element)
    return bg


@pytest.mark.parametrize(("V0", "L", "Cap", "R"), [
    (12.0, 0.1, 1e-3, 4.0),   # alpha = 20 /s, w0 = 100 rad/s: underdamped
    (5.0, 0.01, 1e-4, 30.0),  # alpha = 1500 /s, w0 = 1000 rad/s: overdamped
], ids=["underdamped", "overdamped"])
def test_series_rlc_voltage_step(V0, L, Cap, R):
    w0 = 1 / np.sqrt(L * Cap)
    zeta = R / 2 * np.sqrt(Cap / L)
    t_end = 12 / (zeta * w0) if zeta < 1 else 12 / (w0 * (zeta - np.sqrt(zeta**2 - 1)))
    result = run(rlc_graph(V0, L, Cap, R), t_end, t_end / 2000)
    x, v = second_order_step(result.time, 0.0, w0, zeta)
    # charge to 1e-6 of the final charge C V0; current to 1e-6 of C V0 w0
    np.testing.assert_allclose(result["capacitor.q"], Cap * V0 * x, rtol=0,
                               atol=TIGHT * Cap * V0)
    np.testing.assert_allclose(result["inductor.f"], Cap * V0 * v, rtol=0,
                               atol=TIGHT * Cap * V0 * w0)
    # Kirchhoff's voltage law around the loop holds exactly in the outputs
    kvl = (result["battery.e"] - result["inductor.e"] - result["capacitor.e"]
           - result["resistor.e"])
    assert np.max(np.abs(kvl)) < 1e-12 * V0
    np.testing.assert_allclose(result["capacitor.e"], result["capacitor.q"] / Cap, rtol=1e-12)


# ----------------------------------------------------------------------- 3. DC motor
def dc_motor_graph(Va, Ra, La, K, J, b, source="MSe") -> BondGraph:
    bg = BondGraph("dc_motor")
    for name, value in dict(Va=Va, Ra=Ra, La=La, K=K, J=J, b=b).items():
        bg.parameter(name, value)
    bg.add("supply", source, effort="Va*step(0)")
    bg.add("circuit", "1")  # armature current
    bg.add("winding", "R", resistance="Ra")
    bg.add("coil", "I", inertia="La")
    bg.add("motor", "GY", modulus="K")  # back-emf K w, torque K i
    bg.add("shaft", "1")  # rotor speed
    bg.add("rotor", "I", inertia="J")
    bg.add("friction", "R", resistance="b")
    bg.connect("supply", "circuit")
    bg.connect("circuit", "winding")
    bg.connect("circuit", "coil")
    bg.connect("circuit", "motor")
    bg.connect("motor", "shaft")
    bg.connect("shaft", "rotor")
    bg.connect("shaft", "friction")
    return bg


def dc_motor_reference(t, Va, Ra, La, K, J, b):
    """Current and speed of a DC motor from rest, by eigen-decomposition and by expm.

    ``d/dt [i, w] = A [i, w] + B Va`` with ``A = [[-Ra/La, -K/La], [K/J, -b/J]]``.
    """
    A = np.array([[-Ra / La, -K / La], [K / J, -b / J]])
    B = np.array([1 / La, 0.0])
    x_ss = -np.linalg.solve(A, B * Va)
    lam, S = np.linalg.eig(A)
    Sinv = np.linalg.inv(S)
    x_eig = np.array([(x_ss - (S @ np.diag(np.exp(lam * tk)) @ Sinv @ x_ss)).real
                      for tk in t])
    # independent second route: the augmented matrix exponential [[A, B Va], [0, 0]]
    M = np.zeros((3, 3))
    M[:2, :2], M[:2, 2] = A, B * Va
    x_expm = np.array([expm(M * tk)[:2, 2] for tk in t])
    np.testing.assert_allclose(x_eig, x_expm, rtol=1e-9, atol=1e-12 * np.abs(x_ss).max())
    return x_eig[:, 0], x_eig[:, 1], x_ss


@pytest.mark.parametrize("params", [
    dict(Va=12.0, Ra=1.0, La=0.5, K=0.5, J=0.1, b=0.01),    # complex eigenvalues
    dict(Va=24.0, Ra=2.0, La=0.05, K=0.1, J=0.01, b=0.001),  # real, well separated
], ids=["oscillatory", "overdamped"])
@pytest.mark.parametrize("source", ["MSe", "Se"])
def test_dc_motor_step_response(params, source):
    result = run(dc_motor_graph(**params, source=source), 10.0, 0.01)
    i, w, (i_ss, w_ss) = dc_motor_reference(result.time, **params)
    # current and speed to 1e-6 of the peak of the reference
    np.testing.assert_allclose(result["coil.f"], i, rtol=0, atol=TIGHT * np.abs(i).max())
    np.testing.assert_allclose(result["rotor.f"], w, rtol=0, atol=TIGHT * np.abs(w).max())
    np.testing.assert_allclose(result["circuit.f"], result["coil.f"], rtol=1e-14)
    np.testing.assert_allclose(result["shaft.f"], result["rotor.f"], rtol=1e-14)
    # steady state (closed form): w = K Va / (Ra b + K^2), i = b Va / (Ra b + K^2)
    Va, Ra, K, b = params["Va"], params["Ra"], params["K"], params["b"]
    assert w_ss == pytest.approx(K * Va / (Ra * b + K**2), rel=1e-12)
    assert i_ss == pytest.approx(b * Va / (Ra * b + K**2), rel=1e-12)
    # gyrator laws: back-emf e1 = K w (= K f2), torque e2 = K i (= K f1)
    np.testing.assert_allclose(result["motor.e1"], K * result["rotor.f"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(result["motor.e2"], K * result["coil.f"], rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(result["motor.f1"], result["coil.f"], rtol=1e-14)
    np.testing.assert_allclose(result["motor.f2"], result["rotor.f"], rtol=1e-14)


# ------------------------------------------------------------------ 4. TF / GY chain
CHAIN = dict(E0=3.0, w=4.0, m1=0.5, c1=0.8, n1=2.5, r=1.7, n2=0.4, m2=1.5, c2=0.6)


def chain_graph() -> BondGraph:
    """Se -> 1(I1, R1) -> TF1 -> GY -> TF2 -> 1(I2, R2), with energy integrators."""
    bg = BondGraph("chain")
    for name, value in CHAIN.items():
        bg.parameter(name, value)
    bg.add("src", "Se", effort="E0*sin(w*t)")
    bg.add("j1", "1")
    bg.add("I1", "I", inertia="m1")
    bg.add("R1", "R", resistance="c1")
    bg.add("tf1", "TF", modulus="n1")
    bg.add("gy", "GY", modulus="r")
    bg.add("tf2", "TF", modulus="n2")
    bg.add("j2", "1")
    bg.add("I2", "I", inertia="m2")
    bg.add("R2", "R", resistance="c2")
    bg.connect("src", "j1")
    bg.connect("j1", "I1")
    bg.connect("j1", "R1")
    bg.connect("j1", "tf1")
    bg.connect("tf1", "gy")
    bg.connect("gy", "tf2")
    bg.connect("tf2", "j2")
    bg.connect("j2", "I2")
    bg.connect("j2", "R2")
    # the same energies integrated by the solver itself (exact up to its tolerance)
    bg.integrator("E_in", rate="src.power")
    bg.integrator("E_diss", rate="R1.power + R2.power")
    return bg


def test_tf_gy_chain_power_balance_and_energy():
    result = run(chain_graph(), 10.0, 0.001)
    P = CHAIN
    # ideal two-ports: power in at port 1 equals power out at port 2 at every sample
    for name in ("tf1", "gy", "tf2"):
        p_in = result[f"{name}.e1"] * result[f"{name}.f1"]
        p_out = result[f"{name}.e2"] * result[f"{name}.f2"]
        scale = np.abs(p_in).max()
        assert scale > 0.1  # power actually flows through the chain
        assert np.max(np.abs(p_in - p_out)) <= 1e-10 * scale, name  # 1e-10 relative
        np.testing.assert_allclose(result[f"{name}.power"], p_in, rtol=1e-14)
    # the documented laws of each two-port
    for name, n in (("tf1", P["n1"]), ("tf2", P["n2"])):  # e1 = n e2, f2 = n f1
        np.testing.assert_allclose(result[f"{name}.e1"], n * result[f"{name}.e2"],
                                   rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(result[f"{name}.f2"], n * result[f"{name}.f1"],
                                   rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(result["gy.e1"], P["r"] * result["gy.f2"], rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(result["gy.e2"], P["r"] * result["gy.f1"], rtol=1e-12, atol=1e-14)
    # the bonds between two-ports carry the same effort and flow at both ends
    np.testing.assert_allclose(result["tf1.e2"], result["gy.e1"], rtol=1e-14)
    np.testing.assert_allclose(result["gy.f2"], result["tf2.f1"], rtol=1e-14)

    # energy: supplied = dissipated + stored (trapezoid of the sampled powers, 1e-4 rel.)
    t = result.time
    supplied = trapezoid(result["src.power"], t)
    dissipated = trapezoid(result["R1.power"] + result["R2.power"], t)
    stored = (result["I1.p"][-1] ** 2 / (2 * P["m1"]) + result["I2.p"][-1] ** 2 / (2 * P["m2"]))
    assert supplied > 0.1
    assert dissipated + stored == pytest.approx(supplied, rel=1e-4)
    # same balance with the solver-integrated energies, at every time (1e-7 relative)
    stored_t = result["I1.p"] ** 2 / (2 * P["m1"]) + result["I2.p"] ** 2 / (2 * P["m2"])
    balance = result["E_in"] - result["E_diss"] - stored_t
    assert np.max(np.abs(balance)) <= 1e-7 * np.abs(result["E_in"]).max()
    assert result["E_in"][-1] == pytest.approx(supplied, rel=1e-4)

    # independent reference: the hand-reduced ODE, coupling G = n1 r / n2 (skew-symmetric)
    G = P["n1"] * P["r"] / P["n2"]

    def ode(time, x):
        f1, f2 = x[0] / P["m1"], x[1] / P["m2"]
        return [P["E0"] * np.sin(P["w"] * time) - P["c1"] * f1 - G * f2,
                G * f1 - P["c2"] * f2]

    ref = solve_ivp(ode, (0, t[-1]), [0.0, 0.0], t_eval=t, method="DOP853",
                    rtol=1e-12, atol=1e-14)
    for k, name in enumerate(("I1.p", "I2.p")):
        np.testing.assert_allclose(result[name], ref.y[k], rtol=0,
                                   atol=TIGHT * np.abs(ref.y[k]).max())


# ---------------------------------------------------------------------- 5. pendulum
PENDULUM = dict(m=0.7, g=9.81, l=0.9)


def pendulum_graph(theta0: float) -> BondGraph:
    """A point mass on a massless rod, the gravity force acting through an MTF.

    1-junction ``jw`` carries the angular velocity w, with the I of the angular
    momentum (J = m l^2). An MTF of modulus ``l*sin(theta)`` turns w into the vertical
    velocity of the bob (height y = -l cos(theta), dy/dt = l sin(theta) w) on the
    1-junction ``jy``, where gravity is an effort source -m g. ``theta`` is an
    integrator of the junction flow ``jw.f``. The MTF carries the torque
    e1 = l sin(theta) * m g back to ``jw``: J w' = -m g l sin(theta).
    """
    bg = BondGraph("pendulum")
    for name, value in PENDULUM.items():
        bg.parameter(name, value)
    bg.parameter("theta0", theta0)
    bg.add("jw", "1")
    bg.add("bob", "I", inertia="m*l^2")
    bg.add("lever", "MTF", modulus="l*sin(theta)")
    bg.add("jy", "1")
    bg.add("gravity", "Se", effort="-m*g")
    bg.connect("jw", "bob")
    bg.connect("jw", "lever")
    bg.connect("lever", "jy")
    bg.connect("gravity", "jy")
    bg.integrator("theta", rate="jw.f", initial="theta0")
    return bg


def pendulum_reference(t, theta0):
    g, l = PENDULUM["g"], PENDULUM["l"]
    ref = solve_ivp(lambda _, y: [y[1], -g / l * np.sin(y[0])], (0, t[-1]), [theta0, 0.0],
                    t_eval=t, method="DOP853", rtol=1e-11, atol=1e-13)
    return ref.y[0], ref.y[1]


def rising_zero_crossings(result, theta="theta", omega="jw.f"):
    """Times where theta crosses zero upwards, from a cubic Hermite fit of (theta, w)."""
    spline = CubicHermiteSpline(result.time, result[theta], result[omega])
    roots = spline.roots(extrapolate=False)
    return np.array([r for r in roots if spline(r, 1) > 0])


def exact_period(theta0):
    """Period of the pendulum: 4 sqrt(l/g) K(k), k = sin(theta0/2) (scipy uses m = k^2)."""
    return 4 * np.sqrt(PENDULUM["l"] / PENDULUM["g"]) * ellipk(np.sin(theta0 / 2) ** 2)


def test_pendulum_large_angle_against_solve_ivp():
    theta0 = 1.2
    result = run(pendulum_graph(theta0), 10.0, 0.002)
    theta_ref, omega_ref = pendulum_reference(result.time, theta0)
    # theta to 1e-6 of the amplitude; angular velocity to 1e-6 of its peak
    np.testing.assert_allclose(result["theta"], theta_ref, rtol=0, atol=TIGHT * theta0)
    np.testing.assert_allclose(result["jw.f"], omega_ref, rtol=0,
                               atol=TIGHT * np.abs(omega_ref).max())
    m, g, l = PENDULUM["m"], PENDULUM["g"], PENDULUM["l"]
    # the MTF: f2 = l sin(theta) f1 is the bob's vertical velocity; torque e1 = m g l sin
    np.testing.assert_allclose(result["lever.f2"],
                               l * np.sin(result["theta"]) * result["lever.f1"],
                               rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(result["lever.e1"], m * g * l * np.sin(result["theta"]),
                               rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(result["lever.e1"] * result["lever.f1"],
                               result["lever.e2"] * result["lever.f2"], rtol=1e-10, atol=1e-14)
    # energy J w^2 / 2 + m g l (1 - cos theta) is conserved (to 1e-7 of its value)
    energy = (m * l**2 * result["jw.f"] ** 2 / 2 + m * g * l * (1 - np.cos(result["theta"])))
    e0 = m * g * l * (1 - np.cos(theta0))
    assert np.max(np.abs(energy - e0)) <= 1e-7 * e0
    # the large-angle period from the complete elliptic integral (1e-7 relative)
    crossings = rising_zero_crossings(result)
    assert len(crossings) >= 3
    T = exact_period(theta0)
    assert crossings[0] == pytest.approx(0.75 * T, rel=1e-7)
    assert np.mean(np.diff(crossings)) == pytest.approx(T, rel=1e-7)
    small_angle = 2 * np.pi * np.sqrt(l / g)
    assert T / small_angle > 1.09  # visibly longer than the small-angle period


def test_pendulum_small_angle_period():
    theta0 = 0.01
    T0 = 2 * np.pi * np.sqrt(PENDULUM["l"] / PENDULUM["g"])
    result = run(pendulum_graph(theta0), 6 * T0, 0.002)
    crossings = rising_zero_crossings(result)
    period = np.mean(np.diff(crossings))
    # small-angle period 2 pi sqrt(l/g): the finite amplitude lengthens it by
    # theta0^2 / 16 = 6.25e-6 relative, so the tolerance is 2e-5 ...
    assert period == pytest.approx(T0, rel=2e-5)
    # ... and the exact (elliptic) period is matched to 1e-7 relative
    assert period == pytest.approx(exact_period(theta0), rel=1e-7)
    theta_ref, _ = pendulum_reference(result.time, theta0)
    np.testing.assert_allclose(result["theta"], theta_ref, rtol=0, atol=TIGHT * theta0)


# ------------------------------------------------------------------ 6. solvers agree
@pytest.mark.parametrize("method", ["cvodes", "adams", "Radau", "LSODA", "RK45", "BDF",
                                    "DOP853"])
def test_solvers_agree_on_msd(method):
    model = compile_system(derive_equations(msd_graph(**MSD)))
    result = simulate(model, 6.0, 0.01, method=method, rtol=RTOL, atol=ATOL)
    assert result.status == "complete"
    assert result.statistics["solver"] == method
    x, v = msd_reference(result.time, **MSD)
    scale = MSD["F0"] / MSD["k"]
    # every solver to 1e-6 of F0/k against the closed form ...
    np.testing.assert_allclose(result["spring.q"], x, rtol=0, atol=TIGHT * scale)
    # ... hence within 2e-6 of the default solver
    base = simulate(model, 6.0, 0.01, method="cvodes", rtol=RTOL, atol=ATOL)
    np.testing.assert_array_equal(result.time, base.time)
    np.testing.assert_allclose(result["spring.q"], base["spring.q"], rtol=0,
                               atol=2 * TIGHT * scale)
    np.testing.assert_allclose(result["mass.f"], base["mass.f"], rtol=0,
                               atol=2 * TIGHT * scale * 5.0)


# --------------------------------------------------------- 7. one model, many parameters
def test_compiled_model_reused_across_parameter_sets():
    model = compile_system(derive_equations(msd_graph(**MSD)))
    scale_atol = TIGHT * MSD["F0"] / 200.0  # 1e-6 of the smallest static deflection
    runs = {}
    for k in (50.0, 200.0, 50.0):  # the repeat checks nothing leaked from the k=200 run
        params = dict(MSD, k=k)
        result = simulate(model, 6.0, 0.01, parameters={"k": k}, rtol=RTOL, atol=ATOL)
        x, v = msd_reference(result.time, **params)
        np.testing.assert_allclose(result["spring.q"], x, rtol=0, atol=scale_atol)
        np.testing.assert_allclose(result["spring.e"], k * result["spring.q"], rtol=1e-12)
        runs.setdefault(k, []).append(result)
    first, again = runs[50.0]
    np.testing.assert_array_equal(first.states, again.states)
    assert not np.allclose(runs[200.0][0]["spring.q"], first["spring.q"])
    # the defaults were not changed by the overrides
    default = simulate(model, 6.0, 0.01, rtol=RTOL, atol=ATOL)
    np.testing.assert_array_equal(default.states, first.states)
    # several parameters at once: critical damping with another mass and force
    params = dict(MSD, m=0.5, k=200.0, c=2 * np.sqrt(200.0 * 0.5), F0=3.0, t0=0.1)
    result = simulate(model, 3.0, 0.01, parameters={n: params[n] for n in params},
                      rtol=RTOL, atol=ATOL)
    x, _ = msd_reference(result.time, **params)
    np.testing.assert_allclose(result["spring.q"], x, rtol=0, atol=TIGHT * 3.0 / 200.0)


# ----------------------------------------------------------------------- 8. stop event
def msd_crossing_times(level):
    """Analytic first rising and first falling crossing of spring.q = level (brentq)."""
    m, k, c, F0, t0 = (MSD[n] for n in ("m", "k", "c", "F0", "t0"))
    wd = np.sqrt(k / m) * np.sqrt(1 - (c / (2 * np.sqrt(k * m))) ** 2)

    def gap(time):
        return msd_reference(np.array([time]), **MSD)[0][0] - level

    peak = t0 + np.pi / wd  # first maximum
    trough = t0 + 2 * np.pi / wd  # first minimum after it
    rising = brentq(gap, t0 + 1e-9, peak, xtol=1e-15, rtol=1e-15)
    falling = brentq(gap, peak, trough, xtol=1e-15, rtol=1e-15)
    return rising, falling


@pytest.mark.parametrize("method", ["cvodes", "adams", "Radau", "RK45"])
def test_stop_event_time_matches_analytic_crossing(method):
    level = 0.15  # 75 % of F0/k = 0.2, reached on the first rise
    rising, falling = msd_crossing_times(level)
    model = compile_system(derive_equations(msd_graph(**MSD)))
    event = StopEvent("reached", f"spring.q - {level}", 1)
    result = simulate(model, 10.0, 0.01, method=method, rtol=RTOL, atol=ATOL, events=[event])
    assert result.status == "event"
    assert result.event == "reached"
    assert "reached" in result.message
    # event time to 1e-6 (absolute, s) of the analytic crossing
    assert result.time[-1] == pytest.approx(rising, abs=1e-6)
    assert result["spring.q"][-1] == pytest.approx(level, abs=1e-6 * level)
    assert np.all(result["spring.q"][:-1] < level)
    assert np.all(np.diff(result.time) > 0)
    # direction -1: the rising crossing is ignored, the falling one stops the run
    down = StopEvent("back", f"spring.q - {level}", -1)
    result = simulate(model, 10.0, 0.01, method=method, rtol=RTOL, atol=ATOL, events=[down])
    assert result.event == "back"
    assert result.time[-1] == pytest.approx(falling, abs=1e-6)
    # an event on an output and a parameter: the velocity falls back through v_level
    # after its maximum (an event function that is not identically zero before t0)
    m, k, c, t0 = MSD["m"], MSD["k"], MSD["c"], MSD["t0"]
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - zeta**2)
    v_level = 0.05
    v_max_time = t0 + np.arctan(wd / (zeta * wn)) / wd  # where the acceleration vanishes
    slowing = brentq(lambda time: msd_reference(np.array([time]), **MSD)[1][0] - v_level,
                     v_max_time, t0 + np.pi / wd, xtol=1e-15, rtol=1e-15)
    still = StopEvent("slowing", f"mass.p / m - {v_level}", -1)
    result = simulate(model, 10.0, 0.01, method=method, rtol=RTOL, atol=ATOL, events=[still])
    assert result.event == "slowing"
    assert result.time[-1] == pytest.approx(slowing, abs=1e-6)


def test_first_of_two_stop_events_wins():
    level = 0.15
    rising, _ = msd_crossing_times(level)
    model = compile_system(derive_equations(msd_graph(**MSD)))
    events = [StopEvent("late", "t - 5", 1), StopEvent("reached", f"spring.q - {level}", 1)]
    result = simulate(model, 10.0, 0.01, rtol=RTOL, atol=ATOL, events=events)
    assert result.event == "reached"
    assert result.time[-1] == pytest.approx(rising, abs=1e-6)
    # no crossing before t_end: the run completes normally
    never = StopEvent("never", "spring.q - 10", 0)
    result = simulate(model, 3.0, 0.01, rtol=RTOL, atol=ATOL, events=[never])
    assert result.status == "complete"
    assert result.event is None
    assert result.time[-1] == pytest.approx(3.0)


def test_a_stop_event_before_a_solver_failure_in_the_same_segment_ends_the_run():
    # q' = q^2, q(0) = 1: q = 1/(1 - t) escapes at t = 1 and the solver fails there; the
    # event q = 5 fires at t = 0.8 in the same integrator segment
    graph = BondGraph("blowup")
    graph.add("source", "MSf", flow="store.q**2")
    graph.add("store", "C", stiffness=1.0)
    graph.connect("source", "store")
    graph.set_initial("store", 1.0)
    model = compile_system(derive_equations(graph))
    event = StopEvent("five", "store.q - 5", 1)
    for t_end in (0.9, 2.0):
        result = simulate(model, t_end, 0.01, events=[event])
        assert result.status == "event" and result.event == "five"
        assert result.time[-1] == pytest.approx(0.8, abs=2e-4)  # rtol 1e-6 on a blow-up
        assert result["store.q"][-1] == pytest.approx(5.0, rel=1e-9)
        assert np.all(np.diff(result.time) > 0)
