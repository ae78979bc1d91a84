"""Drive components (DC motor, voltage source, gearbox, lead screw, rack and pinion).

References are independent of bondlift: the motor's hand-written linear state
equations solved with :func:`scipy.linalg.expm`, and power/kinematic identities
evaluated from the load's own elements. Solver tolerances rtol=1e-10, atol=1e-12;
each assertion states its tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.linalg import expm

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.errors import ModelError, UnitError
from bondlift.library.electrical import dc_motor, voltage_source
from bondlift.library.rotational import gearbox, lead_screw, rack_and_pinion

RTOL, ATOL = 1e-10, 1e-12

# An illustrative small servo motor (not a data sheet): R, L, K, J, b in SI.
R, L, K, J, B = 2.0, 0.05, 0.1, 0.01, 0.002


def run(bg: BondGraph, t_end: float, dt_out: float, **kwargs):
    kwargs.setdefault("rtol", RTOL)
    kwargs.setdefault("atol", ATOL)
    return simulate(compile_system(derive_equations(bg)), t_end, dt_out, **kwargs)


def motor_reference(t: np.ndarray, u: float, x0: tuple[float, float]) -> np.ndarray:
    """[i, omega] of L di/dt = u - R i - K w, J dw/dt = K i - b w, by expm (columns: time)."""
    a = np.array([[-R / L, -K / L, 1.0 / L],
                  [K / J, -B / J, 0.0],
                  [0.0, 0.0, 0.0]])
    z0 = np.array([x0[0], x0[1], u])
    return np.array([expm(a * tk) @ z0 for tk in t])[:, :2].T


def driven_motor(u: float, **motor_keys) -> BondGraph:
    bg = BondGraph("servo")
    bg.instantiate("supply", voltage_source(), inputs={"u": str(u)})
    bg.instantiate("motor", dc_motor(R, L, K, J, B, **motor_keys))
    bg.connect("supply.electrical", "motor.electrical")
    return bg


@pytest.mark.parametrize("x0", [(0.0, 0.0), (1.5, 30.0)])
def test_dc_motor_step_response_matches_linear_solution(x0):
    u = 12.0
    result = run(driven_motor(u, current0=x0[0], speed0=x0[1]), 2.0, 0.01)
    current, speed = motor_reference(result.time, u, x0)
    i_scale = u / R
    w_scale = K * u / (R * B + K**2)
    # 1e-7 of the natural scale: three decades above the solver tolerance
    np.testing.assert_allclose(result["motor.current"], current, rtol=0, atol=1e-7 * i_scale)
    np.testing.assert_allclose(result["motor.speed"], speed, rtol=0, atol=1e-7 * w_scale)
    # signals are exact functions of the states (rounding only)
    np.testing.assert_allclose(result["motor.torque"], K * result["motor.current"], rtol=1e-12)
    np.testing.assert_allclose(result["motor.back_emf"], K * result["motor.speed"], rtol=1e-12)
    np.testing.assert_allclose(result["motor.terminal_voltage"], u, rtol=1e-12)
    np.testing.assert_allclose(result["supply.power"], u * result["motor.current"], rtol=1e-12)
    assert np.allclose(result["motor.shaft_torque"], 0.0, atol=1e-12)  # free shaft
    # flux linkage and angular momentum are the states
    np.testing.assert_allclose(result["motor.armature_inductance.p"],
                               L * result["motor.current"], rtol=1e-12)
    np.testing.assert_allclose(result["motor.rotor.p"], J * result["motor.speed"], rtol=1e-12)


def test_dc_motor_steady_state_and_parameters_with_units():
    motor = dc_motor("2 ohm", "50 mH", "0.1 V*s/rad", "0.01 kg*m^2", "2e-3 N*m*s/rad",
                     current0="0.5 A", speed0="60 rpm")
    assert motor.parameters == pytest.approx({
        "resistance": R, "inductance": L, "torque_constant": K, "rotor_inertia": J,
        "viscous_friction": B, "current0": 0.5, "speed0": 2 * np.pi})
    assert set(motor.ports) == {"electrical", "shaft"}
    result = run(driven_motor(12.0), 40.0, 0.5)  # slowest time constant 1.4 s
    w_ss = K * 12.0 / (R * B + K**2)  # R b w + K^2 w = K u
    assert result["motor.speed"][-1] == pytest.approx(w_ss, rel=1e-8)
    assert result["motor.current"][-1] == pytest.approx(B * w_ss / K, rel=1e-8)


def drivetrain(transmission: str, **options) -> BondGraph:
    """Supply -> motor -> [gearbox -> lead screw | rack and pinion] -> spring-damper load."""
    bg = BondGraph("drivetrain")
    bg.instantiate("supply", voltage_source(), inputs={"u": "24*(1 - exp(-t/0.05))"})
    bg.instantiate("motor", dc_motor(R, L, K, J, B))
    bg.connect("supply.electrical", "motor.electrical")
    if transmission == "screw":
        bg.instantiate("gear", gearbox(options["ratio"]))
        bg.instantiate("screw", lead_screw(options["lead"], hand=options.get("hand", "right")))
        bg.connect("motor.shaft", "gear.input")
        bg.connect("gear.output", "screw.shaft")
        bg.connect("screw.nut", "carriage")
    else:
        bg.instantiate("pinion", rack_and_pinion(options["radius"]))
        bg.connect("motor.shaft", "pinion.shaft")
        bg.connect("pinion.rack", "carriage")
    bg.add("carriage", "1")
    bg.add("spring", "C", stiffness="2e4")
    bg.add("damper", "R", resistance="300")
    bg.add("preload", "Se", effort="-40")
    bg.connect("carriage", "spring")
    bg.connect("carriage", "damper")
    bg.connect("preload", "carriage")
    return bg


def load_power(result) -> np.ndarray:
    """Power into the load from its own elements (W): stored + dissipated - supplied."""
    return result["spring.power"] + result["damper.power"] - result["preload.power"]


@pytest.mark.parametrize("hand, sign", [("right", 1.0), ("left", -1.0)])
def test_gearbox_and_lead_screw_transmit_power_without_loss(hand, sign):
    ratio, lead = 12.0, 0.005
    result = run(drivetrain("screw", ratio=ratio, lead="5 mm", hand=hand), 1.5, 0.005)
    shaft_power = result["motor.shaft_torque"] * result["motor.speed"]
    nut_power = load_power(result)
    scale = np.max(np.abs(shaft_power))
    assert scale > 0.1  # the test exercises real power (W)
    # lossless transmission: equal at every output time, 1e-9 of the peak power
    assert np.max(np.abs(shaft_power - nut_power)) <= 1e-9 * scale
    # gearbox speed and torque ratios (rounding only)
    np.testing.assert_allclose(result["gear.output_speed"], result["motor.speed"] / ratio,
                               rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(result["gear.output_torque"], ratio * result["gear.input_torque"],
                               rtol=1e-12, atol=1e-14)
    # lead screw: v = +-lead/(2 pi) * omega_screw
    expected = sign * lead / (2 * np.pi) * result["motor.speed"] / ratio
    np.testing.assert_allclose(result["carriage.f"], expected, rtol=1e-12, atol=1e-16)
    assert sign * result["carriage.f"][-1] > 0  # positive motor speed, nut moves with the hand


def test_rack_and_pinion_speed_ratio_and_power():
    radius = 0.02
    result = run(drivetrain("rack", radius="20 mm"), 1.0, 0.005)
    np.testing.assert_allclose(result["carriage.f"], radius * result["motor.speed"],
                               rtol=1e-12, atol=1e-16)
    np.testing.assert_allclose(result["pinion.torque"], radius * result["pinion.force"],
                               rtol=1e-12, atol=1e-14)
    shaft_power = result["motor.shaft_torque"] * result["motor.speed"]
    assert np.max(np.abs(shaft_power - load_power(result))) <= \
        1e-9 * np.max(np.abs(shaft_power))


def test_lead_per_turn_accepts_angle_units():
    assert lead_screw("5 mm/turn").parameters["lead"] == pytest.approx(0.005)
    assert lead_screw("5 mm").parameters["lead"] == pytest.approx(0.005)
    assert lead_screw(0.005).parameters["lead"] == pytest.approx(0.005)
    with pytest.raises(UnitError, match="LeadScrew: lead"):
        lead_screw("5 kg/turn")


@pytest.mark.parametrize("factory, keys, where", [
    (dc_motor, dict(resistance=0, inductance=L, torque_constant=K, rotor_inertia=J),
     "DCMotor: resistance"),
    (dc_motor, dict(resistance=R, inductance=-1e-3, torque_constant=K, rotor_inertia=J),
     "DCMotor: inductance"),
    (dc_motor, dict(resistance=R, inductance=L, torque_constant=0.0, rotor_inertia=J),
     "DCMotor: torque_constant"),
    (dc_motor, dict(resistance=R, inductance=L, torque_constant=K, rotor_inertia="0 kg*m^2"),
     "DCMotor: rotor_inertia"),
    (dc_motor, dict(resistance=R, inductance=L, torque_constant=K, rotor_inertia=J,
                    viscous_friction=-0.1), "DCMotor: viscous_friction"),
    (dc_motor, dict(resistance=float("nan"), inductance=L, torque_constant=K,
                    rotor_inertia=J, name="M1"), "M1: resistance"),
    (gearbox, dict(ratio=0), "Gearbox: ratio"),
    (gearbox, dict(ratio=-3, name="G2"), "G2: ratio"),
    (lead_screw, dict(lead="-5 mm"), "LeadScrew: lead"),
    (lead_screw, dict(lead=0.005, hand="up"), "LeadScrew: hand"),
    (rack_and_pinion, dict(radius=0), "RackAndPinion: radius"),
])
def test_bad_parameters_name_component_and_parameter(factory, keys, where):
    with pytest.raises(ModelError) as error:
        factory(**keys)
    assert error.value.where == where


def test_wrong_units_are_rejected():
    with pytest.raises(UnitError, match="DCMotor: resistance"):
        dc_motor("2 H", L, K, J)
