"""Mechanisms assembled from the planar components."""

from __future__ import annotations

from bondlift.core.graph import BondGraph
from bondlift.library.planar import STANDARD_GRAVITY, ground, revolute_joint, rigid_link


def pin(graph: BondGraph, joint: str, first: str, second: str) -> None:
    """Connect joint instance ``joint`` between velocity ports ``first`` and ``second``.

    ``first`` and ``second`` are port stems such as ``"link1.B"`` or ``"base"``
    (their ``_x``/``_y`` ports, or ``.x``/``.y`` for a ground instance).
    """
    for axis in ("x", "y"):
        graph.connect(_port(graph, first, axis), f"{joint}.first_{axis}")
        graph.connect(f"{joint}.second_{axis}", _port(graph, second, axis))


def _port(graph: BondGraph, stem: str, axis: str) -> str:
    if stem in graph.instances and graph.instances[stem].component.name == "Ground":
        return f"{stem}.{axis}"
    return f"{stem}_{axis}"


def pendulum_chain(links: int = 5, length: float = 1.0, mass: float = 1.0,
                   stiffness: float = 1e7, damping: float = 2e3,
                   gravity: float = STANDARD_GRAVITY, positions: bool = False) -> BondGraph:
    """A chain of ``links`` uniform links pinned end to end, the first to the ground.

    Parameters
    ----------
    links
        Number of links.
    length, mass
        Link length (m) and mass (kg); inertia m L^2 / 12.
    stiffness, damping
        Parasitic pin stiffness (N/m) and damping (N s/m) per axis.
    gravity
        g (m/s^2), in -y.
    positions
        Also integrate link centre positions.

    Returns
    -------
    BondGraph
        Starts horizontal along +x and at rest: with ``positions=False``, 6 states
        per link (3 momenta, theta, 2 pin gaps): the stiff 30-state benchmark for 5.
    """
    chain = BondGraph(f"chain{links}")
    chain.instantiate("base", ground())
    for i in range(1, links + 1):
        chain.instantiate(f"link{i}", rigid_link(mass, length, gravity=gravity,
                                                 positions=positions))
        chain.instantiate(f"pin{i}", revolute_joint(stiffness, damping))
        pin(chain, f"pin{i}", "base" if i == 1 else f"link{i - 1}.B", f"link{i}.A")
    return chain
