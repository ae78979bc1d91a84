"""The controller comparison's moves (reporting/controller_comparison.py)."""

from __future__ import annotations

import pytest

from bondlift.reporting.controller_comparison import comparison_moves
from bondlift.scissor.presets import load_preset


@pytest.mark.parametrize("name", ["paper-2stage", "en1570-table", "simscape-3stage"])
def test_comparison_moves_stay_inside_the_stroke(name):
    """Found on en1570-table (0.4 m start, 0.5 m step): the down move went below 0 m."""
    spec = load_preset(name)
    for move in comparison_moves(spec):
        for height in (move.initial_height, move.target_height):
            assert 0.15 * spec.max_height < height < 0.9 * spec.max_height
