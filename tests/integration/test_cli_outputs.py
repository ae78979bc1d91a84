"""The lift commands write only through the library: the folder holds exactly the files
the library says it wrote, and the command modules write no file themselves."""

import ast
import inspect
from importlib import resources

from lift_cases import motor_lift_text

from bondlift.cli import graph_commands, lift_commands, main
from bondlift.reporting.outputs import FIGURES

LIFT = motor_lift_text("cli-outputs", "2 s")
WRITING_CALLS = {"open", "write_text", "write_bytes", "dump", "savefig", "atomic_write",
                 "unlink", "write_timeseries", "to_csv", "write_summary", "save_figure"}


def test_simulate_writes_exactly_the_library_outputs(tmp_path):
    lift = tmp_path / "lift.yaml"
    lift.write_text(LIFT)
    out = tmp_path / "out"
    out.mkdir()
    (out / "stale.png").write_bytes(b"\x89PNG left over")
    assert main(["simulate", str(lift), "--out", str(out), "--quiet", "--no-animation"]) == 0
    expected = {"timeseries.csv", "summary.json", "columns.json", "report.html",
                "stale.png"}
    # a motor lift: every figure but the hydraulic drive's, as PNG
    expected |= {f"{role}.png" for role in FIGURES if role != "hydraulics"}
    assert {path.name for path in out.iterdir()} == expected
    assert "left over" not in (out / "report.html").read_text()


def test_simulate_svg_writes_every_figure_in_both_formats(tmp_path):
    lift = tmp_path / "lift.yaml"
    lift.write_text(LIFT)
    out = tmp_path / "out"
    assert main(["simulate", str(lift), "--out", str(out), "--quiet", "--svg"]) == 0
    for role in FIGURES.keys() - {"hydraulics"}:
        assert (out / f"{role}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", role
        assert b"<svg" in (out / f"{role}.svg").read_bytes()[:3000], role
    assert (out / "animation.gif").read_bytes()[:6] == b"GIF89a"
    assert not [path for path in out.iterdir() if path.name.startswith(".")]  # no temporaries


def test_svg_on_a_netlist_is_refused_in_one_line(tmp_path, capsys):
    netlist = tmp_path / "msd.yaml"
    netlist.write_text((resources.files("bondlift.examples") / "msd.yaml").read_text())
    assert main(["simulate", str(netlist), "--out", str(tmp_path / "out"), "--svg"]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and "--svg" in error and "lift" in error
    assert not (tmp_path / "out").exists()


def _writing_calls(function) -> set[str]:
    tree = ast.parse(inspect.cleandoc("\n" + inspect.getsource(function)))
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Call):
            target = node.func
            name = target.attr if isinstance(target, ast.Attribute) else \
                getattr(target, "id", "")
            if name in WRITING_CALLS:
                names.add(name)
    return names


def test_simulate_and_demo_commands_write_nothing_themselves():
    for function in (lift_commands.simulate_command, lift_commands.run_and_write,
                     lift_commands.demo_command, lift_commands.write_report,
                     graph_commands.simulate_command):
        assert _writing_calls(function) == set(), function.__name__
    # and none of the old writers are left in the command module
    for name in ("write_run", "_write_partial", "write_lift_report", "demo_lift"):
        assert not hasattr(lift_commands, name), name
