"""The rigid platform's load path against an independent statics solution (issue 12 s. 3).

Reference: the free-body equilibrium of every link, the slider and the rigid platform of
the n-stage lift, written here from the geometry of paper-notes s. 2 only (no bondlift
code), solved with numpy as one square linear system for the pin forces and the
holding slider force. The platform's centre of mass sits at ``a`` from the top pin
towards the roller; the roller carries vertical force only.

Notes
-----
Tolerances, test by test:

- exact formulation, t = 0 row of :func:`~bondlift.scissor.simulation.run` (the run
  starts in static equilibrium and the reference equals the start height, so it stays
  there): every pin-force column within 1e-6 of the largest pin force of the lift
  (relative; components that vanish, like the top pin's x, make a per-column relative
  bound meaningless). The multipliers are solved from the model's equations to
  round-off, measured ~1e-12.
- parasitic formulation, same row: the same 1e-6. The static pin deflections are gap
  states; the positions start at the nominal geometry, so the equilibrium solver
  meets the same statics to its own tolerance (measured ~1e-11), not to F / k.
- exact against parasitic, same row: within 1e-6 of the largest pin force.
- the platform's own balance: roller W a / s and top pin W (1 - a / s) within 1e-9
  relative, top pin x within 1e-9 W.
"""

import numpy as np
import pytest

from bondlift.errors import ModelError
from bondlift.scissor.geometry import static_slider_force
from bondlift.scissor.loads import lift_loads
from bondlift.scissor.model import LiftDesign, joint_names
from bondlift.scissor.simulation import pin_force_columns, prepare, run
from bondlift.scissor.spec import lift_to_dict, parse_lift, with_overrides

LIFT = """\
scissor_lift:
  name: platform-loads
  stages: {stages}
  gravity: 9.81 m/s^2
  link: {{length: 4 m, mass: 45 kg}}
  platform: {{mass: 550 kg{load}}}
  slider: {{mass: 15 kg, friction: 0 N*s/m}}
  joints: {{stiffness: 1e9 N/m, damping: 2e5 N*s/m}}
  drive:
    type: motor
    motor: {{resistance: 0.1 ohm, inductance: 0.5 mH, torque_constant: 0.2 N*m/A,
            rotor_inertia: 5e-5 kg*m^2, viscous_friction: 1e-4 N*m*s/rad}}
    gear_ratio: 10
    screw_lead: 10 mm
  controller: {{kp: 400 V/m, ti: 5 s, td: 0.1 s, tameness: 0.1, voltage_limit: 48 V}}
scenario:
  initial_height: {height} m
  target_height: {height} m
  duration: 0.02 s
  output_step: 0.01 s
  formulation: {formulation}
"""

LOAD_FRACTIONS = (0.2, 0.5, 0.8)  # a / L
HEIGHT_FRACTIONS = (0.2, 0.45, 0.7, 0.9)  # H / (n L)
TOLERANCE = 1e-6  # of the largest pin force; see the module notes


def lift(stages=2, formulation="exact", height=5.0, load_position=None):
    load = "" if load_position is None else f", load_position: {load_position!r} m"
    return parse_lift(LIFT.format(stages=stages, formulation=formulation, height=height,
                                  load=load))


