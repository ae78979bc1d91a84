"""Netlist files: parse, save, reload; the model and its simulation must survive unchanged.

"Identical" simulation results are asserted bit for bit for a model saved and
reloaded (the same description compiles to the same functions). A model written
with ``components:`` and the same model written flat by hand are compared to
1e-12 relative (the same equations, possibly assembled in another order).
"""

from __future__ import annotations

from importlib.resources import files

import numpy as np
import sympy as sp

from bondlift import (
    BondGraph,
    StopEvent,
    compile_system,
    derive_equations,
    load_netlist,
    parse_netlist,
    save_netlist,
    simulate,
)
from bondlift.io.netlist import SimulationOptions

MSD_PATH = files("bondlift.examples") / "msd.yaml"


def run_netlist(netlist, **overrides):
    """Simulate a parsed netlist with its own ``simulate:`` options (or overrides)."""
    options = netlist.simulation
    settings = dict(method=options.method, rtol=options.rtol, atol=options.atol,
                    events=[StopEvent(*event) for event in options.stop_when])
    settings.update(overrides)
    model = compile_system(derive_equations(netlist.graph))
    return simulate(model, options.t_end, options.dt_out, **settings)


def assert_same_description(first: BondGraph, second: BondGraph) -> None:
    """Elements, bonds, parameters, signals, integrators and initial values are equal."""
    a, b = first.flatten(), second.flatten()
    assert a.name == b.name
    assert a.parameters == b.parameters
    assert list(a.elements) == list(b.elements)
    for name, element in a.elements.items():
        other = b.elements[name]
        assert other.kind == element.kind, name
        assert other.description == element.description, name
        assert list(other.laws) == list(element.laws), name
        for key, law in element.laws.items():
            assert other.laws[key] == law, (name, key, law, other.laws[key])
    assert a.bonds == b.bonds
    assert a.signals == b.signals
    assert a.integrators == b.integrators
    assert list(a.initial) == list(b.initial)
    for name, value in a.initial.items():
        assert b.initial[name] == value, (name, value, b.initial[name])


def assert_identical_results(first, second, names) -> None:
    assert first.status == second.status
    np.testing.assert_array_equal(first.time, second.time)
    np.testing.assert_array_equal(first.states, second.states)
    for name in names:
        np.testing.assert_array_equal(first[name], second[name], err_msg=name)


# ------------------------------------------------------------------------- msd.yaml
def test_packaged_msd_example_parses():
    netlist = load_netlist(MSD_PATH)
    graph = netlist.graph
    assert graph.name == "msd"
    # units are converted to SI floats: "50 N/m" -> 50.0, "1.5 N*s/m" -> 1.5
    assert graph.parameters == {"m": 2.0, "k": 50.0, "c": 1.5}
    assert {n: e.kind.value for n, e in graph.elements.items()} == {
        "force": "Se", "j": "1", "mass": "I", "spring": "C", "damper": "R"}
    assert [(b.tail, b.head) for b in graph.bonds] == [
        ("force", "j"), ("j", "mass"), ("j", "spring"), ("j", "damper")]
    assert netlist.outputs == ["mass.f", "spring.e", "spring.q", "damper.power"]
    assert (netlist.simulation.t_end, netlist.simulation.dt_out) == (5.0, 0.01)


def test_packaged_msd_example_matches_closed_form():
    # 10 N step at 0.5 s on m = 2 kg, k = 50 N/m, c = 1.5 N s/m (zeta = 0.075)
    result = run_netlist(load_netlist(MSD_PATH), rtol=1e-9, atol=1e-11)
    m, k, c, F0, t0 = 2.0, 50.0, 1.5, 10.0, 0.5
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd = wn * np.sqrt(1 - zeta**2)
    tau = np.clip(result.time - t0, 0, None)
    x = F0 / k * (1 - np.exp(-zeta * wn * tau) * (np.cos(wd * tau)
                                                   + zeta * wn / wd * np.sin(wd * tau)))
    # displacement to 1e-6 of the static deflection F0/k
    np.testing.assert_allclose(result["spring.q"], x, rtol=0, atol=1e-6 * F0 / k)


