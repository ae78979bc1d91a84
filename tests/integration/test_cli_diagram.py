"""``bondlift diagram`` end to end: the lift at component level, expanded (exactly the
bonds of ``bondlift export``), one component's inside, netlists, and its errors."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections import Counter
from importlib import resources

import pytest
import yaml

from bondlift.cli import main
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import build_lift_graph

PRESET = "paper-2stage"
SVG = "{http://www.w3.org/2000/svg}"
EXAMPLE = resources.files("bondlift.examples") / "msd.yaml"


def groups(path, kind: str) -> list[dict[str, str]]:
    root = ET.parse(path).getroot()
    return [dict(g.attrib) for g in root.iter(f"{SVG}g")
            if kind in g.attrib.get("class", "").split()]


def bond_ends(bond) -> tuple[str, str]:
    if isinstance(bond, dict):
        return bond["from"], bond["to"]
    return tuple(bond)


def test_expanded_lift_draws_exactly_the_exported_netlist(tmp_path, capsys):
    netlist, drawing = tmp_path / "lift.yaml", tmp_path / "lift.svg"
    assert main(["export", "--preset", PRESET, "-o", str(netlist)]) == 0
    assert main(["diagram", "--preset", PRESET, "--expand", "-o", str(drawing)]) == 0
    exported = yaml.safe_load(netlist.read_text())
    bonds = groups(drawing, "bond")
    assert Counter((b["data-from"], b["data-to"]) for b in bonds) == \
        Counter(bond_ends(b) for b in exported["bonds"])
    drawn = {g["data-name"]: g["data-type"] for g in groups(drawing, "element")}
    assert {n: e["type"] for n, e in exported["elements"].items()}.items() <= drawn.items()
    # the exported netlist, drawn itself, has the same bonds with the same strokes
    again = tmp_path / "netlist.svg"
    assert main(["diagram", str(netlist), "-o", str(again)]) == 0
    key = lambda b: (b["data-from"], b["data-to"], b["data-stroke"])  # noqa: E731
    assert sorted(map(key, groups(again, "bond"))) == sorted(map(key, bonds))
    assert all(b["data-stroke"] in (b["data-from"], b["data-to"]) for b in bonds)


def test_lift_at_component_level(tmp_path):
    drawing = tmp_path / "components.svg"
    assert main(["diagram", "--preset", PRESET, "-o", str(drawing)]) == 0
    graph = build_lift_graph(load_preset(PRESET))
    kinds = {g["data-name"]: g["data-type"] for g in groups(drawing, "element")}
    components = {name for name, kind in kinds.items() if kind == "component"}
    assert components == set(graph.instances)
    assert {"A1", "B2", "slider", "platform", "motor", "screw", "controller"} <= components
    bonds = groups(drawing, "bond")
    assert len(bonds) == len(graph.bonds)
    assert {b["data-from"] for b in bonds} | {b["data-to"] for b in bonds} <= components
    assert ("motor", "gearbox") in {(b["data-from"], b["data-to"]) for b in bonds}
    signals = {(s["data-from"], s["data-to"]) for s in groups(drawing, "signal")}
    assert ("controller", "supply") in signals and ("reference", "controller") in signals


def test_one_component_inside(tmp_path):
    drawing = tmp_path / "a1.svg"
    assert main(["diagram", "--preset", PRESET, "--component", "A1", "-o", str(drawing)]) == 0
    names = {g["data-name"] for g in groups(drawing, "element")}
    assert {"A1.px", "A1.py", "A1.pw", "A1.vx", "A1.weight"} <= names
    assert all(n.startswith("A1.") or n == "lift_angle" or "." not in n for n in names)


@pytest.mark.parametrize("suffix", [".png", ".pdf"])
def test_raster_and_pdf(tmp_path, suffix):
    out = tmp_path / f"msd{suffix}"
    assert main(["diagram", str(EXAMPLE), "-o", str(out)]) == 0
    assert out.stat().st_size > 1000


def test_svg_on_standard_output(capsys):
    assert main(["diagram", str(EXAMPLE)]) == 0
    svg = capsys.readouterr().out
    assert svg.startswith("<svg") and 'data-name="mass"' in svg


@pytest.mark.parametrize(("arguments", "words"), [
    (["--preset", PRESET, "--component", "A9"], "no component 'A9'"),
    (["--preset", PRESET, "--component", "contoller"], "did you mean 'controller'?"),
    (["--preset", PRESET, "-o", "lift.jpg"], "cannot write a diagram as '.jpg'"),
    (["--preset", PRESET, "--expand", "--component", "A1"], "not both"),
])
def test_errors_are_one_line_and_exit_2(tmp_path, monkeypatch, capsys, arguments, words):
    monkeypatch.chdir(tmp_path)
    assert main(["diagram", *arguments]) == 2
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("bondlift: error: ")
    assert words in lines[0]
    assert captured.out == "" and not list(tmp_path.iterdir())


def test_every_lift_report_has_the_component_level_diagram():
    from matplotlib.figure import Figure

    from bondlift.reporting.outputs import FIGURES

    caption, make = FIGURES["bond_graph"]
    figure = make({}, load_preset(PRESET), {})  # drawn from the lift, not the run
    assert isinstance(figure, Figure) and "component level" in caption
    texts = {text.get_text() for text in figure.axes[0].texts}
    assert {"A1", "platform", "motor", "screw", "controller", "slider"} <= texts


def test_two_stage_lift_at_component_level_is_readable(tmp_path):
    # no two labels overlap and no bond or signal runs across a label it does not end at
    # (label boxes are sized for their text; the screenshot in docs/diagrams.md shows it)
    drawing = tmp_path / "components.svg"
    assert main(["diagram", "--preset", PRESET, "-o", str(drawing)]) == 0
    root = ET.parse(drawing).getroot()
    boxes = {}
    for g in root.iter(f"{SVG}g"):
        if "element" in g.attrib.get("class", "").split():
            rect = g.find(f"{SVG}rect")
            boxes[g.attrib["data-name"]] = [float(rect.attrib[k])
                                            for k in ("x", "y", "width", "height")]

    def inside(point, box, margin=2.0):
        x, y, width, height = box
        return x + margin < point[0] < x + width - margin and \
            y + margin < point[1] < y + height - margin

    names = list(boxes)
    for i, first in enumerate(names):
        a = boxes[first]
        for second in names[i + 1:]:
            b = boxes[second]
            assert not (a[0] < b[0] + b[2] and b[0] < a[0] + a[2] and a[1] < b[1] + b[3]
                        and b[1] < a[1] + a[3]), f"{first} overlaps {second}"
    for g in root.iter(f"{SVG}g"):
        if g.attrib.get("class") not in ("bond", "signal"):
            continue
        points = [tuple(map(float, p.split(",")))
                  for p in g.find(f"{SVG}polyline").attrib["points"].split()]
        ends = {g.attrib["data-from"], g.attrib["data-to"]}
        for (x1, y1), (x2, y2) in zip(points, points[1:], strict=False):
            for step in range(1, 40):
                point = (x1 + (x2 - x1) * step / 40, y1 + (y2 - y1) * step / 40)
                crossed = [n for n, box in boxes.items() if n not in ends and inside(point, box)]
                assert not crossed, f"{sorted(ends)} runs across {crossed}"


CELLS = """\
bondgraph: cells
components:
  Cell:
    parameters: {m: 1.0, k: 10.0}
    elements:
      v: {type: "1"}
      mass: {type: I, inertia: m}
      spring: {type: C, stiffness: k}
    bonds: [[v, mass], [v, spring]]
    ports: {port: v}
