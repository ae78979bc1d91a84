"""FMUs of lifts and netlists, checked by an independent importer (FMPy) (issue 17).

The lift FMU (paper-2stage, exact pins, a 2 s step 5 -> 6 m) is simulated by FMPy as
model exchange (FMPy's CVODE, rtol 1e-10) and as co-simulation (the FMU's own RODAS4 at
the 10 ms communication step) and compared with bondlift's own run of the same lift at
rtol 1e-10, atol 1e-12 (CVODES), which is far more accurate than the tolerances asserted.
Netlist FMUs (mass-spring-damper, DC motor) are compared with closed forms written here.
Each FMU is compiled once per module; the runs are short.
"""

import math

import numpy as np
import pytest
import scipy.linalg

from bondlift.cli import main
from bondlift.numerics.native import compiler
from bondlift.units import STANDARD_GRAVITY

fmpy = pytest.importorskip("fmpy")
from fmpy.validation import validate_fmu  # noqa: E402

pytestmark = pytest.mark.skipif(compiler() is None, reason="no C compiler: an FMU's binary "
                                "is compiled on the machine")

DURATION = 2.0  # s of the lift runs: the step response and its settling
STEP = 0.01  # s, the communication/output step


@pytest.fixture(scope="module")
def lift(tmp_path_factory):
    """The prepared lift, its FMU and bondlift's tight run of it."""
    from bondlift.fmu import export_fmu
    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.simulation import prepare, run
    from bondlift.scissor.spec import with_overrides

    spec = with_overrides(load_preset("paper-2stage"), {"scenario.duration": DURATION})
    prepared = prepare(spec, jit=False)
    path = export_fmu(prepared, tmp_path_factory.mktemp("fmu") / "lift.fmu")
    reference = run(prepared, rtol=1e-10, atol=1e-12)
    return prepared, path, reference


def simulate(path, kind, **options):
    return fmpy.simulate_fmu(str(path), fmi_type=kind, stop_time=options.pop("stop", DURATION),
                             output_interval=options.pop("step", STEP), **options)


def pin_columns(series):
    return [c for c in series if c.startswith("pin_force_")]


def pin_error(result, series):
    """Largest pin-force error relative to each column's largest magnitude (floored at
    1e-3 of the largest pin force: a column that is zero to round-off, like the top pin's
    x force, has no scale of its own)."""
    pins = pin_columns(series)
    largest = max(np.abs(series[c]).max() for c in pins)
    return max(np.abs(result[c] - series[c]).max() / max(np.abs(series[c]).max(),
                                                         1e-3 * largest) for c in pins)


def test_the_lift_fmu_validates(lift):
    _, path, _ = lift
    assert validate_fmu(str(path)) == []


def test_the_description_declares_parameters_inputs_outputs_and_states(lift):
    prepared, path, reference = lift
    description = fmpy.read_model_description(str(path))
    variables = {v.name: v for v in description.modelVariables}
    model = prepared.model
    for name in model.parameter_names:
        assert variables[name].causality == "parameter"
        assert variables[name].variability == "tunable"
    assert variables["length"].unit == "m" and variables["platform_mass"].unit == "kg"
    assert float(variables["length"].start) == prepared.spec.link.length
    # the outputs are the columns of the lift run's timeseries.csv (motor lift: all there)
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    assert outputs == [c for c in reference.series if c != "time"]
    assert variables["pin_force_fixed_x"].unit == "N"
    inputs = [v.name for v in description.modelVariables if v.causality == "input"]
    assert inputs == ["input.reference_height", "input.disturbance_voltage",
                      "input.payload_force"]
    states = [d.variable.derivative.name for d in description.derivatives]
    assert states == model.state_names
    for name, value in zip(model.state_names, prepared.initial_state, strict=True):
        assert float(variables[name].start) == pytest.approx(value, rel=1e-15, abs=1e-300)
    # the reference step, then the stops 2 deg from flat and from vertical
    assert description.numberOfEventIndicators == 3
    assert description.modelExchange and description.coSimulation
    assert "bondlift" in description.generationTool


def test_model_exchange_agrees_with_bondlift(lift):
    _, path, reference = lift
    series = reference.series
    result = simulate(path, "ModelExchange", relative_tolerance=1e-10,
                      output=["platform_height", *pin_columns(series)])
    np.testing.assert_allclose(result["time"], series["time"], rtol=0, atol=1e-12)
    # measured 1.0e-11 m and 1.9e-7 (pin forces) on 2026-12-16
    assert np.abs(result["platform_height"] - series["platform_height"]).max() < 1e-6
    assert pin_error(result, series) < 1e-6


def test_co_simulation_agrees_with_bondlift_at_a_10_ms_step(lift):
    _, path, reference = lift
    series = reference.series
    # the lift's own tolerances (rtol 1e-6, atol 1e-8): measured 6.5e-7 m
    result = simulate(path, "CoSimulation", output=["platform_height"])
    assert np.abs(result["platform_height"] - series["platform_height"]).max() < 1e-5
    # tighter: pin forces too (measured 1.2e-7 relative at rtol 1e-8)
    tight = simulate(path, "CoSimulation", relative_tolerance=1e-8,
                     output=["platform_height", *pin_columns(series)])
    assert np.abs(tight["platform_height"] - series["platform_height"]).max() < 1e-5
    assert pin_error(tight, series) < 1e-6


