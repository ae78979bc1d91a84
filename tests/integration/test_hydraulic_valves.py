"""Double-acting cylinders, hose-rupture valves and pressure-compensated lowering valves
(issue 13), end to end against references written for the suite.

Each circuit lifts (or lets down) a mass on a vertical cylinder. The references do not
use bondlift: the same circuit written by hand as ODEs in the compressed volumes (m^3),
the mass's momentum (N s) and the piston position (m), the valve laws re-implemented in
numpy from their documented formulas, solved by :func:`scipy.integrate.solve_ivp`
(LSODA, rtol 1e-12); and closed forms (steady speeds, the shut valve's leak). bondlift
runs its default CVODES BDF solver at rtol 1e-10.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.library import hydraulic as hy
from bondlift.units import STANDARD_GRAVITY as G

RTOL, ATOL = 1e-10, 1e-14
BETA, RHO, CD, DP_T = 1.2e9, 870.0, 0.62, 1e4
BORE, ROD, STROKE = 0.063, 0.035, 0.8
AREA = np.pi * BORE**2 / 4
ANNULUS = np.pi * (BORE**2 - ROD**2) / 4
DEAD, ROD_DEAD = 0.1e-3, 0.05e-3  # m^3
FRICTION = 2000.0  # N s/m
MASS = 2500.0
P0 = MASS * G / AREA  # 78.6 bar
PUMP = 1e-4  # m^3/s, 6 L/min
RETURN_AREA = 10e-6  # m^2: the rod side's passage to the tank


def orifice_flow(dp, k, dp_t=DP_T):
    """Q = k sign(dp) sqrt(|dp|), the cubic k sqrt(dp_t) y (5 - y^2)/4 below dp_t."""
    if abs(dp) >= dp_t:
        return k * np.sign(dp) * np.sqrt(abs(dp))
    y = dp / dp_t
    return k * np.sqrt(dp_t) * y * (5 - y * y) / 4


def smoothstep(u):
    u = min(max(u, 0.0), 1.0)
    return u * u * (3 - 2 * u)


def run(bg: BondGraph, t_end: float, dt_out: float, **kwargs):
    kwargs.setdefault("rtol", RTOL)
    kwargs.setdefault("atol", ATOL)
    result = simulate(compile_system(derive_equations(bg)), t_end, dt_out, **kwargs)
    print(f"\n{bg.name}: {result.statistics['steps']} CVODES BDF steps over {t_end} s")
    return result


def load(bg: BondGraph, x0: float, friction_on: str = "cyl.rod") -> None:
    """The mass on the rod, its weight, the position integrator ``x``."""
    bg.parameter("m", MASS)
    bg.parameter("g", G)
    bg.add("load", "1", "the mass's velocity (m/s), up")
    bg.add("mass", "I", inertia="m")
    bg.add("weight", "Se", effort="-m*g")
    bg.connect(friction_on, "load")
    bg.connect("load", "mass")
    bg.connect("weight", "load")
    bg.integrator("x", "load.f", x0)


# ------------------------------------------------------- 1. double-acting cylinder
def double_acting(x0: float, pump: str, valve_area: str) -> BondGraph:
    """Pump and lowering valve on the cap line; the annulus vented through an orifice."""
    bg = BondGraph("double_acting")
    bg.instantiate("pump", hy.pump(), inputs={"flow_in": pump})
    bg.instantiate("lowering", hy.lowering_valve(CD, RHO), inputs={"area": valve_area})
    bg.instantiate("ret", hy.orifice(RETURN_AREA, CD, RHO))
    bg.instantiate("tank", hy.tank())
    bg.instantiate("cyl", hy.cylinder(BORE, DEAD, rod=ROD, stroke=STROKE,
                                      rod_dead_volume=ROD_DEAD, bulk_modulus=BETA,
                                      friction=FRICTION, acting="double", pressure0=P0,
                                      rod_pressure0=0.0, position0=x0),
                   inputs={"position_in": "x"})
    hy.join(bg, "cap_line", supplied_by=["pump.outlet"], supplies=["cyl.cap", "lowering.inlet"])
    bg.connect("lowering.outlet", "tank.port")
    bg.connect("tank.port", "ret.inlet")
    bg.connect("ret.outlet", "cyl.annulus")
    load(bg, x0)
    return bg


def double_acting_reference(t_eval, *, x0, pump, valve_area):
    """States: q_cap, q_rod (m^3), momentum (N s), x (m)."""
    k = CD * np.sqrt(2 / RHO)

    def rhs(t, y):
        q_c, q_r, momentum, x = y
        v = momentum / MASS
        v_cap, v_rod = DEAD + AREA * x, ROD_DEAD + ANNULUS * (STROKE - x)
        p_c, p_r = BETA * q_c / v_cap, BETA * q_r / v_rod
        swept_cap, swept_rod = AREA * v, -ANNULUS * v  # dV/dt of each chamber
        into_cap = pump(t) - orifice_flow(p_c, k * valve_area(t))
        into_rod = orifice_flow(0.0 - p_r, k * RETURN_AREA)
        return [into_cap - swept_cap + q_c / v_cap * swept_cap,
                into_rod - swept_rod + q_r / v_rod * swept_rod,
                AREA * p_c - ANNULUS * p_r - FRICTION * v - MASS * G,
                v]

    y0 = [P0 * (DEAD + AREA * x0) / BETA, 0.0, 0.0, x0]
    solution = solve_ivp(rhs, (t_eval[0], t_eval[-1]), y0, method="LSODA", t_eval=t_eval,
                         rtol=1e-12, atol=[1e-18, 1e-18, 1e-10, 1e-13], first_step=1e-7)
    assert solution.success
    q_c, q_r, momentum, x = solution.y
    return dict(pressure=BETA * q_c / (DEAD + AREA * x),
                rod_pressure=BETA * q_r / (ROD_DEAD + ANNULUS * (STROKE - x)),
                velocity=momentum / MASS, x=x)


@pytest.mark.parametrize("case", ["raise", "descent"])
def test_double_acting_cylinder_matches_hand_written_ode(case):
    if case == "raise":
        x0, pump, area, t_end = 0.3, lambda t: PUMP, lambda t: 0.0, 2.0
        bg = double_acting(x0, str(PUMP), "0")
    else:  # the lowering valve opens over 1 s; the rod side refills from the tank
        x0, pump, t_end = 0.6, lambda t: 0.0, 3.0
        area = lambda t: 3e-6 * min(max(t, 0.0), 1.0)  # noqa: E731
        bg = double_acting(x0, "0", "3e-6*clip(t, 0, 1)")
    result = run(bg, t_end, 0.005)
    ref = double_acting_reference(result.time, x0=x0, pump=pump, valve_area=area)
    travel = abs(ref["x"][-1] - ref["x"][0])
    assert travel > 0.05
    rod_scale = np.abs(ref["rod_pressure"]).max()
    assert rod_scale > 1e3  # the annulus really carries a (back or suction) pressure
    np.testing.assert_allclose(result["x"], ref["x"], rtol=0, atol=1e-6 * travel)
    np.testing.assert_allclose(result["cyl.pressure"], ref["pressure"], rtol=0,
                               atol=1e-6 * P0)
    np.testing.assert_allclose(result["cyl.rod_pressure"], ref["rod_pressure"], rtol=0,
                               atol=1e-5 * rod_scale)
    # once steady, the rod side's pressure is the return orifice's drop at the swept
    # flow A_r v: a back pressure raising (v > 0), a suction lowering (v < 0)
    v = result["cyl.velocity"][-1]
    expected = np.sign(v) * RHO / 2 * (ANNULUS * v / (CD * RETURN_AREA)) ** 2
    assert result["cyl.rod_pressure"][-1] == pytest.approx(expected, rel=2e-3)


# ---------------------------------------------------------- 2. hose-rupture valve
CLOSING_FLOW = 2e-4  # m^3/s, 12 L/min
VALVE_AREA = 20e-6  # m^2
BAND = 0.2
LEAK = 1e-13  # m^3/s/Pa: the shut seat's leak (large, so that the sinking is measurable)
LINE = 0.3e-3  # m^3: the hose between the valve and the burst
BURST_AREA = 50e-6  # m^2
BURST_TIME = 0.1  # s
DAMPING = 1e5  # N s/m: seals and valve damping, the oil-spring mode's damping ratio ~0.4


def rupture_flow(dp):
    """Flow into the cylinder (m^3/s) at dp = p_line - p_cylinder (the documented law)."""
    k = CD * VALVE_AREA * np.sqrt(2 / RHO)
    closing = RHO / 2 * (CLOSING_FLOW / (CD * VALVE_AREA)) ** 2
    opening = 1 - smoothstep((-dp - closing) / (BAND * closing))
    return opening * orifice_flow(dp, k) + LEAK * dp


def burst_circuit(guarded: bool) -> BondGraph:
    """A single-acting cylinder holding the mass; its line bursts at BURST_TIME."""
    bg = BondGraph("burst")
    bg.instantiate("burst", hy.lowering_valve(CD, RHO),
                   inputs={"area": f"{BURST_AREA}*step({BURST_TIME})"})
    bg.instantiate("tank", hy.tank())
    # unguarded, the line's oil is one compliance with the chamber's (one pressure)
    bg.instantiate("cyl", hy.cylinder(BORE, DEAD if guarded else DEAD + LINE,
                                      bulk_modulus=BETA, friction=DAMPING, pressure0=P0,
                                      position0=0.5), inputs={"position_in": "x"})
    if guarded:
        bg.instantiate("line", hy.hose(LINE, BETA, P0))
        bg.instantiate("fuse", hy.rupture_valve(CLOSING_FLOW, VALVE_AREA, BAND, LEAK, CD, RHO))
        hy.join(bg, "pressure_line", supplies=["line.port", "burst.inlet", "fuse.inlet"])
        bg.connect("fuse.outlet", "cyl.cap")
    else:
        hy.join(bg, "pressure_line", supplies=["burst.inlet", "cyl.cap"])
    bg.connect("burst.outlet", "tank.port")
    load(bg, 0.5)
    return bg


def burst_reference(t_eval, guarded: bool):
    """States: q_line, q_cap (m^3), momentum (N s), x (m); two stretches at the burst."""
    k_burst = CD * BURST_AREA * np.sqrt(2 / RHO)

    def rhs(t, y, bursting):
        q_l, q_c, momentum, x = y
        v = momentum / MASS
        volume = DEAD + AREA * x
        swept = AREA * v
        if guarded:
            p_l, p_c = BETA * q_l / LINE, BETA * q_c / volume
            into_cap = rupture_flow(p_l - p_c)
            line_rate = -into_cap - (orifice_flow(p_l, k_burst) if bursting else 0.0)
        else:  # one compliance of both volumes: the line's state carries none
            p_c = BETA * q_c / (volume + LINE)
            into_cap, line_rate = -(orifice_flow(p_c, k_burst) if bursting else 0.0), 0.0
        return [line_rate, into_cap - swept + q_c / volume * swept if guarded else
                into_cap - swept + q_c / (volume + LINE) * swept,
                AREA * p_c - DAMPING * v - MASS * G, v]

    x0 = 0.5
    y0 = [P0 * LINE / BETA if guarded else 0.0,
          P0 * (DEAD + AREA * x0 + (0.0 if guarded else LINE)) / BETA, 0.0, x0]
    before = t_eval[t_eval < BURST_TIME]
    first = solve_ivp(rhs, (0.0, BURST_TIME), y0, args=(False,), method="LSODA",
                      t_eval=before, rtol=1e-12, atol=[1e-18, 1e-18, 1e-10, 1e-13])
    first_end = solve_ivp(rhs, (0.0, BURST_TIME), y0, args=(False,), method="LSODA",
                          rtol=1e-12, atol=[1e-18, 1e-18, 1e-10, 1e-13]).y[:, -1]
    second = solve_ivp(rhs, (BURST_TIME, t_eval[-1]), first_end, args=(True,),
                       method="LSODA", t_eval=t_eval[t_eval >= BURST_TIME], rtol=1e-12,
                       atol=[1e-18, 1e-18, 1e-10, 1e-13], first_step=1e-9)
    assert first.success and second.success
    q_l, q_c, momentum, x = np.hstack([first.y, second.y])
    volume = DEAD + AREA * x + (0.0 if guarded else LINE)
    return dict(line_pressure=BETA * q_l / LINE, pressure=BETA * q_c / volume,
                velocity=momentum / MASS, x=x)


def test_a_rupture_valve_shuts_after_a_burst_as_the_hand_written_ode_does():
    result = run(burst_circuit(True), 1.0, 0.001)
    ref = burst_reference(result.time, True)
    # the valve shuts within milliseconds: the mass sinks a fraction of a millimetre
    drop = 0.5 - ref["x"][-1]
    assert 1e-5 < drop < 1e-3
    np.testing.assert_allclose(result["x"], ref["x"], rtol=0, atol=1e-4 * drop)
    np.testing.assert_allclose(result["cyl.pressure"], ref["pressure"], rtol=0,
                               atol=1e-5 * P0)
    # the line empties, the cylinder holds the load: 0 bar and P0 across the shut valve
    assert result["line.pressure"][-1] < 1e-3 * P0
    assert result["fuse.opening"][-1] == 0.0
    # the descent stops: it sinks at the seat's leak rate G_l p / A, the pressure p
    # holding the mass less the seals' drag b v: p = P0 / (1 + b G_l / A^2)
    held = P0 / (1 + DAMPING * LEAK / AREA**2)
    assert result["cyl.pressure"][-1] == pytest.approx(held, rel=1e-5)
    sink = -result["cyl.velocity"][-1]
    assert sink == pytest.approx(LEAK * held / AREA, rel=1e-3)
    # and the fastest it ever went is far below the speed of the closing flow Q_c / A:
    # the valve shuts (within about a millisecond) before the mass can gather speed
    peak = -result["cyl.velocity"].min()
    assert peak < 0.1 * CLOSING_FLOW / AREA < 0.15  # EN 1570-1's limit
    print(f"sank {drop * 1e3:.3f} mm, peak descent {peak:.4f} m/s, then {sink:.2e} m/s")


def test_without_a_rupture_valve_the_burst_lets_the_load_fall():
    result = run(burst_circuit(False), 0.4, 0.001)
    ref = burst_reference(result.time, False)
    np.testing.assert_allclose(result["x"], ref["x"], rtol=0, atol=1e-6)
    speed = -result["cyl.velocity"][-1]
    # falling through the burst at the orifice speed v = Cd A_b sqrt(2 p / rho) / A, p
    # the pressure left holding the mass against the seals' drag, p A = m g - b v
    def excess(v):
        return CD * BURST_AREA * np.sqrt(2 * (MASS * G - DAMPING * v) / AREA / RHO) / AREA - v

    closed = brentq(excess, 0.0, MASS * G / DAMPING)
    assert speed == pytest.approx(closed, rel=1e-3)
    assert speed > 0.15  # far above EN 1570-1's limit


# -------------------------------------------- 3. pressure-compensated lowering valve
SET_FLOW = 5e-5  # m^3/s, 3 L/min


def compensated_speed(mass: float) -> float:
    """The steady descent speed (m/s): Q(p) = A v with p A = m g - b v (fixed point)."""
    k = CD * 3e-6 * np.sqrt(2 / RHO)
    speed = 0.0
    for _ in range(200):
        pressure = (mass * G - DAMPING * speed) / AREA
        speed = SET_FLOW * np.tanh(orifice_flow(pressure, k) / SET_FLOW) / AREA
    return speed


def test_a_compensated_lowering_valve_holds_the_descent_speed_whatever_the_load():
    speeds = []
    for mass in (1500.0, 3000.0):
        bg = BondGraph("compensated")
        bg.parameter("m", mass)
        bg.parameter("g", G)
        bg.instantiate("lowering", hy.lowering_valve(CD, RHO, set_flow=SET_FLOW),
                       inputs={"area": "3e-6*clip(t, 0, 1)"})
        bg.instantiate("tank", hy.tank())
        bg.instantiate("cyl", hy.cylinder(BORE, DEAD, bulk_modulus=BETA, friction=DAMPING,
                                          pressure0=mass * G / AREA, position0=0.8),
                       inputs={"position_in": "x"})
        hy.join(bg, "cap_line", supplies=["cyl.cap", "lowering.inlet"])
        bg.connect("lowering.outlet", "tank.port")
        bg.add("load", "1")
        bg.add("mass", "I", inertia="m")
        bg.add("weight", "Se", effort="-m*g")
        bg.connect("cyl.rod", "load")
        bg.connect("load", "mass")
        bg.connect("weight", "load")
        bg.integrator("x", "load.f", 0.8)
        result = run(bg, 4.0, 0.01)
        speed = -result["cyl.velocity"][-1]
        assert speed == pytest.approx(compensated_speed(mass), rel=1e-4)
        speeds.append(speed)
    # twice the load: a plain orifice would go sqrt(2) = 1.41 times as fast; compensated
    # both are within 1 % of the set flow's speed
    assert speeds[1] / speeds[0] < 1.01
    assert speeds == pytest.approx([SET_FLOW / AREA] * 2, rel=1e-2)
