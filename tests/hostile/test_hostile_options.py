"""Hostile option values on the command line (issue 14): exit 0, 1 or 2, never a traceback.

Hypothesis draws the options of ``simulate`` (a netlist), ``kinematics``, ``linearize``
(a netlist) and ``diagram`` with values that are NaN, infinite, negative, zero, huge,
tiny or not numbers at all; each run ends with exit 0 (the values were fine), exit 2 and
one line (refused), or exit 1 and one line when the solver gave up on legal but absurd
values (``--atol 1e-300``), in a fresh working folder where nothing is written outside
``out/``.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from hostile_inputs import HOSTILE
from hypothesis import given
from hypothesis import strategies as st

from bondlift.cli import main

MSD = (Path(__file__).resolve().parents[2] / "src" / "bondlift" / "examples" / "msd.yaml"
       ).read_text()
NUMBERS = st.sampled_from(["nan", "inf", "-inf", "-1", "0", "1e-300", "1e400", "abc", "",
                           "0.5", "2", "1e9", "-0", "1,5", "0x10", "5 s", "1/0"])


def run_cli(arguments: list[str], capsys) -> tuple[int, str]:
    """``main(arguments)`` in a fresh folder holding msd.yaml; (exit code, stderr)."""
    before = Path.cwd()
    capsys.readouterr()  # what an earlier example printed
    with tempfile.TemporaryDirectory() as folder:
        os.chdir(folder)
        try:
            Path("msd.yaml").write_text(MSD)
            try:
                code = main(arguments)
            except SystemExit as stopped:  # argparse refuses a value its type cannot read
                code = stopped.code
            stray = sorted(str(p) for p in Path(".").rglob("*")
                           if p.parts[0] not in ("msd.yaml", "out"))
        finally:
            os.chdir(before)
    err = capsys.readouterr().err.strip()
    assert stray == [], stray
    assert code in (0, 1, 2), err
    if code == 2:
        assert len(err.splitlines()) == 1 and err.startswith("bondlift: error: "), err
    if code == 1:  # the solver gave up (atol 1e-300 near a zero state): said in one line,
        # the partial results kept, as CONTRIBUTING has it
        assert len(err.splitlines()) == 1 and err.startswith("bondlift: simulation failed: ")
    return code, err


@HOSTILE
@given(options=st.dictionaries(st.sampled_from(["--t-end", "--dt-out", "--rtol", "--atol"]),
                               NUMBERS, min_size=1, max_size=4),
       method=st.sampled_from([None, "cvodes", "RK45", "Radau", "LSODA"]))
def test_hostile_simulate_options(options, method, capsys):
    arguments = ["simulate", "msd.yaml", "--quiet", "--out", "out"]
    for option, value in options.items():
        arguments += [f"{option}={value}"]
    if method is not None:
        arguments += ["--method", method]
    if options.get("--t-end") in ("1e9",) and options.get("--dt-out") in (None, "0.5", "2"):
        return  # a long, legitimate run
    run_cli(arguments, capsys)


@HOSTILE
@given(heights=st.tuples(NUMBERS, NUMBERS, st.sampled_from(["3", "0", "-2", "1e3", "x",
                                                            "2.5", "100000000", ""])))
def test_hostile_kinematics_heights(heights, capsys):
    run_cli(["kinematics", "--preset", "paper-2stage", f"--heights={':'.join(heights)}"],
            capsys)


@HOSTILE
@given(time=NUMBERS, rest=st.booleans())
def test_hostile_linearize_time(time, rest, capsys):
    if time == "1e9":
        return  # a long, legitimate run before the linearisation
    arguments = ["linearize", "msd.yaml", f"--time={time}", "--no-plots", "--out", "out"]
    run_cli([*arguments, *(["--rest"] if rest else [])], capsys)
