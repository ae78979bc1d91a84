"""Actuator placement and statics (scissor/actuators.py) against references written here.

References: the lift's potential energy summed body by body from explicitly constructed
link end points, and the actuator length from the same construction, both differentiated
by a five-point central difference (step 1e-3 rad, error ~1e-13 relative); the classic
bottom-actuator formula F = -n (W + W_a/2) cot(theta) of paper-notes s. 2.
"""

import numpy as np
import pytest

from bondlift.errors import BondliftError, ModelError
from bondlift.scissor.actuators import (
    Attachment,
    Placement,
    actuator_length,
    add_linear_actuator,
    attachment_from_dict,
    check_placement,
    static_actuator_force,
)

N, L, M_LINK, M_PLATFORM, G = 2, 4.0, 45.0, 550.0, 9.80665


def ends(theta):
    """Explicit end points of every link: name -> (lower end, upper end)."""
    s, h = L * np.cos(theta), L * np.sin(theta)
    points = {}
    for i in range(1, N + 1):
        points[f"A{i}"] = (np.array([0.0, (i - 1) * h]), np.array([s, i * h]))
        points[f"B{i}"] = (np.array([s, (i - 1) * h]), np.array([0.0, i * h]))
    return points


def point(spec, theta):
    s, h = L * np.cos(theta), L * np.sin(theta)
    kind = next(iter(spec))
    if kind == "ground":
        return np.array(spec["ground"], float)
    if kind == "slider":
        return np.array([s, 0.0]) + np.array(spec["slider"], float)
    if kind == "platform":
        return np.array([0.0, N * h]) + np.array(spec["platform"], float)
    lower, upper = ends(theta)[spec["link"]]
    axis = (upper - lower) / L
    normal = np.array([-axis[1], axis[0]])
    return lower + spec.get("at", 0.5) * (upper - lower) + spec.get("offset", 0.0) * normal


def potential(theta):
    centres = [(lower + upper) / 2 for lower, upper in ends(theta).values()]
    return G * (M_LINK * sum(c[1] for c in centres) + M_PLATFORM * N * L * np.sin(theta))


def derivative(f, theta, step=1e-3):
    return (f(theta - 2 * step) - 8 * f(theta - step) + 8 * f(theta + step)
            - f(theta + 2 * step)) / (12 * step)


PLACEMENTS = [
    ({"ground": [1.5, 0.15]}, {"link": "A1", "at": 0.5}),
    ({"ground": [0.3, 0.0]}, {"link": "B1", "at": 0.7, "offset": 0.1}),
    ({"slider": [-0.2, 0.1]}, {"link": "A1", "at": 0.3}),
    ({"ground": [2.0, 0.0]}, {"link": "A2", "at": 0.25, "offset": -0.05}),
    ({"link": "A1", "at": 0.2}, {"link": "B1", "at": 0.8}),
    ({"ground": [0.5, 0.0]}, {"platform": [1.0, -0.1]}),
]


@pytest.mark.parametrize("start, end", PLACEMENTS)
@pytest.mark.parametrize("height", [2.0, 4.0, 5.0, 6.5])
def test_static_force_is_that_of_virtual_work(start, end, height):
    theta = np.arcsin(height / (N * L))
    placement = Placement(attachment_from_dict(start, "from", N),
                          attachment_from_dict(end, "to", N))

    def span(angle):
        return float(np.linalg.norm(point(end, angle) - point(start, angle)))

    length, rate = actuator_length(placement, N, L, theta)
    assert length == pytest.approx(span(theta), rel=1e-12)
    assert rate == pytest.approx(derivative(span, theta), rel=1e-9, abs=1e-12)
    expected = derivative(potential, theta) / derivative(span, theta)
    force = static_actuator_force(placement, N, L, M_LINK, M_PLATFORM, G, theta)
    assert force == pytest.approx(expected, rel=1e-9)


def test_a_horizontal_pull_on_the_slider_is_the_bottom_actuator_formula():
    # an actuator from the slider pin to a far point on the base behind the fixed pin
    placement = Placement(Attachment("slider"), Attachment("ground", -100.0, 0.0))
    theta = np.radians(np.array([20.0, 38.0, 55.0]))
    force = static_actuator_force(placement, N, L, M_LINK, M_PLATFORM, G, theta)
    weight, links = M_PLATFORM * G, 2 * N * M_LINK * G
    classic = -N * (weight + links / 2) / np.tan(theta)  # on the slider, +x
    assert np.allclose(force, classic, rtol=1e-12)  # pushing apart pushes the slider +x


