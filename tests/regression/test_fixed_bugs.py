"""One test per fixed bug, named after what went wrong.

Each test states the bug, the version of bondlift it was found in, and the fix.
"""

import pytest
import sympy as sp

from bondlift.core.expressions import TIME, parse_expression
from bondlift.core.printing import to_text


def test_step_whose_argument_is_not_t_minus_a_constant_prints_back_to_itself():
    # found in 0.1.0.dev0: a Heaviside whose argument is not ``t - a`` (``step(t - t0)``
    # read as a constant, ``step(2*t)``) was printed as ``step(t - (t - arg))``, which
    # reads back as Heaviside(t - arg): exported netlists switched at the wrong time.
    for text in ("step(t - (t0 + 1))", "step(2*t)"):  # Heaviside(t0 + 1), Heaviside(-t)
        expression = parse_expression(text, "regression")
        assert isinstance(expression, sp.Heaviside) and expression.args[0] != TIME
        assert parse_expression(to_text(expression), "regression") == expression


def test_parameter_with_units_is_converted_not_called_unknown():
    # found in 0.1.0.dev0 (issue 14): simulate(model, parameters={"k": "80 N/m"}) said
    # "unknown parameter 'k' (did you mean 'k'?)": the failed float() was taken for a
    # failed name lookup. Quantity text is converted to SI; NaN and inf are refused.
    import math

    import pytest

    from bondlift import BondGraph, compile_system, derive_equations
    from bondlift.errors import ModelError

    bg = BondGraph("msd")
    bg.parameter("k", 50.0)
    bg.add("mass", "I", inertia=1.0)
    bg.add("spring", "C", stiffness="k")
    bg.connect("mass", "spring")
    model = compile_system(derive_equations(bg))
    vector = model.parameter_vector({"k": "80 N/m"})
    assert vector[model.parameter_names.index("k")] == 80.0
    with pytest.raises(ModelError, match="'kk': unknown parameter \\(did you mean 'k'"):
        model.parameter_vector({"kk": 1.0})
    for bad in (math.nan, math.inf):
        with pytest.raises(ModelError, match="finite"):
            model.parameter_vector({"k": bad})
    with pytest.raises(ModelError, match="must be a number"):
        model.parameter_vector({"k": [1, 2]})


def test_bad_tolerances_grids_and_unbounded_explicit_runs_are_refused():
    # found in 0.1.0.dev0 (issue 14): rtol -1 reached CVODES (CV_ILL_INPUT traceback); a
    # t_eval with NaN returned "complete" with one point; an explicit method on a stiff
    # model ran without bound; a huge t_end / dt_out ratio tried to allocate the grid.
    import math

    import pytest

    from bondlift import BondGraph, compile_system, derive_equations, simulate
    from bondlift.errors import ModelError, SimulationError

    bg = BondGraph("stiff")
    bg.add("force", "Se", effort=1.0)
    bg.add("j", "1")
    bg.add("mass", "I", inertia=1e-6)
    bg.add("damper", "R", resistance=1e4)  # time constant 1e-10 s
    bg.connect("force", "j")
    bg.connect("j", "mass")
    bg.connect("j", "damper")
    model = compile_system(derive_equations(bg))
    for key, value in (("rtol", -1.0), ("atol", 0.0), ("rtol", math.nan)):
        with pytest.raises(ModelError, match=key):
            simulate(model, 1.0, 0.1, **{key: value})
    with pytest.raises(ModelError, match="finite"):
        simulate(model, 1.0, t_eval=[0.0, math.nan, 1.0])
    with pytest.raises(ModelError, match="output points"):
        simulate(model, 1e9, 1e-3)
    with pytest.raises(SimulationError, match="too stiff for RK45"):
        simulate(model, 1.0, 0.1, method="RK45", max_steps=2000)


@pytest.mark.parametrize("text", [
    "+".join(["x"] * 600),  # was: RecursionError in the recursive translator
])
def test_long_sums_parse_without_recursion(text):
    from bondlift.core.expressions import parse_expression

    assert parse_expression(text, "regression") == 600 * parse_expression("x", "regression")


@pytest.mark.parametrize("text, match", [
    ("10**10**10", "not a finite real number"),  # was: an exact integer power, a hang
    ("2**20000", "not a finite real number"),  # was: int-to-str ValueError
    ("max(" + ",".join(f"x{i}" for i in range(99)) + ")", "limit of 64"),  # was: 8 s
    ("1/0", "division by zero"),  # was: "cannot compile ComplexInfinity in zoo"
    ("(" * 20000 + "1" + ")" * 20000, "limit of 20000"),  # was: RecursionError
    ("9" * 5000, "malformed"),  # was: a ValueError traceback
    ("1\x00", "NUL"),  # was: a two-line message
])
def test_hostile_expressions_are_refused_quickly_with_an_excerpt(text, match):
    from bondlift.core.expressions import parse_expression
    from bondlift.errors import ExpressionError

    with pytest.raises(ExpressionError, match=match) as error:
        parse_expression(text, "element 'force', effort")
    assert "element 'force', effort" in str(error.value)
    assert len(str(error.value)) < 400 and "\n" not in str(error.value)


