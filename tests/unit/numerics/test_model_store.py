"""The model store, :mod:`bondlift.numerics.model_store`, and pickled compiled models.

Reference: the mass-spring-damper's closed-form step response and the same model
compiled in this process; a pickled model must give the same numbers to the bit (it
runs the same expressions).
"""

from __future__ import annotations

import pickle
import subprocess
import sys

import numpy as np
import pytest

from bondlift import compile_system, derive_equations, simulate
from bondlift.errors import ModelError, UnitError
from bondlift.numerics import model_store, native
from graph_cases import msd

needs_compiler = pytest.mark.skipif(native.compiler() is None, reason="no C compiler")


def closed_form_position(t: np.ndarray) -> np.ndarray:
    """Step response of m x'' + c x' + k x = F step(t - 0.5), at rest before."""
    m, c, k, force = 2.0, 1.5, 50.0, 10.0
    wn, zeta = np.sqrt(k / m), c / (2 * np.sqrt(k * m))
    wd, tau = wn * np.sqrt(1 - zeta**2), np.clip(t - 0.5, 0.0, None)
    response = 1 - np.exp(-zeta * wn * tau) * (np.cos(wd * tau)
                                               + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * tau))
    return force / k * response


@pytest.fixture
def store(tmp_path, monkeypatch):
    monkeypatch.setenv("BONDLIFT_CACHE", str(tmp_path))
    monkeypatch.delenv(model_store.STORE_ENVIRONMENT, raising=False)
    return tmp_path


@pytest.mark.parametrize("jit", [False, pytest.param(True, marks=needs_compiler)])
def test_a_pickled_model_runs_to_the_same_numbers_without_its_equation_system(jit):
    compiled = compile_system(derive_equations(msd()), jit=jit)
    grid = np.linspace(0.0, 5.0, 501)
    before = simulate(compiled, t_end=5.0, dt_out=0.01)
    restored = pickle.loads(pickle.dumps(compiled))
    assert restored._system is None  # (unpickled only when asked for)
    after = simulate(restored, t_end=5.0, dt_out=0.01)
    assert np.array_equal(before.states, after.states)
    assert np.max(np.abs(after["spring.q"] - closed_form_position(grid))) < 1e-5  # m
    assert (restored.native is not None) == (compiled.native is not None)
    assert restored.system.name == "msd"  # the whole system, on demand


def test_a_pickled_model_checks_parameter_units_and_bounds():
    restored = pickle.loads(pickle.dumps(compile_system(derive_equations(msd()))))
    assert restored.parameter_vector({"k": "80 N/m"})[restored.parameter_names.index("k")] \
        == 80.0
    with pytest.raises(UnitError, match="'k'"):
        restored.parameter_vector({"k": "80 kg"})
    with pytest.raises(ModelError, match="must be > 0"):
        restored.parameter_vector({"m": 0.0})


def test_a_pickled_model_compiles_new_expressions_from_its_system():
    restored = pickle.loads(pickle.dumps(compile_system(derive_equations(msd()))))
    monitor = restored.monitor_function([("x", "spring.q")])
    values = np.array(monitor(0.7, [0.4, 0.02], restored.defaults)).ravel()
    # y = q, y' = f = p/m, y'' = (F - k q - c f) / m
    assert values == pytest.approx([0.02, 0.2, (10 - 50 * 0.02 - 1.5 * 0.2) / 2], rel=1e-12)


def test_load_gives_what_save_stored_under_the_same_key_only(store):
    assert model_store.load(("a", 1)) is None
    path = model_store.save(("a", 1), {"answer": 42})
    assert path is not None and path.parent == store / "models"
    assert model_store.load(("a", 1)) == {"answer": 42}
    assert model_store.load(("a", 2)) is None
    assert model_store.store_path(("a", 1)) != model_store.store_path(("a", 2))