def test_msd_netlist_roundtrip(tmp_path):
    original = load_netlist(MSD_PATH)
    path = tmp_path / "x.yaml"
    save_netlist(original.graph, path, original.outputs, original.simulation)
    reloaded = load_netlist(path)
    assert_same_description(original.graph, reloaded.graph)
    assert reloaded.outputs == original.outputs
    assert reloaded.simulation == original.simulation
    assert_identical_results(run_netlist(original), run_netlist(reloaded), original.outputs)
    # saving the reloaded model again writes the same file (the format is a fixed point)
    again = tmp_path / "y.yaml"
    save_netlist(reloaded.graph, again, reloaded.outputs, reloaded.simulation)
    assert again.read_text() == path.read_text()
    # and parsing the text directly gives the same model
    parsed = parse_netlist(path.read_text())
    assert_same_description(original.graph, parsed.graph)


def rich_graph() -> BondGraph:
    """Every kind of law the writer has to localise and re-print, plus signals,
    integrators, a fixed stroke, descriptions and an MTF modulated by a state."""
    bg = BondGraph("rich")
    for name, value in dict(m=2.0, cl=0.05, k=40.0, k3=8.0, c=0.75, g2=4.0, F0=3.0, w=2.5,
                            a=1.5, t0=0.25).items():
        bg.parameter(name, value)
    bg.add("force", "MSe", "drive, fades with the integrator",
           effort="F0*sin(w*t)*(1 + 0.5*tanh(x_int))*step(t0)")
    bg.add("j", "1")
    bg.add("mass", "I", "flow law in the momentum", flow="p/m")
    bg.add("spring", "C", "hardening", effort="k*q + k3*q^3")
    bg.add("damper", "R", effort="c*f + 0.25*f*abs(f)")
    bg.add("lever", "MTF", modulus="a*(1 + 0.125*cos(spring.q))")
    bg.add("j2", "1")
    bg.add("load", "C", compliance="cl")
    bg.add("drag", "R", conductance="g2")
    bg.connect("force", "j", stroke="head")
    bg.connect("j", "mass")
    bg.connect("j", "spring")
    bg.connect("j", "damper")
    bg.connect("j", "lever")
    bg.connect("lever", "j2")
    bg.connect("j2", "load")
    bg.connect("j2", "drag")
    bg.signal("spring_energy", "k*spring.q^2/2 + k3*spring.q^4/4")
    bg.signal("speed_ratio", "load.f / max(abs(mass.f), 1e-3)")
    bg.integrator("x_int", rate="mass.f - 0.5*x_int", initial="0.25*a")
    bg.set_initial("mass", 0.5)
    bg.set_initial("spring", "0.125")
    bg.set_initial("load", "-cl/4")
    return bg


def test_rich_model_roundtrip(tmp_path):
    graph = rich_graph()
    outputs = ["mass.f", "load.f", "spring.e", "spring_energy", "speed_ratio", "x_int",
               "lever.e1", "lever.f2", "damper.power"]
    options = SimulationOptions(t_end=4.0, dt_out=0.01, method="cvodes", rtol=1e-9,
                                atol=1e-11, stop_when=[("far", "spring.q - 5", 1)])
    path = tmp_path / "rich.yaml"
    save_netlist(graph, path, outputs, options)
    reloaded = load_netlist(path)
    assert_same_description(graph, reloaded.graph)
    assert reloaded.outputs == outputs
    assert reloaded.simulation == options
    assert reloaded.graph.bonds[0].stroke == "head"
    assert reloaded.graph.elements["force"].description == "drive, fades with the integrator"

    original = run_netlist(parse_netlist(path.read_text()))  # same options as the file
    direct = simulate(compile_system(derive_equations(graph)), 4.0, 0.01, rtol=1e-9,
                      atol=1e-11, events=[StopEvent("far", "spring.q - 5", 1)])
    assert original.status == "complete"
    assert_identical_results(direct, original, outputs)
    assert_identical_results(direct, run_netlist(reloaded), outputs)
    save_netlist(reloaded.graph, tmp_path / "again.yaml", reloaded.outputs, reloaded.simulation)
    assert (tmp_path / "again.yaml").read_text() == path.read_text()


