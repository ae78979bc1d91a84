"""Planar mechanisms built from the library, checked against their closed forms.

The pins are closed by parasitic stiffness (``revolute_joint``), so a simulated
mechanism violates its ideal kinematics by the pin gaps, F / k. Each mechanism is
compared with the closed form evaluated at the *simulated* crank angle, which removes
the drive from the comparison and leaves the pin compliance (plus solver error) as the
only error; rerunning the same compiled model with every pin ten times stiffer must
shrink that error about ten times.

Tolerances (solver ``rtol=1e-8, atol=1e-10`` unless stated; measured values in brackets):

- slider-crank, k = 1e8 N/m: slider position 1e-6 m [2.1e-7 m]; slider velocity 1e-5 m/s
  once the start-up pin vibration has died out (t >= 0.05 s) [1.6e-6 m/s], 2e-3 m/s
  over the whole run [5e-4 m/s, the pins start unloaded and ring at sqrt(k/m) under
  gravity]; k x 10 divides the position error by 5 to 20 [10.8].
- four-bar, k = 1e8 N/m: rocker angle 1e-5 rad [1.4e-6 rad]; coupler-rocker pin
  2e-6 m [4.4e-7 m]; k x 10 divides both by 5 to 20 [10.0].
- compound pendulum (``rtol=1e-9, atol=1e-11``): mean period over 100 periods within
  1e-5 relative of 2 pi sqrt(I_O / (m g d)) (1 + theta0^2 / 16) [7e-8; without the
  amplitude correction the error would be 1.6e-4]; total energy within 2e-5 of the
  swing energy m g d (1 - cos theta0) [4e-6; 3.5e-5 at rtol=1e-8].
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline
from scipy.optimize import brentq

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.library.planar import applied_effort, ground, pin, revolute_joint, rigid_link, slider
from bondlift.units import STANDARD_GRAVITY

RTOL, ATOL = 1e-8, 1e-10
STIFFNESS = 1e8  # N/m, every pin
PIN_DAMPING = 100.0  # N s/m: damps the pin ringing (~1e4 rad/s) in ~0.05 s, F error c gap'
OMEGA0 = 2 * np.pi  # rad/s, crank speed demand (one revolution per second)
T_END = 1.5  # s: the ramped crank turns ~1.4 revolutions
DT_OUT = 1e-3  # s
SETTLED = 0.05  # s: the start-up pin vibration has decayed by then


# --------------------------------------------------------------------------- helpers
def add_servo(bg: BondGraph, crank: str, theta0: float) -> None:
    """Drive ``crank`` with a stiff PD servo torque towards a ramped speed demand.

    The reference angle is ``theta0 + omega0 (t - tau (1 - exp(-t/tau)))``, so the
    demand starts at the initial angle and at rest and reaches ``omega0`` smoothly.
    """
    for name, value in (("kt", 2e3), ("ct", 50.0), ("omega0", OMEGA0), ("tau", 0.1),
                        ("theta_start", theta0)):
        bg.parameter(name, value)
    angle = "theta_start + omega0*(t - tau*(1 - exp(-t/tau)))"
    speed = "omega0*(1 - exp(-t/tau))"
    bg.instantiate("motor", applied_effort(), inputs={
        "value": f"kt*({angle} - {crank}.theta) + ct*({speed} - {crank}.w.f)"})
    bg.connect("motor.port", f"{crank}.w")


def stiffness_of(pins: int, k: float) -> dict[str, float]:
    return {f"pin{i}.stiffness": k for i in range(1, pins + 1)}


def run(model, k: float, pins: int, **kwargs):
    kwargs.setdefault("rtol", RTOL)
    kwargs.setdefault("atol", ATOL)
    return simulate(model, T_END, DT_OUT, parameters=stiffness_of(pins, k), **kwargs)


def wrapped(angle: np.ndarray) -> np.ndarray:
    """Angle difference folded into (-pi, pi]."""
    return np.angle(np.exp(1j * angle))


# ----------------------------------------------------------------------- slider-crank
CRANK, ROD = 0.1, 0.3  # m
SC_THETA0 = 0.3  # rad


def slider_crank_position(theta, r=CRANK, l=ROD):
    """Slider position x(theta) and dx/dtheta of the in-line slider-crank."""
    s, c = np.sin(theta), np.cos(theta)
    root = np.sqrt(l**2 - r**2 * s**2)
    return r * c + root, -r * s - r**2 * s * c / root


def slider_crank_graph() -> BondGraph:
    """Crank (pinned to the ground at A = origin), rod, slider on the x axis, gravity on."""
    th = SC_THETA0
    bx, by = CRANK * np.cos(th), CRANK * np.sin(th)
    xs, _ = slider_crank_position(th)
    bg = BondGraph("slider_crank")
    bg.instantiate("base", ground())
    bg.instantiate("crank", rigid_link(1.0, CRANK, theta0=th, x0=bx / 2, y0=by / 2))
    bg.instantiate("rod", rigid_link(0.5, ROD, theta0=np.arctan2(-by, xs - bx),
                                     x0=(bx + xs) / 2, y0=by / 2))
    bg.instantiate("slider", slider(0.8, position0=xs, axis="x"))
    for i in (1, 2, 3):
        bg.instantiate(f"pin{i}", revolute_joint(STIFFNESS, PIN_DAMPING))
    pin(bg, "pin1", "base", "crank.A")
    pin(bg, "pin2", "crank.B", "rod.A")
    for axis in ("x", "y"):
        bg.connect(f"rod.B_{axis}", f"pin3.first_{axis}")
        bg.connect(f"pin3.second_{axis}", f"slider.{axis}")
    add_servo(bg, "crank", th)
    return bg


def slider_crank_errors(result):
    """Max |position error| (all t), velocity errors (all t, settled) vs the closed form."""
    theta, omega = result["crank.theta"], result["crank.w.f"]
    x, dx = slider_crank_position(theta)
    position = np.abs(result["slider.position"] - x)
    velocity = np.abs(result["slider.velocity"] - dx * omega)
    settled = result.time >= SETTLED
    return position.max(), velocity.max(), velocity[settled].max()


@pytest.fixture(scope="module")
def slider_crank_runs():
    model = compile_system(derive_equations(slider_crank_graph()))
    # tight enough that the solver's error stays well below the pin compliance's at 10 k
    return (run(model, STIFFNESS, 3, rtol=1e-10, atol=1e-12),
            run(model, 10 * STIFFNESS, 3, rtol=1e-10, atol=1e-12))


def test_slider_crank_follows_closed_form(slider_crank_runs):
    result, _ = slider_crank_runs
    theta = result["crank.theta"]
    assert theta[-1] - theta[0] > 2 * np.pi  # at least one full revolution
    assert result["crank.w.f"][-1] == pytest.approx(OMEGA0, rel=1e-2)
    position, velocity, velocity_settled = slider_crank_errors(result)
    assert position < 1e-6  # m, k = 1e8 N/m
    assert velocity_settled < 1e-5  # m/s after the start-up pin ringing
    assert velocity < 2e-3  # m/s including it
    # The slider stays on its guide and the pin forces are finite and not all zero.
    assert np.ptp(result["slider.position"]) == pytest.approx(2 * CRANK, rel=1e-4)
    assert 0 < np.abs(result["pin1.force_x"]).max() < 1e3


def test_slider_crank_error_scales_as_inverse_stiffness(slider_crank_runs):
    soft, stiff = slider_crank_runs
    ratio = slider_crank_errors(soft)[0] / slider_crank_errors(stiff)[0]
    assert 5 < ratio < 20, ratio


# --------------------------------------------------------------------------- four-bar
GROUND, R2, R3, R4 = 0.4, 0.1, 0.35, 0.3  # m: Grashof crank-rocker (0.1 + 0.4 < 0.35 + 0.3)
FB_THETA0 = 0.5  # rad


def four_bar_closed_form(theta2):
    """Crank pin A, coupler-rocker pin B (open branch, B above) and rocker angle theta4.

    B is the intersection of the circle of radius r3 about A with the circle of
    radius r4 about O4 = (d, 0), on the left of the line A -> O4.
    """
    ax, ay = R2 * np.cos(theta2), R2 * np.sin(theta2)
    ex, ey = GROUND - ax, -ay
    e = np.hypot(ex, ey)
    along = (R3**2 - R4**2 + e**2) / (2 * e)
    across = np.sqrt(R3**2 - along**2)
    ux, uy = ex / e, ey / e
    bx, by = ax + along * ux - across * uy, ay + along * uy + across * ux
    return (ax, ay), (bx, by), np.arctan2(by, bx - GROUND)


def test_four_bar_reference_satisfies_freudenstein():
    theta2 = np.linspace(0, 2 * np.pi, 73)
    _, (bx, by), theta4 = four_bar_closed_form(theta2)
    k1, k2 = GROUND / R2, GROUND / R4
    k3 = (R2**2 - R3**2 + R4**2 + GROUND**2) / (2 * R2 * R4)
    residual = k1 * np.cos(theta4) - k2 * np.cos(theta2) + k3 - np.cos(theta2 - theta4)
    assert np.abs(residual).max() < 1e-12
    assert np.all(by > 0)  # the open branch never crosses the ground line (no toggle)


def four_bar_graph() -> BondGraph:
    (ax, ay), (bx, by), theta4 = four_bar_closed_form(FB_THETA0)
    bg = BondGraph("four_bar")
    bg.instantiate("O2", ground())
    bg.instantiate("O4", ground())
    bg.instantiate("crank", rigid_link(1.0, R2, theta0=FB_THETA0, x0=ax / 2, y0=ay / 2))
    bg.instantiate("coupler", rigid_link(1.0, R3, theta0=np.arctan2(by - ay, bx - ax),
                                         x0=(ax + bx) / 2, y0=(ay + by) / 2))
    bg.instantiate("rocker", rigid_link(1.0, R4, theta0=theta4, x0=(GROUND + bx) / 2,
                                        y0=by / 2))
    for i in (1, 2, 3, 4):
        bg.instantiate(f"pin{i}", revolute_joint(STIFFNESS, PIN_DAMPING))
    pin(bg, "pin1", "O2", "crank.A")
    pin(bg, "pin2", "crank.B", "coupler.A")
    pin(bg, "pin3", "coupler.B", "rocker.B")
    pin(bg, "pin4", "O4", "rocker.A")
    add_servo(bg, "crank", FB_THETA0)
    return bg


def four_bar_errors(result):
    """Max rocker-angle error (rad) and coupler-rocker pin position error (m)."""
    _, (bx, by), theta4 = four_bar_closed_form(result["crank.theta"])
    rocker = np.abs(wrapped(result["rocker.theta"] - theta4)).max()
    phi = result["coupler.theta"]
    px = result["coupler.x"] + R3 / 2 * np.cos(phi)
    py = result["coupler.y"] + R3 / 2 * np.sin(phi)
    return rocker, np.hypot(px - bx, py - by).max()


@pytest.fixture(scope="module")
def four_bar_runs():
    model = compile_system(derive_equations(four_bar_graph()))
    return run(model, STIFFNESS, 4), run(model, 10 * STIFFNESS, 4)


def test_four_bar_follows_closed_form(four_bar_runs):
    result, _ = four_bar_runs
    theta = result["crank.theta"]
    assert theta[-1] - theta[0] > 2 * np.pi
    rocker, point = four_bar_errors(result)
    assert rocker < 1e-5  # rad, k = 1e8 N/m
    assert point < 2e-6  # m
    # The rocker end B (from the rocker's own states) agrees too.
    _, (bx, by), _ = four_bar_closed_form(theta)
    psi = result["rocker.theta"]
    qx = result["rocker.x"] + R4 / 2 * np.cos(psi)
    qy = result["rocker.y"] + R4 / 2 * np.sin(psi)
    assert np.hypot(qx - bx, qy - by).max() < 2e-6
    swing = np.ptp(psi)  # rocker swing of this linkage, about 0.70 rad
    assert swing == pytest.approx(np.ptp(four_bar_closed_form(
        np.linspace(0, 2 * np.pi, 20001))[2]), abs=1e-4)


def test_four_bar_error_scales_as_inverse_stiffness(four_bar_runs):
    soft, stiff = four_bar_runs
    for soft_error, stiff_error in zip(four_bar_errors(soft), four_bar_errors(stiff),
                                       strict=True):
        assert 5 < soft_error / stiff_error < 20, (soft_error, stiff_error)


# ------------------------------------------------------------------ compound pendulum
def test_compound_pendulum_period_and_energy():
    m, length, k, amplitude = 1.0, 1.0, 1e8, 0.05
    g, d = STANDARD_GRAVITY, length / 2
    J = m * length**2 / 12
    inertia_o = J + m * d**2
    period0 = 2 * np.pi * np.sqrt(inertia_o / (m * g * d))
    theta0 = -np.pi / 2 + amplitude  # hanging down from A, released at rest
    bg = BondGraph("compound_pendulum")
    bg.instantiate("base", ground())
    bg.instantiate("bar", rigid_link(m, length, theta0=theta0, x0=d * np.cos(theta0),
                                     y0=d * np.sin(theta0), gravity=g))
    bg.instantiate("pin", revolute_joint(k, 0.0))
    pin(bg, "pin", "base", "bar.A")
    model = compile_system(derive_equations(bg))
    # Preload the pin with its force at release (at rest: alpha = m g r_x / I_O, with
    # r = G->A) so the undamped pin does not ring; this leaves the energy unchanged.
    rx, ry = -d * np.cos(theta0), -d * np.sin(theta0)
    alpha = m * g * rx / inertia_o
    force = (m * alpha * ry, -m * alpha * rx + m * g)  # on the bar (second point): +F
    result = simulate(model, 100.1 * period0, period0 / 50, rtol=1e-9, atol=1e-11,
                      initial={"pin.gap_x.q": force[0] / k, "pin.gap_y.q": force[1] / k})

    swing = result["bar.theta"] + np.pi / 2
    spline = CubicHermiteSpline(result.time, swing, result["bar.w.f"])
    down = np.nonzero((swing[:-1] > 0) & (swing[1:] <= 0))[0]
    crossings = np.array([brentq(spline, result.time[i], result.time[i + 1]) for i in down])
    assert len(crossings) >= 100
    expected = period0 * (1 + amplitude**2 / 16)
    periods = np.diff(crossings)
    assert periods.mean() == pytest.approx(expected, rel=1e-5)
    assert periods.std() < 1e-6 * period0

    energy = (result["bar.px.p"]**2 / (2 * m) + result["bar.py.p"]**2 / (2 * m)
              + result["bar.pw.p"]**2 / (2 * J) + m * g * result["bar.y"]
              + k * (result["pin.gap_x.q"]**2 + result["pin.gap_y.q"]**2) / 2)
    swing_energy = m * g * d * (1 - np.cos(amplitude))
    assert np.abs(energy - energy[0]).max() < 2e-5 * swing_energy


# ------------------------------------------------------------------- bad parameters
@pytest.mark.parametrize(("build", "where", "words"), [
    (lambda: rigid_link(-1.0, 1.0, name="bar"), "bar: mass", "positive"),
    (lambda: rigid_link(-1.0, 1.0), "RigidLink: mass", "positive"),
    (lambda: rigid_link(1.0, 1.0, inertia=-0.1, name="bar"), "bar: inertia", "positive"),
    (lambda: rigid_link(1.0, 0.0, name="bar"), "bar: length", "positive"),
    (lambda: rigid_link(1.0, "-2 m", name="bar"), "bar: length", "positive"),
    (lambda: revolute_joint(-1e8, name="pin"), "pin: stiffness", "positive"),
    (lambda: revolute_joint(-1e8), "RevoluteJoint: stiffness", "positive"),
    (lambda: revolute_joint(1e8, damping=-1.0, name="pin"), "pin: damping", "non-negative"),
    (lambda: slider(0.0, name="block"), "block: mass", "positive"),
])
def test_bad_parameters_are_rejected(build, where, words):
    with pytest.raises(ModelError) as info:
        build()
    assert info.value.where == where
    assert words in info.value.message
    assert str(info.value).startswith(where)


@pytest.mark.parametrize(("tail", "head", "component", "port"), [
    ("pin.first_x", "bar.C_x", "RigidLink", "C_x"),
    ("bar.A_x", "pin.first_z", "RevoluteJoint", "first_z"),
])
def test_bond_to_unknown_port_is_rejected(tail, head, component, port):
    bg = BondGraph("bad_port")
    bg.instantiate("bar", rigid_link(1.0, 1.0))
    bg.instantiate("pin", revolute_joint(1e8))
    bg.connect(tail, head)
    with pytest.raises(ModelError) as info:
        bg.validate()
    message = str(info.value)
    assert f"component {component!r}" in message
    assert f"no port {port!r}" in message
    assert "ports:" in message  # lists the ports that exist
