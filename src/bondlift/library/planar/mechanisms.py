"""Mechanisms assembled from the planar components: a pendulum chain and a slider-crank."""

from __future__ import annotations

import math

from bondlift.core.graph import BondGraph
from bondlift.library.planar.components import revolute_joint, rigid_link, slider
from bondlift.library.planar.ports import pin
from bondlift.library.planar.sources import ground
from bondlift.units import STANDARD_GRAVITY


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


def slider_crank(crank: float = 0.1, rod: float = 0.3, theta0: float = 0.3,
                 masses: tuple[float, float, float] = (1.0, 2.0, 3.0),
                 stiffness: float | None = None, damping: float = 0.0) -> BondGraph:
    """A slider-crank: crank pinned to the ground at the origin, rod, block on the x axis.

    Parameters
    ----------
    crank, rod
        Crank and rod lengths (m); ``rod > crank``.
    theta0
        Initial crank angle (rad); the rod starts on the branch with the block at +x.
    masses
        Crank, rod and block masses (kg).
    stiffness, damping
        Pin stiffness (N/m) and damping (N s/m) per axis; ``None`` for ideal pins.

    Returns
    -------
    BondGraph
        At rest, with gravity. The crank's angular port ``crank.w`` is free for a drive
        (e.g. an ``applied_effort``); the block's position is ``block.position``.
    """
    graph = BondGraph("slider_crank")
    graph.instantiate("base", ground())
    bx, by = crank * math.cos(theta0), crank * math.sin(theta0)
    phi = -math.asin(by / rod)
    graph.instantiate("crank", rigid_link(masses[0], crank, theta0=theta0, x0=bx / 2,
                                          y0=by / 2))
    graph.instantiate("rod", rigid_link(masses[1], rod, theta0=phi,
                                        x0=bx + rod / 2 * math.cos(phi),
                                        y0=by + rod / 2 * math.sin(phi)))
    graph.instantiate("block", slider(masses[2], 0.0, bx + rod * math.cos(phi)))
    for joint in ("p0", "p1", "p2"):
        graph.instantiate(joint, revolute_joint(stiffness, damping))
    pin(graph, "p0", "base", "crank.A")
    pin(graph, "p1", "crank.B", "rod.A")
    for axis in "xy":
        graph.connect(f"rod.B_{axis}", f"p2.first_{axis}")
        graph.connect(f"p2.second_{axis}", f"block.{axis}")
    return graph