def test_roundtrip_keeps_full_float_precision(tmp_path):
    graph = BondGraph("precise")
    graph.parameter("k", 1 / 3)
    graph.add("force", "Se", effort=f"{1 / 7!r}*step(0.5)")
    graph.add("j", "1")
    graph.add("mass", "I", inertia=2.0)
    graph.add("spring", "C", stiffness="k")
    graph.connect("force", "j")
    graph.connect("j", "mass")
    graph.connect("j", "spring")
    graph.set_initial("spring", 1 / 3)
    path = tmp_path / "precise.yaml"
    save_netlist(graph, path, ["spring.q"], SimulationOptions(t_end=2.0, dt_out=0.1))
    reloaded = load_netlist(path).graph
    assert reloaded.parameters["k"] == 1 / 3  # parameters are written as plain floats
    assert float(reloaded.initial["spring"]) == 1 / 3
    assert reloaded.elements["force"].laws["effort"] == graph.elements["force"].laws["effort"]


# ----------------------------------------------------------------------- components
COMPONENT_NETLIST = """
bondgraph: pair
description: two damped oscillators from one component, coupled by a spring
parameters: {F0: 5.0, kc: "20 N/m", m0: 1.5}
components:
  cell:
    parameters: {m: 1.0, k: "10 N/m", c: 0.3}
    elements:
      j: {type: "1"}
      mass: {type: I, inertia: m}
      spring: {type: C, stiffness: k}
      damper: {type: R, resistance: c}
    bonds: [[j, mass], [j, spring], [j, damper]]
    initial: {spring: 0.25}
    ports: {node: j}
elements:
  force: {type: Se, effort: "F0*step(0.2)"}
  a: {type: cell}
  b: {type: cell, k: "30 N/m", m: "2*m0"}
  coupler: {type: "0"}
  kcoup: {type: C, stiffness: kc}
bonds: [[force, a.node], [a.node, coupler], [coupler, kcoup], [coupler, b.node]]
outputs: [a.mass.f, b.mass.f, kcoup.e, b.spring.q]
simulate: {t_end: 6.0, dt_out: 0.01, rtol: 1e-9, atol: 1e-11}
"""

FLAT_NETLIST = """
bondgraph: pair
parameters: {F0: 5.0, kc: 20.0, m0: 1.5, a_m: 1.0, a_k: 10.0, a_c: 0.3, b_k: 30.0, b_c: 0.3}
elements:
  force: {type: Se, effort: "F0*step(0.2)"}
  coupler: {type: "0"}
  kcoup: {type: C, stiffness: kc}
  a_j: {type: "1"}
  a_mass: {type: I, inertia: a_m}
  a_spring: {type: C, stiffness: a_k}
  a_damper: {type: R, resistance: a_c}
  b_j: {type: "1"}
  b_mass: {type: I, inertia: 2*m0}
  b_spring: {type: C, stiffness: b_k}
  b_damper: {type: R, resistance: b_c}
bonds: [[a_j, a_mass], [a_j, a_spring], [a_j, a_damper],
        [b_j, b_mass], [b_j, b_spring], [b_j, b_damper],
        [force, a_j], [a_j, coupler], [coupler, kcoup], [coupler, b_j]]
initial: {a_spring: 0.25, b_spring: 0.25}
outputs: [a_mass.f, b_mass.f, kcoup.e, b_spring.q]
simulate: {t_end: 6.0, dt_out: 0.01, rtol: 1e-9, atol: 1e-11}
"""

# component name -> flat name, for every variable compared
PAIRS = {"a.mass.f": "a_mass.f", "b.mass.f": "b_mass.f", "kcoup.e": "kcoup.e",
         "a.spring.q": "a_spring.q", "b.spring.q": "b_spring.q", "a.mass.p": "a_mass.p",
         "b.mass.p": "b_mass.p", "kcoup.q": "kcoup.q", "a.j.f": "a_j.f", "b.j.f": "b_j.f",
         "coupler.e": "coupler.e", "b.damper.power": "b_damper.power", "force.power":
         "force.power"}