@pytest.mark.parametrize("text", ["1 m * 9**9**9", "3 m^100", "1e400", "1e308 km"])
def test_hostile_quantity_text_is_refused(text):
    # was: pint evaluated 9**9**9 exactly (a hang); overflowing numbers passed as inf
    from bondlift.errors import UnitError
    from bondlift.units import to_si

    with pytest.raises(UnitError):
        to_si(text, "scissor_lift.link.length", "m")


@pytest.mark.parametrize(("kind", "key", "text"),
                         [("LeadScrew", "lead", "5 mm**9**9"),
                          ("LeadScrew", "lead", "5 mm/turn^999"),
                          ("DisplacementPump", "displacement", "8 cm**3**99**9/rev")])
def test_a_per_turn_quantity_with_a_huge_power_is_refused_quickly(kind, key, text):
    # found by the hostile-input property (session 8): the lead screw's and the pump's
    # per-turn units were parsed by pint before the screening every other quantity
    # passes, and '5 mm**9**9' hung in exact integer powers
    from bondlift.errors import UnitError
    from bondlift.library.registry import component

    with pytest.raises(UnitError, match="at most two digits") as error:
        component(kind, **{key: text})
    assert key in str(error.value) and "\n" not in str(error.value)


def test_a_zero_inertia_is_named_not_a_compiler_error():
    # found in 0.1.0.dev0 (issue 14): "cannot compile ComplexInfinity in zoo" named no
    # element
    from bondlift import BondGraph, compile_system, derive_equations, simulate
    from bondlift.errors import ModelError

    bg = BondGraph("zero")
    bg.add("force", "Se", effort=1.0)
    with pytest.raises(ModelError, match="'mass'.*inertia must be > 0"):  # a constant
        bg.add("mass", "I", inertia=0)
    bg.parameter("zero", 0.0)
    with pytest.raises(ModelError, match="'mass', inertia = zero.*must be > 0"):  # a parameter
        bg.add("mass", "I", inertia="zero")
    # later (0.1.0.dev0, issue 14 again): a parameter set to zero at run time ran to inf
    bg.parameter("m", 2.0)
    bg.add("mass", "I", inertia="m")
    bg.connect("force", "mass")
    model = compile_system(derive_equations(bg))
    with pytest.raises(ModelError, match="'m'"):
        simulate(model, 1.0, 0.1, parameters={"m": 0.0})


def test_simulate_honours_or_refuses_every_option_for_lifts(tmp_path, capsys):
    # found in 0.1.0.dev0 (issue 14): simulate FILE --preset NAME ran the preset and
    # ignored the file; --t-end/--dt-out/--rtol/--atol were silently ignored for lifts;
    # --rtol -1 reached CVODES; anti_windup: true was refused
    import json

    from bondlift.cli import main
    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.spec import lift_to_dict, save_lift

    path = tmp_path / "lift.yaml"
    save_lift(load_preset("paper-2stage"), path)
    assert main(["simulate", str(path), "--preset", "paper-2stage"]) == 2
    assert "not both" in capsys.readouterr().err
    assert main(["simulate", str(path), "--method", "RK45"]) == 2
    assert "--method" in capsys.readouterr().err
    assert main(["simulate", str(path), "--plot"]) == 2  # later: --plot did nothing for lifts
    assert "--plot" in capsys.readouterr().err
    assert main(["simulate", str(path), "--rtol", "-1"]) == 2
    assert "scenario.rtol" in capsys.readouterr().err
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--t-end", "0.5", "--dt-out", "0.05", "--rtol",
                 "1e-8", "--out", str(out), "--quiet", "--no-animation"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    assert summary["solver"]["rtol"] == 1e-8
    lines = (out / "timeseries.csv").read_text().splitlines()
    assert len(lines) == 1 + 11 and lines[-1].startswith("0.5")
    data = lift_to_dict(load_preset("paper-2stage"))
    data["scissor_lift"]["controller"]["anti_windup"] = True
    from bondlift.scissor.spec import lift_from_dict

    assert lift_from_dict(data).controller.anti_windup == "back_calculation"


