"""Study designs (grids, Latin hypercube samples, keys) and the append-only result store."""

import json

import pytest

from bondlift.errors import ModelError
from bondlift.scissor.presets import load_preset
from bondlift.scissor.studies.designs import (
    check_keys,
    design_key,
    grid_designs,
    parse_grid,
    parse_range,
    sample_designs,
)
from bondlift.scissor.studies.store import RESULTS, ResultStore, StoreError

PAPER = load_preset("paper-2stage")


def test_grid_axes_and_their_product():
    lengths = parse_grid("link_length=3:5:9", "--vary")
    assert lengths.key == "link_length" and len(lengths.values) == 9
    assert lengths.values[0] == 3.0 and lengths.values[-1] == 5.0
    masses = parse_grid("platform.mass=300,550 kg")
    assert masses.values == (300.0, 550.0)
    designs = grid_designs([lengths, masses])
    assert len(designs) == 18
    assert designs[0] == {"link_length": 3.0, "platform.mass": 300.0}
    assert designs[1] == {"link_length": 3.0, "platform.mass": 550.0}  # first axis slowest


@pytest.mark.parametrize("text, fragment", [("link_length", "KEY=VALUES"),
                                            ("link_length=3:5", "FROM:TO:N"),
                                            ("link_length=3:5:0", "at least 1"),
                                            ("link_length=3:5:x", "whole number")])
def test_bad_grid_text_says_what_to_write(text, fragment):
    with pytest.raises(ModelError, match=fragment):
        parse_grid(text)


def test_latin_hypercube_is_reproducible_and_in_range():
    axes = [parse_range("link_length=3:5"), parse_range("platform.mass=300:800")]
    first = sample_designs(axes, 12, seed=3)
    assert first == sample_designs(axes, 12, seed=3)
    assert first != sample_designs(axes, 12, seed=4)
    lengths = sorted(d["link_length"] for d in first)
    assert lengths[0] >= 3 and lengths[-1] <= 5
    # one sample in each of the 12 strata of every axis
    assert sorted(int((v - 3) / 2 * 12) for v in lengths) == list(range(12))
    with pytest.raises(ModelError, match="TO must exceed FROM"):
        parse_range("link_length=5:3")


def test_unknown_keys_are_refused_with_the_closest_one():
    check_keys(PAPER, ["link_length", "platform.mass", "controller.kp", "scenario.duration"])
    with pytest.raises(ModelError, match="did you mean 'link_length'"):
        check_keys(PAPER, ["link_lenght"])


def test_design_keys_name_the_lift_the_design_and_the_task():
    key = design_key(PAPER, {"link_length": 4.0}, {"kind": "size"})
    assert key == design_key(PAPER, {"link_length": 4.0}, {"kind": "size"})
    assert key != design_key(PAPER, {"link_length": 4.5}, {"kind": "size"})
    assert key != design_key(PAPER, {"link_length": 4.0}, {"kind": "sweep"})
    assert key != design_key(PAPER, {"link_length": 4.0}, {"kind": "size", "max_torque": 5})


def test_store_rows_survive_a_reopen_and_are_never_duplicated(tmp_path):
    with ResultStore(tmp_path) as store:
        assert store.add("a", {"design": {"x": 1.0}, "metrics": {"m": 2.5}, "status": "ok"})
        assert not store.add("a", {"design": {"x": 1.0}, "metrics": {"m": 9.0}, "status": "ok"})
        assert store.add("b", {"design": {"x": 2.0}, "metrics": {"m": float("nan")},
                               "status": "failed: singular"})
    with ResultStore(tmp_path) as store:
        assert list(store) == ["a", "b"]
        assert store.rows["a"]["metrics"]["m"] == 2.5
        assert store.rows["b"]["metrics"]["m"] is None  # NaN is written as null
    lines = (tmp_path / RESULTS).read_text().splitlines()
    assert len(lines) == 2 and all(json.loads(line)["key"] for line in lines)


def test_a_line_cut_short_by_a_kill_is_dropped_and_repaired(tmp_path):
    with ResultStore(tmp_path) as store:
        store.add("a", {"status": "ok"})
    path = tmp_path / RESULTS
    with open(path, "ab") as handle:
        handle.write(b'{"key": "b", "status": "o')  # kill -9 in the middle of a write
    with ResultStore(tmp_path) as store:
        assert list(store) == ["a"] and store.dropped == 1
        store.add("b", {"status": "ok"})
    rows = [json.loads(line) for line in path.read_text().splitlines()]
    assert [r["key"] for r in rows] == ["a", "b"]


def test_two_studies_cannot_write_one_folder(tmp_path):
    with ResultStore(tmp_path), pytest.raises(StoreError, match="another bondlift study"):
        ResultStore(tmp_path)
    ResultStore(tmp_path).close()  # free again once the first is closed
