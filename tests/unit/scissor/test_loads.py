"""Link internal loads (bondlift.scissor.loads) against hand calculations.

Every expected value is worked out by hand in the test's comments (free bodies of one
link or one cut half); tolerances are round-off (1e-12 relative).
"""

import json
from types import SimpleNamespace

import numpy as np
import pytest

from bondlift.errors import ModelError
from bondlift.scissor.loads import lift_loads, link_internal_loads

REL = 1e-12


def test_horizontal_link_on_two_supports_with_a_centre_load():
    # L = 2 m, m = 10 kg, g = 10: weight 100 N; P = 400 N down at the centre; each end
    # support pushes up (100 + 400) / 2 = 250 N. Bottom half (u <= 0), d = u + 1:
    # V = 250 - 50 d, M = 250 d - 50 d^2 / 2, so M(0) = P L / 4 + m g L / 8 = 225 N m
    L, m, g, P = 2.0, 10.0, 10.0, 400.0
    u = np.linspace(-1.0, 1.0, 9)
    loads = link_internal_loads(L, m, 0.0, [(-1.0, 0.0, 250.0), (0.0, 0.0, -P),
                                            (1.0, 0.0, 250.0)], u, gravity=g)
    d = u + 1.0
    left = u < 0
    assert np.allclose(loads.bending_moment[0, left], (250 * d - 25 * d**2)[left], rtol=REL)
    assert np.allclose(loads.shear_force[0, left], (250 - 50 * d)[left], rtol=REL)
    assert loads.bending_moment[0, 4] == pytest.approx(P * L / 4 + m * g * L / 8, rel=REL)
    # symmetric about the centre, zero at the ends, no axial force
    assert np.allclose(loads.bending_moment[0], loads.bending_moment[0, ::-1], atol=1e-9)
    assert abs(loads.bending_moment[0, 0]) < 1e-12 and abs(loads.bending_moment[0, -1]) < 1e-9
    assert np.allclose(loads.axial_force, 0.0, atol=1e-12)
    assert loads.imbalance[0] < 1e-12


def test_inclined_link_in_pure_tension():
    # massless, at 30 deg, pulled apart by T = 1 kN along its axis at both ends
    phi, T = np.radians(30.0), 1000.0
    e = np.array([np.cos(phi), np.sin(phi)])
    loads = link_internal_loads(3.0, 0.0, phi, [(-1.5, *(-T * e)), (1.5, *(T * e))],
                                np.linspace(-1.5, 1.5, 7))
    assert np.allclose(loads.axial_force, T, rtol=REL)
    assert np.allclose(loads.shear_force, 0.0, atol=1e-9)
    assert np.allclose(loads.bending_moment, 0.0, atol=1e-9)


def test_inclined_heavy_link_on_vertical_end_supports():
    # each end pushes up m g / 2; the weight's normal part m g cos(phi) is a uniform line
    # load: M(0) = m g L cos(phi) / 8. Its axial part: the bottom end is compressed by
    # (m g / 2) sin(phi), the top end hangs in tension by the same
    L, m, g, phi = 4.0, 45.0, 9.81, np.radians(40.0)
    W = m * g
    loads = link_internal_loads(L, m, phi, [(-2.0, 0.0, W / 2), (2.0, 0.0, W / 2)],
                                [-2.0, 0.0, 2.0], gravity=g)
    assert loads.bending_moment[0, 1] == pytest.approx(W * L * np.cos(phi) / 8, rel=REL)
    assert loads.axial_force[0, 0] == pytest.approx(-W / 2 * np.sin(phi), rel=REL)
    assert loads.axial_force[0, 2] == pytest.approx(W / 2 * np.sin(phi), rel=REL)
    assert loads.shear_force[0, 0] == pytest.approx(W / 2 * np.cos(phi), rel=REL)


def test_spinning_link_carries_the_centripetal_tension():
    # no gravity, no pins, spinning at w about its centre: N(u) = (m/L) w^2 (L^2/4 - u^2)/2
    L, m, w = 2.0, 6.0, 3.0
    u = np.linspace(-1.0, 1.0, 11)
    loads = link_internal_loads(L, m, 0.7, [], u, gravity=0.0, angular_velocity=w)
    assert np.allclose(loads.axial_force[0], m / L * w**2 * (L**2 / 4 - u**2) / 2,
                       rtol=REL, atol=1e-12)
    assert np.allclose(loads.bending_moment, 0.0, atol=1e-12)


