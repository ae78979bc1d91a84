"""scissor.simulation.simulate_lift: the lift pipeline from Python in one call."""

import numpy as np

from bondlift.numerics.dense import dense_solution
from bondlift.scissor.envelopes import structural_summary
from bondlift.scissor.metrics import FLOORS, monitored_quantities
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import DENSE_RTOL, prepare, run, simulate_lift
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


def test_one_refinement_serves_the_drive_and_the_pins_as_each_alone():
    # the full run refines one dense solution for the drive quantities and the pin
    # resultants together; each set refined alone gives the same peaks to the dense tolerance
    spec = with_overrides(load_preset("paper-2stage"), {"scenario.duration": "0.5 s"})
    lift_run = run(prepare(spec, jit=False))
    result, dense = lift_run.result, lift_run.dense
    assert dense is not None and "pin_force_fixed" in dense.names
    assert "motor_torque" in dense.names
    alone = structural_summary(result, spec, rtol=DENSE_RTOL).summary["pin_forces"]
    shared = lift_run.summary["structure"]["pin_forces"]
    largest = max(pin["max_force"] for pin in alone.values())
    for joint, pin in alone.items():
        assert abs(shared[joint]["max_force"] - pin["max_force"]) <= DENSE_RTOL * largest, joint
    drive = dense_solution(result.model, result.time, result.states, result.parameters,
                           monitored_quantities(True), rtol=DENSE_RTOL, floors=FLOORS)
    for name in ("motor_torque", "motor_current", "platform_velocity"):
        expected = drive.peak(name).value
        assert abs(dense.peak(name).value - expected) <= DENSE_RTOL * expected, name
    # the plotted series are evaluated at the shared nodes and the pin peaks
    resolved = lift_run.resolved
    assert resolved is not None and np.all(np.isin(dense.time, resolved["time"]))
    assert np.all(np.diff(resolved["time"]) > 0)


def test_the_plotted_series_keeps_every_output_point_and_adds_the_dense_nodes():
    # the dense solution starts from every few output points only: a plot of its nodes
    # alone ended at the last of them (0.48 s of a 0.5 s window in the demo's figure)
    spec = with_overrides(load_preset("paper-2stage"), {"scenario.duration": "0.5 s"})
    lift_run = run(prepare(spec, jit=False))
    plotted, series = lift_run.plotted, lift_run.series
    assert plotted.keys() == series.keys()
    assert np.all(np.diff(plotted["time"]) > 0)
    assert plotted["time"][-1] == series["time"][-1] == 0.5
    rows = np.searchsorted(plotted["time"], series["time"])
    np.testing.assert_array_equal(plotted["time"][rows], series["time"])
    for column, values in series.items():
        np.testing.assert_array_equal(plotted[column][rows], values, err_msg=column)
    added = np.setdiff1d(plotted["time"], series["time"])
    assert len(added) > 0  # the start-up transient's nodes between output points
    # between output points: the height at an added node lies between its neighbours'
    # (the platform only rises in this move)
    height = plotted["platform_height"]
    inner = np.searchsorted(plotted["time"], added)
    assert np.all(height[inner - 1] <= height[inner]) and \
        np.all(height[inner] <= height[inner + 1])
