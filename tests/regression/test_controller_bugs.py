"""Fixed bugs of the controller design and comparison, one test each, named after what
went wrong; each says where it was found and what the fix was."""

from __future__ import annotations

import numpy as np
import pytest

from bondlift.reporting.controller_comparison import comparison_moves
from bondlift.scissor import controllers as design
from bondlift.scissor.presets import load_preset


def test_dominant_poles_took_half_of_a_conjugate_pair():
    # found on en1570-table (commit 5c34eee): the three slowest poles by modulus ended in
    # one pole of a pair, four real conditions for three gains. Fix: pairs are kept
    # whole, a pair that would exceed three conditions is passed over for a real pole.
    poles = np.array([-0.13, -14.8, -41.9 + 78.4j, -41.9 - 78.4j, -500.0])
    assert list(design.dominant_poles(poles)) == [-0.13, -14.8, -500.0]
    pair_first = np.array([-1 + 1j, -1 - 1j, -3.0 + 4j, -3.0 - 4j, -9.0])
    assert list(design.dominant_poles(pair_first)) == [-1 + 1j, -1 - 1j, -9.0]


@pytest.mark.parametrize("name", ["paper-2stage", "en1570-table", "simscape-3stage"])
def test_comparison_down_move_went_below_the_ground(name):
    # found on en1570-table (0.4 m start, 0.5 m step; commit 8ccd3cd): the down move by
    # the step ended at -0.1 m. Fix: moves stay inside the schedule's span (20% to 85% of
    # n L), the up move reversed where the paper's down move does not fit.
    spec = load_preset(name)
    for move in comparison_moves(spec):
        for height in (move.initial_height, move.target_height):
            assert 0.15 * spec.max_height < height < 0.9 * spec.max_height


def test_a_tracking_time_shared_the_compiled_model_of_a_lift_without_one():
    # found by tune --method poles --controller state_feedback (commit 1ee1a59): a lift
    # with controller.tracking_time has the parameter tracking_time, one without it not,
    # yet lift_structure called them equal, so for_design failed with "unknown parameter
    # 'tracking_time'". Fix: whether a tracking time is given is part of the structure.
    from bondlift.errors import ModelError
    from bondlift.scissor.simulation import lift_structure, prepare
    from bondlift.scissor.spec import with_overrides

    paper = load_preset("paper-2stage")
    timed = with_overrides(paper, {"controller.tracking_time": 0.5})
    assert lift_structure(timed) != lift_structure(paper)
    with pytest.raises(ModelError, match="prepare it separately"):
        prepare(paper, jit=False).for_design(timed)


@pytest.mark.parametrize("name", ["paper-2stage", "en1570-table", "simscape-3stage"])
def test_tune_by_poles_checked_a_mirror_move_below_the_ground(name):
    # found on en1570-table and simscape-3stage (commit 7db0d07): tune --method poles
    # checked the tuned gains on the scenario's move and its mirror below the initial
    # height, which ended at -0.1 m and 0 m. Fix: the scenario's move and back.
    from bondlift.reporting.controller_comparison import there_and_back

    spec = load_preset(name)
    for move in there_and_back(spec):
        for height in (move.initial_height, move.target_height):
            assert height in (spec.scenario.initial_height, spec.scenario.target_height)
