"""Placing a bond graph diagram: a layered (Sugiyama) layout by grandalf.

grandalf is pure Python (no Graphviz binary to install), so ``pip install bondlift``
is all a diagram needs; see CONTRIBUTING.md, "Diagrams". Bonds are laid out from tail
to head and signals from source to target, so power flows down the layers (or to the
right with ``direction="LR"``); cycles are broken by grandalf's feedback edges.
Parallel bonds between one pair of nodes (the x and y bonds of a pin) share one route
and are drawn side by side.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

Point = tuple[float, float]

LAYER_GAP = 56.0  # px between layers: room for the half-arrows and strokes
NODE_GAP = 26.0  # px between neighbours in a layer
MARGIN = 24.0


@dataclass(frozen=True)
class Box:
    """A node's place: centre ``x``, ``y`` and size ``width``, ``height`` (px)."""

    x: float
    y: float
    width: float
    height: float

    def clip(self, towards: Point, pad: float = 3.0) -> Point:
        """Where the segment from the centre to ``towards`` leaves the box (+ ``pad``)."""
        dx, dy = towards[0] - self.x, towards[1] - self.y
        if dx == 0 and dy == 0:
            return (self.x, self.y)
        half_w, half_h = self.width / 2 + pad, self.height / 2 + pad
        scale = min(half_w / abs(dx) if dx else math.inf, half_h / abs(dy) if dy else math.inf)
        return (self.x + dx * scale, self.y + dy * scale)


@dataclass(frozen=True)
class Layout:
    """Node boxes and edge routes (px, y down), and the drawing's size."""

    boxes: dict[str, Box]
    routes: dict[tuple[str, str], list[Point]]
    width: float
    height: float

    def route(self, tail: str, head: str) -> list[Point]:
        """Points from ``tail``'s border to ``head``'s border, through the bends."""
        if (tail, head) in self.routes:
            points = list(self.routes[(tail, head)])
        else:
            points = list(reversed(self.routes[(head, tail)]))
        return points


def layered_layout(sizes: Mapping[str, tuple[float, float]],
                   edges: Sequence[tuple[str, str]], direction: str = "TB") -> Layout:
    """Lay out nodes of the given sizes (px) joined by ``edges`` (tail, head).

    Parameters
    ----------
    sizes
        Node name -> (width, height) in px.
    edges
        Directed pairs; repeated or reversed pairs share one route.
    direction
        ``"TB"``: layers top to bottom; ``"LR"``: left to right.

    Returns
    -------
    Layout
        Connected parts are placed side by side (TB) or one under another (LR).
    """
    from grandalf.graphs import Edge, Vertex, graph_core
    from grandalf.layouts import SugiyamaLayout, VertexViewer

    across = direction == "LR"
    vertices = {}
    for name, (width, height) in sizes.items():
        vertex = Vertex(name)
        vertex.view = VertexViewer(w=height if across else width, h=width if across else height)
        vertices[name] = vertex
    unique: list[tuple[str, str]] = []
    for tail, head in edges:
        if tail != head and (tail, head) not in unique and (head, tail) not in unique:
            unique.append((tail, head))
    edge_of = {}
    for tail, head in unique:
        edge = Edge(vertices[tail], vertices[head])
        edge.view = _EdgeView()
        edge_of[(tail, head)] = edge
    # connected parts found here, in the order given: grandalf's Graph gathers them in
    # sets of objects hashed by address, which would change the drawing from run to run
    parts = [graph_core([vertices[n] for n in names], [edge_of[e] for e in pairs])
             for names, pairs in _connected_parts(list(sizes), unique)]
    boxes: dict[str, Box] = {}
    routes: dict[tuple[str, str], list[Point]] = {}
    offset = MARGIN
    extent = 0.0
    for part in parts:
        sugiyama = SugiyamaLayout(part)
        sugiyama.xspace, sugiyama.yspace = NODE_GAP, LAYER_GAP
        if across:
            sugiyama.xspace, sugiyama.yspace = NODE_GAP / 2, LAYER_GAP * 1.6
        sugiyama.init_all()
        sugiyama.draw(3)
        bends = [p for e in part.sE for p in getattr(e.view, "points", [])]
        left = min([v.view.xy[0] - v.view.w / 2 for v in part.sV] + [p[0] for p in bends])
        top = min([v.view.xy[1] - v.view.h / 2 for v in part.sV] + [p[1] for p in bends])
        right = max([v.view.xy[0] + v.view.w / 2 for v in part.sV] + [p[0] for p in bends])
        bottom = max([v.view.xy[1] + v.view.h / 2 for v in part.sV] + [p[1] for p in bends])

        def place(point, left=left, top=top, offset=offset):
            along, down = point[0] - left, point[1] - top  # in a layer, across layers
            return (down + MARGIN, along + offset) if across else (along + offset, down + MARGIN)

        for vertex in part.sV:
            x, y = place(vertex.view.xy)
            width, height = sizes[vertex.data]
            boxes[vertex.data] = Box(x, y, width, height)
        for edge in part.sE:
            tail, head = edge.v[0].data, edge.v[1].data
            points = [place(p) for p in getattr(edge.view, "points", [])]
            routes[(tail, head)] = _clipped(points, boxes[tail], boxes[head])
        offset += (right - left) + 2 * NODE_GAP
        extent = max(extent, bottom - top)
    width = offset - 2 * NODE_GAP + MARGIN
    height = extent + 2 * MARGIN
    if across:
        width, height = height, width
    return Layout(boxes, routes, width, height)


