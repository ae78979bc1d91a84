"""Attacks on the model store: where a stored compiled model could serve wrong numbers.

References: a fresh compile of the same design in this process (the store's claim is
that a stored model runs to its numbers to the bit); for the over-centre actuator also
the physics of a PID-controlled raise (the platform moves towards its target, it does
not fall by metres); for the bit-flipped file the closed-form right-hand side of the
mass-spring-damper, ``p' = F - k q - c p/m`` with ``c = 1.5 N s/m``.

The first four were bugs found by review of 8dc54e1 (fixed in a34b391); each fails on
the code before the fix at the assertion its comment names. (A model too large for a
symbolic solve, which never has native code, was refused by the first fix: its test
is a regression test of the second.)
"""

from __future__ import annotations

import os
import pickle
import struct
import subprocess
import sys

import casadi as ca
import numpy as np
import pytest

from bondlift import compile_system, derive_equations
from bondlift.errors import ModelError
from bondlift.numerics import compiled, model_store, native
from bondlift.scissor.actuators import actuator_length
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import (
    PreparedLift,
    lift_structure,
    prepare_stored,
    run,
    store_key,
    store_prepared,
)
from bondlift.scissor.spec import with_overrides
from graph_cases import msd

needs_compiler = pytest.mark.skipif(native.compiler() is None, reason="no C compiler")


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("BONDLIFT_CACHE", str(tmp_path))
    monkeypatch.setenv("BONDLIFT_JIT", "0")
    monkeypatch.delenv(model_store.STORE_ENVIRONMENT, raising=False)
    return tmp_path


def msd_rates(model, state: list[float]) -> np.ndarray:
    return np.array(model.rhs(1.0, state, model.defaults)).ravel()


def casadi_text(value: float) -> bytes:
    # CasADi's StringSerializer writes each byte as two letters, low nibble first
    return "".join(chr(97 + (b & 15)) + chr(97 + (b >> 4))
                   for b in struct.pack("<d", value)).encode()


# ------------------------------------------------------------------ found bugs, fixed
# (review of 8dc54e1; fixed in a34b391: each test fails on the code before the fix)
def over_centre(base):
    """``base`` (electric-actuator) with links so long that the actuator shortens as the
    platform rises from 0.3 m: its screw needs the other hand."""
    return with_overrides(base, {"link.length": 6.0, "scenario.initial_height": 0.3,
                                 "scenario.target_height": 0.4})


def test_an_over_centre_actuator_design_is_not_served_the_stored_screw_hand(store):
    base = with_overrides(load_preset("electric-actuator"), {"scenario.duration": 1.0})
    over = over_centre(base)
    # the geometry (independent of the model): the actuator shortens as this design rises
    for spec, sign in ((base, 1.0), (over, -1.0)):
        theta0 = np.arcsin(spec.scenario.initial_height / spec.max_height)
        assert np.sign(actuator_length(spec.drive.placement, spec.stages,
                                       spec.link.length, theta0)[1]) == sign
    assert lift_structure(over) != lift_structure(base)  # (before the fix: equal)
    first = prepare_stored(base)
    run(first)
    assert store_prepared(first)
    with pytest.raises(ModelError, match="changes the structure"):
        first.for_design(over)  # (studies and the explorer share a model this way)
    served = prepare_stored(over)
    assert served.store_key is not None  # its own compile, not the stored lift
    height = run(served).series["platform_height"]
    # a PID raise from 0.3 m towards 0.4 m stays within the move (+-5 cm); before the
    # fix the stored hand drove it down, to -0.54 m after 1 s
    assert height.min() > 0.25 and height.max() < 0.45, (height.min(), height[-1])


def test_the_preset_is_not_served_a_stored_over_centre_model(store):
    base = with_overrides(load_preset("electric-actuator"), {"scenario.duration": 1.0})
    first = prepare_stored(over_centre(base))
    run(first)
    assert store_prepared(first)
    served = prepare_stored(base)
    assert served.store_key is not None  # its own compile (before the fix: the stored one)
    height = run(served).series["platform_height"]
    # the ramp asks for 1.5 m + 0.05 m/s t: after 1 s the platform is near 1.55 m (before
    # the fix: 1.406 m and falling; bondlift simulate stopped at the flat singular
    # configuration at t = 7.0 s)
    assert abs(height[-1] - 1.55) < 0.05, height[-1]