def test_a_dead_point_inside_the_range_is_refused_with_its_height():
    # the middle of A1 moves on a circle of radius L/2 about the fixed pin: its distance
    # to the base point (1, 1) is stationary where A1 points at it, theta = 45 deg,
    # H = n L sin(45 deg) = 5.657 m
    placement = Placement(attachment_from_dict({"ground": [1.0, 1.0]}, "from", N),
                          attachment_from_dict({"link": "A1", "at": 0.5}, "to", N))
    with pytest.raises(ModelError, match=r"dead point at H = 5\.6[56] m"):
        check_placement(placement, N, L, 0.5, 7.5)
    check_placement(placement, N, L, 0.5, 5.0)  # below it: fine


def test_a_stroke_too_short_names_the_lengths_and_the_reachable_heights():
    placement = Placement(attachment_from_dict({"ground": [1.5, 0.15]}, "from", N),
                          attachment_from_dict({"link": "A1", "at": 0.5}, "to", N))
    with pytest.raises(ModelError, match=r"cylinder\.stroke.*needs [\d.]+-[\d.]+ m.*reaches"):
        check_placement(placement, N, L, 4.0, 6.0, stroke=(0.45, 0.9))
    check_placement(placement, N, L, 4.0, 6.0)  # without a stroke to respect: fine


@pytest.mark.parametrize("data, match", [
    ({"link": "A3", "at": 0.5}, "no link 'A3'"),
    ({"link": "A1", "at": 1.5}, "fraction"),
    ({"ground": [1.0]}, "two coordinates"),
    ({"floor": [1.0, 0.0]}, "exactly one of"),
    ({"ground": ["1 kg", 0.0]}, "ground"),
])
def test_bad_attachments_are_refused_naming_the_key(data, match):
    with pytest.raises(BondliftError, match=match):
        attachment_from_dict(data, "scissor_lift.drive.to", N)


# ------------------------------------------------------------------ in the bond graph
FALL_LIFT = """\
scissor_lift:
  name: inclined-force
  stages: 2
  link: {length: 4 m, mass: 45 kg}
  platform: {mass: 550 kg}
  slider: {mass: 15 kg}
  joints: {stiffness: 1e9 N/m, damping: 2e5 N*s/m}
  drive: {type: force, force: "0"}
scenario: {initial_height: 5 m, target_height: 5 m, duration: 0.5 s, output_step: 0.01 s}
"""


def reduced_fall(placement, force, theta0, times):
    """theta(t) of the reduced 1-DOF model under a constant actuator force (N, apart):
    M theta'' + M' theta'^2 / 2 + V' = F l'(theta)."""
    from scipy.integrate import solve_ivp

    from bondlift.scissor.reduced import ReducedLift

    body = ReducedLift(N, L, M_LINK, M_PLATFORM, 15.0, G)

    def rhs(t, y):
        theta, rate = y
        _, dl = actuator_length(placement, N, L, theta)
        generalised = force * float(dl)
        return [rate, (generalised - 0.5 * body.mass_derivative(theta) * rate**2
                       - body.potential_derivative(theta)) / body.mass(theta)]

    solution = solve_ivp(rhs, (times[0], times[-1]), [theta0, 0.0], t_eval=times,
                         method="DOP853", rtol=1e-11, atol=1e-13)
    return N * L * np.sin(solution.y[0])


