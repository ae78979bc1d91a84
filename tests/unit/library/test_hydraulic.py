"""Hydraulic components, one at a time, against their documented laws and closed forms.

Each law is sampled through the whole pipeline (derive, compile, simulate): a pressure
drop that sweeps with time (``dp = t`` Pa) or a flow source drives the component, and the
recorded signals are compared with the formula of the docstring written here in numpy.
Solver tolerances rtol=1e-10, atol=1e-14; each assertion states its tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, parse_netlist, simulate
from bondlift.errors import ModelError
from bondlift.library import hydraulic as hy
from bondlift.library.registry import COMPONENTS

RTOL, ATOL = 1e-10, 1e-14
BETA, RHO, CD = 1.2e9, 870.0, 0.62


def run(bg: BondGraph, t_end: float, dt_out: float | None = None, **kwargs):
    kwargs.setdefault("rtol", RTOL)
    kwargs.setdefault("atol", ATOL)
    return simulate(compile_system(derive_equations(bg)), t_end, dt_out, **kwargs)


def swept(component: BondGraph, drops: np.ndarray, *, sign: float = 1.0):
    """The component between an effort source ``dp = sign*t`` and the tank, at ``t = drops``."""
    bg = BondGraph("sweep")
    bg.add("drop", "MSe", effort=f"{sign}*t")
    bg.instantiate("part", component)
    bg.instantiate("tank", hy.tank())
    bg.connect("drop", "part.inlet")
    bg.connect("part.outlet", "tank.port")
    bg.integrator("clock", 1.0)
    return run(bg, float(drops[-1]), t_eval=drops)


def orifice_reference(dp, k, dp_t):
    dp = np.asarray(dp, float)
    y = np.clip(dp / dp_t, -1, 1)
    return np.where(np.abs(dp) >= dp_t, k * np.sign(dp) * np.sqrt(np.abs(dp)),
                    k * np.sqrt(dp_t) * y * (5 - y**2) / 4)


# ------------------------------------------------------------------- restrictions
@pytest.mark.parametrize("sign", [1.0, -1.0])
def test_orifice_follows_its_documented_law_both_ways(sign):
    drops = np.linspace(0.0, 3e5, 601)
    result = swept(hy.orifice("2 mm^2", CD, RHO, "0.1 bar"), drops, sign=sign)
    k = CD * 2e-6 * np.sqrt(2 / RHO)
    expected = orifice_reference(sign * drops, k, 1e4)
    # the documented law to 1e-12 of its largest value; odd in dp
    np.testing.assert_allclose(result["part.flow"], expected, rtol=0,
                               atol=1e-12 * np.abs(expected).max())
    np.testing.assert_allclose(result["part.pressure_drop"], sign * drops, rtol=1e-15)
    assert np.all(result["part.power"] >= 0)


def test_orifice_regularisation_is_c1_at_the_transition():
    k, dp_t = 1.0, 1e4
    h = 1e-3  # Pa
    below = orifice_reference([dp_t - h, dp_t], k, dp_t)
    above = orifice_reference([dp_t, dp_t + h], k, dp_t)
    slope_below, slope_above = np.diff(below)[0] / h, np.diff(above)[0] / h
    # the value and slope (1/(2 sqrt(dp_t))) agree on both sides, to the finite difference
    assert slope_below == pytest.approx(slope_above, rel=1e-6)
    assert slope_above == pytest.approx(k / (2 * np.sqrt(dp_t)), rel=1e-6)


def test_lowering_valve_area_is_an_input_and_zero_closes_it():
    valve = hy.lowering_valve(CD, RHO)
    bg = BondGraph("valve")
    bg.add("drop", "Se", effort=50e5)
    bg.instantiate("valve", valve, inputs={"area": "3e-6*clip(t - 1, 0, 1)"})
    bg.instantiate("tank", hy.tank())
    bg.connect("drop", "valve.inlet")
    bg.connect("valve.outlet", "tank.port")
    bg.integrator("clock", 1.0)
    result = run(bg, 3.0, 0.5)
    assert np.all(result["valve.flow"][result.time <= 1.0] == 0.0)
    open_flow = CD * 3e-6 * np.sqrt(2 * 50e5 / RHO)
    assert result["valve.flow"][-1] == pytest.approx(open_flow, rel=1e-12)
    assert result["valve.flow"][result.time == 1.5][0] == pytest.approx(open_flow / 2,
                                                                          rel=1e-12)


def test_relief_valve_is_shut_below_cracking_and_linear_above():
    pc, gradient, s = 100e5, 1e-10, 1e5
    drops = np.concatenate([np.linspace(0, pc, 11), np.linspace(pc + 1e3, pc + 20e5, 400)])
    result = swept(hy.relief_valve("100 bar", gradient, "1 bar"), drops)
    z = drops - pc
    expected = gradient * (np.clip(z, 0, s) ** 2 / (2 * s) + np.maximum(z - s, 0))
    np.testing.assert_allclose(result["part.flow"], expected, rtol=1e-12, atol=1e-20)
    assert np.all(result["part.flow"][drops <= pc] == 0.0)
    # above cracking + s the flow is linear: dp = p_c + s/2 + Q/G
    linear = drops >= pc + s
    np.testing.assert_allclose(drops[linear],
                               pc + s / 2 + result["part.flow"][linear] / gradient, rtol=1e-12)
    # reverse pressure: nothing flows
    reverse = swept(hy.relief_valve("100 bar"), np.linspace(0, 200e5, 5), sign=-1.0)
    assert np.all(reverse["part.flow"] == 0.0)


def test_check_valve_passes_forward_and_leaks_backward():
    area, pc, po, leak = 10e-6, 0.5e5, 2e5, 1e-14
    valve = hy.check_valve(area, pc, po, leak, CD, RHO)
    drops = np.linspace(0, 10e5, 501)
    forward = swept(valve, drops)
    u = np.clip((drops - pc) / po, 0, 1)
    expected = u**2 * (3 - 2 * u) * orifice_reference(drops, CD * area * np.sqrt(2 / RHO),
                                                       1e4) + leak * drops
    np.testing.assert_allclose(forward["part.flow"], expected, rtol=1e-12, atol=1e-22)
    assert np.all(np.diff(forward["part.flow"]) >= 0)  # monotonic in dp
    assert forward["part.opening"][-1] == 1.0
    reverse = swept(hy.check_valve(area, pc, po, leak, CD, RHO), drops, sign=-1.0)
    # reverse: exactly the documented leak
    np.testing.assert_allclose(reverse["part.flow"], -leak * drops, rtol=1e-12, atol=0)
    assert np.all(reverse["part.opening"] == 0.0)


def test_flow_control_valve_limits_the_flow_to_its_set_value():
    drops = np.linspace(0, 100e5, 201)
    result = swept(hy.flow_control_valve("10 L/min", "5 bar"), drops)
    set_flow = 10e-3 / 60
    np.testing.assert_allclose(result["part.flow"], set_flow * np.tanh(drops / 5e5),
                               rtol=1e-12, atol=1e-20)
    assert np.all(result["part.flow"] <= set_flow * (1 + 1e-15))
    # within 1 % of the set flow above 2.65 dp_r, whatever the pressure
    assert np.all(result["part.flow"][drops > 2.65 * 5e5] > 0.99 * set_flow)


def test_compensated_lowering_valve_saturates_the_orifice_flow_at_its_set_value():
    drops = np.linspace(0, 200e5, 401)
    valve = hy.lowering_valve(CD, RHO, set_flow="3 L/min")
    bg = BondGraph("sweep")
    bg.add("drop", "MSe", effort="t")
    bg.instantiate("part", valve, inputs={"area": 2e-6})
    bg.instantiate("tank", hy.tank())
    bg.connect("drop", "part.inlet")
    bg.connect("part.outlet", "tank.port")
    bg.integrator("clock", 1.0)
    result = run(bg, float(drops[-1]), t_eval=drops)
    set_flow = 3e-3 / 60
    plain = orifice_reference(drops, CD * 2e-6 * np.sqrt(2 / RHO), 1e4)
    expected = set_flow * np.tanh(plain / set_flow)
    np.testing.assert_allclose(result["part.flow"], expected, rtol=1e-12, atol=1e-20)
    assert np.all(result["part.flow"] <= np.minimum(plain, set_flow) * (1 + 1e-12))
    # the orifice's own flow while well below the set flow, the set flow far above it
    small = plain < set_flow / 4
    assert np.all(result["part.flow"][small] >= 0.99 * plain[small])
    assert np.all(result["part.flow"][plain > 2.65 * set_flow] > 0.99 * set_flow)


def test_rupture_valve_passes_in_and_shuts_on_excessive_outflow():
    closing_flow, area, band, leak = 12e-3 / 60, 20e-6, 0.2, 1e-14
    k = CD * area * np.sqrt(2 / RHO)
    closing = RHO / 2 * (closing_flow / (CD * area)) ** 2  # dp_c, 1.04 bar here
    drops = np.linspace(0, 3 * closing, 601)
    # into the cylinder (dp > 0): an open orifice plus the leak, any flow
    inflow = swept(hy.rupture_valve(closing_flow, area, band, leak, CD, RHO), drops)
    np.testing.assert_allclose(inflow["part.flow"],
                               orifice_reference(drops, k, 1e4) + leak * drops,
                               rtol=1e-12, atol=1e-22)
    # out of it (dp < 0): open up to dp_c, where the outflow is the closing flow, then
    # shutting over band dp_c to the leak alone
    out = swept(hy.rupture_valve(closing_flow, area, band, leak, CD, RHO), drops, sign=-1.0)
    u = np.clip((drops - closing) / (band * closing), 0, 1)
    expected = -(1 - u**2 * (3 - 2 * u)) * orifice_reference(drops, k, 1e4) - leak * drops
    np.testing.assert_allclose(out["part.flow"], expected, rtol=1e-12, atol=1e-22)
    at_closing = np.argmin(np.abs(drops - closing))
    assert -out["part.flow"][at_closing] == pytest.approx(closing_flow, rel=1e-2)
    shut = drops >= (1 + band) * closing
    np.testing.assert_allclose(out["part.flow"][shut], -leak * drops[shut], rtol=1e-12)
    assert np.all(out["part.opening"][shut] == 0.0)
    assert out["part.closing_pressure"][0] == pytest.approx(closing, rel=1e-12)
    assert np.all(out["part.power"] >= 0)


def test_leakage_is_linear():
    drops = np.linspace(0, 100e5, 11)
    result = swept(hy.leakage("1e-13 m^3/s/Pa"), drops)
    np.testing.assert_allclose(result["part.flow"], 1e-13 * drops, rtol=1e-14, atol=0)


# ---------------------------------------------------------------- compliance, pumps
def test_hose_pressure_rises_at_beta_q_over_v_under_a_constant_flow():
    bg = BondGraph("filling")
    bg.instantiate("pump", hy.pump(flow="6 L/min"))
    bg.instantiate("hose", hy.hose("0.3 L", BETA, "10 bar"))
    bg.instantiate("gauge", hy.pressure_sensor())
    hy.join(bg, "line", supplied_by=["pump.outlet"], supplies=["hose.port", "gauge.port"])
    result = run(bg, 0.01, 0.001)
    expected = 10e5 + BETA * 1e-4 * result.time / 0.3e-3
    np.testing.assert_allclose(result["hose.pressure"], expected, rtol=1e-10)
    np.testing.assert_allclose(result["gauge.pressure"], result["hose.pressure"], rtol=1e-14)
    np.testing.assert_allclose(result["pump.pressure"], result["line.e"], rtol=1e-14)
    np.testing.assert_allclose(result["pump.power"], result["line.e"] * 1e-4, rtol=1e-14)
    # the stored energy p^2 V / (2 beta) grows by the pump work
    work = np.trapezoid(result["pump.power"], result.time)
    stored = result["hose.stored_energy"][-1] - result["hose.stored_energy"][0]
    assert stored == pytest.approx(work, rel=1e-6)


def test_displacement_pump_delivers_d_omega_less_its_leak():
    displacement, leak = 8e-6, 2e-12  # 8 cm^3/rev; 2e-12 m^3/s/Pa
    bg = BondGraph("driven_pump")
    bg.add("motor", "Sf", flow=150.0)  # rad/s
    bg.instantiate("pump", hy.displacement_pump("8 cm^3/rev", leak))
    bg.instantiate("hose", hy.hose("0.3 L", BETA))
    bg.instantiate("orifice", hy.orifice("3 mm^2", CD, RHO))
    bg.instantiate("meter", hy.flow_sensor())
    bg.instantiate("tank", hy.tank())
    bg.connect("motor", "pump.shaft")
    hy.join(bg, "line", supplied_by=["pump.outlet"], supplies=["hose.port", "meter.inlet"])
    bg.connect("meter.outlet", "orifice.inlet")
    bg.connect("orifice.outlet", "tank.port")
    result = run(bg, 0.5, 0.01)
    p = result["pump.pressure"][-1]
    displaced = displacement * 150.0 / (2 * np.pi)
    assert result["pump.displacement_flow"][-1] == pytest.approx(displaced, rel=1e-14)
    assert result["pump.flow"][-1] == pytest.approx(displaced - leak * p, rel=1e-12)
    assert result["pump.torque"][-1] == pytest.approx(displacement * p / (2 * np.pi), rel=1e-12)
    # settled: the orifice passes the delivery, which the meter reads
    assert result["meter.flow"][-1] == pytest.approx(result["pump.flow"][-1], rel=1e-6)
    assert result["orifice.flow"][-1] == pytest.approx(CD * 3e-6 * np.sqrt(2 * p / RHO),
                                                       rel=1e-6)
    assert result["pump.volumetric_efficiency"][-1] == pytest.approx(
        1 - leak * p / displaced, rel=1e-12)
    # shaft power = hydraulic power + leak loss
    shaft = result["pump.torque"][-1] * 150.0
    assert shaft == pytest.approx(result["pump.power"][-1] + leak * p**2, rel=1e-12)


# ----------------------------------------------------------------------- cylinders
def test_piston_is_a_lossless_transformer():
    bg = BondGraph("press")
    bg.instantiate("pump", hy.pump(flow=1e-4))
    bg.instantiate("hose", hy.hose("0.1 L", BETA))
    bg.instantiate("chamber", hy.cylinder_chamber("20 cm^2", "0.05 L", BETA),
                   inputs={"position": "x"})
    bg.instantiate("face", hy.piston("20 cm^2"))
    bg.instantiate("orifice", hy.orifice("5 mm^2"))
    hy.join(bg, "line", supplied_by=["pump.outlet"], supplies=["hose.port", "orifice.inlet"])
    bg.connect("orifice.outlet", "chamber.port")
    bg.connect("chamber.piston", "face.fluid")
    bg.add("load", "1")
    bg.add("mass", "I", inertia=50.0)
    bg.add("spring", "C", stiffness=1e5)
    bg.connect("face.rod", "load")
    bg.connect("load", "mass")
    bg.connect("load", "spring")
    bg.integrator("x", "load.f", 0.0)
    result = run(bg, 0.3, 0.001)
    area = 20e-4
    np.testing.assert_allclose(result["face.force"], area * result["face.pressure"], rtol=1e-13)
    np.testing.assert_allclose(result["face.flow"], area * result["face.velocity"], rtol=1e-12,
                               atol=1e-18)
    np.testing.assert_allclose(result["chamber.volume"], 0.05e-3 + area * result["x"],
                               rtol=1e-14)
    # the chamber's law p = beta q / V(x), and its compressed volume grows with the net
    # inflow and the dilation (q/V) dV/dt
    np.testing.assert_allclose(result["chamber.pressure"],
                               BETA * result["chamber.compressed_volume"]
                               / result["chamber.volume"], rtol=1e-13)
    net = result["chamber.flow"] - result["face.flow"]
    dilation = result["chamber.compressed_volume"] / result["chamber.volume"] * result["face.flow"]
    np.testing.assert_allclose(result["chamber.compliance.f"], net + dilation, rtol=1e-12,
                               atol=1e-12 * np.abs(net).max())


def test_chamber_obeys_the_standard_hydraulic_equation():
    # dp/dt = beta/V (Q - A v), by finite differences on a fine grid
    bg = BondGraph("chamber")
    bg.instantiate("pump", hy.pump(flow=1e-4))
    bg.instantiate("chamber", hy.cylinder_chamber("20 cm^2", "0.05 L", BETA),
                   inputs={"position": "x"})
    bg.instantiate("face", hy.piston("20 cm^2"))
    bg.connect("pump.outlet", "chamber.port")
    bg.connect("chamber.piston", "face.fluid")
    bg.add("load", "1")
    bg.add("mass", "I", inertia=50.0)
    bg.add("spring", "C", stiffness=1e6)
    bg.connect("face.rod", "load")
    bg.connect("load", "mass")
    bg.connect("load", "spring")
    bg.integrator("x", "load.f", 0.0)
    result = run(bg, 0.02, 1e-6)
    p, t = result["chamber.pressure"], result.time
    rate = np.gradient(p, t)
    expected = BETA / result["chamber.volume"] * (result["chamber.flow"] - result["face.flow"])
    inner = slice(5, -5)
    assert np.max(np.abs(rate[inner] - expected[inner])) < 1e-4 * np.max(np.abs(expected))


def test_double_acting_cylinder_balances_both_chambers_at_rest():
    bore, rod, stroke = 0.063, 0.035, 0.85
    cap, annulus = np.pi * bore**2 / 4, np.pi * (bore**2 - rod**2) / 4
    p_cap, p_rod = 100e5, 50e5
    force = cap * p_cap - annulus * p_rod  # the load it holds
    bg = BondGraph("held")
    bg.instantiate("cyl", hy.cylinder(bore, "0.1 L", rod=rod, stroke=stroke, acting="double",
                                      friction=500.0, pressure0=p_cap, rod_pressure0=p_rod,
                                      position0=0.4, driven_position=False))
    bg.instantiate("gauge_a", hy.pressure_sensor())  # gauges take no flow: both ports shut
    bg.instantiate("gauge_b", hy.pressure_sensor())
    hy.join(bg, "a", supplies=["cyl.cap", "gauge_a.port"])
    hy.join(bg, "b", supplies=["cyl.annulus", "gauge_b.port"])
    bg.add("load", "1")
    bg.add("mass", "I", inertia=100.0)
    bg.add("weight", "Se", effort=-force)
    bg.connect("cyl.rod", "load")
    bg.connect("load", "mass")
    bg.connect("weight", "load")
    result = run(bg, 0.2, 0.01)
    # in equilibrium at rest: nothing moves, the pressures hold
    assert np.max(np.abs(result["cyl.velocity"])) < 1e-12
    np.testing.assert_allclose(result["gauge_a.pressure"], p_cap, rtol=1e-12)
    np.testing.assert_allclose(result["gauge_b.pressure"], p_rod, rtol=1e-12)
    np.testing.assert_allclose(result["cyl.rod_pressure"], p_rod, rtol=1e-12)
    np.testing.assert_allclose(result["cyl.hydraulic_force"], force, rtol=1e-12)
    np.testing.assert_allclose(result["cyl.rod_chamber.volume"],
                               0.1e-3 + annulus * (stroke - 0.4), rtol=1e-14)


def test_double_acting_cylinder_extends_under_cap_flow_and_returns_annulus_flow():
    bore, rod = 0.05, 0.03
    cap, annulus = np.pi * bore**2 / 4, np.pi * (bore**2 - rod**2) / 4
    bg = BondGraph("extend")
    bg.instantiate("pump", hy.pump(flow=1e-4))
    bg.instantiate("cyl", hy.cylinder(bore, "0.05 L", rod=rod, stroke=0.5, acting="double",
                                      friction=2000.0, driven_position=False))
    bg.instantiate("back", hy.orifice("10 mm^2"))
    bg.instantiate("tank", hy.tank())
    bg.connect("pump.outlet", "cyl.cap")  # a supplier's port straight into a consumer's
    hy.join(bg, "return_line", supplies=["cyl.annulus", "back.inlet"])
    bg.connect("back.outlet", "tank.port")
    bg.add("load", "1")
    bg.add("mass", "I", inertia=20.0)
    bg.connect("cyl.rod", "load")
    bg.connect("load", "mass")
    result = run(bg, 1.0, 0.01)
    v = result["cyl.velocity"][-1]
    # settled: the cap flow sets the speed, the annulus returns A_r v through the orifice
    assert v == pytest.approx(1e-4 / cap, rel=1e-6)
    assert -result["cyl.rod_flow"][-1] == pytest.approx(annulus * v, rel=1e-6)
    assert result["back.flow"][-1] == pytest.approx(annulus * v, rel=1e-6)
    # the rod-side back pressure is the orifice's, the cap side adds friction and back force
    p_rod = result["cyl.rod_pressure"][-1]
    assert result["back.flow"][-1] == pytest.approx(CD * 10e-6 * np.sqrt(2 * p_rod / RHO),
                                                    rel=1e-9)
    assert result["cyl.pressure"][-1] * cap == pytest.approx(p_rod * annulus + 2000.0 * v,
                                                             rel=1e-6)


def test_cylinder_energy_signals_and_force():
    cyl = hy.cylinder(0.063, "0.1 L", friction=200.0, pressure0=50e5, position0=0.2)
    assert set(cyl.ports) == {"cap", "rod"}
    assert "position_in" in cyl.inputs
    double = hy.cylinder(0.063, "0.1 L", rod="35 mm", stroke="0.85 m", acting="double")
    assert set(double.ports) == {"cap", "annulus", "rod"}
    assert double.parameters["rod_diameter"] == pytest.approx(0.035)


# --------------------------------------------------------------------- errors
@pytest.mark.parametrize(("build", "where", "words"), [
    (lambda: hy.orifice("2 mm^2", transition_pressure="2 bar"), "Orifice: transition_pressure",
     "at most 1 bar"),
    (lambda: hy.orifice(0.0), "Orifice: area", "positive"),
    (lambda: hy.orifice(1e-6, discharge_coefficient=1.2), "Orifice: discharge_coefficient",
     "0 < Cd <= 1"),
    (lambda: hy.cylinder(0.05, 1e-4, rod=0.06), "Cylinder: rod", "thinner than the bore"),
    (lambda: hy.cylinder(0.05, 1e-4, acting="double", rod=0.03), "Cylinder: acting",
     "stroke"),
    (lambda: hy.cylinder(0.05, 1e-4, acting="triple"), "Cylinder: acting", "'single'"),
    (lambda: hy.piston(1e-3, side="left"), "Piston: side", "'cap' or 'rod'"),
    (lambda: hy.relief_valve("-5 bar"), "ReliefValve: cracking_pressure", "positive"),
    (lambda: hy.hose("0 L"), "Hose: volume", "positive"),
])
def test_bad_arguments_name_the_parameter_and_the_fix(build, where, words):
    with pytest.raises(ModelError) as error:
        build()
    assert error.value.where == where
    assert words in error.value.message


def test_a_relief_valve_fed_straight_by_a_pump_says_to_add_a_compliance():
    bg = BondGraph("no_hose")
    bg.instantiate("pump", hy.pump(flow=1e-4))
    bg.instantiate("relief", hy.relief_valve("100 bar"))
    bg.instantiate("tank", hy.tank())
    bg.connect("pump.outlet", "relief.inlet")
    bg.connect("relief.outlet", "tank.port")
    with pytest.raises(ModelError, match="resistance causality"):
        derive_equations(bg)


# ----------------------------------------------------------------------- netlist
NETLIST = """
bondgraph: tank_fill
elements:
  pump:   {type: Pump, flow: "6 L/min"}
  hose:   {type: Hose, volume: "0.3 L", bulk_modulus: "1.2 GPa"}
  relief: {type: ReliefValve, cracking_pressure: "20 bar"}
  tank:   {type: Tank}
  supply: {type: "0"}
bonds: [[pump.outlet, supply], [supply, hose.port], [supply, relief.inlet],
        [relief.outlet, tank.port]]
outputs: [hose.pressure, relief.flow]
simulate: {t_end: 0.2, dt_out: 0.01}
"""


def test_components_are_in_the_netlist_registry():
    for name in ("Cylinder", "CylinderChamber", "Piston", "Orifice", "LoweringValve",
                 "ReliefValve", "CheckValve", "FlowControlValve", "RuptureValve", "Hose",
                 "Leakage", "Pump", "DisplacementPump", "Tank", "PressureSensor",
                 "FlowSensor"):
        assert name in COMPONENTS
    netlist = parse_netlist(NETLIST, COMPONENTS)
    result = run(netlist.graph, 0.2, 0.01)
    # the relief valve takes the whole pump flow at 20 bar + s/2 + Q/G = 30.5 bar
    assert result["relief.flow"][-1] == pytest.approx(1e-4, rel=1e-6)
    assert result["hose.pressure"][-1] == pytest.approx(20e5 + 0.5e5 + 10e5, rel=1e-6)
