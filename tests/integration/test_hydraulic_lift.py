"""The hydraulic lifting table (issue 13): a cylinder on an actuator line, pump, valves.

References: the static actuator force by virtual work (scissor/actuators.py, checked in
tests/unit/scissor/test_actuators.py) for the holding pressure; the quasi-static orifice
descent, solved here from ``Q = Cd A_v sqrt(2 p / rho)`` and the cylinder's force balance
``p A = F_static(theta) + c v`` (friction c, rod velocity v < 0), for the lowering speed.
"""

import numpy as np
import pytest

from bondlift.errors import ModelError
from bondlift.scissor.actuators import actuator_length, static_actuator_force
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run
from bondlift.scissor.spec import lift_to_dict, parse_lift, with_overrides


def table(**scenario):
    spec = load_preset("hydraulic-table")
    return with_overrides(spec, {f"scenario.{k}": v for k, v in scenario.items()})


def static_force(spec, theta):
    return static_actuator_force(spec.drive.placement, spec.stages, spec.link.length,
                                 spec.link.mass, spec.platform.mass, spec.gravity, theta)


def area(spec):
    return np.pi * spec.drive.cylinder.bore**2 / 4


def test_the_table_starts_with_the_pressure_that_holds_it():
    spec = table(target_height=1.5, duration=0.5)
    series = run(prepare(spec)).series
    theta0 = np.arcsin(1.5 / spec.max_height)
    expected = static_force(spec, theta0) / area(spec)
    assert series["cylinder_pressure"][0] == pytest.approx(expected, rel=1e-9)
    assert np.abs(series["platform_height"] - 1.5).max() < 1e-6  # held: pump off, valves shut


def test_raising_stops_at_the_target_and_the_check_valve_holds():
    spec = table()
    lift_run = run(prepare(spec))
    series = lift_run.series
    assert abs(series["platform_height"][-1] - 2.5) < 0.01
    # the level switch's smooth tail: Q (1 + tanh((H_t - H)/band - 2))/2, band 10 mm
    # (scissor/hydraulic_drive.py), a few per cent of the flow near the target
    tail = (1 + np.tanh((2.5 - series["platform_height"][-1]) / 0.01 - 2)) / 2
    assert series["pump_flow"][-1] == pytest.approx(spec.drive.pump.flow * tail, rel=1e-6)
    assert tail < 0.05
    theta = series["link_angle"][-1]
    assert series["cylinder_pressure"][-1] == pytest.approx(
        static_force(spec, theta) / area(spec), rel=0.01)
    length, _ = actuator_length(spec.drive.placement, 2, 2.0, series["link_angle"])
    assert np.allclose(series["cylinder_stroke"],
                       length - spec.drive.cylinder.closed_length, atol=1e-9)
    summary = lift_run.summary
    assert summary["peak_cylinder_pressure"] >= series["cylinder_pressure"].max()
    # the start-up surge is capped by the relief valve: p_c + s/2 + Q/G (smoothing 1 bar,
    # gradient 1e-10 m^3/s/Pa, the library's defaults)
    relief = spec.drive.pump.relief_pressure + 0.5e5 + spec.drive.pump.flow / 1e-10
    assert summary["peak_cylinder_pressure"] < relief


def quasi_static_descent(spec, theta):
    """Platform speed (m/s, down positive) of the orifice descent at lift angle theta."""
    drive = spec.drive
    valve, rho, c = drive.lowering_valve, drive.fluid.density, drive.cylinder.friction
    a = area(spec)
    _, dl = actuator_length(drive.placement, spec.stages, spec.link.length, theta)
    dl_dh = dl / (spec.stages * spec.link.length * np.cos(theta))
    rod = 0.0
    for _ in range(200):  # fixed point: rod speed <-> pressure
        pressure = (static_force(spec, theta) + c * rod) / a
        rod = -valve.discharge_coefficient * valve.area * np.sqrt(2 * pressure / rho) / a
    return -rod / dl_dh


