"""Shared cases of the exact-loop tests (imported by them; not a test module)."""

from dataclasses import replace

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
