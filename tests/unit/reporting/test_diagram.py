"""Bond graph diagrams: every causal stroke where the hand-assigned causality puts it.

The strokes are read back from the SVG (``<g class="bond" data-from data-to
data-stroke>``): ``data-stroke`` names the element at the stroked end, the one the
effort acts on. The small graphs are the textbook ones whose causality is fixed by
sources and integral storage alone, so it is known without running the procedure.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections import Counter

import pytest

from bondlift import BondGraph, assign_causality, diagram
from bondlift.errors import ModelError
from bondlift.library.planar import pendulum_chain
from bondlift.reporting.diagram import DiagramSVG, write_diagram
from bondlift.reporting.diagram_model import CONSTRAINT, DERIVATIVE

SVG = "{http://www.w3.org/2000/svg}"


def groups(svg: str, kind: str) -> list[dict[str, str]]:
    """The attributes of every ``<g class="KIND ...">`` of the SVG."""
    root = ET.fromstring(svg)
    return [dict(g.attrib) for g in root.iter(f"{SVG}g")
            if kind in g.attrib.get("class", "").split()]


def strokes(svg: str) -> dict[tuple[str, str], str]:
    """(from, to) -> the node the causal stroke is at, one entry per bond."""
    bonds = groups(svg, "bond")
    pairs = {(b["data-from"], b["data-to"]): b["data-stroke"] for b in bonds}
    assert len(pairs) == len(bonds), "a test graph with parallel bonds needs another reader"
    return pairs


def elements(svg: str) -> dict[str, str]:
    return {g["data-name"]: g["data-type"] for g in groups(svg, "element")}


# ------------------------------------------------------------------ hand-known causality
def msd() -> BondGraph:
    bg = BondGraph("msd")
    bg.add("force", "Se", effort=10.0)
    bg.add("j", "1")
    bg.add("mass", "I", inertia=2.0)
    bg.add("spring", "C", stiffness=50.0)
    bg.add("damper", "R", resistance=1.5)
    bg.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        bg.connect("j", element)
    return bg


def test_mass_spring_damper_strokes():
    # the mass takes effort from the junction (integral I); the force, spring and damper
    # give it their efforts, so their strokes sit at the junction
    svg = diagram(msd())
    assert strokes(svg) == {("force", "j"): "j", ("j", "mass"): "mass",
                            ("j", "spring"): "j", ("j", "damper"): "j"}
    assert elements(svg) == {"force": "Se", "j": "1", "mass": "I", "spring": "C",
                             "damper": "R"}
    assert "I:mass" in svg and "Se:force" in svg


def quarter_car() -> BondGraph:
    bg = BondGraph("quarter_car")
    bg.add("road", "Sf", flow="0.1*sin(5*t)")  # road profile velocity
    bg.add("tyre_force", "0")
    bg.add("tyre", "C", stiffness=2e5)
    bg.add("wheel", "1")  # unsprung mass velocity
    bg.add("wheel_mass", "I", inertia=40.0)
    bg.add("suspension_force", "0")
    bg.add("stroke_rate", "1")  # relative velocity across the suspension
    bg.add("spring", "C", stiffness=2e4)
    bg.add("damper", "R", resistance=1.5e3)
    bg.add("body", "1")  # sprung mass velocity
    bg.add("body_mass", "I", inertia=300.0)
    for tail, head in (("road", "tyre_force"), ("tyre_force", "tyre"),
                       ("tyre_force", "wheel"), ("wheel", "wheel_mass"),
                       ("wheel", "suspension_force"), ("suspension_force", "stroke_rate"),
                       ("stroke_rate", "spring"), ("stroke_rate", "damper"),
                       ("suspension_force", "body"), ("body", "body_mass")):
        bg.connect(tail, head)
    return bg


def test_quarter_car_strokes():
    # flow source: the effort acts on it; both springs and both masses integral; the
    # suspension's 0-junction takes its effort from the spring-damper 1-junction
    assert strokes(diagram(quarter_car())) == {
        ("road", "tyre_force"): "road", ("tyre_force", "tyre"): "tyre_force",
        ("tyre_force", "wheel"): "wheel", ("wheel", "wheel_mass"): "wheel_mass",
        ("wheel", "suspension_force"): "wheel",
        ("suspension_force", "stroke_rate"): "suspension_force",
        ("stroke_rate", "spring"): "stroke_rate", ("stroke_rate", "damper"): "stroke_rate",
        ("suspension_force", "body"): "body", ("body", "body_mass"): "body_mass"}


def dc_motor() -> BondGraph:
    bg = BondGraph("dc_motor")
    bg.add("supply", "Se", effort=24.0)
    bg.add("circuit", "1")
    bg.add("winding", "R", resistance=1.2)
    bg.add("coil", "I", inertia=3e-3)
    bg.add("motor", "GY", modulus=0.05)
    bg.add("shaft", "1")
    bg.add("rotor", "I", inertia=1e-4)
    bg.add("friction", "R", resistance=1e-5)
    for tail, head in (("supply", "circuit"), ("circuit", "winding"), ("circuit", "coil"),
                       ("circuit", "motor"), ("motor", "shaft"), ("shaft", "rotor"),
                       ("shaft", "friction")):
        bg.connect(tail, head)
    return bg


def test_dc_motor_strokes_and_gyrator_modulus():
    # coil and rotor integral: the gyrator takes both flows and gives both efforts
    svg = diagram(dc_motor())
    assert strokes(svg) == {
        ("supply", "circuit"): "circuit", ("circuit", "winding"): "circuit",
        ("circuit", "coil"): "coil", ("circuit", "motor"): "circuit",
        ("motor", "shaft"): "shaft", ("shaft", "rotor"): "rotor",
        ("shaft", "friction"): "shaft"}
    assert "GY:motor" in svg and "r = 0.05" in svg


def test_single_link_inside_strokes():
    # the paper's Fig. 5: one rigid link (pinned at A by a parasitic joint, B free).
    # Integral inertias set every velocity junction's flow; each port's 0-junction gets
    # its effort from the port (the pin's spring at A, the free end's zero force at B)
    svg = diagram(pendulum_chain(1), component="link1")
    found = strokes(svg)
    expected = {("link1.vx", "link1.px"): "link1.px", ("link1.vy", "link1.py"): "link1.py",
                ("link1.w", "link1.pw"): "link1.pw",
                ("link1.weight", "link1.vy"): "link1.vy"}
    for port in ("A", "B"):
        for axis, velocity in (("x", "link1.vx"), ("y", "link1.vy")):
            arm, total = f"link1.{port}_arm_{axis}", f"link1.{port}_sum_{axis}"
            expected[(velocity, total)] = velocity
            expected[("link1.w", arm)] = "link1.w"
            expected[(arm, total)] = arm
            expected[(total, f"link1.{port}_{axis}")] = total
    assert found == expected
    kinds = elements(svg)
    assert kinds["link1.A_arm_x"] == "MTF" and kinds["link1.theta"] == "integrator"
    # the angle modulates every arm: a full arrow from the integrator to each MTF
    signals = {(s["data-from"], s["data-to"]) for s in groups(svg, "signal")}
    assert {("link1.theta", f"link1.{p}_arm_{a}") for p in "AB" for a in "xy"} <= signals
    assert ("link1.w", "link1.theta") in signals
    assert "port A_x" in svg


def test_component_level_draws_instances_with_the_flat_strokes():
    graph = pendulum_chain(2)
    svg = diagram(graph)
    kinds = elements(svg)
    assert kinds == {name: "component" for name in ("base", "link1", "link2", "pin1", "pin2")}
    causal = assign_causality(graph)
    flat = causal.graph
    offset = len(flat.bonds) - len(graph.bonds)
    bonds = groups(svg, "bond")
    assert len(bonds) == len(graph.bonds)
    for drawn in bonds:
        index = int(drawn["data-index"])
        assert index >= offset
        flat_bond = flat.bonds[index]
        receiver = flat_bond.other(causal.effort_setter[index])
        # the stroke is at the instance holding the element that receives the effort
        assert receiver.startswith(drawn["data-stroke"] + ".")
        assert flat_bond.tail.startswith(drawn["data-from"] + ".")
        assert flat_bond.head.startswith(drawn["data-to"] + ".")


def test_expanded_view_draws_every_flat_bond():
    graph = pendulum_chain(2)
    flat = graph.flatten()
    svg = diagram(graph, expand=True)
    drawn = Counter((b["data-from"], b["data-to"]) for b in groups(svg, "bond"))
    assert drawn == Counter((b.tail, b.head) for b in flat.bonds)
    assert set(elements(svg)) >= set(flat.elements)


# ------------------------------------------------------------------ highlights
def test_derivative_storage_is_highlighted_and_named():
    bg = BondGraph("rigid_pair")
    bg.add("push", "Se", effort=1.0)
    bg.add("v", "1")
    bg.add("first", "I", inertia=1.0)
    bg.add("second", "I", inertia=2.0)
    for tail, head in (("push", "v"), ("v", "first"), ("v", "second")):
        bg.connect(tail, head)
    causal = assign_causality(bg)
    (dependent,) = causal.derivative_storage
    svg = diagram(bg)
    highlighted = [g["data-name"] for g in groups(svg, "derivative")]
    assert highlighted == [dependent]
    assert DERIVATIVE in svg
    # derivative causality: the I sets the effort, so its stroke is at the junction
    assert strokes(svg)[("v", dependent)] == "v"


def test_constraint_multiplier_is_highlighted_and_named():
    bg = BondGraph("held")
    bg.add("weight", "Se", effort=-9.81)
    bg.add("v", "1")
    bg.add("mass", "I", inertia=1.0)
    bg.add("damper", "R", resistance=2.0)
    bg.add("hold", "Sf", flow=0.0, constraint=True)
    for tail, head in (("weight", "v"), ("v", "mass"), ("v", "damper"), ("v", "hold")):
        bg.connect(tail, head)
    svg = diagram(bg)
    assert [g["data-name"] for g in groups(svg, "constraint")] == ["hold"]
    assert CONSTRAINT in svg
    # an ideal constraint sets the effort (its multiplier): the stroke is at the junction
    assert strokes(svg)[("v", "hold")] == "v"


def test_modulated_source_gets_a_signal_arrow():
    bg = msd()
    bg.add("feedback", "MSe", effort="-3*mass.f")
    bg.add("k", "1")
    bg.add("load", "I", inertia=1.0)
    bg.connect("feedback", "k")
    bg.connect("k", "load")
    signals = [(s["data-from"], s["data-to"]) for s in groups(diagram(bg), "signal")]
    assert signals == [("mass", "feedback")]


def test_causal_conflict_still_draws_without_strokes():
    bg = BondGraph("conflict")
    bg.add("a", "Se", effort=1.0)
    bg.add("b", "Se", effort=2.0)
    bg.add("node", "0")
    bg.connect("a", "node")
    bg.connect("b", "node")
    svg = diagram(bg)
    assert {b["data-stroke"] for b in groups(svg, "bond")} == {""}
    assert "no causal strokes" in svg


# ------------------------------------------------------------------ API and files
def test_diagram_is_svg_text_that_jupyter_displays():
    svg = diagram(msd())
    assert isinstance(svg, DiagramSVG) and isinstance(svg, str)
    assert svg._repr_svg_() == str(svg)
    ET.fromstring(svg)  # well-formed XML
    assert diagram(assign_causality(msd())) == diagram(msd())


def test_unknown_component_names_the_closest():
    with pytest.raises(ModelError, match=r"no component 'lnk1' \(did you mean 'link1'\?\)"):
        diagram(pendulum_chain(1), component="lnk1")


@pytest.mark.parametrize(("suffix", "magic"), [(".svg", b"<svg"), (".png", b"\x89PNG"),
                                               (".pdf", b"%PDF")])
def test_write_diagram_formats(tmp_path, suffix, magic):
    path = write_diagram(quarter_car(), tmp_path / f"car{suffix}")
    assert path.read_bytes().startswith(magic)


def test_write_diagram_refuses_other_suffixes(tmp_path):
    with pytest.raises(ModelError, match=r"use \.svg, \.png, \.pdf"):
        write_diagram(msd(), tmp_path / "msd.jpg")
    assert not list(tmp_path.iterdir())


def test_drawing_is_the_same_every_time():
    # grandalf's own Graph orders parts by object address; the layout must not
    first = diagram(pendulum_chain(3), expand=True)
    assert all(diagram(pendulum_chain(3), expand=True) == first for _ in range(3))
    assert diagram(pendulum_chain(3)) == diagram(pendulum_chain(3))


def test_figure_lines_are_drawn_as_one_line_each_would_draw_them():
    # the figure draws every bond, stroke, signal and legend sample in two line
    # collections; matplotlib lines of the same ends, colours and widths, one each and in
    # the same order, give the same pixels
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D

    from bondlift.reporting.diagram import diagram_figure

    def pixels(figure):
        figure.canvas.draw()
        return np.asarray(figure.canvas.buffer_rgba()).copy()

    bg = msd()
    bg.add("feedback", "MSe", effort="-3*mass.f")
    bg.add("k", "1")
    bg.add("load", "I", inertia=1.0)
    bg.connect("feedback", "k")
    bg.connect("k", "load")
    figure = diagram_figure(bg)
    drawn = pixels(figure)
    (axes,) = figure.axes
    collections = [c for c in axes.collections if isinstance(c, LineCollection)]
    assert len(collections) == 2
    segments = sum(len(c.get_segments()) for c in collections)
    assert segments >= 2 * len(bg.bonds) + 1  # bond and barb each, and the signal
    for collection in collections:
        collection.remove()
        for points, colour, width in zip(collection.get_segments(), collection.get_colors(),
                                         np.broadcast_to(collection.get_linewidths(),
                                                         len(collection.get_segments())),
                                         strict=True):
            axes.add_line(Line2D(points[:, 0], points[:, 1], color=colour, linewidth=width,
                                 solid_capstyle=collection.get_capstyle()))
    assert np.array_equal(drawn, pixels(figure))
