"""The command line end to end on netlists: outputs, printouts, every bad-input class."""

import csv
import json
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

from bondlift.cli import main

EXAMPLE = resources.files("bondlift.examples") / "msd.yaml"

GOOD = """\
bondgraph: msd
parameters: {m: 2.0, k: "50 N/m", c: 1.5}
elements:
  force:  {type: Se, effort: "10*step(0.5)"}
  j:      {type: "1"}
  mass:   {type: I, inertia: m}
  spring: {type: C, stiffness: k}
  damper: {type: R, resistance: c}
bonds: [[force, j], [j, mass], [j, spring], [j, damper]]
signals: {}
integrators: {}
initial: {mass: 0.0, spring: 0.0}
outputs: [mass.f, spring.e, spring.q]
simulate: {t_end: 5.0, dt_out: 0.01}
"""


def run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "bondlift", *args], capture_output=True,
                          text=True, timeout=120)


def test_simulate_writes_timeseries_and_summary(tmp_path):
    model = tmp_path / "msd.yaml"
    model.write_text(GOOD)
    out = tmp_path / "out"
    assert main(["simulate", str(model), "--out", str(out), "--quiet"]) == 0
    with open(out / "timeseries.csv") as handle:
        rows = list(csv.reader(handle))
    assert rows[0] == ["time", "mass.f", "spring.e", "spring.q"]
    assert len(rows) == 502 and float(rows[-1][0]) == pytest.approx(5.0)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "complete"
    assert summary["statistics"]["solver"] == "cvodes"
    assert summary["statistics"]["wall_time"] > 0
    assert set(summary["final"]) == {"mass.f", "spring.e", "spring.q"}
    assert not list(out.glob("*.part"))


def test_command_line_overrides(tmp_path):
    model = tmp_path / "msd.yaml"
    model.write_text(GOOD)
    out = tmp_path / "o"
    code = main(["simulate", str(model), "--t-end", "1", "--dt-out", "0.1", "--method",
                 "Radau", "--out", str(out), "--quiet", "--plot"])
    assert code == 0
    lines = (out / "timeseries.csv").read_text().splitlines()
    assert len(lines) == 12
    assert (out / "timeseries.png").stat().st_size > 1000
    assert (out / "timeseries.svg").exists()


def test_causality_and_equations_printouts(tmp_path, capsys):
    model = tmp_path / "msd.yaml"
    model.write_text(GOOD)
    assert main(["causality", str(model)]) == 0
    text = capsys.readouterr().out
    assert "mass (I): integral" in text and "damper: resistance" in text
    assert main(["equations", str(model)]) == 0
    text = capsys.readouterr().out
    assert "d(mass.p)/dt = " in text and "d(spring.q)/dt = mass.p/m" in text
    assert main(["equations", str(model), "--latex"]) == 0
    assert "\\begin{align}" in capsys.readouterr().out


def test_packaged_netlist_example_simulates(tmp_path):
    out = tmp_path / "msd"
    assert main(["simulate", str(EXAMPLE), "--out", str(out), "--quiet", "--plot"]) == 0
    assert (out / "timeseries.csv").exists() and (out / "timeseries.png").exists()


BAD_CASES = {
    "unknown element type": (GOOD.replace("type: I,", "type: Q,"), "element 'mass'"),
    "unknown attribute": (GOOD.replace("inertia: m", "mass: m"), "element 'mass'"),
    "bond to a missing element": (GOOD.replace("[j, damper]]", "[j, dampr]]"), "'dampr'"),
    "missing parameter": (GOOD.replace("c: 1.5", "cc: 1.5"), "unknown name 'c'"),
    "TF with wrong bonds": (GOOD.replace("damper: {type: R, resistance: c}",
                                         "damper: {type: TF, modulus: c}"), "element 'damper'"),
    "malformed expression": (GOOD.replace("10*step(0.5)", "10*step(0.5"), "element 'force'"),
    "unsafe expression": (GOOD.replace("10*step(0.5)", "__import__('os').system('x')"),
                          "element 'force'"),
    "unit mismatch": (GOOD.replace('"50 N/m"', '"50 N/m + 2 kg"'), "parameter 'k'"),
    "causal conflict": (GOOD.replace("spring: {type: C, stiffness: k}",
                                     "spring: {type: Sf, flow: 1}").replace(
        "force:  {type: Se, effort: \"10*step(0.5)\"}", "force: {type: Sf, flow: 2}").replace(
        "initial: {mass: 0.0, spring: 0.0}", "initial: {mass: 0.0}").replace(
        "spring.e, spring.q", "spring.e"), "causal conflict: Sf 'spring'"),
    "unknown output": (GOOD.replace("spring.q]", "sprng.q]"), "sprng.q"),
    "unknown top-level key": (GOOD.replace("signals: {}", "signal: {}"), "did you mean"),
    "not yaml": ("bondgraph: [", "not valid YAML"),
    "unknown solver": (GOOD.replace("dt_out: 0.01}", "dt_out: 0.01, method: euler}"),
                       "simulate.method"),
}


@pytest.mark.parametrize("case", sorted(BAD_CASES))
def test_bad_input_is_one_line_exit_2_and_no_output(tmp_path, case):
    text, fragment = BAD_CASES[case]
    model = tmp_path / "bad.yaml"
    model.write_text(text)
    out = tmp_path / "out"
    completed = run("simulate", str(model), "--out", str(out), "--quiet")
    assert completed.returncode == 2, completed.stderr
    lines = completed.stderr.strip().splitlines()
    assert len(lines) == 1, completed.stderr
    assert "Traceback" not in completed.stderr
    assert str(model) in lines[0] and fragment in lines[0]
    assert not (out / "timeseries.csv").exists()


def test_missing_file_and_bad_arguments_are_one_line():
    completed = run("simulate", "no-such-file.yaml")
    assert completed.returncode == 2 and len(completed.stderr.strip().splitlines()) == 1
    completed = run("simulate", str(Path(str(EXAMPLE))), "--t-end", "soon")
    assert completed.returncode == 2 and len(completed.stderr.strip().splitlines()) == 1


def test_solver_failure_keeps_a_partial_file_and_exits_nonzero(tmp_path):
    # a finite-time blow-up: x' = x^2 from x(0) = 1 escapes at t = 1
    model = tmp_path / "blowup.yaml"
    model.write_text("""\
bondgraph: blowup
elements: {}
integrators: {x: {rate: "x^2", initial: 1.0}}
outputs: [x]
simulate: {t_end: 2.0, dt_out: 0.01}
""")
    out = tmp_path / "out"
    completed = run("simulate", str(model), "--out", str(out), "--quiet")
    assert completed.returncode == 1
    assert "failed" in completed.stderr and len(completed.stderr.strip().splitlines()) == 1
    assert not (out / "timeseries.csv").exists()
    partial = (out / "timeseries.partial.csv").read_text().splitlines()
    assert len(partial) > 10
    assert json.loads((out / "summary.json").read_text())["partial"] is True