def test_a_parameter_changed_through_start_values_moves_the_equilibrium_too(lift):
    from bondlift.scissor.simulation import run

    prepared, path, reference = lift
    heavier = {"platform_mass": 800.0}
    expected = run(prepared, parameters=heavier, rtol=1e-10, atol=1e-12).series
    assert np.abs(expected["platform_height"] - reference.series["platform_height"]).max() \
        > 1e-3  # the change shows
    for kind, tolerance, bound in (("ModelExchange", 1e-10, 1e-6), ("CoSimulation", 1e-6, 1e-5)):
        result = simulate(path, kind, relative_tolerance=tolerance, start_values=heavier,
                          output=["platform_height", "pin_force_fixed_x"])
        assert np.abs(result["platform_height"] - expected["platform_height"]).max() < bound
        # the start is the heavier lift's static equilibrium: its pin forces from t = 0
        assert result["pin_force_fixed_x"][0] == pytest.approx(
            expected["pin_force_fixed_x"][0], rel=1e-9)


def test_the_payload_input_is_the_linearisation_s_extra_platform_mass(lift):
    from bondlift.scissor.simulation import run

    prepared, path, _ = lift
    force = 1500.0  # N on the platform, from the start
    expected = run(prepared, parameters={
        "platform_mass": prepared.spec.platform.mass + force / STANDARD_GRAVITY},
        rtol=1e-10, atol=1e-12).series
    assert prepared.model.parameter_vector()[
        prepared.model.parameter_names.index("gravity")] == STANDARD_GRAVITY
    result = simulate(path, "ModelExchange", relative_tolerance=1e-10,
                      start_values={"input.payload_force": force}, output=["platform_height"])
    assert np.abs(result["platform_height"] - expected["platform_height"]).max() < 1e-6


def test_the_reference_input_shifts_the_whole_profile_as_in_the_linearisation(lift):
    from bondlift.scissor.simulation import run

    prepared, path, _ = lift
    shift = 0.1  # m, given at the start: the start moves with it
    spec = prepared.spec.scenario
    expected = run(prepared, parameters={"initial_height": spec.initial_height + shift,
                                         "target_height": spec.target_height + shift},
                   rtol=1e-10, atol=1e-12).series
    result = simulate(path, "ModelExchange", relative_tolerance=1e-10,
                      start_values={"input.reference_height": shift},
                      output=["platform_height", "reference_height"])
    assert result["platform_height"][0] == pytest.approx(spec.initial_height + shift,
                                                         abs=1e-9)
    assert np.abs(result["platform_height"] - expected["platform_height"]).max() < 1e-6
    assert np.abs(result["reference_height"] - expected["reference_height"]).max() < 1e-9


def test_the_run_ends_where_bondlift_stops_near_the_flat_configuration(lift):
    from bondlift.errors import SimulationError
    from bondlift.scissor.simulation import run

    prepared, path, _ = lift
    down = {"initial_height": 0.5, "target_height": 0.1}  # below 2 deg from flat
    with pytest.raises(SimulationError, match="flat") as stopped:
        run(prepared, parameters=down, rtol=1e-10, atol=1e-12)
    stop = stopped.value.partial.time[-1]
    exchange = simulate(path, "ModelExchange", stop=10.0, relative_tolerance=1e-10,
                        start_values=down, output=["link_angle"])
    assert exchange["time"][-1] == pytest.approx(stop, abs=1e-6)
    assert math.degrees(exchange["link_angle"][-1]) == pytest.approx(2.0, abs=1e-6)
    # co-simulation ends within the communication step that crossed it
    cosimulation = simulate(path, "CoSimulation", stop=10.0, start_values=down,
                            output=["link_angle"])
    assert stop <= cosimulation["time"][-1] < stop + STEP + 1e-9


def test_the_parasitic_lift_co_simulates_its_stiff_pins(tmp_path):
    from bondlift.fmu import export_fmu
    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.simulation import prepare, run
    from bondlift.scissor.spec import with_overrides

    spec = with_overrides(load_preset("paper-2stage"), {"scenario.formulation": "parasitic",
                                                        "scenario.duration": 0.2})
    prepared = prepare(spec, jit=False)
    path = export_fmu(prepared, tmp_path / "parasitic.fmu")
    assert validate_fmu(str(path)) == []
    series = run(prepared, rtol=1e-10, atol=1e-12).series
    result = simulate(path, "CoSimulation", stop=0.2, relative_tolerance=1e-8,
                      output=["platform_height", *pin_columns(series)])
    # measured 2.6e-12 m and 4.7e-8 relative over 2 s
    assert np.abs(result["platform_height"] - series["platform_height"]).max() < 1e-6
    assert pin_error(result, series) < 1e-6