def _connected_parts(names: list[str], edges: list[tuple[str, str]]
                     ) -> list[tuple[list[str], list[tuple[str, str]]]]:
    """Connected parts as (node names, edges), largest first, each in the given order."""
    order = {name: index for index, name in enumerate(names)}
    neighbours: dict[str, list[str]] = {name: [] for name in names}
    for tail, head in edges:
        neighbours[tail].append(head)
        neighbours[head].append(tail)
    part_of: dict[str, int] = {}
    parts: list[tuple[list[str], list[tuple[str, str]]]] = []
    for start in names:
        if start in part_of:
            continue
        part_of[start] = len(parts)
        members, queue = [], [start]
        while queue:
            name = queue.pop()
            members.append(name)
            for other in neighbours[name]:
                if other not in part_of:
                    part_of[other] = len(parts)
                    queue.append(other)
        parts.append((sorted(members, key=order.__getitem__), []))
    for edge in edges:
        parts[part_of[edge[0]]][1].append(edge)
    return sorted(parts, key=lambda part: -len(part[0]))


class _EdgeView:
    """grandalf's hook for an edge's route (the centres it passes through)."""

    points: list[Point]

    def setpath(self, points: list[Point]) -> None:
        self.points = list(points)


def _clipped(points: list[Point], tail: Box, head: Box) -> list[Point]:
    if len(points) < 2:
        points = [(tail.x, tail.y), (head.x, head.y)]
    start = tail.clip(points[1])
    end = head.clip(points[-2])
    return [start, *points[1:-1], end]


def offset_route(points: Sequence[Point], distance: float) -> list[Point]:
    """The route shifted sideways, to the left of its direction (y down).

    Parameters
    ----------
    points
        The route (px).
    distance
        The shift (px); negative to the right.
    """
    if distance == 0 or len(points) < 2:
        return list(points)
    shifted = []
    for i, (x, y) in enumerate(points):
        a = points[max(i - 1, 0)]
        b = points[min(i + 1, len(points) - 1)]
        dx, dy = b[0] - a[0], b[1] - a[1]
        norm = math.hypot(dx, dy) or 1.0
        shifted.append((x + dy / norm * distance, y - dx / norm * distance))
    return shifted