def test_an_unreadable_stored_file_counts_as_missing(store):
    path = model_store.save("key", [1, 2, 3])
    assert path is not None
    path.write_bytes(path.read_bytes()[:10])  # truncated
    assert model_store.load("key") is None


def test_the_store_can_be_turned_off(store, monkeypatch):
    monkeypatch.setenv(model_store.STORE_ENVIRONMENT, "0")
    assert model_store.save("key", 1) is None
    assert model_store.load("key") is None
    assert not (store / "models").exists()


def test_a_changed_package_source_names_another_file(store, tmp_path):
    # the fingerprint hashes the package's source: a copy with one line added differs
    script = ("import sys; sys.path.insert(0, sys.argv[1]); "
              "from bondlift.numerics import model_store; "
              "print(model_store.store_path('key').name)")
    source = model_store.Path(model_store.__file__).resolve().parents[2]
    copy = tmp_path / "src"
    subprocess.run(["cp", "-r", str(source), str(copy)], check=True)
    names = []
    for edit in (False, True):
        if edit:
            with open(copy / "bondlift" / "errors.py", "a") as handle:
                handle.write("\n# edited\n")
        names.append(subprocess.run([sys.executable, "-c", script, str(copy)],
                                    capture_output=True, text=True, check=True,
                                    env={"BONDLIFT_CACHE": str(store), "PATH": ""}
                                    ).stdout.strip())
    assert names[0] != names[1]


def _aged(path, seconds_ago):
    """Set ``path``'s time ``seconds_ago`` in the past (its last use)."""
    import os
    import time

    stamp = time.time() - seconds_ago
    os.utime(path, (stamp, stamp))


def test_an_over_full_store_removes_the_least_recently_used_first(store, monkeypatch):
    # four models of ~100 kB, the limit at 350 kB: the fifth save cuts the store to 80 %
    # of it (280 kB), oldest first, never the one just written
    monkeypatch.setenv(model_store.LIMIT_ENVIRONMENT, "0.35")
    paths = [model_store.save(("model", k), bytes(100_000)) for k in range(3)]
    for age, path in zip((300, 100, 200), paths, strict=True):
        _aged(path, age)
    assert model_store.load(("model", 0)) is not None  # used now: kept
    newest = model_store.save(("model", 3), bytes(100_000))
    assert newest is not None and newest.exists()
    kept = {path.name for path in (store / "models").glob("*.pickle")}
    # total 400 kB > 350: remove the oldest, model 2 (200 s) then model 1 (100 s) -> 200 kB
    assert kept == {paths[0].name, newest.name}


def test_a_store_within_its_limit_is_left_alone(store, monkeypatch):
    monkeypatch.setenv(model_store.LIMIT_ENVIRONMENT, "10")
    paths = [model_store.save(("model", k), bytes(100_000)) for k in range(4)]
    assert all(path.exists() for path in paths)
    assert model_store.evict(model_store.cache_limit()) == (0, 0)


def test_the_limit_defaults_and_a_bad_one_is_refused(monkeypatch):
    monkeypatch.delenv(model_store.LIMIT_ENVIRONMENT, raising=False)
    assert model_store.cache_limit() == model_store.DEFAULT_LIMIT_MB * 1e6
    monkeypatch.setenv(model_store.LIMIT_ENVIRONMENT, "250")
    assert model_store.cache_limit() == 250e6
    for bad in ("lots", "-5", "0", "nan", "inf", "1e400", "9" * 5000):
        monkeypatch.setenv(model_store.LIMIT_ENVIRONMENT, bad)
        with pytest.raises(ModelError, match=model_store.LIMIT_ENVIRONMENT) as raised:
            model_store.cache_limit()
        assert len(str(raised.value)) < 200


def test_a_bad_limit_does_not_stop_storing(store, monkeypatch):
    monkeypatch.setenv(model_store.LIMIT_ENVIRONMENT, "lots")
    assert model_store.save("key", 1) is not None
    assert model_store.load("key") == 1
