"""Sliding ports of a planar rigid body (a contact whose lever arm follows the motion).

Reference: a free body (no gravity) pushed by 1 N in y at a contact that slides along
it at a = t (m from the centre): the torque about the centre is a(t) cos(theta) x 1 N.
With J = 1e6 kg m^2 the body turns by theta < 2e-7 rad in 1 s (cos(theta) = 1 to
2e-14), so the angular momentum is t^2 / 2 (N m s) and the vertical momentum t (N s),
to the solver's tolerance (rtol 1e-10).
"""

import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError
from bondlift.library.planar import applied_effort, rigid_link


def test_sliding_port_lever_arm_follows_its_input():
    graph = BondGraph("pushed")
    graph.instantiate("body", rigid_link(2.0, inertia=1e6, ports={"contact": (0.0, 0.0)},
                                         gravity=0.0, sliding_ports=("contact",)),
                      inputs={"contact_a_in": "t"})
    graph.instantiate("push", applied_effort(), inputs={"value": 1.0})
    graph.connect("push.port", "body.contact_y")
    result = simulate(compile_system(derive_equations(graph)), 1.0, 0.25, rtol=1e-10,
                      atol=1e-12)
    assert result["body.pw.p"] == pytest.approx(result.time**2 / 2, abs=1e-9)
    assert result["body.py.p"] == pytest.approx(result.time, abs=1e-9)


def test_unknown_sliding_port_is_named():
    with pytest.raises(ModelError, match="roller"):
        rigid_link(1.0, 1.0, sliding_ports=("roller",))
