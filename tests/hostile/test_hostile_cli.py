"""Hostile command lines and files (issue 14): exit 2, one line naming the culprit, and
nothing written outside the output folder.

Every case runs ``bondlift`` in a fresh working folder; afterwards the folder holds at
most the case's own input files and what the command wrote below ``out/`` (a refused
command writes nothing else anywhere). A few cases that would take unbounded memory or
time run in a subprocess with its address space limited to 2 GiB and a time limit: they
must be refused, not survived.
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from bondlift.cli import main

MSD = (Path(__file__).resolve().parents[2] / "src" / "bondlift" / "examples" / "msd.yaml"
       ).read_text()
LIFT = ["--preset", "paper-2stage"]
NAUGHTY_NETLISTS = {
    "kg-stiffness.yaml": MSD.replace("stiffness: k", 'stiffness: "5 kg"'),
    "kg-parameter.yaml": MSD.replace('k: "50 N/m"', 'k: "50 kg"'),
    "negative-inertia.yaml": MSD.replace("inertia: m}", "inertia: -2}"),
    "zero-mass.yaml": MSD.replace("m: 2.0 kg", "m: 0 kg"),
    "nan.yaml": MSD.replace("c: \"1.5 N*s/m\"", "c: .nan"),
    "inf.yaml": MSD.replace("t_end: 5.0", "t_end: .inf"),
    "library-typo.yaml": "bondgraph: x\nelements:\n  body: {type: PointMass, mas: 3}\n",
    "library-missing.yaml": "bondgraph: x\nelements:\n  body: {type: PointMass}\n",
    "library-bad-value.yaml": "bondgraph: x\nelements:\n  body: {type: PointMass, mass: [1]}\n",
    "alias-flood.yaml": "bondgraph: x\nparameters:\n" + "".join(
        f"  a{i}: &a{i} [{', '.join([f'*a{i - 1}'] * 9) if i else 'x'}]\n" for i in range(15)),
    "deep.yaml": "bondgraph: x\nparameters: " + "[" * 20000 + "]" * 20000 + "\n",
    "binary.yaml": "bondgraph: x\n\udcff\udcfe",
    "nul.yaml": "bondgraph: x\x00\n",
    "duplicate.yaml": MSD + "bondgraph: again\n",
    "escape.yaml": MSD.replace("bondgraph: msd", "bondgraph: ../../escaped"),
}

CASES = [
    # sizes: refused with the numbers, before anything is allocated
    (["size", *LIFT, "--vary", "link_length=3:4:100000000"], "100,000,000 designs"),
    (["size", *LIFT, "--vary", "link_length=3:4:1000", "--vary", "platform.mass=1:2:1000"],
     "1,000,000 designs"),
    (["sweep", *LIFT, "--samples", "100000000", "--vary", "link_length=3:4"], "--samples"),
    (["sweep", *LIFT, "--grid", "link_length=3:4:3", "--max-designs", "2"], "limit of 2"),
    (["tune", *LIFT, "--iterations", "100000000"], "--samples + --iterations"),
    (["kinematics", *LIFT, "--heights", "4:6:100000000"], "--heights"),
    (["kinematics", *LIFT, "--heights", "4:inf:3"], "finite"),
    (["simulate", "msd.yaml", "--t-end", "1e9", "--dt-out", "1e-3", "--out", "out"],
     "1e+12 output points"),
    (["simulate", *LIFT, "--t-end", "inf", "--out", "out"], "finite"),
    (["simulate", "msd.yaml", "--t-end", "inf", "--out", "out"], "t_end"),
    (["simulate", "msd.yaml", "--rtol", "-1", "--out", "out"], "rtol"),
    (["simulate", "msd.yaml", "--dt-out", "0", "--out", "out"], "dt_out"),
    # files and paths
    (["simulate", "msd.yaml", "--out", "afile"], "afile: is a file"),
    (["simulate", "msd.yaml", "--out", "afile/below"], "afile: is a file"),
    (["simulate", *LIFT, "--out", "afile"], "afile: is a file"),
    (["size", *LIFT, "--vary", "link_length=3:4:2", "--out", "afile"], "afile: is a file"),
    (["linearize", *LIFT, "--out", "afile"], "afile: is a file"),
    (["demo", "--out", "afile"], "afile: is a file"),
    (["export", *LIFT, "-o", "out"], "is a folder"),
    (["diagram", "msd.yaml", "-o", "out/picture.svg"], "is a folder"),
    (["kinematics", *LIFT, "--out", "out"], "is a folder"),
    (["simulate", "missing.yaml"], "missing.yaml"),
    (["simulate", "out"], "not a regular file"),
    (["simulate", "/dev/zero"], "not a regular file"),
    # options: honoured or refused
    (["simulate", "msd.yaml", *LIFT], "not both"),
    (["simulate", *LIFT, "--method", "RK45"], "--method"),
    (["size", *LIFT, "--vary", "link_length=3:4:2", "--max-torque", "nan"], "--max-torque"),
    (["size", *LIFT, "--vary", "link_length=3:4:2", "--rated-torque", "-1"], "--rated-torque"),
    (["size", *LIFT, "--vary", "link_length=3:4:2", "--workers", "0"], "--workers"),
    (["size", *LIFT, "--vary", "link_length=3:4:2", "--workers", "100000"], "--workers"),
    (["sweep", *LIFT, "--samples", "3", "--vary", "link_length=3:4", "--seed", "-1"], "--seed"),
    (["tune", *LIFT, "--span", "1"], "--span"),
    (["tune", *LIFT, "--max-overshoot", "-5"], "--max-overshoot"),
    (["size", *LIFT, "--vary", "link_length=3:4:2", "--scheduler", "nonsense"],
     "not a scheduler address"),
    (["linearize", *LIFT, "--input", "x"], "--input"),
    (["linearize", "msd.yaml", "--heights", "4:6:3"], "--heights"),
    (["diagram", *LIFT, "--component", "nope"], "nope"),
    (["sweep", *LIFT, "--grid", "link_length=3:4:2", "--seed", "3"], "--seed"),
    (["simulate", "msd.yaml", "--no-animation"], "--no-animation"),
    (["linearize", "msd.yaml", "--no-step"], "--no-step"),
    # damaged netlists: the culprit named
    *[(["simulate", name, "--out", "out"], culprit) for name, culprit in [
        ("kg-stiffness.yaml", "N/m (translational)"), ("kg-parameter.yaml", "parameter 'k'"),
        ("negative-inertia.yaml", "element 'mass', inertia"),
        ("zero-mass.yaml", "inertia = m"), ("nan.yaml", "parameters.c"),
        ("inf.yaml", "simulate.t_end"), ("library-typo.yaml", "did you mean 'mass'"),
        ("library-missing.yaml", "needs 'mass'"), ("library-bad-value.yaml", "'body'"),
        ("alias-flood.yaml", "aliases"), ("deep.yaml", "nested"),
        ("binary.yaml", "UTF-8"), ("nul.yaml", "NUL"), ("duplicate.yaml", "duplicate key")]],
]


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A fresh working folder with the case's input files, made the current one."""
    for name, text in {"msd.yaml": MSD, **NAUGHTY_NETLISTS}.items():
        (tmp_path / name).write_bytes(text.encode("utf-8", "surrogateescape"))
    (tmp_path / "afile").write_text("not a folder\n")
    (tmp_path / "out" / "picture.svg").mkdir(parents=True)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def written_outside_out(folder: Path) -> list[str]:
    given = {"msd.yaml", "afile", "out", *NAUGHTY_NETLISTS}
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*")
                  if p.relative_to(folder).parts[0] not in given)


