"""Energy audit of hydraulic lift runs (issue 13): the pump's work is stored or dissipated.

    pump work = potential gained + kinetic gained + fluid compression work + dissipated

Every term comes from the element variables of the bondlift Result, element by element
of the flattened graph (sign conventions: power out of the sources, into C, I and R):
the potential gained is minus the work of the gravity sources (``*.weight``), checked
against ``g (M_p + n m) (H - H0)`` (the platform and the 2n link centres at
``(i - 1/2) L sin(theta)``); the kinetic energy ``p f / 2`` of every I; the fluid's
compression work the integral of the power into every C (hoses, chambers) less the work
of the chambers' dilation sources (``*.dilation``: the chamber's ``compression_power``,
see :func:`bondlift.library.hydraulic.cylinder_chamber`, Notes); the dissipation the
integral of every R's power (valves, orifices, the relief, seals, the pins' guides). The
remaining sources (ground, guides, tank, the exact pins' constraints) must do no work.
Powers are integrated with the trapezoid rule on a 1 ms output grid (the densely
integrated quantities); the solver runs at rtol 1e-9.
"""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from bondlift.core.elements import ElementType
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run
from bondlift.scissor.spec import lift_from_dict, lift_to_dict

TOLERANCE = 1e-3  # of the largest energy in the balance (the 0.1 %)
OUTPUT_STEP = 0.001  # s


def table(scenario: dict, **drive) -> object:
    data = lift_to_dict(load_preset("hydraulic-table"))
    data["scenario"].update(scenario, output_step=OUTPUT_STEP)
    for key, value in drive.items():
        section = data["scissor_lift"]["drive"]
        section[key] = {**section[key], **value} if key in section else value
    return lift_from_dict(data)


def energy_terms(prepared, lift_run) -> dict[str, np.ndarray]:
    """Cumulative energy terms (J) over the run, each 0 at t = 0."""
    result = lift_run.result
    time = result.time
    elements = prepared.graph.flatten().elements
    kinds: dict[ElementType, list[str]] = {}
    for name, element in elements.items():
        kinds.setdefault(element.kind, []).append(name)
    sources = [name for name, element in elements.items() if element.kind.is_source]
    wanted = [f"{name}.power" for name in elements if elements[name].kind.is_source
              or elements[name].kind in (ElementType.C, ElementType.R)]
    wanted += [f"{n}.{v}" for n in kinds[ElementType.I] for v in ("p", "f")]
    values = result.select(wanted)  # all at once: one evaluation of the outputs

    def value(name):
        return np.asarray(values[name], float)

    def work(name):
        return cumulative_trapezoid(value(f"{name}.power"), time, initial=0.0)

    weights = [name for name in sources if name.endswith(".weight")]
    dilations = [name for name in sources if name.endswith(".dilation")]
    assert "pump.source" in sources and weights and dilations
    others = [n for n in sources if n not in weights + dilations + ["pump.source"]]
    zero = np.zeros(len(time))
    kinetic = sum((value(f"{n}.p") * value(f"{n}.f") / 2 for n in kinds[ElementType.I]), zero)
    return {
        "pump": work("pump.source"),
        "others": {name: work(name) for name in others},
        "potential": -sum((work(name) for name in weights), zero),
        "kinetic": kinetic - kinetic[0],
        "fluid": sum((work(name) for name in kinds[ElementType.C]), zero)
        - sum((work(name) for name in dilations), zero),
        "dissipated": sum((work(name) for name in kinds[ElementType.R]), zero),
        "by_element": {name: work(name)[-1] for name in kinds[ElementType.R]},
    }


CASES = {
    # the preset's table raised 0.2 m by its pump, stopped by the level switch
    "raise": ({"target_height": 1.7, "duration": 2.5}, {}),
    # let down 0.2 m through the lowering valve
    "descent": ({"initial_height": 2.0, "target_height": 1.8, "duration": 3.0},
                {"lowering_valve": {"area": "1 mm^2"}}),
    # double acting (the rod side's return dissipates), a rupture valve in the cap port
    # (the line its own compliance) and a compensated lowering valve
    "double-acting raise": ({"target_height": 1.7, "duration": 2.5},
                            {"cylinder": {"acting": "double"},
                             "directional_valve": {"area": "4 mm^2"},
                             "rupture_valve": {"closing_flow": "12 L/min"}}),
    "double-acting compensated descent": (
        {"initial_height": 2.0, "target_height": 1.8, "duration": 4.0},
        {"cylinder": {"acting": "double"}, "lowering_valve": {"area": "2 mm^2"},
         "flow_control": {"flow": "4 L/min"}, "rupture_valve": {"closing_flow": "8 L/min"}}),
}


@pytest.mark.parametrize("case", list(CASES))
def test_hydraulic_energy_balance(case):
    scenario, drive = CASES[case]
    spec = table(scenario, **drive)
    prepared = prepare(spec)
    # (the height column alone: the pin-load envelopes are not needed here)
    lift_run = run(prepared, rtol=1e-9, atol=1e-11, columns=["platform_height"])
    terms = energy_terms(prepared, lift_run)
    height = lift_run.series["platform_height"]
    moved = height[-1] - height[0]
    assert abs(moved - (spec.scenario.target_height - spec.scenario.initial_height)) < 0.02
    # the potential energy of the platform and links, from the heights
    weight = spec.gravity * (spec.platform.mass + spec.stages * spec.link.mass)
    np.testing.assert_allclose(terms["potential"], weight * (height - height[0]), rtol=0,
                               atol=1e-6 * weight * abs(moved))
    accounted = terms["potential"] + terms["kinetic"] + terms["fluid"] + terms["dissipated"]
    residual = terms["pump"] - accounted
    scale = max(abs(terms["pump"][-1]), abs(terms["potential"][-1]))
    print(f"\n{case}: pump {terms['pump'][-1]:.2f} J = potential {terms['potential'][-1]:.2f}"
          f" + kinetic {terms['kinetic'][-1]:.3g} + fluid {terms['fluid'][-1]:.3g} + "
          f"dissipated {terms['dissipated'][-1]:.2f} J; residual "
          f"{np.abs(residual).max() / scale:.1e} of {scale:.0f} J; losses "
          + ", ".join(f"{k} {v:.1f}" for k, v in terms["by_element"].items() if abs(v) > 1e-2))
    # every other source (ground, guides, the tank at 0 bar, the pins' constraints)
    # does no work
    for name, work in terms["others"].items():
        assert np.abs(work).max() <= 1e-6 * scale, name
    # balanced at the end and at every sample along the way
    assert np.abs(residual).max() <= TOLERANCE * scale
    # the terms are real: the losses are a visible share, the fluid stores something
    assert terms["dissipated"][-1] > 0.01 * scale
    assert np.abs(terms["fluid"]).max() > 0
    if moved > 0:
        assert terms["pump"][-1] > terms["potential"][-1] > 0
        assert lift_run.summary["pump_energy"] == pytest.approx(terms["pump"][-1], rel=1e-3)
    else:
        assert np.abs(terms["pump"]).max() == 0.0  # lowering: the pump stands still
        assert terms["potential"][-1] < 0