@pytest.mark.parametrize("start, end", [PLACEMENTS[0], PLACEMENTS[2], PLACEMENTS[5]])
def test_a_fall_under_a_constant_inclined_force_matches_the_reduced_model(start, end):
    from bondlift import compile_system, derive_equations, simulate
    from bondlift.scissor.model import build_mechanism
    from bondlift.scissor.simulation import design_of
    from bondlift.scissor.spec import parse_lift

    spec = parse_lift(FALL_LIFT)
    placement = Placement(attachment_from_dict(start, "from", N),
                          attachment_from_dict(end, "to", N))
    theta0 = np.arcsin(5.0 / (N * L))
    holding = float(static_actuator_force(placement, N, L, M_LINK, M_PLATFORM, G, theta0))
    force = 0.8 * holding  # too weak: the lift falls
    lift = build_mechanism(design_of(spec), 5.0, "exact")
    line = add_linear_actuator(lift, placement, N)
    lift.add("push", "Se", effort=force)
    lift.connect("push", line)
    model = compile_system(derive_equations(lift))
    result = simulate(model, 0.5, 0.01, rtol=1e-10, atol=1e-12)
    expected = reduced_fall(placement, force, theta0, result.time)
    assert expected[-1] < 5.0 - 0.01  # it really falls
    assert np.abs(result["platform_height"] - expected).max() < 1e-7
    length, rate = actuator_length(placement, N, L, result["link_angle"])
    assert np.allclose(result["actuator_length"], length, rtol=1e-9)
    theta_rate = np.gradient(result["link_angle"], result.time)
    assert np.allclose(result["actuator_velocity"][5:-5], (rate * theta_rate)[5:-5],
                       rtol=1e-3, atol=1e-5)


# ------------------------------------------------------------ ends on the wrong side
def test_a_cylinder_that_would_have_to_pull_is_refused_with_the_heights():
    # the middle of A1, (L/2 cos, L/2 sin), and a base point (a, b): the length's rate
    # is L/2 (a sin(theta) - b cos(theta)) / l, negative for a point behind the fixed
    # pin (a < 0): the cylinder shortens as the lift rises, its force a pull
    behind = Placement(attachment_from_dict({"ground": [-0.5, 0.1]}, "from", N),
                       attachment_from_dict({"link": "A1", "at": 0.5}, "to", N))
    theta = np.arcsin(np.array([2.0, 6.0]) / (N * L))
    assert np.all(static_actuator_force(behind, N, L, M_LINK, M_PLATFORM, G, theta) < 0)
    with pytest.raises(ModelError, match=r"wrong side.*dl/dH = -[\d.]+ at H = 2 m.*"
                                         r"at H = 6 m.*pull"):
        check_placement(behind, N, L, 2.0, 6.0, pushes_only=True)
    check_placement(behind, N, L, 2.0, 6.0)  # a force or a screw jack may pull: fine
    ahead = Placement(attachment_from_dict({"ground": [1.5, 0.15]}, "from", N),
                      attachment_from_dict({"link": "A1", "at": 0.5}, "to", N))
    check_placement(ahead, N, L, 2.0, 6.0, pushes_only=True)  # pushes: fine


def test_ends_that_cross_are_a_dead_point_named_as_such():
    # a base point just inside the circle the middle of A1 moves on (radius L/2), at
    # 45 deg: between theta = 20 and 70 deg the link point passes beside it, the length
    # least at 45 deg (H = n L sin 45 deg = 5.657 m) and the line turning through about
    # 180 deg
    near = 0.95 * L / 2 * np.array([np.cos(np.pi / 4), np.sin(np.pi / 4)])
    placement = Placement(attachment_from_dict({"ground": list(near)}, "from", N),
                          attachment_from_dict({"link": "A1", "at": 0.5}, "to", N))
    low, high = N * L * np.sin(np.radians([20.0, 70.0]))
    with pytest.raises(ModelError, match=r"dead point at H = 5\.6[56] m.*least there: the "
                                         r"ends cross.*turns through 1[5-9]\d deg between "
                                         r"H = 2\.74 and 7\.52 m"):
        check_placement(placement, N, L, low, high)
    # a short range before the pass is fine
    check_placement(placement, N, L, low, N * L * np.sin(np.radians(40.0)))


def test_a_line_stretched_through_its_dead_centre_is_named_as_such():
    # a base point on the far side of the pin, (-1, -1): the distance to the middle of
    # A1 is greatest where A1 points away from it, theta = 45 deg
    placement = Placement(attachment_from_dict({"ground": [-1.0, -1.0]}, "from", N),
                          attachment_from_dict({"link": "A1", "at": 0.5}, "to", N))
    with pytest.raises(ModelError, match=r"dead point at H = 5\.6[56] m.*greatest there: "
                                         r"the line is stretched"):
        check_placement(placement, N, L, 2.0, 7.5)
