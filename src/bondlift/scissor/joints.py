"""The joints of an n-stage scissor lift: names, axes and the bodies each pin joins.

Layout as in :mod:`bondlift.scissor.model`, which builds the bond graph; this module
needs nothing of the bond-graph engine (no sympy), so that a stored lift (the model
store) reads its pin forces and link loads without it.
"""

from __future__ import annotations

from bondlift.errors import ModelError

JOINT_AXES = {"roller": "y"}


FORMULATIONS = ("parasitic", "exact")


def joint_names(stages: int, formulation: str = "parasitic") -> list[str]:
    """Names of the lift's joints, base to platform (the same in both formulations).

    The platform is a rigid body that can rotate, so the roller is a real constraint
    (it holds the platform's rotation) with ideal pins too, not a redundant one.

    Parameters
    ----------
    stages
        Number of stages n.
    formulation
        ``"parasitic"`` or ``"exact"`` (checked).

    Returns
    -------
    list of str
    """
    if formulation not in FORMULATIONS:
        raise ModelError(f"formulation must be one of {', '.join(FORMULATIONS)}, got "
                         f"{formulation!r}", "formulation")
    return [name for name, _, _ in joint_connections(stages)]


def joint_connections(stages: int) -> list[tuple[str, str, str]]:
    """Every joint of the lift as (name, first port, second port), base to platform.

    Ports are ``<link>.A`` (bottom end, a = -L/2 along the link), ``<link>.C`` (centre)
    and ``<link>.B`` (top end, a = +L/2), ``base`` (ground), ``slider``,
    ``platform.pin`` and ``platform.roller``. A joint's pin force acts on the body of the
    second port, its opposite on the first's. The order is :func:`joint_names`'.

    Parameters
    ----------
    stages
        Number of stages n.

    Returns
    -------
    list of tuple
    """
    n = int(stages)
    joints = [("fixed", "base", "A1.A"), ("slide", "B1.A", "slider")]
    for i in range(1, n + 1):
        joints.append((f"cross{i}", f"A{i}.C", f"B{i}.C"))
        if i < n:
            joints.append((f"knee_right{i}", f"A{i}.B", f"B{i + 1}.A"))
            joints.append((f"knee_left{i}", f"B{i}.B", f"A{i + 1}.A"))
    joints.append(("top_pin", f"B{n}.B", "platform.pin"))
    joints.append(("roller", f"A{n}.B", "platform.roller"))
    return joints
