"""The command line starts without the heavy libraries (issue 18).

``bondlift --help`` and ``bondlift presets`` must answer at once: they may not import
sympy, casadi, pint, matplotlib or dask, which take over a second together. Each check
runs in a fresh interpreter (this test process has imported everything already) and
reads ``sys.modules`` there; how long anything takes is measured in
``benchmarks/cli_startup.py``, never here.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest

HEAVY = ("sympy", "casadi", "pint", "matplotlib", "dask", "scipy")


def imported_after(code: str) -> dict:
    """Run ``code`` in a new interpreter; the heavy modules it left in ``sys.modules``."""
    script = textwrap.dedent("""
        import contextlib, io, json, sys
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed), contextlib.redirect_stderr(printed):
            try:
        {code}
            except SystemExit as exit:
                code = exit.code
            else:
                code = 0
        heavy = sorted({{name.partition(".")[0] for name in sys.modules}} & set({heavy!r}))
        print(json.dumps({{"heavy": heavy, "exit": code, "printed": printed.getvalue()}}))
    """).format(code=textwrap.indent(textwrap.dedent(code), " " * 16), heavy=HEAVY)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=120, check=False)
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.splitlines()[-1])


@pytest.mark.parametrize("argv", [["--help"], ["--version"], ["presets"], []])
def test_help_version_and_presets_load_no_heavy_library(argv):
    outcome = imported_after(f"import bondlift.cli\nbondlift.cli.main({argv!r})")
    assert outcome["heavy"] == [], outcome["heavy"]
    assert outcome["exit"] in (0, 2)  # no command: help on stderr and exit 2
    assert outcome["printed"].strip()


def test_presets_lists_every_preset_with_its_stages_and_link_length():
    outcome = imported_after("import bondlift.cli\nbondlift.cli.main(['presets'])")
    lines = {line.split()[0]: line for line in outcome["printed"].splitlines()}
    assert "2 stage(s), L = 4 m: The paper's 2-stage experiment" in lines["paper-2stage"]
    assert "3 stage(s), L = 2.4 m:" in lines["simscape-3stage"]  # '2.40 m' in the file
    assert "1 stage(s), L = 1.2 m:" in lines["en1570-table"]


def test_import_bondlift_is_light_and_its_names_load_on_first_use():
    outcome = imported_after("""
        import bondlift
        assert bondlift.__version__
        light = sorted({name.partition(".")[0] for name in sys.modules} & {"sympy", "pint"})
        assert light == [], light
        from bondlift import BondGraph, simulate
        assert BondGraph.__module__ == "bondlift.core.graph"
        assert simulate.__module__ == "bondlift.numerics.simulate"
        assert set(bondlift.__all__) <= set(dir(bondlift))
        try:
            bondlift.no_such_name
        except AttributeError as error:
            print(error)
    """)
    assert outcome["exit"] == 0
    assert "no attribute 'no_such_name'" in outcome["printed"]


def test_every_public_name_of_the_package_resolves():
    import bondlift

    for name in bondlift.__all__:
        assert getattr(bondlift, name) is not None, name


def test_simulate_draws_its_figures_in_other_processes(tmp_path):
    # the figures and the animation are drawn by forked workers (reporting.figure_workers):
    # the process that simulates and writes the data and the report never loads matplotlib
    out = tmp_path / "out"
    outcome = imported_after(f"""
        import os
        os.environ["BONDLIFT_FIGURE_PROCESSES"] = "2"
        import bondlift.cli
        code = bondlift.cli.main(["simulate", "--preset", "paper-2stage", "--t-end", "1",
                                  "--quiet", "--out", {str(out)!r}])
        assert code == 0, code
    """)
    assert outcome["exit"] == 0
    assert "matplotlib" not in outcome["heavy"], outcome["heavy"]
    written = {path.name for path in out.iterdir()}
    assert {"schematic.png", "bond_graph.png", "paper.png", "animation.gif",
            "report.html"} <= written
