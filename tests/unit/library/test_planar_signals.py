"""The planar domain's published signals and sensors, against closed forms.

References (closed forms, rtol 1e-10 runs):
- a slider of mass m pushed by a constant force F against viscous friction b from rest:
  v(t) = F/b (1 - exp(-b t / m)), a(t) = F/m exp(-b t / m);
- a free rigid body under gravity g and a constant torque T about its centre:
  centre acceleration (0, -g), angular acceleration T / J, angular velocity T t / J;
- a velocity and a displacement sensor on a point mass falling from rest: -g t and
  -g t^2 / 2, and the sensors draw no power (the fall is unchanged).
"""

import math

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.library import (
    COMPONENTS,
    applied_effort,
    displacement_sensor,
    point_mass,
    rigid_link,
    slider,
    velocity_port,
    velocity_sensor,
)
from bondlift.units import STANDARD_GRAVITY


def run(graph, t_end=1.0, dt=0.1):
    return simulate(compile_system(derive_equations(graph)), t_end, dt, rtol=1e-10,
                    atol=1e-12)


def test_slider_publishes_velocity_and_acceleration():
    m, b, force = 3.0, 2.0, 5.0
    graph = BondGraph("pushed_slider")
    graph.instantiate("block", slider(m, friction=b))
    graph.instantiate("push", applied_effort(), inputs={"value": force})
    graph.connect("push.port", "block.x")
    result = run(graph)
    decay = np.exp(-b * result.time / m)
    assert result["block.velocity"] == pytest.approx(force / b * (1 - decay), abs=1e-9)
    assert result["block.acceleration"] == pytest.approx(force / m * decay, abs=1e-9)


def test_rigid_link_publishes_centre_and_angular_motion():
    m, J, torque = 2.0, 0.5, 0.3
    graph = BondGraph("spun_body")
    graph.instantiate("body", rigid_link(m, inertia=J, ports={"P": (0.1, 0.0)}))
    graph.instantiate("spin", applied_effort(), inputs={"value": torque})
    graph.connect("spin.port", "body.w")
    result = run(graph)
    assert result["body.alpha"] == pytest.approx(np.full_like(result.time, torque / J))
    assert result["body.omega"] == pytest.approx(torque / J * result.time, abs=1e-9)
    assert result["body.y_acceleration"] == pytest.approx(
        np.full_like(result.time, -STANDARD_GRAVITY))
    assert result["body.x_velocity"] == pytest.approx(0 * result.time, abs=1e-12)
    assert result["body.y_velocity"] == pytest.approx(-STANDARD_GRAVITY * result.time,
                                                      abs=1e-9)


def test_sensors_read_a_fall_without_changing_it():
    graph = BondGraph("watched_fall")
    graph.instantiate("mass", point_mass(1.5))
    graph.instantiate("speed", velocity_sensor())
    graph.instantiate("drop", displacement_sensor(initial="0 m"))
    graph.connect(velocity_port(graph, "mass", "y"), "speed.port")
    graph.connect(velocity_port(graph, "mass", "y"), "drop.port")
    result = run(graph)
    g, t = STANDARD_GRAVITY, result.time
    assert result["speed.velocity"] == pytest.approx(-g * t, abs=1e-9)
    assert result["drop.displacement"] == pytest.approx(-g * t**2 / 2, abs=1e-9)
    assert result["mass.y_acceleration"] == pytest.approx(np.full_like(t, -g))
    assert math.isclose(result["mass.y_velocity"][-1], -g * t[-1], abs_tol=1e-9)


def test_velocity_port_names_points_by_structure_not_by_name():
    graph = BondGraph("mechanism")
    graph.instantiate("anchor", slider(1.0))           # a one-point component
    graph.instantiate("bar", rigid_link(1.0, 1.0))     # a multi-point body
    assert velocity_port(graph, "anchor", "x") == "anchor.x"
    assert velocity_port(graph, "bar.B", "y") == "bar.B_y"


def test_sensors_are_netlist_components():
    assert COMPONENTS["VelocitySensor"] is velocity_sensor
    assert COMPONENTS["DisplacementSensor"] is displacement_sensor


def test_curated_namespace_resolves_every_name():
    import bondlift.library as library

    for name in library.__all__:
        assert getattr(library, name) is not None, name
    with pytest.raises(AttributeError):
        _ = library.no_such_component