# ------------------------------------------------------------------ the reference
def independent_statics(stages, length, link_mass, platform_mass, gravity, a, height):
    """Pin forces (N) of the lift at rest at ``height`` (m), by free-body equilibrium.

    Every joint force is the force on the joint's second body by its first (global x
    along the base away from the fixed pin, y up); the first body feels the opposite.

    Returns
    -------
    forces : dict
        ``pin_force_<joint>_<axis>`` to value (N).
    slider_force : float
        The drive force on the slider (N, +x) that holds the lift.
    """
    n, L = stages, length
    theta = np.arcsin(height / (n * L))
    s, h = L * np.cos(theta), L * np.sin(theta)
    # points of the bodies (global); links: bottom, centre, top
    bodies = {}
    for i in range(1, n + 1):
        centre = np.array([s / 2, (i - 0.5) * h])
        bodies[f"A{i}"] = {"centre": centre, "bottom": np.array([0.0, (i - 1) * h]),
                           "top": np.array([s, i * h]), "mass": link_mass}
        bodies[f"B{i}"] = {"centre": centre, "bottom": np.array([s, (i - 1) * h]),
                           "top": np.array([0.0, i * h]), "mass": link_mass}
    bodies["platform"] = {"centre": np.array([a, n * h]), "pin": np.array([0.0, n * h]),
                          "roller": np.array([s, n * h]), "mass": platform_mass}
    # joint: (first body, its point, second body, its point, axes); ground and slider
    # are None points (the slider is a point, the ground has no equation)
    joints = [("fixed", None, None, "A1", "bottom", "xy"),
              ("slide", "B1", "bottom", "slider", None, "xy")]
    for i in range(1, n + 1):
        joints.append((f"cross{i}", f"A{i}", "centre", f"B{i}", "centre", "xy"))
        if i < n:
            joints.append((f"knee_right{i}", f"A{i}", "top", f"B{i + 1}", "bottom", "xy"))
            joints.append((f"knee_left{i}", f"B{i}", "top", f"A{i + 1}", "bottom", "xy"))
    joints.append(("top_pin", f"B{n}", "top", "platform", "pin", "xy"))
    joints.append(("roller", f"A{n}", "top", "platform", "roller", "y"))
    unknowns = [f"pin_force_{j[0]}_{axis}" for j in joints for axis in j[5]]
    unknowns.append("slider_force")
    column = {name: k for k, name in enumerate(unknowns)}
    rows = {}  # equation name -> row
    rhs = {}

    def row(name):
        return rows.setdefault(name, np.zeros(len(unknowns)))

    for name, body in bodies.items():
        row(f"{name}.x")
        row(f"{name}.y")
        row(f"{name}.moment")
        rhs[f"{name}.y"] = body["mass"] * gravity  # sum of forces = m g up
    row("slider.x")
    row("slider.x")[column["slider_force"]] = 1.0
    for name, first, first_point, second, second_point, axes in joints:
        for body, point, sign in ((first, first_point, -1.0), (second, second_point, 1.0)):
            if body is None or body == "slider":
                if body == "slider" and "x" in axes:
                    row("slider.x")[column[f"pin_force_{name}_x"]] += sign
                continue
            arm = bodies[body][point] - bodies[body]["centre"]
            for axis in axes:
                k = column[f"pin_force_{name}_{axis}"]
                row(f"{body}.{axis}")[k] += sign
                # moment about the centre: r x F = r_x F_y - r_y F_x
                row(f"{body}.moment")[k] += sign * (arm[0] if axis == "y" else -arm[1])
    names = list(rows)
    matrix = np.array([rows[name] for name in names])
    vector = np.array([rhs.get(name, 0.0) for name in names])
    assert matrix.shape == (len(unknowns), len(unknowns))  # statically determinate
    solution = np.linalg.solve(matrix, vector)
    assert np.allclose(matrix @ solution, vector, rtol=0, atol=1e-9 * np.abs(vector).max())
    forces = dict(zip(unknowns[:-1], solution[:-1], strict=True))
    return forces, float(solution[-1])


def test_the_reference_is_the_classic_holding_force_and_lever_rule():
    # the reference's own check: the holding force is the virtual-work closed form
    # whatever a is, and the platform splits its weight by the lever rule
    n, L, m, M, g = 2, 4.0, 45.0, 550.0, 9.81
    for a in (0.0, 0.8, 2.0, 3.2, 4.0):
        forces, slider_force = independent_statics(n, L, m, M, g, a, 5.0)
        theta = np.arcsin(5.0 / (n * L))
        expected = static_slider_force(theta, n, M * g, 2 * n * m * g)
        assert slider_force == pytest.approx(expected, rel=1e-12)
        s = L * np.cos(theta)
        assert forces["pin_force_roller_y"] == pytest.approx(M * g * a / s, rel=1e-12)
        assert forces["pin_force_top_pin_y"] == pytest.approx(M * g * (1 - a / s),
                                                              rel=1e-12, abs=1e-9)
        support = forces["pin_force_fixed_y"] - forces["pin_force_slide_y"]
        assert support == pytest.approx((M + 2 * n * m) * g, rel=1e-12)


# ------------------------------------------------------------------ bondlift against it
@pytest.fixture(scope="module", params=["exact", "parasitic"])
def prepared(request):
    """One compiled 2-stage lift per formulation; designs are parameter changes."""
    return prepare(lift(formulation=request.param))


def static_rows(prepared, a, height):
    spec = with_overrides(prepared.spec, {"platform.load_position": a,
                                          "scenario.initial_height": height,
                                          "scenario.target_height": height})
    lift_run = run(prepared.for_design(spec), rtol=1e-10, atol=1e-12)
    return spec, lift_run.series


def reference_of(spec):
    return independent_statics(spec.stages, spec.link.length, spec.link.mass,
                               spec.platform.mass, spec.gravity,
                               spec.platform.load_position, spec.scenario.initial_height)


MEASURED: dict = {}


@pytest.mark.parametrize("load", LOAD_FRACTIONS)
@pytest.mark.parametrize("height", HEIGHT_FRACTIONS)
def test_static_pin_forces_match_the_independent_statics(prepared, load, height):
    spec0 = prepared.spec
    L = spec0.link.length
    spec, series = static_rows(prepared, load * L, height * spec0.stages * L)
    forces, _ = reference_of(spec)
    columns = pin_force_columns(spec.stages, spec.scenario.formulation)
    assert sorted(columns) == sorted(forces)
    scale = max(abs(v) for v in forces.values())
    worst = max(abs(series[c][0] - forces[c]) for c in columns) / scale
    MEASURED[(spec.scenario.formulation, load, height)] = worst
    assert worst < TOLERANCE, {c: (series[c][0], forces[c]) for c in columns}
    # the lever rule on the platform itself
    W = spec.platform.mass * spec.gravity
    s = L * np.cos(np.arcsin(height))
    a = load * L
    assert series["pin_force_roller_y"][0] == pytest.approx(W * a / s, rel=1e-9)
    assert series["pin_force_top_pin_y"][0] == pytest.approx(W * (1 - a / s), rel=1e-9,
                                                             abs=1e-9 * W)
    assert abs(series["pin_force_top_pin_x"][0]) < 1e-9 * W
    # the target equals the start: the run stays in the same static state
    assert abs(series["platform_height"][-1] - series["platform_height"][0]) < 1e-9


