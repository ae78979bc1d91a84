"""Atomic writes leave complete files with ordinary permissions."""

import os

import pytest

from bondlift.io.files import FILE_MODE, atomic_write


def current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def test_written_files_get_the_permissions_open_gives(tmp_path):
    # mkstemp creates 0600 files; an output folder shared with colleagues needs 0644
    with atomic_write(tmp_path / "a.txt") as handle:
        handle.write("x")
    with open(tmp_path / "b.txt", "w") as handle:
        handle.write("x")
    mode = (tmp_path / "a.txt").stat().st_mode & 0o777
    assert mode == (tmp_path / "b.txt").stat().st_mode & 0o777 == FILE_MODE
    assert current_umask() | FILE_MODE == 0o666 | current_umask()
    if current_umask() == 0o022:
        assert mode == 0o644


def test_a_failed_write_leaves_nothing(tmp_path):
    with pytest.raises(RuntimeError), atomic_write(tmp_path / "c.txt") as handle:
        handle.write("half")
        raise RuntimeError("stop")
    assert list(tmp_path.iterdir()) == []
