"""scissor.simulation.simulate_lift: the lift pipeline from Python in one call."""

import numpy as np

from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run, simulate_lift
from bondlift.scissor.spec import with_overrides


def test_simulate_lift_is_prepare_then_run():
    spec = with_overrides(load_preset("paper-2stage"), {"scenario.duration": "0.5 s"})
    one_call = simulate_lift(spec, jit=False)
    two_steps = run(prepare(spec, jit=False))
    assert one_call.series.keys() == two_steps.series.keys()
    for column, values in one_call.series.items():
        np.testing.assert_array_equal(values, two_steps.series[column], err_msg=column)
    assert one_call.summary["peak_motor_torque"] == two_steps.summary["peak_motor_torque"]
    assert one_call.summary["status"] == "complete"
