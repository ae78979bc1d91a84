"""Closed-form kinematics and statics of the n-stage scissor lift (paper-notes s. 2).

All links have length L and cross at their midpoints; theta is every link's angle to
the horizontal. Platform height ``H = n L sin(theta)``; slider position
``s = L cos(theta)`` from the fixed pin.
"""

from __future__ import annotations

import numpy as np

from bondlift.errors import ModelError


def angle_at_height(height: float, stages: int, length: float) -> float:
    """Link angle theta (rad) that puts the platform at ``height`` (m).

    Parameters
    ----------
    height
        Platform height H (m).
    stages
        Number of stages n.
    length
        Link length L (m).

    Raises
    ------
    ModelError
        If ``height`` is outside the reachable range 0 < H < n L.
    """
    reach = stages * length
    if not 0.0 < height < reach:
        raise ModelError(f"height {height:g} m is outside the reachable range 0 < H < "
                         f"{reach:g} m (n L for {stages} stage(s) of {length:g} m)", "height")
    return float(np.arcsin(height / reach))


def platform_height(theta, stages: int, length: float):
    """H = n L sin(theta) (m).

    Parameters
    ----------
    theta
        Lift angle(s) theta (rad).
    stages
        Number of stages n.
    length
        Link length L (m).
    """
    return stages * length * np.sin(theta)


def slider_position(theta, length: float):
    """s = L cos(theta) (m), from the fixed pin.

    Parameters
    ----------
    theta
        Lift angle(s) theta (rad).
    length
        Link length L (m).
    """
    return length * np.cos(theta)


def height_per_slider_travel(theta, stages: int):
    """dH/ds = -n cot(theta) (dimensionless).

    Parameters
    ----------
    theta
        Lift angle(s) theta (rad).
    stages
        Number of stages n.
    """
    return -stages / np.tan(theta)


def static_slider_force(theta, stages: int, platform_weight: float, links_weight: float):
    """Horizontal slider force (N, +x away from the fixed pin) that holds the lift still.

    ``F = -n (W + W_a/2) cot(theta)`` with W the platform + payload weight (N) and W_a
    the weight of all 2n links (N). Negative: the actuator pulls.

    Parameters
    ----------
    theta
        Lift angle(s) theta (rad).
    stages
        Number of stages n.
    platform_weight
        Weight W of the platform and payload (N).
    links_weight
        Weight W_a of all 2n links (N).
    """
    return -stages * (platform_weight + links_weight / 2.0) / np.tan(theta)
