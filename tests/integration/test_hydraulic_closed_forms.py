"""Hydraulic circuits end to end, against references written for the suite.

The circuit: a pump (ideal flow source) feeds a supply line with a hose compliance and a
relief valve; a check valve passes the flow to a single-acting vertical cylinder (dead
volume, bulk modulus 1.2 GPa, seal friction) that lifts a mass against gravity; a
lowering valve and a seal leak drain the cylinder line to the tank.

References do not use bondlift: the same system written by hand as four ODEs (hose and
chamber compressed volumes, the mass's momentum, the piston position) with the valve
laws re-implemented in numpy from their documented formulas, solved by
:func:`scipy.integrate.solve_ivp` (LSODA) at rtol 1e-12; and closed forms (the steady
descent speed through an orifice, the relief pressure, the check valve's leak). The
models are stiff (1.2 GPa in litre volumes): bondlift runs its default CVODES BDF
solver; the step counts are printed (``pytest -s``).
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.library import hydraulic as hy
from bondlift.units import STANDARD_GRAVITY as G

RTOL, ATOL = 1e-10, 1e-14
TIGHT = 1e-6  # asserted relative error against the hand-written ODE

# The circuit's numbers (SI): a 63 mm bore cylinder lifting 2.5 t, about 79 bar.
BETA, RHO, CD = 1.2e9, 870.0, 0.62
BORE = 0.063
AREA = np.pi * BORE**2 / 4
DEAD, HOSE = 0.1e-3, 0.3e-3  # m^3: cylinder dead volume 0.1 L, hose 0.3 L
FRICTION = 200.0  # N s/m
PUMP = 1e-4  # m^3/s: 6 L/min
RELIEF = dict(cracking=150e5, gradient=1e-10, smoothing=1e5)
CHECK = dict(area=20e-6, cracking=0.5e5, opening=2e5, leak=1e-14)
VALVE_AREA = 2e-6  # m^2: the lowering valve's opening
DP_T = 1e4  # Pa: the orifices' default transition pressure
LEAK = 1e-13  # m^3/s/Pa: the seal leak to the tank


def circuit(*, mass: float, x0: float, pump: str, valve_area: str, leak: float = LEAK,
            hose_pressure0: float | None = None, relief: float = RELIEF["cracking"],
            energy: bool = False) -> BondGraph:
    """The circuit of the module docstring; starts at rest, the load held by the chamber."""
    p0 = mass * G / AREA
    bg = BondGraph("lift_circuit")
    bg.parameter("m", mass)
    bg.parameter("g", G)
    bg.instantiate("pump", hy.pump(), inputs={"flow_in": pump})
    bg.instantiate("hose", hy.hose(HOSE, BETA, p0 if hose_pressure0 is None else
                                   hose_pressure0))
    bg.instantiate("relief", hy.relief_valve(relief, RELIEF["gradient"],
                                             RELIEF["smoothing"]))
    bg.instantiate("check", hy.check_valve(CHECK["area"], CHECK["cracking"], CHECK["opening"],
                                           CHECK["leak"], CD, RHO))
    bg.instantiate("lowering", hy.lowering_valve(CD, RHO), inputs={"area": valve_area})
    bg.instantiate("leak", hy.leakage(leak))
    bg.instantiate("tank", hy.tank())
    bg.instantiate("cyl", hy.cylinder(BORE, DEAD, bulk_modulus=BETA, friction=FRICTION,
                                      pressure0=p0, position0=x0), inputs={"position_in": "x"})
    hy.join(bg, "supply", supplied_by=["pump.outlet"],
            supplies=["hose.port", "relief.inlet", "check.inlet"])
    hy.join(bg, "cylinder_line", supplied_by=["check.outlet"],
            supplies=["cyl.cap", "lowering.inlet", "leak.inlet"])
    for drain in ("relief.outlet", "lowering.outlet", "leak.outlet"):
        bg.connect(drain, "tank.port")
    bg.add("load", "1", "the mass's velocity (m/s), up")
    bg.add("mass", "I", inertia="m")
    bg.add("weight", "Se", effort="-m*g")
    bg.connect("cyl.rod", "load")
    bg.connect("load", "mass")
    bg.connect("weight", "load")
    bg.integrator("x", "load.f", x0)
    if energy:  # energies as integrators of primitive variables of the circuit
        bg.integrator("pump_work", "supply.e*pump.source.f")
        bg.integrator("dissipated", "relief.restriction.e*relief.restriction.f"
                      " + check.restriction.e*check.restriction.f"
                      " + lowering.restriction.e*lowering.restriction.f"
                      " + leak.restriction.e*leak.restriction.f + cyl.friction*load.f^2")
        bg.integrator("compression_work", "cyl.compression_power")
        bg.integrator("volume_term", f"cyl.pressure^2*{AREA}*load.f/(2*{BETA})")
    return bg


def run(bg: BondGraph, t_end: float, dt_out: float, **kwargs):
    kwargs.setdefault("rtol", RTOL)
    kwargs.setdefault("atol", ATOL)
    result = simulate(compile_system(derive_equations(bg)), t_end, dt_out, **kwargs)
    print(f"\n{bg.name}: {result.statistics['steps']} CVODES BDF steps over {t_end} s, "
          f"{result.statistics['wall_time']:.2f} s")
    return result


# ---------------------------------------------------------- hand-written reference
def orifice_flow(dp, k, dp_t=DP_T):
    """Q = k sign(dp) sqrt(|dp|), the cubic k sqrt(dp_t) y (5 - y^2)/4 below dp_t."""
    if abs(dp) >= dp_t:
        return k * np.sign(dp) * np.sqrt(abs(dp))
    y = dp / dp_t
    return k * np.sqrt(dp_t) * y * (5 - y * y) / 4


def relief_flow(dp, cracking, gradient=RELIEF["gradient"], smoothing=RELIEF["smoothing"]):
    z = dp - cracking
    return gradient * (min(max(z, 0.0), smoothing) ** 2 / (2 * smoothing) + max(z - smoothing,
                                                                                0.0))


def check_flow(dp):
    u = min(max((dp - CHECK["cracking"]) / CHECK["opening"], 0.0), 1.0)
    k = CD * CHECK["area"] * np.sqrt(2 / RHO)
    return u * u * (3 - 2 * u) * orifice_flow(dp, k) + CHECK["leak"] * dp


def reference(t_eval, *, mass, x0, pump, valve_area, leak=LEAK, hose_pressure0=None,
              relief=RELIEF["cracking"]):
    """solve_ivp of the circuit: states q_hose, q_chamber (m^3), momentum (N s), x (m)."""
    p0 = mass * G / AREA
    ph0 = p0 if hose_pressure0 is None else hose_pressure0
    k_valve = CD * np.sqrt(2 / RHO)

    def rhs(t, y):
        q_h, q_c, momentum, x = y
        v = momentum / mass
        volume = DEAD + AREA * x
        p_h, p_c = BETA * q_h / HOSE, BETA * q_c / volume
        q_check = check_flow(p_h - p_c)
        q_out = leak * p_c + orifice_flow(p_c, k_valve * valve_area(t))
        swept = AREA * v
        return [pump(t) - relief_flow(p_h, relief) - q_check,
                q_check - q_out - swept + q_c / volume * swept,
                AREA * p_c - FRICTION * v - mass * G,
                v]

    y0 = [ph0 * HOSE / BETA, p0 * (DEAD + AREA * x0) / BETA, 0.0, x0]
    solution = solve_ivp(rhs, (t_eval[0], t_eval[-1]), y0, method="LSODA", t_eval=t_eval,
                         rtol=1e-12, atol=[1e-18, 1e-18, 1e-10, 1e-13], first_step=1e-7)
    assert solution.success
    q_h, q_c, momentum, x = solution.y
    return dict(hose_pressure=BETA * q_h / HOSE, pressure=BETA * q_c / (DEAD + AREA * x),
                velocity=momentum / mass, x=x)


def report_agreement(result, ref, travel):
    """Print the largest differences from the reference, relative to their scales."""
    x = np.max(np.abs(result["x"] - ref["x"])) / travel
    p = np.max(np.abs(result["cyl.pressure"] - ref["pressure"])) / P0
    print(f"largest difference from the ODE: position {x:.1e} of the travel, "
          f"pressure {p:.1e} of the holding pressure")


MASS = 2500.0
P0 = MASS * G / AREA  # 78.6 bar


# ------------------------------------------------------------- 1. pump-driven raise
def test_pump_driven_raise_matches_hand_written_ode():
    result = run(circuit(mass=MASS, x0=0.3, pump=str(PUMP), valve_area="0"), 3.0, 0.005)
    ref = reference(result.time, mass=MASS, x0=0.3, pump=lambda t: PUMP,
                    valve_area=lambda t: 0.0)
    travel = ref["x"][-1] - ref["x"][0]  # about 0.09 m
    assert travel > 0.08
    report_agreement(result, ref, travel)
    # position to 1e-6 of the travel, pressures to 1e-6 of the holding pressure
    np.testing.assert_allclose(result["x"], ref["x"], rtol=0, atol=TIGHT * travel)
    np.testing.assert_allclose(result["cyl.pressure"], ref["pressure"], rtol=0,
                               atol=TIGHT * P0)
    np.testing.assert_allclose(result["hose.pressure"], ref["hose_pressure"], rtol=0,
                               atol=TIGHT * P0)
    # the mean speed is the pump flow less the leak, over the area
    speed = (result["x"][-1] - result["x"][200]) / (result.time[-1] - result.time[200])
    assert speed == pytest.approx((PUMP - LEAK * P0) / AREA, rel=2e-2)


# ------------------------------------------------------- 2. orifice-controlled descent
OPEN_TIME = 2.0  # s: the lowering valve opens linearly over 2 s


def descent(t_end: float, dt_out: float):
    bg = circuit(mass=MASS, x0=0.8, pump="0", leak=0.0,
                 valve_area=f"{VALVE_AREA}*clip(t/{OPEN_TIME}, 0, 1)")
    return run(bg, t_end, dt_out)


def test_orifice_controlled_descent_matches_hand_written_ode():
    result = descent(4.0, 0.005)
    ref = reference(result.time, mass=MASS, x0=0.8, pump=lambda t: 0.0, leak=0.0,
                    valve_area=lambda t: VALVE_AREA * min(max(t / OPEN_TIME, 0.0), 1.0))
    travel = ref["x"][0] - ref["x"][-1]
    assert travel > 0.1
    report_agreement(result, ref, travel)
    np.testing.assert_allclose(result["x"], ref["x"], rtol=0, atol=TIGHT * travel)
    np.testing.assert_allclose(result["cyl.pressure"], ref["pressure"], rtol=0,
                               atol=TIGHT * P0)


def test_descent_speed_is_the_steady_orifice_closed_form():
    result = descent(12.0, 0.01)
    closed_form = CD * VALVE_AREA * np.sqrt(2 * P0 / RHO) / AREA  # 0.0535 m/s
    settled = result.time >= 10.0
    speed = -result["cyl.velocity"][settled]
    # within 0.1 % once settled, sample by sample (measured: ~2e-4, the friction's share
    # b v / (m g) of the pressure, halved by the square root)
    np.testing.assert_allclose(speed, closed_form, rtol=1e-3)
    print(f"descent speed {speed.mean():.6f} m/s, closed form {closed_form:.6f} m/s, "
          f"relative {abs(speed.mean() / closed_form - 1):.2e}")


# ------------------------------------------------------------- 3. energy balance
def test_hydraulic_energy_balance():
    x0 = 0.3
    result = run(circuit(mass=MASS, x0=x0, pump=str(PUMP), valve_area="0", energy=True),
                 3.0, 0.01)
    pump_work = result["pump_work"][-1]
    potential = MASS * G * (result["x"][-1] - x0)
    kinetic = 0.5 * MASS * result["load.f"][-1] ** 2
    dissipated = result["dissipated"][-1]
    hose_stored = result["hose.stored_energy"][-1] - result["hose.stored_energy"][0]
    chamber_compression = result["compression_work"][-1]
    total = potential + kinetic + dissipated + hose_stored + chamber_compression
    print(f"pump {pump_work:.3f} J = potential {potential:.3f} + kinetic {kinetic:.4f} + "
          f"dissipated {dissipated:.3f} + stored (hose {hose_stored:.4f}, chamber "
          f"{chamber_compression:.4f}) J; balance {total / pump_work - 1:.2e}")
    assert dissipated > 1e-3 * pump_work  # the losses are in the balance, not negligible
    assert total == pytest.approx(pump_work, rel=1e-3)
    assert total == pytest.approx(pump_work, rel=1e-7)  # measured: ~1e-10
    # the compression work is the change of p^2 V/(2 beta) less the documented volume term
    chamber_state = result["cyl.stored_energy"][-1] - result["cyl.stored_energy"][0]
    assert chamber_compression == pytest.approx(chamber_state - result["volume_term"][-1],
                                                rel=1e-6)


# ------------------------------------------------------------------ 4. relief valve
def test_relief_valve_holds_relief_pressure_plus_gradient_term():
    heavy = 5000.0  # 157 bar to hold: more than the relief's 120 bar can lift
    relief = 120e5
    result = run(circuit(mass=heavy, x0=0.3, pump=str(PUMP), valve_area="0", leak=0.0,
                         hose_pressure0=0.0, relief=relief), 0.5, 0.001)
    # all the pump flow (plus the check valve's reverse leak) passes the relief valve:
    # p = p_c + s/2 + Q/G
    through = PUMP - result["check.flow"][-1]
    expected = relief + RELIEF["smoothing"] / 2 + through / RELIEF["gradient"]
    assert result["supply.e"][-1] == pytest.approx(expected, rel=1e-6)
    assert result["relief.flow"][-1] == pytest.approx(through, rel=1e-6)
    # 130.5 bar: the gradient term 10 bar, above the cracking pressure
    assert expected == pytest.approx(relief + 0.5e5 + 10e5, rel=1e-3)
    # the check valve stays shut and the load does not rise
    assert np.all(result["check.opening"] == 0.0)
    assert np.all(result["x"] <= 0.3 + 1e-9)


# -------------------------------------------------------------------- 5. orifice law
def test_orifice_regularisation_changes_nothing_above_one_bar():
    bg = BondGraph("orifice_sweep")
    bg.add("drop", "MSe", effort="t")  # the pressure drop sweeps with time: dp = t Pa
    bg.instantiate("orifice", hy.orifice(VALVE_AREA, CD, RHO, transition_pressure="1 bar"))
    bg.instantiate("tank", hy.tank())
    bg.connect("drop", "orifice.inlet")
    bg.connect("orifice.outlet", "tank.port")
    bg.integrator("clock", 1.0)
    drops = np.unique(np.concatenate([np.linspace(0.0, 2e5, 401), np.geomspace(1e5, 4e7, 400)]))
    result = simulate(compile_system(derive_equations(bg)), drops[-1], t_eval=drops)
    flow = result["orifice.flow"]
    turbulent = CD * VALVE_AREA * np.sqrt(2 * drops / RHO)
    above = drops >= 1e5
    relative = np.abs(flow[above] / turbulent[above] - 1)
    print(f"largest relative difference at dp >= 1 bar: {relative.max():.1e}")
    assert relative.max() < 1e-12
    # below: the cubic, smaller than the square root's flow and with a finite slope at 0
    below = (drops > 0) & (drops < 1e5)
    assert np.all(flow[below] < turbulent[below])
    slope = flow[1] / drops[1]
    assert slope == pytest.approx(5 * CD * VALVE_AREA * np.sqrt(2 / RHO) / (4 * np.sqrt(1e5)),
                                  rel=1e-4)


# ---------------------------------------------------------- 6. the check valve holds
def test_check_valve_holds_the_load_within_its_leak():
    bg = BondGraph("held")
    bg.parameter("m", MASS)
    bg.parameter("g", G)
    bg.instantiate("check", hy.check_valve(CHECK["area"], CHECK["cracking"], CHECK["opening"],
                                           CHECK["leak"], CD, RHO))
    bg.instantiate("tank", hy.tank())
    bg.instantiate("cyl", hy.cylinder(BORE, DEAD, bulk_modulus=BETA, friction=FRICTION,
                                      pressure0=P0, position0=0.5, driven_position=False))
    bg.connect("tank.port", "check.inlet")  # the supply burst: the check valve sees 0 bar
    bg.connect("check.outlet", "cyl.cap")
    bg.add("load", "1")
    bg.add("mass", "I", inertia="m")
    bg.add("weight", "Se", effort="-m*g")
    bg.connect("cyl.rod", "load")
    bg.connect("load", "mass")
    bg.connect("weight", "load")
    result = run(bg, 10.0, 0.01)
    # the reverse flow is exactly the documented leak G_l dp, nothing more
    np.testing.assert_allclose(result["check.flow"], CHECK["leak"] * result["check.pressure_drop"],
                               rtol=1e-12, atol=0)
    assert np.all(result["check.flow"] <= 0)
    # and the load sinks at the leak's rate G_l p / A (2.5e-7 m in 10 s)
    sunk = 0.5 - result["cyl.position"][-1]
    assert sunk == pytest.approx(CHECK["leak"] * P0 * 10.0 / AREA, rel=1e-3)