# ------------------------------------------------------------------- netlists
DC_MOTOR = """\
bondgraph: dc_motor
parameters: {R: 1.2 ohm, L: 0.05 H, K: 0.3, J: 0.02, b: 0.01}
elements:
  supply:   {type: Se, effort: "12*step(0.1)"}
  circuit:  {type: "1"}
  winding:  {type: R, resistance: R}
  armature: {type: I, inertia: L}
  motor:    {type: GY, modulus: K}
  shaft:    {type: "1"}
  rotor:    {type: I, inertia: J}
  bearing:  {type: R, resistance: b}
bonds: [[supply, circuit], [circuit, winding], [circuit, armature], [circuit, motor],
        [motor, shaft], [shaft, rotor], [shaft, bearing]]
initial: {armature: 0.0, rotor: 0.0}
outputs: [armature.f, rotor.f]
simulate: {t_end: 2.0, dt_out: 0.01}
"""


@pytest.fixture(scope="module")
def msd(tmp_path_factory):
    from importlib.resources import files

    path = tmp_path_factory.mktemp("msd") / "msd.fmu"
    netlist = str(files("bondlift.examples") / "msd.yaml")
    # the inputs of tests/unit/fmu's msd FMU: the same sources, compiled once per run
    assert main(["export", netlist, "--fmu", str(path), "--fmu-input", "push=rate:mass.p",
                 "--fmu-input", "stiffness_change=k"]) == 0
    return path


def msd_displacement(t, force=10.0, start=0.5, m=2.0, k=50.0, c=1.5):
    """Closed-form step response of m x'' + c x' + k x = F step(t - start) (m)."""
    wn, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    wd, tau = wn * math.sqrt(1 - zeta**2), np.clip(t - start, 0, None)
    return force / k * (1 - np.exp(-zeta * wn * tau) * (
        np.cos(wd * tau) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tau)))


@pytest.mark.parametrize("kind", ["ModelExchange", "CoSimulation"])
def test_the_mass_spring_damper_fmu_follows_the_closed_form(msd, kind):
    assert validate_fmu(str(msd)) == []
    result = simulate(msd, kind, stop=5.0, relative_tolerance=1e-10)
    # measured 4.3e-9 m (ME, atol 1e-10) and 4e-11 m (CS)
    assert np.abs(result["spring.q"] - msd_displacement(result["time"])).max() < 1e-7


def test_the_mass_spring_damper_input_and_a_changed_stiffness(msd):
    push = 4.0  # N, a constant input force on the mass, with the stiffness doubled
    result = simulate(msd, "CoSimulation", stop=5.0, relative_tolerance=1e-10,
                      start_values={"input.push": push, "k": 100.0})
    t = result["time"]
    # linear: the input's response from rest at t = 0 plus the step's
    expected = msd_displacement(t, force=push, start=0.0, k=100.0) + \
        msd_displacement(t, k=100.0)
    assert np.abs(result["spring.q"] - expected).max() < 1e-7


def test_a_dc_motor_fmu_follows_the_closed_form(tmp_path):
    netlist = tmp_path / "dc.yaml"
    netlist.write_text(DC_MOTOR)
    path = tmp_path / "dc.fmu"
    assert main(["export", str(netlist), "--fmu", str(path)]) == 0
    assert validate_fmu(str(path)) == []
    resistance, inductance, constant, inertia, friction, voltage = 1.2, 0.05, 0.3, 0.02, 0.01, 12
    # states: flux linkage L i and angular momentum J w; input the supply voltage
    a = np.array([[-resistance / inductance, -constant / inertia],
                  [constant / inductance, -friction / inertia]])
    for kind in ("ModelExchange", "CoSimulation"):
        result = simulate(path, kind, stop=2.0, relative_tolerance=1e-10)
        states = np.array([np.linalg.solve(a, (scipy.linalg.expm(a * max(t - 0.1, 0.0))
                                               - np.eye(2)) @ [voltage, 0.0])
                           for t in result["time"]])
        current, speed = states[:, 0] / inductance, states[:, 1] / inertia
        # measured 1.9e-8 A / 4.0e-8 rad/s (ME), 1e-10 (CS)
        assert np.abs(result["armature.f"] - current).max() < 1e-6
        assert np.abs(result["rotor.f"] - speed).max() < 1e-6


@pytest.mark.parametrize(("arguments", "message"), [
    (["--preset", "paper-2stage", "--fmu", "x.fmu", "--fmi", "3"], "FMI 3 is not written"),
    (["--preset", "paper-2stage", "--fmu", "x.fmu", "--fmu-input", "kp"],
     "apply to netlists"),
    (["--preset", "paper-2stage", "--fmu", "x.fmu", "-o", "x.yaml"], "one per command"),
    (["--preset", "paper-2stage", "--fmi", "2"], "applies to --fmu only"),
    (["--preset", "paper-2stage"], "give -o NETLIST"),
])
def test_the_export_command_refuses_what_it_cannot_do(arguments, message, tmp_path,
                                                      monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["export", *arguments]) == 2
    error = capsys.readouterr().err
    assert message in error and error.count("\n") == 1
    assert not (tmp_path / "x.fmu").exists()