def assert_same_as_flat(result, flat):
    np.testing.assert_array_equal(result.time, flat.time)
    for name, flat_name in PAIRS.items():
        reference = flat[flat_name]
        # the same equations, assembled from the component: 1e-12 relative to the peak
        np.testing.assert_allclose(result[name], reference, rtol=0,
                                   atol=1e-12 * max(np.abs(reference).max(), 1e-300),
                                   err_msg=name)


def test_component_netlist_instantiates_with_overrides():
    graph = parse_netlist(COMPONENT_NETLIST).graph
    flat = graph.flatten()
    assert set(graph.instances) == {"a", "b"}
    # numeric override (with units) replaces the parameter; expression override inlines it
    assert flat.parameters["a.k"] == 10.0
    assert flat.parameters["b.k"] == 30.0
    assert "b.m" not in flat.parameters
    assert flat.elements["b.mass"].laws["inertia"] == 2 * sp.Symbol("m0", real=True)
    assert flat.elements["a.mass"].laws["inertia"] == sp.Symbol("a.m", real=True)
    assert sorted(flat.initial) == ["a.spring", "b.spring"]
    # the port resolves to the instance's junction
    assert ("force", "a.j") in [(b.tail, b.head) for b in flat.bonds]
    assert ("coupler", "b.j") in [(b.tail, b.head) for b in flat.bonds]


def test_component_netlist_simulates_like_flat_netlist():
    components = parse_netlist(COMPONENT_NETLIST)
    flat = parse_netlist(FLAT_NETLIST)
    result, reference = run_netlist(components), run_netlist(flat)
    assert result.model.state_names == [n.replace("_", ".", 1) if n.startswith(("a_", "b_"))
                                        else n for n in reference.model.state_names]
    assert_same_as_flat(result, reference)
    # the motion is not trivial: both masses move and the coupling spring works
    assert np.abs(result["b.mass.f"]).max() > 0.05
    assert np.abs(result["kcoup.e"]).max() > 0.5


def test_component_built_in_python_matches_netlist():
    cell = BondGraph("cell")
    cell.parameter("m", 1.0)
    cell.parameter("k", "10 N/m")
    cell.parameter("c", 0.3)
    cell.add("j", "1")
    cell.add("mass", "I", inertia="m")
    cell.add("spring", "C", stiffness="k")
    cell.add("damper", "R", resistance="c")
    for element in ("mass", "spring", "damper"):
        cell.connect("j", element)
    cell.set_initial("spring", 0.25)
    cell.expose("node", "j")
    pair = BondGraph("pair")
    pair.parameter("F0", 5.0)
    pair.parameter("kc", 20.0)
    pair.parameter("m0", 1.5)
    pair.add("force", "Se", effort="F0*step(0.2)")
    pair.instantiate("a", cell)
    pair.instantiate("b", cell, parameters={"k": "30 N/m", "m": "2*m0"})
    pair.add("coupler", "0")
    pair.add("kcoup", "C", stiffness="kc")
    pair.connect("force", "a.node")
    pair.connect("a.node", "coupler")
    pair.connect("coupler", "kcoup")
    pair.connect("coupler", "b.node")
    netlist = parse_netlist(COMPONENT_NETLIST)
    assert_same_description(netlist.graph, pair)
    result = simulate(compile_system(derive_equations(pair)), 6.0, 0.01, rtol=1e-9, atol=1e-11)
    assert_identical_results(result, run_netlist(netlist), list(PAIRS))


def test_component_netlist_roundtrip(tmp_path):
    original = parse_netlist(COMPONENT_NETLIST)
    path = tmp_path / "x.yaml"
    save_netlist(original.graph, path, original.outputs, original.simulation)
    reloaded = load_netlist(path)
    assert_same_description(original.graph, reloaded.graph)
    assert reloaded.outputs == original.outputs
    assert reloaded.simulation == original.simulation
    result = run_netlist(reloaded)
    assert_identical_results(run_netlist(original), result, original.outputs)
    assert_same_as_flat(result, run_netlist(parse_netlist(FLAT_NETLIST)))
