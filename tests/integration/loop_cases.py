"""Shared cases of the exact-loop tests (imported by them; not a test module)."""

from dataclasses import replace

import numpy as np

from bondlift import BondGraph
from bondlift.library.planar import (
    applied_effort,
    ground,
    pin,
    revolute_joint,
    rigid_link,
    slider_crank,
)
from bondlift.scissor.presets import load_preset


def scenario(stages, up, duration):
    """The paper's lift with ``stages`` stages, moving from 0.625 to 0.75 (or 0.5) n L."""
    spec = load_preset("paper-2stage")
    L = spec.link.length
    start, end = 0.625 * stages * L, (0.75 if up else 0.5) * stages * L
    return replace(spec, stages=stages, scenario=replace(
        spec.scenario, initial_height=start, target_height=end, duration=duration,
        formulation="exact"))


def exact_slider_crank(crank=0.1, rod=0.3, theta0=0.3):
    """Crank driven towards 6.3 rad/s, rod, block on a slide; three ideal pins."""
    graph = slider_crank(crank, rod, theta0)
    graph.instantiate("motor", applied_effort(), inputs={"value": "2*(6.3 - crank.w.f)"})
    graph.connect("motor.port", "crank.w")
    return graph


def four_bar_rocker(theta2, d, r2, r3, r4):
    """Rocker angle (open branch) from circle intersection at crank angle theta2."""
    bx, by = r2 * np.cos(theta2), r2 * np.sin(theta2)
    dx, dy = d - bx, -by
    distance = np.hypot(dx, dy)
    along = (r3**2 - r4**2 + distance**2) / (2 * distance)
    height = np.sqrt(r3**2 - along**2)
    cx = bx + along * dx / distance - height * dy / distance
    cy = by + along * dy / distance + height * dx / distance
    return np.arctan2(cy, cx - d), cx, cy


def exact_four_bar(d=0.4, r2=0.1, r3=0.35, r4=0.3, theta2=0.5):
    """Crank (1 kg), coupler (2 kg) and rocker (1.5 kg) on ground pins O2 = (0, 0) and
    O4 = (d, 0), open branch, four ideal pins; crank driven towards 6.3 rad/s."""
    bx, by = r2 * np.cos(theta2), r2 * np.sin(theta2)
    theta4, cx, cy = four_bar_rocker(theta2, d, r2, r3, r4)
    graph = BondGraph("four_bar")
    graph.instantiate("base", ground())
    graph.instantiate("rocker_base", ground())
    graph.instantiate("crank", rigid_link(1.0, r2, theta0=theta2, x0=bx / 2, y0=by / 2))
    graph.instantiate("coupler", rigid_link(2.0, r3, theta0=np.arctan2(cy - by, cx - bx),
                                            x0=(bx + cx) / 2, y0=(by + cy) / 2))
    graph.instantiate("rocker", rigid_link(1.5, r4, theta0=theta4 + np.pi,
                                           x0=(cx + d) / 2, y0=cy / 2))
    for joint in ("o2", "b", "c", "o4"):
        graph.instantiate(joint, revolute_joint(None))
    pin(graph, "o2", "base", "crank.A")
    pin(graph, "b", "crank.B", "coupler.A")
    pin(graph, "c", "coupler.B", "rocker.A")
    for axis in "xy":  # rocker end B at O4 = (d, 0): the ground ports sit at the origin
        graph.connect(f"rocker.B_{axis}", f"o4.first_{axis}")
        graph.connect(f"o4.second_{axis}", f"rocker_base.{axis}")
    graph.instantiate("motor", applied_effort(), inputs={"value": "2*(6.3 - crank.w.f)"})
    graph.connect("motor.port", "crank.w")
    return graph