def test_an_orifice_descent_follows_the_quasi_static_closed_form():
    spec = table(initial_height=2.5, target_height=1.5, duration=30)
    series = run(prepare(spec)).series
    middle = np.argmin(np.abs(series["platform_height"] - 2.0))
    expected = quasi_static_descent(spec, series["link_angle"][middle])
    # 2 %: the quasi-static form leaves out the oil's compression (V/beta dp/dt, about
    # 0.8 % of the flow here) and the platform's changing speed
    assert -series["platform_velocity"][middle] == pytest.approx(expected, rel=0.02)
    assert abs(series["platform_height"][-1] - 1.5) < 0.02
    assert series["valve_flow"][middle] > 0


def test_a_hose_rupture_is_reported_with_the_descent_after_it():
    text = lift_to_dict(table(initial_height=2.0, target_height=2.0, duration=3))
    text["scissor_lift"]["drive"]["hose_rupture"] = {"at": 1.0}
    from bondlift.errors import SimulationError
    from bondlift.scissor.spec import lift_from_dict

    with pytest.raises(SimulationError, match="singular flat") as error:
        run(prepare(lift_from_dict(text)))  # no rupture valve: it falls to the stop
    lift_run = error.value.partial_run
    summary = lift_run.summary
    assert summary["descent_speed_after_rupture"] > 0.15
    assert any("hose rupture at t = 1 s" in w and "fit a hose-rupture valve" in w
               for w in summary["warnings"])
    before = lift_run.series["time"] < 1.0
    assert np.abs(lift_run.series["platform_height"][before] - 2.0).max() < 1e-6


@pytest.mark.parametrize("change, match", [
    ({"cylinder": None}, "needs 'cylinder:"),
    ({"cylinder": {"bore": "63 mm", "closed_length": "0.9 m", "stroke": "0.1 m"}},
     "cylinder.stroke.*needs"),
    ({"cylinder": {"bore": "63 mm", "closed_length": "0.9 m", "stroke": "0.85 m",
                   "acting": "double"}}, r"cylinder\.rod: a double-acting cylinder needs "
     "its rod diameter"),
    # a bore written as a plain 50 (metres) where 50 mm was meant
    ({"cylinder": {"bore": 50, "closed_length": "0.9 m", "stroke": "0.85 m"}},
     r"cylinder\.bore: must lie in 0 < D <= 1 m \(a plain number is in metres"),
    # behind the fixed pin the cylinder shortens as the table rises: it would pull
    ({"from": {"ground": ["-0.3 m", "0.1 m"]}}, r"drive: the actuator's ends are on the "
     r"wrong side: .*dl/dH = -[\d.]+ at H = 1\.5 m, -[\d.]+ at H = 2\.5 m"),
])
def test_bad_hydraulic_drives_are_refused_naming_the_key(change, match):
    data = lift_to_dict(load_preset("hydraulic-table"))
    drive = data["scissor_lift"]["drive"]
    for key, value in change.items():
        if value is None:
            drive.pop(key)
        else:
            drive[key] = value
    from bondlift.scissor.spec import lift_from_dict

    with pytest.raises(ModelError, match=match):
        lift_from_dict(data)


def test_parse_of_the_issue_example_keys():
    spec = load_preset("hydraulic-table")
    assert spec.drive.cylinder.bore == pytest.approx(0.080)
    assert spec.drive.pump.flow == pytest.approx(5e-3 / 60)  # 5 L/min
    assert spec.drive.pump.relief_pressure == pytest.approx(250e5)
    assert parse_lift  # the file format is the one the issue shows (presets/hydraulic-table)


