"""Small bond graphs shared by test modules (imported by them; not a test module)."""

from bondlift import BondGraph


def msd() -> BondGraph:
    """m q'' + c q' + k q = F step(0.5): m = 2 kg, k = 50 N/m, c = 1.5 N s/m, F = 10 N."""
    graph = BondGraph("msd")
    graph.parameter("m", "2 kg", minimum=0.0, strict=True)
    graph.parameter("k", "50 N/m")
    graph.add("force", "Se", effort="10*step(0.5)")
    graph.add("j", "1")
    graph.add("mass", "I", inertia="m")
    graph.add("spring", "C", stiffness="k")
    graph.add("damper", "R", resistance=1.5)
    graph.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        graph.connect("j", element)
    return graph