def test_a_stored_model_with_a_flipped_bit_is_not_served(store):
    compiled = compile_system(derive_equations(msd()))
    assert compiled.state_names == ["mass.p", "spring.q"]
    state = [0.4, 0.02]  # kg m/s, m
    expected = msd_rates(compiled, state)
    # closed form: p' = F - k q - c p/m, q' = p/m at t = 1 s (after the step)
    assert expected == pytest.approx([10 - 50 * 0.02 - 1.5 * 0.2, 0.2], rel=1e-12)
    path = model_store.save(("attack", "msd"), compiled)
    assert path is not None
    content = path.read_bytes()
    assert content.count(casadi_text(1.5)) == 1  # the damper's constant
    # one bit of the mantissa flipped: 1.5 -> 1.5625 (c p/m: 0.3125 N instead of 0.3 N);
    # before the fix this unpickled into a model with p' = 8.6875 N instead of 8.7 N
    bits = struct.unpack("<Q", struct.pack("<d", 1.5))[0] ^ (1 << 48)
    flipped = content.replace(casadi_text(1.5),
                              casadi_text(struct.unpack("<d", struct.pack("<Q", bits))[0]))
    assert flipped != content
    path.write_bytes(flipped)
    assert model_store.load(("attack", "msd")) is None
    path.write_bytes(content)  # (undamaged, it is served: the check refuses damage only)
    assert np.array_equal(msd_rates(model_store.load(("attack", "msd")), state), expected)


@needs_compiler
def test_a_model_stored_without_its_native_code_is_not_served_to_a_native_run(
        store, monkeypatch):
    spec = with_overrides(load_preset("paper-2stage"), {"scenario.duration": 0.2})

    def broken(parts):
        raise RuntimeError("cc failed: (a broken compiler)")

    with monkeypatch.context() as patch:
        patch.setattr(native, "_library", broken)
        first = prepare_stored(spec, jit=True)
        assert first.model.native is None  # (fell back to the virtual machine)
        run(first)
        assert not store_prepared(first)  # (before the fix: stored, and served forever)
    later = prepare_stored(spec, jit=True)
    assert later.store_key is not None and later.model.native is not None


def test_a_model_too_large_for_native_code_is_still_stored(store, monkeypatch):
    monkeypatch.setattr(compiled, "SYMBOLIC_SOLVE_LIMIT", -1)  # (msd: 0 unknowns > -1)
    model = compile_system(derive_equations(msd()), jit=True)
    assert isinstance(model.rhs_expression, ca.MX) and model.native is None  # by design
    model.output_subset(("spring.q",), 3)  # (a run makes its functions)
    prepared = PreparedLift(load_preset("paper-2stage"), None, model, np.zeros(2),
                            store_key=("attack", "msd", True))
    assert store_prepared(prepared)


# ------------------------------------------------------------------ what holds
@needs_compiler
def test_a_stored_model_whose_native_library_was_deleted_counts_as_missing(store):
    compiled = compile_system(derive_equations(msd()), jit=True)
    assert compiled.native is not None
    assert model_store.save(("attack", "msd-native"), compiled) is not None
    assert model_store.load(("attack", "msd-native")) is not None
    libraries = sorted(store.glob("*.so"))
    assert libraries
    for library in libraries:  # the cache partly cleaned
        library.unlink()
    # (this process keeps the libraries it loaded: a later process is what meets the gap)
    script = ("from bondlift.numerics import model_store; "
              "print(model_store.load(('attack', 'msd-native')) is None)")
    later = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                           check=True, env={**os.environ, "BONDLIFT_CACHE": str(store)})
    assert later.stdout.split() == ["True"]


def test_a_cache_that_cannot_be_written_stores_nothing_and_runs(tmp_path, monkeypatch):
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder")
    monkeypatch.setenv("BONDLIFT_CACHE", str(blocked))
    monkeypatch.delenv(model_store.STORE_ENVIRONMENT, raising=False)
    compiled = compile_system(derive_equations(msd()), jit=native.compiler() is not None)
    assert compiled.native is None  # (no library could be written: the virtual machine)
    assert model_store.save(("attack", "msd"), compiled) is None
    assert model_store.load(("attack", "msd")) is None
    assert msd_rates(compiled, [0.4, 0.02]) == pytest.approx([8.7, 0.2], rel=1e-12)


def test_a_stored_file_of_another_kind_is_not_taken_for_a_lift(store):
    # a file under the lift's key that unpickles to something else: compiled afresh
    spec = with_overrides(load_preset("paper-2stage"), {"scenario.duration": 0.2})
    path = model_store.store_path(store_key(spec, False))
    path.parent.mkdir(parents=True)
    path.write_bytes(pickle.dumps({"not": "a lift"}))
    assert prepare_stored(spec, jit=False).store_key is not None