# ------------------------------------------------------- options of the circuit
def with_drive(spec, **sections):
    """``spec`` with drive sections replaced or added (lift-file mappings)."""
    from bondlift.scissor.spec import lift_from_dict

    data = lift_to_dict(spec)
    drive = data["scissor_lift"]["drive"]
    for key, value in sections.items():
        if isinstance(value, dict) and isinstance(drive.get(key), dict):
            drive[key] = {**drive[key], **value}
        else:
            drive[key] = value
    return lift_from_dict(data)


def rod_speed_and_rate(spec, series, index):
    """Rod velocity (m/s) and dl/dH (-) at an output sample."""
    _, dl = actuator_length(spec.drive.placement, spec.stages, spec.link.length,
                            series["link_angle"][index])
    dl_dh = dl / (spec.stages * spec.link.length * np.cos(series["link_angle"][index]))
    return series["platform_velocity"][index] * dl_dh, dl_dh


def test_a_double_acting_table_rises_against_the_rod_sides_back_pressure():
    spec = with_drive(table(), cylinder={"acting": "double"},
                      directional_valve={"area": "4 mm^2"})
    lift_run = run(prepare(spec))
    series, summary = lift_run.series, lift_run.summary
    assert abs(series["rod_pressure"][0]) < 1e-3  # the start: rod side at tank pressure
    theta0 = np.arcsin(1.5 / spec.max_height)
    assert series["cylinder_pressure"][0] == pytest.approx(
        static_force(spec, theta0) / area(spec), rel=1e-9)
    assert abs(series["platform_height"][-1] - 2.5) < 0.01
    # mid-raise, quasi-steady: the annulus empties through the valve's B-T passage at
    # its swept flow A_r v, so p_r = rho/2 (A_r v / (Cd A_T))^2, and the cap side
    # carries the static force, the seals' drag and the annulus: A p = F + c v + A_r p_r
    middle = np.argmin(np.abs(series["platform_height"] - 2.0))
    v, _ = rod_speed_and_rate(spec, series, middle)
    annulus = np.pi * (spec.drive.cylinder.bore**2 - spec.drive.cylinder.rod**2) / 4
    back = 870.0 / 2 * (annulus * v / (0.62 * 4e-6)) ** 2
    assert back > 1e5  # more than a bar: the small passage matters
    # 1 %: quasi-steady (the platform's acceleration and the oil's compression left out)
    assert series["rod_pressure"][middle] == pytest.approx(back, rel=1e-2)
    cap = (static_force(spec, series["link_angle"][middle])
           + spec.drive.cylinder.friction * v + annulus * back) / area(spec)
    assert series["cylinder_pressure"][middle] == pytest.approx(cap, rel=1e-2)
    assert summary["peak_rod_pressure"] >= series["rod_pressure"].max()


def test_a_double_acting_table_lowers_by_its_weight_the_rod_side_refilling():
    spec = with_drive(table(initial_height=2.5, target_height=1.5, duration=30),
                      cylinder={"acting": "double"}, directional_valve={"area": "10 mm^2"})
    lift_run = run(prepare(spec))
    series = lift_run.series
    assert abs(series["platform_height"][-1] - 1.5) < 0.02
    middle = np.argmin(np.abs(series["platform_height"] - 2.0))
    v, _ = rod_speed_and_rate(spec, series, middle)
    annulus = np.pi * (spec.drive.cylinder.bore**2 - spec.drive.cylinder.rod**2) / 4
    suction = -870.0 / 2 * (annulus * v / (0.62 * 10e-6)) ** 2  # above 0.1 bar: turbulent
    assert suction < -1e4
    assert series["rod_pressure"][middle] == pytest.approx(suction, rel=1e-2)
    assert -0.5e5 < lift_run.summary["lowest_rod_pressure"] < 0  # a small suction
    # the descent is the single-acting one, slowed only by the rod side's suction
    single = run(prepare(table(initial_height=2.5, target_height=1.5, duration=30))).series
    at = np.argmin(np.abs(single["platform_height"] - 2.0))
    assert series["platform_velocity"][middle] == pytest.approx(
        single["platform_velocity"][at], rel=2e-2)


