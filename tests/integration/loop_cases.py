"""Shared cases of the exact-loop tests (imported by them; not a test module)."""

from dataclasses import replace

import numpy as np

from bondlift.library.planar import applied_effort, slider_crank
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
