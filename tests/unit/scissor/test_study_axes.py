"""studies.designs.check_axes: a range its own key refuses is a command error, refused
before any design runs; a value refused only with the other keys is a failed design."""

import pytest

from bondlift.errors import ModelError
from bondlift.scissor.presets import load_preset
from bondlift.scissor.studies.designs import check_axes, parse_grid


def test_a_bore_in_plain_numbers_is_metres_and_refused_up_front():
    base = load_preset("hydraulic-table")
    with pytest.raises(ModelError, match="plain number is in metres") as caught:
        check_axes(base, [parse_grid("drive.cylinder.bore=50:80:7", "--vary")])
    assert caught.value.where == "--vary drive.cylinder.bore"


def test_a_bore_with_units_passes():
    base = load_preset("hydraulic-table")
    check_axes(base, [parse_grid("drive.cylinder.bore=70 mm:90 mm:3", "--vary")])


def test_an_unknown_key_is_named():
    with pytest.raises(ModelError, match="unknown"):
        check_axes(load_preset("paper-2stage"), [parse_grid("link.lenght=3:4:2", "--vary")])