def _alias_bomb(levels: int = 9) -> str:
    lines = ['a0: &a0 ["x", "x", "x", "x", "x", "x", "x", "x", "x"]']
    for level in range(1, levels + 1):
        lines.append(f"a{level}: &a{level} [" + ", ".join([f"*a{level - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("content, match", [
    (_alias_bomb(12).encode(), "YAML aliases"),  # 9^13 strings if expanded
    (b"scissor_lift:\n  name: a\n  name: b\n", "duplicate key 'name' at line 3"),
    (("x: " + "[" * 20000 + "]" * 20000).encode(), "nested more than"),
    (bytes(range(256)) * 4, "not UTF-8"),
    (b"scissor_lift: {name: a\x00}\n", "NUL"),
])
def test_hostile_yaml_files_are_refused_in_one_line(content, match, tmp_path, capsys):
    # found in 0.1.0.dev0 (issue 14): alias bombs expanded in messages, deep nesting was
    # a RecursionError, binary files a UnicodeDecodeError, duplicate keys kept the last
    from bondlift.cli import main

    path = tmp_path / "hostile.yaml"
    path.write_bytes(content)
    assert main(["simulate", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert match in err and len(err.strip().splitlines()) == 1 and len(err) < 400
    assert not (tmp_path / "out").exists()


def test_a_device_or_folder_is_not_read(tmp_path, capsys):
    from bondlift.cli import main

    for target in ("/dev/zero", str(tmp_path)):
        assert main(["simulate", target]) == 2
        assert "not a regular file" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["../../escape", "/tmp/absolute", "..", "a/b\\\\c"])
def test_a_model_name_never_takes_a_command_outside_its_output_folder(name, tmp_path,
                                                                       monkeypatch):
    # found in 0.1.0.dev0 (issue 14): a lift named ../../x without --out wrote outside
    # the working folder
    from dataclasses import replace

    from bondlift.cli import main
    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.spec import lift_to_dict, save_lift

    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    spec = load_preset("paper-2stage")
    spec = replace(spec, name=name, scenario=replace(spec.scenario, duration=0.2))
    save_lift(spec, work / "lift.yaml")
    assert lift_to_dict(spec)["scissor_lift"]["name"] == name
    assert main(["simulate", "lift.yaml", "--quiet", "--no-animation"]) == 0
    written = [p for p in tmp_path.rglob("*") if p.is_file() and p.name != "lift.yaml"]
    assert written and all(work / "bondlift-out" in p.parents for p in written)


def test_huge_and_deep_hierarchies_are_refused_before_expanding():
    # found in 0.1.0.dev0 (issue 14): components nested 2000 deep were a RecursionError,
    # 40 levels of 2 copies (2^40 elements) hung, stages: 10000 hung
    from bondlift import BondGraph
    from bondlift.errors import ModelError
    from bondlift.scissor.presets import load_preset
    from bondlift.scissor.spec import with_overrides

    leaf = BondGraph("leaf")
    leaf.add("mass", "I", inertia=1.0)
    deep = leaf
    for level in range(60):
        outer = BondGraph(f"level{level}")
        outer.instantiate("inner", deep)
        deep = outer
    with pytest.raises(ModelError, match="nested more than 50"):
        deep.flatten()
    wide = leaf
    for level in range(40):
        outer = BondGraph(f"copies{level}")
        outer.instantiate("a", wide)
        outer.instantiate("b", wide)
        wide = outer
    with pytest.raises(ModelError, match="more than 200000 elements"):
        wide.flatten()
    with pytest.raises(ModelError, match="at most 50"):
        with_overrides(load_preset("paper-2stage"), {"stages": 10000})


def test_fuzzed_inputs_of_session_8_are_refused_in_one_line(tmp_path):
    # found by `make fuzz` (benchmarks/fuzz.py), session 8; each was an internal error
    import numpy as np

    from bondlift.core.graph import BondGraph
    from bondlift.errors import BondliftError, ModelError, SimulationError, UnitError
    from bondlift.numerics.simulate import output_grid
    from bondlift.units import to_si

    # a control character that regular expressions take for whitespace and float() not
    with pytest.raises(UnitError, match="is not a number"):
        to_si("0\x1f", "spring.stiffness", "N/m")
    # 1e9 s at 1e-300 s: the count of output times overflowed to inf
    with pytest.raises(ModelError, match="inf output points"):
        output_grid(1e9, 1e-300)
    # a bond to an unknown element with a name thousands of characters long
    graph = BondGraph("long")
    graph.add("source", "Se", effort=1.0)
    graph.add("j", "1")
    graph.connect("source", "j")
    graph.connect("j", "s2." + "+".join(["x"] * 400))
    from bondlift import derive_equations
    with pytest.raises(BondliftError) as long_name:
        derive_equations(graph)
    assert len(str(long_name.value)) < 600 and "\n" not in str(long_name.value)
    # a failure in the segment after a switching time that is no output time: the last
    # output block is empty (IndexError), now the switch's time is the time reached
    from tests.graph_cases import msd

    from bondlift import compile_system, simulate

    model = compile_system(derive_equations(msd()))
    with pytest.raises(SimulationError, match=r"after t = 0.5 s") as failed:
        simulate(model, 2.0, 2.0, atol=1e-300)
    assert np.array_equal(failed.value.partial.time, [0.0])
