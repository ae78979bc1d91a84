"""The exact presets' runs through CVODES driven directly, against CasADi's integrator.

Reference: each preset's platform height at tight tolerances (rtol 1e-10) through
CasADi's integrator, the path runs took before the driver. A run at the preset's own
tolerance (1e-6) through the driver (BDF up to order 5, with stability limit detection)
and one through CasADi (order 3) both stay within 5e-6 m of it: measured 3e-8 to 2.4e-6 m
either way (`tests/integration/test_native_cvodes_lifts.py`, session 8).
"""

from __future__ import annotations

import numpy as np
import pytest

from bondlift.numerics import native, native_cvodes
from bondlift.numerics.simulate import simulate
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import SINGULAR_STOPS, highest_order, prepare

pytestmark = pytest.mark.skipif(
    native.compiler() is None or native_cvodes.driver() is None,
    reason="no C compiler, or CasADi's CVODES not as expected")

TOLERANCE = 5e-6  # m, platform height against the tight reference


def _height(model, prepared, rtol, atol, max_order):
    scenario = prepared.spec.scenario
    result = simulate(model, scenario.duration, scenario.output_step,
                      parameters=prepared.parameters or None, initial=prepared.initial_state,
                      rtol=rtol, atol=atol, max_order=max_order, events=SINGULAR_STOPS)
    return result, result.select(["platform_height"])["platform_height"]


@pytest.mark.parametrize("name", ["paper-2stage", "electric-actuator", "hydraulic-table"])
def test_a_preset_through_the_driver_matches_casadi_integrator(name):
    prepared = prepare(load_preset(name), jit=True)
    model = prepared.model
    scenario = prepared.spec.scenario
    assert model.grid_solver is not None and highest_order(model, scenario.rtol) is None
    assert highest_order(model, 1e-3) == 3
    direct, height = _height(model, prepared, scenario.rtol, scenario.atol, None)
    model.__dict__["grid_solver"] = None  # CasADi's integrator from here on
    try:
        assert highest_order(model, scenario.rtol) == 3
        _, reference = _height(model, prepared, 1e-10, 1e-12, 3)
        through_casadi, casadi_height = _height(model, prepared, scenario.rtol,
                                                scenario.atol, 3)
    finally:
        model.__dict__.pop("grid_solver")
    assert direct.status == through_casadi.status == "complete"
    assert np.abs(height - reference).max() < TOLERANCE
    assert np.abs(casadi_height - reference).max() < TOLERANCE
    # order 5 with the detection takes fewer steps than order 3 without
    assert direct.statistics["steps"] < through_casadi.statistics["steps"]