def test_exact_and_parasitic_agree_at_an_off_centre_load():
    L = 4.0
    for a in (0.2 * L, 0.8 * L):
        rows = {}
        for formulation in ("exact", "parasitic"):
            prepared_lift = prepare(lift(formulation=formulation, load_position=a))
            rows[formulation] = run(prepared_lift).series
        columns = pin_force_columns(2, "exact")
        assert columns == pin_force_columns(2, "parasitic")  # the same load path
        scale = max(abs(rows["exact"][c][0]) for c in columns)
        for column in columns:
            difference = abs(rows["exact"][column][0] - rows["parasitic"][column][0])
            assert difference < TOLERANCE * scale, column


def test_three_stage_exact_lift_matches_the_independent_statics():
    spec = lift(stages=3, height=7.0, load_position=0.8)
    series = run(prepare(spec)).series
    forces, _ = reference_of(spec)
    scale = max(abs(v) for v in forces.values())
    for column, value in forces.items():
        assert abs(series[column][0] - value) < TOLERANCE * scale, column


# ------------------------------------------------------------------ the lift-file key
def test_load_position_defaults_to_half_the_link_and_round_trips():
    spec = lift()
    assert spec.platform.load_position is None
    assert LiftDesign(2, 4.0, 45.0, 550.0, 15.0).load_position == 2.0
    given = lift(load_position=0.8)
    assert given.platform.load_position == 0.8
    assert lift_to_dict(given)["scissor_lift"]["platform"]["load_position"] == 0.8
    assert "load_position" not in lift_to_dict(spec)["scissor_lift"]["platform"]
    centimetres = with_overrides(spec, {"platform.load_position": "80 cm"})
    assert centimetres.platform.load_position == pytest.approx(0.8)


@pytest.mark.parametrize("position", [-0.1, 4.5])
def test_load_position_off_the_platform_is_refused(position):
    with pytest.raises(ModelError) as caught:
        lift(load_position=position)
    assert caught.value.where == "scissor_lift.platform.load_position"
    assert "0 m <= a <= L = 4 m" in caught.value.message
    with pytest.raises(ModelError, match="platform_load_position"):
        LiftDesign(2, 4.0, 45.0, 550.0, 15.0, platform_load_position=position)


def test_load_position_is_a_parameter_of_the_compiled_lift(prepared):
    assert "platform_load_position" in prepared.model.parameter_names
    spec = with_overrides(prepared.spec, {"platform.load_position": 1.0})
    assert prepared.for_design(spec).parameters["platform_load_position"] == 1.0


def test_both_formulations_have_the_same_joints():
    assert joint_names(3, "exact") == joint_names(3, "parasitic")
    assert joint_names(1, "exact")[-2:] == ["top_pin", "roller"]


def test_measured_agreement_is_reported():
    # not a check: prints the worst relative difference per formulation (pytest -s)
    for formulation in ("exact", "parasitic"):
        values = [v for k, v in MEASURED.items() if k[0] == formulation]
        if values:
            print(f"{formulation}: worst pin-force difference {max(values):.2e} of the "
                  f"largest pin force over {len(values)} designs")


def test_link_loads_of_an_exact_move_are_in_dynamic_equilibrium():
    # the paper-sized lift stepping 5 -> 5.3 m: with their inertial loads (from theta'
    # and theta'' of the platform series) the links' free bodies balance the model's pin
    # forces to round-off (measured 2e-15 of the largest pin force); quasi-statically (3e-2)
    # they do not during the start transient, so the inertial loads matter there
    spec = with_overrides(lift(), {"scenario.target_height": 5.3, "scenario.duration": 3.0})
    series = run(prepare(spec)).series
    dynamic = lift_loads(series, spec)
    assert max(link.imbalance for link in dynamic.links.values()) < 1e-9
    quasi_static = lift_loads(series, spec, inertia=False)
    assert max(link.imbalance for link in quasi_static.links.values()) > 1e-4
    # pins carry no moment: M = 0 at both ends of every link, all along the move
    for link in dynamic.links.values():
        moment = np.array(link.bending_moment)
        assert np.abs(moment[:, [0, -1]]).max() < 1e-9 * link.max_bending_moment.magnitude
    worst = dynamic.max_bending_moment
    assert worst["magnitude"] > 0 and 0.0 <= worst["time"] <= 3.0
    assert set(dynamic.pins) == set(joint_names(2, "exact"))
