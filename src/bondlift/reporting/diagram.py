"""Bond graph diagrams: standard notation, causal strokes, SVG that tools can read.

:func:`diagram` returns the SVG text of a bond graph, a netlist or a lift (it shows
itself inline in Jupyter); :func:`write_diagram` writes ``.svg``, ``.png`` or ``.pdf``;
:func:`diagram_figure` draws the same picture on a matplotlib figure (the report's).

Notation (as in 20-sim): elements are labelled ``TYPE:name`` (a second line gives the
modulus of TF/GY/MTF/MGY), junctions ``0`` and ``1``; a bond's half-arrow points the
way power is counted positive; the causal stroke is drawn across the end where the
effort acts (the end that does *not* set it, see :mod:`bondlift.core.causality`);
signals are thin full arrows into the elements they modulate. Storage in derivative
causality and ideal constraints (Lagrange multipliers) are highlighted and named as
``bondlift causality`` names them.

Every bond is ``<g class="bond" data-from=TAIL data-to=HEAD data-stroke=NODE>`` (the
node the stroke is at: the one that receives the effort), every signal
``<g class="signal" data-from data-to>``, every node ``<g class="element"
data-name=NAME data-type=TYPE>``.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any
from xml.sax.saxutils import escape, quoteattr

from bondlift.errors import ModelError
from bondlift.reporting.diagram_data import CONSTRAINT, DERIVATIVE, DiagramContent, Node
from bondlift.reporting.diagram_layout import Layout, Point, layered_layout, offset_route

if TYPE_CHECKING:  # the bond-graph engine (sympy) loads where a graph is drawn, not a
    from matplotlib.figure import Figure  # stored diagram's content

    from bondlift.core.causality import CausalGraph
    from bondlift.core.graph import BondGraph

SUFFIXES = (".svg", ".png", ".pdf")
FONT = "DejaVu Sans, Helvetica, Arial, sans-serif"
LABEL_PX, DETAIL_PX, JUNCTION_PX, NAME_PX = 12.0, 9.5, 15.0, 8.5
CHAR_WIDTH = 0.62  # average glyph width / font size of the sans font, with margin
BOND, SIGNAL, MUTED = "#222222", "#1f5fbf", "#6b6b6b"
HIGHLIGHT = {"derivative": ("#fff1dc", "#d9822b"), "constraint": ("#f4e9fb", "#8e44ad")}
COMPONENT = ("#eef4fb", "#4a6fa5")
BARB, STROKE_HALF, PARALLEL_GAP = 10.0, 5.5, 13.0  # px; strokes of twins stay apart
ASPECT = 4 / 3  # width / height the automatic direction aims at


class DiagramSVG(str):
    """The SVG text of a diagram; Jupyter displays it inline."""

    def _repr_svg_(self) -> str:
        return str(self)


@dataclass(frozen=True)
class _Drawn:
    """A node as drawn: its lines of text ``(text, px, colour, weight)`` and its frame."""

    node: Node
    lines: tuple[tuple[str, float, str, str], ...]
    frame: tuple[str, str] | None  # fill, outline
    dashed: bool = False


# ------------------------------------------------------------------ public API
def diagram(model: Any, *, expand: bool = False, component: str | None = None,
            direction: str = "auto") -> DiagramSVG:
    """The bond graph diagram of ``model`` as SVG text.

    Parameters
    ----------
    model
        A :class:`~bondlift.core.graph.BondGraph`, a
        :class:`~bondlift.core.causality.CausalGraph`, a netlist
        (:class:`~bondlift.io.netlist.Netlist`), a lift description
        (:class:`~bondlift.scissor.spec.LiftSpec`), anything with a ``graph``
        attribute that is a BondGraph (a prepared lift), or the
        :class:`~bondlift.reporting.diagram_data.DiagramContent` of one (drawn as it
        is: ``expand`` and ``component`` need the graph).
    expand
        Draw every element instead of one box per component instance.
    component
        Draw the inside of this component instance (``"A1"``, ``"motor"``).
    direction
        ``"LR"`` (power from left to right), ``"TB"`` (top to bottom) or ``"auto"``
        (the default: whichever drawing is closer to a 4:3 landscape page).

    Returns
    -------
    DiagramSVG
        The SVG text (a ``str``); ``_repr_svg_`` shows it in Jupyter.

    Raises
    ------
    ModelError
        An unknown component (with the closest name), or a model that is not a graph.
    """
    content = _content(model, expand, component)
    drawn, layout = _arrange(content, direction)
    return DiagramSVG(_svg(content, drawn, layout))


def diagram_figure(model: Any, *, expand: bool = False, component: str | None = None,
                   direction: str = "auto") -> Figure:
    """The diagram of :func:`diagram` on a matplotlib figure (1 px = 1/100 in).

    Parameters
    ----------
    model, expand, component, direction
        As for :func:`diagram`.
    """
    content = _content(model, expand, component)
    drawn, layout = _arrange(content, direction)
    return _figure(content, drawn, layout)


def write_diagram(model: Any, path: str | Path, *, expand: bool = False,
                  component: str | None = None, direction: str = "auto") -> Path:
    """Write the diagram of ``model`` to ``path``: ``.svg``, ``.png`` (100 dpi) or ``.pdf``.

    Parameters
    ----------
    model, expand, component, direction
        As for :func:`diagram`.
    path
        The file to write (atomically); its suffix chooses the format.

    Returns
    -------
    Path
        ``path``.

    Raises
    ------
    ModelError
        Any other suffix; an unknown component.
    """
    from bondlift.io.files import atomic_write

    path = Path(path)
    suffix = check_suffix(path)
    if suffix == ".svg":
        text = diagram(model, expand=expand, component=component, direction=direction)
        with atomic_write(path) as handle:
            handle.write(text)
        return path
    figure = diagram_figure(model, expand=expand, component=component, direction=direction)
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.part{suffix}")
    figure.savefig(temporary, dpi=100, format=suffix[1:])
    temporary.replace(path)
    return path


def check_suffix(path: Path) -> str:
    """``path``'s suffix (lower case) if a diagram can be written as it.

    Parameters
    ----------
    path
        The output file.

    Raises
    ------
    ModelError
        The suffix is not one of ``.svg``, ``.png``, ``.pdf``.
    """
    suffix = path.suffix.lower()
    if suffix not in SUFFIXES:
        raise ModelError(f"cannot write a diagram as {suffix or 'a file without suffix'!r}; "
                         f"use {', '.join(SUFFIXES)}", f"-o {path}")
    return suffix


def graph_of(model: Any) -> BondGraph | CausalGraph:
    """The bond graph a model stands for.

    Parameters
    ----------
    model
        See :func:`diagram`; a lift description is built with
        :func:`~bondlift.scissor.simulation.build_lift_graph`.
    """
    from bondlift.core.causality import CausalGraph
    from bondlift.core.graph import BondGraph

    if isinstance(model, BondGraph | CausalGraph):
        return model
    inner = getattr(model, "graph", None)
    if isinstance(inner, BondGraph):
        return inner
    from bondlift.scissor.spec import LiftSpec

    if isinstance(model, LiftSpec):
        from bondlift.scissor.assembly import build_lift_graph

        return build_lift_graph(model)
    raise ModelError(f"cannot draw a {type(model).__name__}; give a BondGraph, CausalGraph, "
                     "netlist or lift description", "diagram")


def _content(model: Any, expand: bool, component: str | None) -> DiagramContent:
    # a stored content (of a lift, from the model store) is drawn as it is
    if isinstance(model, DiagramContent) and not expand and component is None:
        return model
    from bondlift.reporting.diagram_model import diagram_content

    return diagram_content(graph_of(model), expand=expand, component=component)


# ------------------------------------------------------------------ text and layout
def _text_width(text: str, px: float) -> float:
    return len(text) * px * CHAR_WIDTH


def _drawn(node: Node, small: bool) -> _Drawn:
    lines: list[tuple[str, float, str, str]] = []
    frame: tuple[str, str] | None = None
    if node.kind == "component":
        lines.append((node.label, LABEL_PX, BOND, "bold"))
        if node.detail != node.label:
            lines.append((node.detail, DETAIL_PX, MUTED, "normal"))
        marks = []
        if node.derivative:
            marks.append(f"{node.derivative} eliminated")
        if node.constraint:
            marks.append(f"{node.constraint} multiplier{'s' if node.constraint > 1 else ''}")
        if marks:
            lines.append((", ".join(marks), DETAIL_PX, HIGHLIGHT["derivative" if node.derivative
                                                                 else "constraint"][1],
                          "normal"))
        frame = COMPONENT
    elif node.is_junction:
        lines.append((node.label, JUNCTION_PX, BOND, "bold"))
        if small:
            lines.append((node.name.rpartition(".")[2], NAME_PX, MUTED, "normal"))
    elif node.is_signal:
        lines.append((node.label, DETAIL_PX + 1, SIGNAL, "normal"))
        return _Drawn(node, tuple(lines), ("#ffffff", SIGNAL), dashed=True)
    else:
        lines.append((node.label, LABEL_PX, BOND, "normal"))
        if node.detail:
            lines.append((node.detail, DETAIL_PX, MUTED, "normal"))
        if node.derivative:
            lines.append(("derivative causality", DETAIL_PX, HIGHLIGHT["derivative"][1], "normal"))
            frame = HIGHLIGHT["derivative"]
        elif node.constraint:
            lines.append(("multiplier \u03bb", DETAIL_PX, HIGHLIGHT["constraint"][1], "normal"))
            frame = HIGHLIGHT["constraint"]
    if node.ports:
        lines.append(("port " + ", ".join(node.ports), NAME_PX, SIGNAL, "normal"))
    return _Drawn(node, tuple(lines), frame)


def _size(drawn: _Drawn) -> tuple[float, float]:
    width = max(_text_width(text, px) for text, px, _, _ in drawn.lines) + 12
    height = sum(px * 1.25 for _, px, _, _ in drawn.lines) + 8
    if drawn.node.is_junction:
        width = max(width, 22.0)
    if drawn.node.kind == "component":
        width = max(width, 64.0)  # room for the strokes of several bonds side by side
    return width, height


def _arrange(content: DiagramContent, direction: str) -> tuple[dict[str, _Drawn], Layout]:
    if direction not in ("auto", "LR", "TB"):
        raise ModelError(f"direction is 'auto', 'LR' or 'TB', not {direction!r}", "diagram")
    small = len(content.nodes) <= 60
    drawn = {name: _drawn(node, small) for name, node in content.nodes.items()}
    sizes = {name: _size(d) for name, d in drawn.items()}
    edges = [(b.tail, b.head) for b in content.bonds]
    edges += [(s.source, s.target) for s in content.signals]
    if direction != "auto":
        return drawn, layered_layout(sizes, edges, direction)
    # the layout whose shape is closer to a page's (or a screen's)
    layouts = [layered_layout(sizes, edges, way) for way in ("LR", "TB")]
    return drawn, min(layouts, key=lambda lay: abs(math.log(lay.width / lay.height / ASPECT)))


# ------------------------------------------------------------------ geometry
@dataclass(frozen=True)
class _BondShape:
    points: list[Point]
    barb: tuple[Point, Point]  # from the tip to the barb's end
    stroke: tuple[Point, Point] | None


def _unit(a: Point, b: Point) -> Point:
    dx, dy = b[0] - a[0], b[1] - a[1]
    norm = math.hypot(dx, dy) or 1.0
    return dx / norm, dy / norm


def _bond_shapes(content: DiagramContent, layout: Layout) -> list[_BondShape]:
    pairs = Counter(frozenset((b.tail, b.head)) for b in content.bonds)
    seen: Counter = Counter()
    shapes = []
    for bond in content.bonds:
        key = frozenset((bond.tail, bond.head))
        count, k = pairs[key], seen[key]
        seen[key] += 1
        route = layout.route(bond.tail, bond.head)
        # parallel bonds side by side; the sign keeps a reversed twin on its own side
        sign = 1.0 if (bond.tail, bond.head) == tuple(sorted((bond.tail, bond.head))) else -1.0
        points = offset_route(route, sign * (k - (count - 1) / 2) * PARALLEL_GAP)
        tip, before = points[-1], points[-2]
        ux, uy = _unit(before, tip)
        barb = (tip, (tip[0] - BARB * ux - 0.6 * BARB * uy, tip[1] - BARB * uy + 0.6 * BARB * ux))
        stroke = None
        if bond.stroke:
            end, inner = (points[-1], points[-2]) if bond.stroke == bond.head else \
                (points[0], points[1])
            vx, vy = _unit(inner, end)
            stroke = ((end[0] - STROKE_HALF * vy, end[1] + STROKE_HALF * vx),
                      (end[0] + STROKE_HALF * vy, end[1] - STROKE_HALF * vx))
        shapes.append(_BondShape(points, barb, stroke))
    return shapes


def _signal_route(content: DiagramContent, layout: Layout, source: str,
                  target: str) -> list[Point]:
    route = layout.route(source, target)
    twin = any(s.source == target and s.target == source for s in content.signals)
    return offset_route(route, 4.0) if twin else route


def _signal_arrow(points: list[Point]) -> tuple[Point, Point, Point]:
    tip, before = points[-1], points[-2]
    ux, uy = _unit(before, tip)
    back = (tip[0] - 8 * ux, tip[1] - 8 * uy)
    return (tip, (back[0] - 3.5 * uy, back[1] + 3.5 * ux), (back[0] + 3.5 * uy, back[1] - 3.5 * ux))


def _legend(content: DiagramContent) -> list[tuple[str, str]]:
    entries = [(BOND, "bond: half-arrow = positive power; stroke = end the effort acts on")]
    if content.signals:
        entries.append((SIGNAL, "signal (full arrow) into a modulated element"))
    nodes = content.nodes.values()
    if any(n.derivative for n in nodes):
        entries.append((HIGHLIGHT["derivative"][1], f"storage {DERIVATIVE}"))
    if any(n.constraint for n in nodes):
        entries.append((HIGHLIGHT["constraint"][1], CONSTRAINT))
    if content.causality_note:
        entries.append(("#b00020", content.causality_note))
    return entries


def _canvas(content: DiagramContent, layout: Layout) -> tuple[float, float, float]:
    """Width, height and the y offset of the drawing below the title (px)."""
    legend = _legend(content)
    top = 30.0
    legend_width = max(_text_width(t, DETAIL_PX + 1) for _, t in legend) + 60
    width = max(layout.width, _text_width(content.title, 14) + 40, legend_width)
    height = top + layout.height + 18 * len(legend) + 16
    return width, height, top


def _point(point: Point, top: float) -> str:
    return f"{point[0]:.1f},{point[1] + top:.1f}"


# ------------------------------------------------------------------ SVG
def _svg(content: DiagramContent, drawn: dict[str, _Drawn], layout: Layout) -> str:
    width, height, top = _canvas(content, layout)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0f}" height="{height:.0f}" '
           f'viewBox="0 0 {width:.0f} {height:.0f}" font-family="{FONT}">',
           f"<title>{escape(content.title)}</title>",
           "<style>.bond polyline,.bond line{stroke:#222;fill:none;stroke-width:1.4}"
           ".bond line.stroke{stroke-width:2.2}.signal polyline{stroke:#1f5fbf;fill:none;"
           "stroke-width:1}.signal polygon{fill:#1f5fbf}</style>",
           f'<rect width="{width:.0f}" height="{height:.0f}" fill="#ffffff"/>',
           f'<text x="12" y="20" font-size="14" font-weight="bold">{escape(content.title)}'
           "</text>"]
    for signal in content.signals:
        points = _signal_route(content, layout, signal.source, signal.target)
        tip, left, right = _signal_arrow(points)
        out.append(f'<g class="signal" data-from={quoteattr(signal.source)} '
                   f'data-to={quoteattr(signal.target)}>'
                   f"<title>signal {escape(', '.join(signal.names))}: {escape(signal.source)} "
                   f"-&gt; {escape(signal.target)}</title>"
                   f'<polyline points="{" ".join(_point(p, top) for p in points)}"/>'
                   f'<polygon points="{_point(tip, top)} {_point(left, top)} '
                   f'{_point(right, top)}"/></g>')
    for bond, shape in zip(content.bonds, _bond_shapes(content, layout), strict=True):
        ports = " ".join(p for p in bond.ports if p)
        title = f"bond {bond.index + 1}: {bond.tail} -> {bond.head}" + (
            f" ({ports})" if ports else "") + (
            f"; effort acts on {bond.stroke}" if bond.stroke else "")
        out.append(f'<g class="bond" data-from={quoteattr(bond.tail)} '
                   f'data-to={quoteattr(bond.head)} data-stroke={quoteattr(bond.stroke)} '
                   f'data-index="{bond.index}"><title>{escape(title)}</title>'
                   f'<polyline points="{" ".join(_point(p, top) for p in shape.points)}"/>'
                   f'<line class="arrow" x1="{shape.barb[0][0]:.1f}" '
                   f'y1="{shape.barb[0][1] + top:.1f}" x2="{shape.barb[1][0]:.1f}" '
                   f'y2="{shape.barb[1][1] + top:.1f}"/>')
        if shape.stroke is not None:
            (x1, y1), (x2, y2) = shape.stroke
            out.append(f'<line class="stroke" x1="{x1:.1f}" y1="{y1 + top:.1f}" '
                       f'x2="{x2:.1f}" y2="{y2 + top:.1f}"/>')
        out.append("</g>")
    for name, item in drawn.items():
        out.append(_svg_node(item, layout.boxes[name], top))
    out += _svg_legend(content, layout, top)
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _svg_node(item: _Drawn, box, top: float) -> str:
    node = item.node
    classes = "element" + (" derivative" if node.derivative else "") + (
        " constraint" if node.constraint else "")
    extra = f' data-component={quoteattr(node.detail)}' if node.kind == "component" else ""
    x, y = box.x - box.width / 2, box.y - box.height / 2 + top
    fill, outline = item.frame if item.frame else ("#ffffff", "none")
    dash = ' stroke-dasharray="3,2"' if item.dashed else ""
    radius = 6 if node.kind == "component" else 3
    parts = [f'<g class="{classes}" data-name={quoteattr(node.name)} '
             f'data-type={quoteattr(node.kind)}{extra}><title>{escape(_node_title(node))}</title>',
             f'<rect x="{x:.1f}" y="{y:.1f}" width="{box.width:.1f}" height="{box.height:.1f}" '
             f'rx="{radius}" fill="{fill}" stroke="{outline}"{dash}/>']
    baseline = y + 4
    for text, px, colour, weight in item.lines:
        baseline += px * 1.25
        parts.append(f'<text x="{box.x:.1f}" y="{baseline - px * 0.3:.1f}" font-size="{px:g}" '
                     f'fill="{colour}" font-weight="{weight}" text-anchor="middle">'
                     f"{escape(text)}</text>")
    parts.append("</g>")
    return "".join(parts)


def _node_title(node: Node) -> str:
    if node.kind == "component":
        return f"{node.name}: component {node.detail}"
    words = [f"{node.name} ({node.kind})"]
    if node.detail:
        words.append(node.detail)
    if node.derivative:
        words.append(DERIVATIVE)
    if node.constraint:
        words.append(CONSTRAINT)
    return "; ".join(words)


def _svg_legend(content: DiagramContent, layout: Layout, top: float) -> list[str]:
    out = []
    y = top + layout.height + 4
    for colour, text in _legend(content):
        y += 18
        out.append(f'<g class="legend"><line x1="14" y1="{y - 4:.1f}" x2="44" y2="{y - 4:.1f}" '
                   f'stroke="{colour}" stroke-width="2"/><text x="52" y="{y:.1f}" '
                   f'font-size="{DETAIL_PX + 1:g}" fill="{colour}">{escape(text)}</text></g>')
    return out


# ------------------------------------------------------------------ matplotlib
def _figure(content: DiagramContent, drawn: dict[str, _Drawn], layout: Layout) -> Figure:
    import numpy as np
    from matplotlib.collections import LineCollection
    from matplotlib.patches import FancyBboxPatch, Polygon

    from bondlift.reporting.plots import new_figure

    width, height, top = _canvas(content, layout)
    # sized at 100 px to the inch (the SVG's pixels), drawn at the resolution it is saved at
    figure = new_figure(width / 100, height / 100)
    axes = figure.add_axes((0, 0, 1, 1))
    axes.set_xlim(0, width)
    axes.set_ylim(height, 0)
    axes.set_axis_off()
    points_per_px = 72 / 100
    # every line in one collection, in the order they were drawn one by one (a line
    # each took 1.5 ms to add; overlapping lines still cover each other in that order)
    segments: list[list[tuple[float, float]]] = []
    colours: list[str] = []
    widths: list[float] = []

    def line(points, colour=BOND, lw=1.4, *, scale=points_per_px, shift=top):
        segments.append([(p[0], p[1] + shift) for p in points])
        colours.append(colour)
        widths.append(lw * scale)

    axes.text(12, 20, content.title, fontsize=14 * points_per_px, fontweight="bold",
              va="baseline")
    for signal in content.signals:
        points = _signal_route(content, layout, signal.source, signal.target)
        line(points, SIGNAL, 1.0)
        axes.add_patch(Polygon([(p[0], p[1] + top) for p in _signal_arrow(points)],
                               closed=True, color=SIGNAL))
    for shape in _bond_shapes(content, layout):
        line(shape.points)
        line(shape.barb)
        if shape.stroke is not None:
            line(shape.stroke, lw=2.2)
    for name, item in drawn.items():
        box = layout.boxes[name]
        fill, outline = item.frame if item.frame else ("#ffffff", "none")
        axes.add_patch(FancyBboxPatch(
            (box.x - box.width / 2, box.y - box.height / 2 + top), box.width, box.height,
            boxstyle="round,pad=0,rounding_size=4", facecolor=fill,
            edgecolor=outline if outline != "none" else fill,
            linestyle="--" if item.dashed else "-", linewidth=0.8, zorder=3))
        baseline = box.y - box.height / 2 + top + 4
        for text, px, colour, weight in item.lines:
            baseline += px * 1.25
            axes.text(box.x, baseline - px * 0.3, text, fontsize=px * points_per_px,
                      color=colour, fontweight=weight, ha="center", va="baseline", zorder=4)
    axes.add_collection(LineCollection(segments, colors=colours, linewidths=widths,
                                       capstyle="butt", zorder=2), autolim=False)
    y = top + layout.height + 4
    legend = _legend(content)
    for colour, text in legend:
        y += 18
        axes.text(52, y, text, fontsize=(DETAIL_PX + 1) * points_per_px, color=colour,
                  va="baseline")
    ends = top + layout.height + 4 + 18 * np.arange(1, len(legend) + 1) - 4
    axes.add_collection(LineCollection(  # the legend's samples, with projecting ends
        [[(14, end), (44, end)] for end in ends], colors=[colour for colour, _ in legend],
        linewidths=1.5, capstyle="projecting", zorder=2), autolim=False)
    return figure