@pytest.mark.parametrize("arguments, culprit", CASES, ids=lambda v: " ".join(v)[:70]
                         if isinstance(v, list) else None)
def test_a_hostile_command_is_one_line_and_exit_2(arguments, culprit, workdir, capsys):
    code = main(arguments)
    err = capsys.readouterr().err.strip()
    assert code == 2, err
    assert len(err.splitlines()) == 1 and err.startswith("bondlift: error: "), err
    assert culprit in err, err
    assert written_outside_out(workdir) == []


def test_a_model_named_like_a_path_writes_below_the_default_folder_only(workdir, capsys):
    assert main(["simulate", "escape.yaml", "--quiet"]) == 0
    assert written_outside_out(workdir) == ["bondlift-out", "bondlift-out/_.._escaped",
                                            "bondlift-out/_.._escaped/summary.json",
                                            "bondlift-out/_.._escaped/timeseries.csv"]
    assert not (workdir.parent / "escaped").exists()


def test_an_internal_error_is_one_line_and_exit_1(workdir, capsys, monkeypatch):
    from bondlift.cli import graph_commands

    def broken(path):
        raise ZeroDivisionError("division by zero")

    monkeypatch.setattr(graph_commands, "read", broken)
    monkeypatch.delenv("BONDLIFT_DEBUG", raising=False)
    assert main(["simulate", "msd.yaml"]) == 1
    err = capsys.readouterr().err.strip()
    assert err == ("bondlift: internal error: ZeroDivisionError: division by zero (re-run "
                   "with BONDLIFT_DEBUG=1 for the traceback, and please report it)")
    monkeypatch.setenv("BONDLIFT_DEBUG", "1")
    with pytest.raises(ZeroDivisionError):
        main(["simulate", "msd.yaml"])


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes into read-only folders")
def test_a_read_only_output_folder_is_one_line(workdir, capsys):
    locked = workdir / "out" / "locked"
    locked.mkdir()
    locked.chmod(0o555)
    try:
        assert main(["simulate", "msd.yaml", "--out", str(locked / "run")]) == 2
    finally:
        locked.chmod(0o755)
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "locked" in err


MEMORY = 2 * 2**30  # bytes of address space for the bounded cases


def _bounded() -> None:
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))


@pytest.mark.parametrize("arguments, culprit", [
    (["size", *LIFT, "--vary", "link_length=3:4:100000000", "--out", "out"], "designs"),
    (["simulate", "msd.yaml", "--t-end", "1e9", "--dt-out", "1e-3", "--out", "out"],
     "1e+12 output points"),
    (["simulate", "alias-flood.yaml", "--out", "out"], "aliases"),
])
def test_a_hostile_command_is_refused_in_bounded_memory_and_time(arguments, culprit, workdir):
    finished = subprocess.run([sys.executable, "-m", "bondlift", *arguments],
                              capture_output=True, text=True, timeout=120,
                              preexec_fn=_bounded, cwd=workdir)
    err = finished.stderr.strip()
    assert finished.returncode == 2 and len(err.splitlines()) == 1 and culprit in err, err
    assert written_outside_out(workdir) == []