def test_link_swung_about_its_bottom_end_by_a_force_at_its_top():
    # pinned at A (a = -L/2), pushed by P along its normal n at B, from rest, no gravity:
    # alpha = P L / (m L^2 / 3) = 3 P / (m L), a_G = alpha L / 2 along n, pin reaction at
    # A: m a_G - P = P / 2 along n. Moment at the centre (bottom half: the pin's -P L / 4
    # plus the inertial line load's P L / 16): M(0) = 3 P L / 16
    L, m, P, phi = 2.0, 3.0, 60.0, np.radians(25.0)
    normal = np.array([-np.sin(phi), np.cos(phi)])
    alpha = 3 * P / (m * L)
    centre = alpha * L / 2 * normal
    loads = link_internal_loads(L, m, phi, [(-1.0, *(P / 2 * normal)), (1.0, *(P * normal))],
                                [-1.0, 0.0, 1.0], gravity=0.0,
                                centre_acceleration=tuple(centre),
                                angular_acceleration=alpha)
    assert loads.bending_moment[0, 1] == pytest.approx(3 * P * L / 16, rel=REL)
    assert loads.imbalance[0] < 1e-12 * P


def test_stations_off_the_link_are_refused():
    with pytest.raises(ModelError, match="stations"):
        link_internal_loads(2.0, 1.0, 0.0, [], [-1.5, 0.0])


def one_stage_static_series(heights, L, W):
    """Hand statics of a 1-stage lift with massless links, platform weight W (N) centred
    on s/2: platform on the top pin and roller W/2 each; fixed pin on A1 (W cot, W/2);
    cross pin on B1 (W cot, 0); slide pin on the slider (W cot, -W/2)."""
    theta = np.arcsin(np.asarray(heights) / L)
    cot = 1 / np.tan(theta)
    zero = np.zeros_like(theta)
    return {
        "time": np.arange(len(theta), dtype=float), "link_angle": theta,
        "platform_height": np.asarray(heights, float),
        "pin_force_fixed_x": W * cot, "pin_force_fixed_y": W / 2 + zero,
        "pin_force_slide_x": W * cot, "pin_force_slide_y": -W / 2 + zero,
        "pin_force_cross1_x": W * cot, "pin_force_cross1_y": zero,
        "pin_force_top_pin_x": zero, "pin_force_top_pin_y": W / 2 + zero,
        "pin_force_roller_y": W / 2 + zero,
    }


def test_lift_loads_of_a_one_stage_lift_against_the_hand_statics():
    # the top half of A1 is a cantilever from the cross pin carrying the roller's W/2 at
    # a horizontal lever (L/2) cos(theta): M(0) = -W L cos(theta) / 4 (clockwise on the
    # bottom half); the top half is compressed by (W/2) sin(theta)
    L, W = 2.0, 1000.0
    heights = [0.4, 1.0, 1.6]
    series = one_stage_static_series(heights, L, W)
    spec = SimpleNamespace(stages=1, link=SimpleNamespace(length=L, mass=0.0), gravity=9.81)
    loads = lift_loads(series, spec, stations=5, inertia=False)
    theta = series["link_angle"]
    link = loads.links["A1"]
    assert link.stations.tolist() == [-1.0, -0.5, 0.0, 0.5, 1.0]
    moment = np.array(link.bending_moment)
    assert np.allclose(moment[:, 2], -W * L * np.cos(theta) / 4, rtol=REL)
    assert np.allclose(moment[:, [0, -1]], 0.0, atol=1e-9)
    assert np.allclose(np.array(link.axial_force)[:, 3], -W / 2 * np.sin(theta), rtol=REL)
    assert link.imbalance < 1e-12
    # B1 mirrors A1: its top half carries the top pin's W/2 the other way
    assert np.allclose(np.array(loads.links["B1"].bending_moment)[:, 2],
                       W * L * np.cos(theta) / 4, rtol=REL)
    # the largest moment is at the lowest height (largest cos), at the centre
    worst = link.max_bending_moment
    assert worst.magnitude == pytest.approx(W * L * np.cos(theta[0]) / 4, rel=REL)
    assert (worst.time, worst.platform_height, worst.position) == (0.0, 0.4, 0.0)
    # the cross pin's resultant W cot(theta) peaks at the lowest height too
    cross = loads.pins["cross1"].max_force
    assert cross.magnitude == pytest.approx(W / np.tan(theta[0]), rel=REL)
    assert cross.platform_height == 0.4
    assert loads.pins["roller"].max_force.magnitude == pytest.approx(W / 2, rel=REL)
    assert loads.max_bending_moment["link"] in ("A1", "B1")
    # plain data: JSON through as_dict, with or without the distributions
    assert json.loads(json.dumps(loads.as_dict()))["links"]["A1"]["stations"][2] == 0.0
    assert "bending_moment" not in loads.as_dict(distributions=False)["links"]["A1"]


def test_lift_loads_name_what_is_missing():
    L, W = 2.0, 1000.0
    series = one_stage_static_series([1.0], L, W)
    spec = SimpleNamespace(stages=1, link=SimpleNamespace(length=L, mass=1.0), gravity=9.81)
    with pytest.raises(ModelError, match="platform_velocity"):
        lift_loads(series, spec)  # inertial loads need the platform's velocity
    del series["pin_force_cross1_y"]
    with pytest.raises(ModelError, match="pin_force_cross1_y"):
        lift_loads(series, spec, inertia=False)
    with pytest.raises(ModelError, match="stations"):
        lift_loads(one_stage_static_series([1.0], L, W), spec, stations=4, inertia=False)