elements:
  force: {type: Se, effort: 1}
  left: {type: Cell}
  right: {type: Cell, m: 2.0}
  link: {type: "0"}
  coupling: {type: C, stiffness: 5.0}
bonds: [[force, left.port], [left.port, link], [link, right.port], [link, coupling]]
"""


def test_netlist_with_components(tmp_path):
    netlist = tmp_path / "cells.yaml"
    netlist.write_text(CELLS)
    top, inside = tmp_path / "top.svg", tmp_path / "right.svg"
    assert main(["diagram", str(netlist), "-o", str(top)]) == 0
    kinds = {g["data-name"]: g["data-type"] for g in groups(top, "element")}
    assert kinds == {"force": "Se", "left": "component", "right": "component", "link": "0",
                     "coupling": "C"}
    # both masses integral, so each cell's junction takes its efforts from outside: the
    # force's and, through the 0-junction, the coupling spring's
    assert {(b["data-from"], b["data-to"]): b["data-stroke"] for b in groups(top, "bond")} == {
        ("force", "left"): "left", ("left", "link"): "left", ("link", "right"): "right",
        ("link", "coupling"): "link"}
    assert main(["diagram", str(netlist), "--component", "right", "-o", str(inside)]) == 0
    assert {(b["data-from"], b["data-to"]): b["data-stroke"]
            for b in groups(inside, "bond")} == {("right.v", "right.mass"): "right.mass",
                                                 ("right.v", "right.spring"): "right.v"}