def test_a_compensated_lowering_valve_sets_the_descent_speed():
    spec = with_drive(table(initial_height=2.5, target_height=1.5, duration=40),
                      flow_control={"flow": "3 L/min"}, lowering_valve={"area": "2 mm^2"})
    series = run(prepare(spec)).series
    assert abs(series["platform_height"][-1] - 1.5) < 0.02
    middle = np.argmin(np.abs(series["platform_height"] - 2.0))
    v, _ = rod_speed_and_rate(spec, series, middle)
    # Q = Q_set tanh(Q_o / Q_set), Q_o the 2 mm^2 orifice at the quasi-static pressure
    pressure = (static_force(spec, series["link_angle"][middle])
                + spec.drive.cylinder.friction * v) / area(spec)
    orifice = 0.62 * 2e-6 * np.sqrt(2 * pressure / 870.0)
    set_flow = 3e-3 / 60
    assert orifice > 2.65 * set_flow  # the compensator regulates here
    expected = set_flow * np.tanh(orifice / set_flow)
    assert series["valve_flow"][middle] == pytest.approx(expected, rel=1e-3)
    # the cylinder's flow A v is the valve's plus the oil's expansion V/beta |dp/dt| as
    # the holding pressure rises towards the bottom (about 1 % here)
    assert -v * area(spec) == pytest.approx(expected, rel=2e-2)


def burst_table(**sections):
    return with_drive(table(initial_height=2.0, target_height=2.0, duration=3),
                      hose_rupture={"at": 1.0}, **sections)


def test_a_rupture_valve_stops_the_descent_after_a_hose_rupture():
    spec = burst_table(rupture_valve={"closing_flow": "8 L/min"})
    lift_run = run(prepare(spec))
    series, summary = lift_run.series, lift_run.summary
    # without the valve the same burst lets the table fall to its stop above 0.15 m/s
    # (test_a_hose_rupture_is_reported_with_the_descent_after_it); with it the
    # valve shuts within milliseconds and the table stays where it was
    after = summary["descent_speed_after_rupture"]
    assert after < 0.01 * 0.15
    assert not any("hose rupture" in w for w in summary["warnings"])
    assert np.abs(series["platform_height"] - 2.0).max() < 1e-3
    # the cylinder still holds the load: its pressure the static one, the line empty
    theta = series["link_angle"][-1]
    assert series["cylinder_pressure"][-1] == pytest.approx(
        static_force(spec, theta) / area(spec), rel=1e-3)
    assert lift_run.result["line_pressure"][-1] < 1e5


def test_a_rupture_valve_closing_only_above_the_bursts_flow_is_warned_about():
    from bondlift.errors import SimulationError

    # 2000 L/min: more than the burst line passes, so the valve never shuts
    spec = burst_table(rupture_valve={"closing_flow": "2000 L/min"})
    with pytest.raises(SimulationError, match="singular flat") as error:
        run(prepare(spec))
    summary = error.value.partial_run.summary
    assert summary["descent_speed_after_rupture"] > 0.15
    assert any("its rupture valve does not stop it: lower the valve's closing_flow" in w
               for w in summary["warnings"])


def test_a_rupture_valve_that_lowering_would_shut_is_refused():
    with pytest.raises(ModelError, match=r"rupture_valve\.closing_flow: lowering at H = "
                                         r"1\.5 m passes [\d.]+ L/min"):
        with_drive(table(), rupture_valve={"closing_flow": "0.5 L/min"})


