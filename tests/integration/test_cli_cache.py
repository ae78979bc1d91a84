"""``bondlift cache``: what the cache of compiled lifts holds, and ``--clear``.

Reference: the files this test puts in a cache folder of its own (a stored model, a
native library, an FMU build, a file of the user's).
"""

from __future__ import annotations

import pytest

from bondlift.cli import main
from bondlift.numerics import model_store


@pytest.fixture
def cache(tmp_path, monkeypatch):
    monkeypatch.setenv("BONDLIFT_CACHE", str(tmp_path))
    monkeypatch.delenv(model_store.STORE_ENVIRONMENT, raising=False)
    assert model_store.save(("a", "model"), list(range(1000))) is not None
    (tmp_path / "bondlift_ode-abc.so").write_bytes(b"\0" * 4096)
    (tmp_path / "fmu" / "build").mkdir(parents=True)
    (tmp_path / "fmu" / "build" / "lift.fmu").write_bytes(b"\0" * 100)
    (tmp_path / "notes.txt").write_text("the user's own")
    return tmp_path


def test_the_cache_is_listed_by_kind(cache, capsys):
    assert main(["cache"]) == 0
    out = capsys.readouterr().out
    assert str(cache) in out and "store on" in out
    lines = {line.split("  ")[1].strip(): line.split() for line in out.splitlines()
             if line.startswith("  ")}
    assert lines["native-code libraries"][-4:-2] == ["1", "files"]
    assert lines["stored compiled models"][-4:-2] == ["1", "files"]
    assert lines["FMU builds"][-4:-2] == ["1", "files"]
    assert lines["other files"][-4:-2] == ["1", "files"]


def test_clear_removes_what_bondlift_wrote_and_nothing_else(cache, capsys):
    assert main(["cache", "--clear"]) == 0
    assert "removed 3 files" in capsys.readouterr().out
    assert sorted(path.name for path in cache.iterdir()) == ["notes.txt"]
    assert model_store.load(("a", "model")) is None
    assert main(["cache", "--clear"]) == 0
    assert "removed 0 files" in capsys.readouterr().out


def test_an_unknown_option_is_refused_in_one_line(cache, capsys):
    with pytest.raises(SystemExit) as stopped:
        main(["cache", "--purge"])
    assert stopped.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_the_listing_states_the_stores_limit(cache, capsys, monkeypatch):
    monkeypatch.setenv(model_store.LIMIT_ENVIRONMENT, "250")
    assert main(["cache"]) == 0
    assert "stored models kept within 250 MB (BONDLIFT_CACHE_LIMIT" in capsys.readouterr().out


def test_a_bad_limit_is_refused_in_one_line(cache, capsys, monkeypatch):
    monkeypatch.setenv(model_store.LIMIT_ENVIRONMENT, "lots")
    assert main(["cache"]) == 2
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1
    assert "BONDLIFT_CACHE_LIMIT" in err and "positive number of megabytes" in err
