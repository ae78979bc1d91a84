"""Energy audit of whole lift runs: what the drive puts in is stored or dissipated.

Every term comes from the element variables of the bondlift Result, element by element
of the flattened graph (sign conventions: power out of the sources, into C, I and R):

    drive work = potential gained + kinetic gained + spring energy gained + dissipated

with the potential gained = minus the work of the gravity sources (``*.weight``), the
kinetic energy ``p f / 2`` of every I (the motor rotor too, which is in derivative
causality), the spring energy ``e q / 2`` of every C (the pin gaps) and the dissipation
the integral of every R's power (pin dampers, slider guide, armature, rotor friction).
Powers are integrated with the trapezoid rule on a 1 ms output grid.
"""

from dataclasses import replace

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from bondlift.core.elements import ElementType
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run

TOLERANCE = 1e-3  # of the drive's work
OUTPUT_STEP = 0.001  # s: the trapezoid error of the 1 ms grid is ~2e-4 of the work


def energy_terms(prepared, lift_run) -> dict[str, np.ndarray]:
    """Cumulative energy terms (J) over the run, each 0 at t = 0."""
    result = lift_run.result
    time = result.time

    def value(name):
        return np.asarray(result[name], float)

    def work(name):
        return cumulative_trapezoid(value(f"{name}.power"), time, initial=0.0)

    def gained(stored):
        return stored - stored[0]

    elements = prepared.graph.flatten().elements
    by_kind: dict[ElementType, list[str]] = {}
    for name, element in elements.items():
        by_kind.setdefault(element.kind, []).append(name)
    sources = [name for name, element in elements.items() if element.kind.is_source]
    weights = [name for name in sources if name.endswith(".weight")]
    drives = [name for name in sources if name not in weights]
    assert weights and by_kind[ElementType.I] and by_kind[ElementType.C]
    assert by_kind[ElementType.R]
    zero = np.zeros(len(time))
    return {
        "drive": sum((work(name) for name in drives), zero),
        "sources": {name: work(name) for name in drives},
        "potential": -sum((work(name) for name in weights), zero),
        "kinetic": sum((gained(value(f"{n}.p") * value(f"{n}.f") / 2)
                        for n in by_kind[ElementType.I]), zero),
        "spring": sum((gained(value(f"{n}.e") * value(f"{n}.q") / 2)
                       for n in by_kind[ElementType.C]), zero),
        "dissipated": sum((work(name) for name in by_kind[ElementType.R]), zero),
    }


def assert_balanced(terms, energy_in):
    """At the end, and at every sample along the way, within TOLERANCE of the work in."""
    accounted = terms["potential"] + terms["kinetic"] + terms["spring"] + terms["dissipated"]
    residual = terms["drive"] - accounted
    scale = abs(energy_in[-1])
    assert abs(residual[-1]) <= TOLERANCE * scale, residual[-1] / scale
    assert np.abs(residual).max() <= TOLERANCE * scale, np.abs(residual).max() / scale


def potential_from_heights(spec, lift_run) -> np.ndarray:
    """m g (y - y0) of the platform and every link centre (the slider moves horizontally)."""
    result = lift_run.result

    def rise(name):
        y = np.asarray(result[name], float)
        return y - y[0]

    links = sum(rise(f"{side}{i}.y") for side in "AB" for i in range(1, spec.stages + 1))
    # the platform is a rigid body since issue 12 s. 3: ``platform.y`` is its centre's y
    return spec.gravity * (spec.platform.mass * rise("platform.y")
                           + spec.link.mass * links)


@pytest.fixture(scope="module")
def paper():
    # the audit counts the energy in the pin springs: the paper's parasitic pins, named
    # explicitly since the presets use the exact formulation
    spec = load_preset("paper-2stage")
    return replace(spec, scenario=replace(spec.scenario, formulation="parasitic"))


def test_motor_driven_move_electrical_energy_is_stored_or_dissipated(paper):
    # a short move: the paper lift from 5 m to 5.3 m by its tuned PID, motor and screw
    spec = replace(paper, scenario=replace(paper.scenario, target_height=5.3, duration=8.0,
                                           output_step=OUTPUT_STEP))
    prepared = prepare(spec)
    lift_run = run(prepared, rtol=1e-9, atol=1e-11)
    assert lift_run.summary["settling_time_2pct"] is not None  # it really made the move
    terms = energy_terms(prepared, lift_run)
    electrical = terms["sources"]["supply.source"]
    others = [work for name, work in terms["sources"].items() if name != "supply.source"]
    # the ground and the slider guide are flow sources that do not move: no work
    assert all(np.abs(work).max() <= 1e-9 * abs(electrical[-1]) for work in others)
    assert_balanced(terms, electrical)
    # 0.3 m of 550 kg + 4 x 45 kg links raised by ~0.15 m: about 1.9 kJ of 2.0 kJ in
    expected = potential_from_heights(spec, lift_run)
    assert terms["potential"][-1] == pytest.approx(expected[-1], rel=1e-5)
    assert terms["potential"][-1] == pytest.approx(
        spec.gravity * (spec.platform.mass + spec.stages * spec.link.mass) * 0.3, rel=2e-3)
    assert electrical[-1] > terms["potential"][-1] > 0
    assert terms["dissipated"][-1] > 0.01 * electrical[-1]  # the audit sees the losses
    assert terms["kinetic"].max() > 1.0  # and the motion (rotor and links) on the way
    assert lift_run.summary["energy_drawn"] == pytest.approx(electrical[-1], rel=1e-3)


def test_force_driven_lift_work_of_the_force_is_stored_or_dissipated(paper):
    # no motor: a prescribed slider force at 80 % of the holding force lets the lift sink
    # against a viscous slider guide, so the force's work (negative) and gravity's feed
    # the dissipation, the motion and the pins
    spec = replace(paper,
                   slider=replace(paper.slider, friction=2e4),
                   drive=replace(paper.drive, type="force", force="0.8*holding_force",
                                 motor=None, gear_ratio=None, screw_lead=None),
                   scenario=replace(paper.scenario, duration=2.0, output_step=OUTPUT_STEP))
    prepared = prepare(spec)
    assert not prepared.motor_driven
    lift_run = run(prepared, rtol=1e-9, atol=1e-11)
    terms = energy_terms(prepared, lift_run)
    assert set(terms["sources"]) >= {"drive.source"}
    force_work = terms["sources"]["drive.source"]
    assert_balanced(terms, force_work)
    height = lift_run.series["platform_height"]
    assert height[-1] < height[0] - 0.1  # it really sank
    assert force_work[-1] < 0 and terms["potential"][-1] < 0
    expected = potential_from_heights(spec, lift_run)
    assert terms["potential"][-1] == pytest.approx(expected[-1], rel=1e-5)
    assert terms["dissipated"][-1] > 0.01 * abs(force_work[-1])
    assert terms["kinetic"][-1] > 0
