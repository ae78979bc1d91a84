"""A lift's compiled model and diagram taken from the model store by a later process.

Reference: the same lift compiled afresh (:func:`prepare`) in this process; the stored
model runs the same expressions with the same parameter values, so every number must
agree to the bit, for the stored design and for another design of its structure.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from bondlift.numerics import model_store
from bondlift.scissor import simulation
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, prepare_stored, run, store_prepared
from bondlift.scissor.spec import with_overrides


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("BONDLIFT_CACHE", str(tmp_path))
    monkeypatch.delenv(model_store.STORE_ENVIRONMENT, raising=False)
    return tmp_path


def same_numbers(a: simulation.LiftRun, b: simulation.LiftRun) -> None:
    assert list(a.series) == list(b.series)
    for column in a.series:
        assert np.array_equal(a.series[column], b.series[column], equal_nan=True), column
    assert {k: v for k, v in a.summary.items() if k != "solver"} == \
        {k: v for k, v in b.summary.items() if k != "solver"}


@pytest.mark.parametrize("preset", ["paper-2stage", "hydraulic-table"])
def test_a_stored_lift_runs_to_the_numbers_of_a_fresh_compile(store, preset):
    base = load_preset(preset)
    phases: list[str] = []
    first = prepare_stored(base, phase=phases.append)
    assert first.store_key is not None and phases == ["build", "compile"]
    reference = run(first)
    assert store_prepared(first)
    assert not store_prepared(first)  # nothing new since
    phases.clear()
    again = prepare_stored(base, phase=phases.append)
    assert again.store_key is None and again.graph is None and phases == []
    same_numbers(run(again), reference)
    other = with_overrides(base, {"link.length": base.link.length * 1.05,
                                  "platform.mass": base.platform.mass * 0.9})
    stored_other = prepare_stored(other)
    assert stored_other.store_key is None  # the same structure: from the store
    same_numbers(run(stored_other), run(prepare(other)))


def test_another_structure_is_compiled_and_stored_apart(store):
    base = load_preset("paper-2stage")
    store_prepared(_ran(prepare_stored(base)))
    three = with_overrides(base, {"stages": 3, "scenario.initial_height": 7.0,
                                  "scenario.target_height": 8.0})
    assert prepare_stored(three).store_key is not None


def test_a_design_whose_partition_differs_is_compiled_afresh(store, monkeypatch):
    base = load_preset("paper-2stage")
    store_prepared(_ran(prepare_stored(base)))
    other = with_overrides(base, {"link.length": base.link.length * 1.05})
    monkeypatch.setattr(simulation.CompiledModel, "choose_partition",
                        lambda self, parameters: None)
    assert prepare_stored(other).store_key is not None


def test_each_coordinate_partition_of_a_structure_is_stored_apart(store):
    # near vertical (7.8 m of 8 m) the exact lift integrates another momentum
    base = with_overrides(load_preset("paper-2stage"), {"scenario.duration": 2.0})
    high = with_overrides(base, {"scenario.initial_height": 7.8,
                                 "scenario.target_height": 7.5})
    fresh = {"base": prepare(base), "high": prepare(high)}
    assert fresh["base"].model.partition.dependent != fresh["high"].model.partition.dependent
    for spec in (base, high):  # each compiled once, then stored
        assert store_prepared(_ran(prepare_stored(spec)))
    for name, spec in (("base", base), ("high", high), ("base", base)):
        served = prepare_stored(spec)
        assert served.store_key is None, name  # from the store, no recompile
        assert served.model.partition.dependent == fresh[name].model.partition.dependent
        same_numbers(run(served), run(fresh[name]))


def test_a_stored_lift_runs_without_sympy(store):
    model_store._fingerprint.cache_clear()  # (as the new process will hash it: now)
    base = load_preset("paper-2stage")
    store_prepared(_ran(prepare_stored(base)))
    script = ("import sys\n"
              "from bondlift.scissor.presets import load_preset\n"
              "from bondlift.scissor.simulation import prepare_stored, run\n"
              "prepared = prepare_stored(load_preset('paper-2stage'))\n"
              "lift_run = run(prepared)\n"
              "print(prepared.store_key is None, 'sympy' in sys.modules, "
              "repr(lift_run.summary['peak_motor_torque']))\n")
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                         check=True).stdout.split()
    peak = run(prepare(base)).summary["peak_motor_torque"]
    assert out == ["True", "False", repr(peak)]


def test_the_lift_diagram_is_stored_by_structure(store):
    from bondlift.reporting.diagram import graph_of
    from bondlift.reporting.diagram_model import diagram_content
    from bondlift.reporting.lift_diagram import lift_diagram

    base = load_preset("hydraulic-table")
    built = lift_diagram(base)
    assert built == diagram_content(graph_of(base))
    other = with_overrides(base, {"link.length": base.link.length * 1.1})
    # the diagram names parameters and shows no values: the same for every design
    assert diagram_content(graph_of(other)) == built
    assert model_store.load(("scissor-lift diagram", simulation.lift_structure(other))) \
        == built


def _ran(prepared: simulation.PreparedLift) -> simulation.PreparedLift:
    run(prepared)
    return prepared


def test_linearize_takes_its_lift_from_the_store_and_gives_the_same_system(store, tmp_path,
                                                                         monkeypatch):
    import json

    from bondlift.cli import main

    arguments = ["linearize", "--preset", "paper-2stage", "--no-plots", "--no-step"]
    assert main([*arguments, "--out", str(tmp_path / "fresh")]) == 0  # compiles
    base = load_preset("paper-2stage")
    store_prepared(_ran(prepare_stored(base)))

    def compile_again(*_, **__):
        raise AssertionError("the lift was compiled again instead of taken from the store")

    monkeypatch.setattr(simulation, "prepare", compile_again)
    assert main([*arguments, "--out", str(tmp_path / "stored")]) == 0
    fresh, stored = (json.loads((tmp_path / name / "linear.json").read_text())
                     for name in ("fresh", "stored"))
    assert fresh == stored