def test_a_check_valve_that_cannot_open_keeps_the_table_down():
    # cracking at 300 bar: more than the relief lets the pump make, so the pump's flow
    # goes over the relief and the table rises only by the shut seat's leak G_l dp,
    # dp = p_relief - p_cylinder (p_c + s/2 + Q/G on the supply side)
    spec = with_drive(table(duration=2), check_valve={"cracking_pressure": "300 bar",
                                                      "leakage": "1e-14"})
    series = run(prepare(spec)).series
    assert series["pump_flow"][-1] == pytest.approx(spec.drive.pump.flow, rel=1e-6)
    supply = spec.drive.pump.relief_pressure + 0.5e5 + spec.drive.pump.flow / 1e-10
    _, dl_dh = rod_speed_and_rate(spec, series, 0)
    leak_speed = 1e-14 * (supply - series["cylinder_pressure"][0]) / area(spec) / dl_dh
    rise = series["platform_height"][-1] - 1.5
    assert rise == pytest.approx(leak_speed * 2.0, rel=0.1)  # the leak: about 0.2 mm
    assert rise < 1e-3


def test_sizing_over_attachment_and_bore_reports_the_worst_points(tmp_path):
    from bondlift.cli import main

    out = tmp_path / "size"
    assert main(["size", "--preset", "hydraulic-table", "--vary", "drive.from.x=2.1:2.3:2",
                 "--vary", "drive.cylinder.bore=50 mm:70 mm:2", "--workers", "1", "--quiet",
                 "--out", str(out)]) == 0
    header, *rows = (out / "designs.csv").read_text().splitlines()
    columns = header.split(",")
    assert columns[:5] == ["drive.from.x", "drive.cylinder.bore", "peak_cylinder_pressure",
                           "peak_cylinder_force", "height_at_peak_cylinder_pressure"]
    assert {"peak_static_pressure", "height_of_peak_static_pressure"} <= set(columns)
    assert len(rows) == 4
    for row in rows:
        x, bore = (float(v) for v in row.split(",")[:2])
        if bore == pytest.approx(0.05):  # 50 mm: the relief cannot hold the load
            assert "the load needs 3" in row and "bar at H = 1.5 m" in row
            continue
        values = dict(zip(columns, row.split(","), strict=True))
        assert values["status"] == "ok"
        spec = with_overrides(load_preset("hydraulic-table"),
                              {"drive.from.x": x, "drive.cylinder.bore": bore})
        # the statics' worst point: the virtual-work pressure over 1.5-2.5 m, largest at
        # the bottom for this placement
        heights = np.linspace(1.5, 2.5, 401)
        pressure = static_force(spec, np.arcsin(heights / spec.max_height)) / area(spec)
        assert float(values["peak_static_pressure"]) == pytest.approx(pressure.max(),
                                                                      rel=1e-9)
        assert float(values["height_of_peak_static_pressure"]) == pytest.approx(
            heights[np.argmax(pressure)])
        # the run's worst point: the start-up surge, near the bottom, above the statics
        assert float(values["peak_cylinder_pressure"]) > pressure.max()
        assert 1.5 <= float(values["height_at_peak_cylinder_pressure"]) < 1.6
    for figure in ("pressure_vs_drive_from_x.png", "pressure_vs_height.png"):
        assert (out / figure).exists()


def test_a_cylinder_pressure_near_the_relief_setting_is_warned_about():
    # with a 63 mm bore the table holds 236.6 bar at 1.5 m against a 250 bar relief: the
    # start-up surge opens the relief; the preset's 80 mm bore holds 147 bar there and
    # peaks (seal drag and acceleration) below 90 % of 250 bar
    near = with_overrides(table(target_height=1.6, duration=2),
                          {"drive.cylinder.bore": 0.063})
    near = run(prepare(near)).summary
    assert near["peak_cylinder_pressure"] > 250e5
    assert any("reaches 25" in w and "above the relief valve's setting" in w
               and "(250 bar)" in w for w in near["warnings"])
    wide = with_overrides(table(target_height=1.6, duration=2), {"drive.cylinder.bore": 0.08})
    summary = run(prepare(wide)).summary
    assert summary["peak_cylinder_pressure"] < 0.9 * 250e5
    assert not any("relief" in w for w in summary["warnings"])
