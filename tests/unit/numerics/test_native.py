"""Native code (CasADi JIT through the machine's C compiler), :mod:`bondlift.numerics.native`.

References: the same model in CasADi's virtual machine, and the closed-form step
response of a mass-spring-damper. Native code runs the virtual machine's expressions, so
the lift must give identical numbers; tolerances are stated per test. Skipped where no C
compiler is found.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from bondlift import BondGraph, compile_system, derive_equations, simulate
from bondlift.numerics import native, native_cvodes
from bondlift.scissor.presets import load_preset
from bondlift.scissor.simulation import prepare, run

needs_compiler = pytest.mark.skipif(native.compiler() is None, reason="no C compiler")


def msd() -> BondGraph:
    graph = BondGraph("msd")
    graph.add("force", "Se", effort="10*step(0.5)")
    graph.add("j", "1")
    graph.add("mass", "I", inertia=2.0)
    graph.add("spring", "C", stiffness=50.0)
    graph.add("damper", "R", resistance=1.5)
    graph.connect("force", "j")
    for element in ("mass", "spring", "damper"):
        graph.connect("j", element)
    return graph


@needs_compiler
def test_native_mass_spring_damper_matches_the_closed_form_and_the_virtual_machine():
    system = derive_equations(msd())
    compiled = compile_system(system, jit=True)
    assert compiled.native is not None
    interpreted = compile_system(system)
    assert interpreted.native is None
    fast = simulate(compiled, 5.0, 0.01, rtol=1e-10, atol=1e-12)
    slow = simulate(interpreted, 5.0, 0.01, rtol=1e-10, atol=1e-12)
    # x = F0/k (1 - e^{-zeta wn t'} (cos wd t' + zeta/sqrt(1 - zeta^2) sin wd t'))
    wn, zeta = np.sqrt(50.0 / 2.0), 1.5 / (2.0 * np.sqrt(100.0))
    wd, after = wn * np.sqrt(1 - zeta**2), np.clip(fast.time - 0.5, 0.0, None)
    expected = 0.2 * (1 - np.exp(-zeta * wn * after) * (
        np.cos(wd * after) + zeta / np.sqrt(1 - zeta**2) * np.sin(wd * after)))
    assert np.abs(fast["spring.q"] - expected).max() < 1e-8
    assert np.abs(fast["spring.q"] - slow["spring.q"]).max() < 1e-10
    # outputs evaluated natively agree with the virtual machine's
    assert np.allclose(fast.select(["damper.power"])["damper.power"],
                       slow.select(["damper.power"])["damper.power"], rtol=1e-9, atol=1e-12)


@needs_compiler
def test_native_jacobian_covers_the_states_and_flags_the_rest():
    model = compile_system(derive_equations(msd()), jit=True)
    jacobian = model.native.jacobian()
    x = np.array([0.3, 0.01])
    blocks = jacobian(x, model.defaults, 1.0, model.native(x, model.defaults, 1.0))
    expected = np.array(model.jacobian(1.0, x, model.defaults))
    assert np.allclose(np.array(blocks[0]), expected)
    # sensitivities are not supported natively: those blocks are NaN, never silent zeros
    assert np.isnan(np.array(blocks[1])).all() and np.isnan(np.array(blocks[2])).all()


def test_without_a_compiler_the_virtual_machine_is_used(monkeypatch):
    monkeypatch.setattr(native, "compiler", lambda: None)
    from bondlift.numerics import compiled

    monkeypatch.setattr(compiled, "compiler", lambda: None)
    model = compile_system(derive_equations(msd()), jit=True)
    assert model.native is None
    assert simulate(model, 1.0, 0.1).status == "complete"


def test_the_environment_turns_native_code_off(monkeypatch):
    monkeypatch.setenv(native.ENVIRONMENT, "0")
    assert native.wanted(True) is False
    monkeypatch.setenv(native.ENVIRONMENT, "1")
    assert native.wanted(False) is (native.compiler() is not None)
    monkeypatch.delenv(native.ENVIRONMENT)
    assert native.wanted(False) is False


@needs_compiler
def test_native_exact_lift_gives_the_numbers_of_the_virtual_machine(monkeypatch):
    # the same SX expressions compiled or interpreted: through CasADi's integrator bit for
    # bit, pin forces included
    spec = load_preset("paper-2stage")
    spec = replace(spec, scenario=replace(spec.scenario, formulation="exact", duration=10.0))
    fast, slow = prepare(spec, jit=True), prepare(spec, jit=False)
    assert fast.model.native is not None and slow.model.native is None
    assert fast.model.state_names == slow.model.state_names
    monkeypatch.setenv(native_cvodes.ENVIRONMENT, "0")
    fast.model.__dict__.pop("grid_solver", None)
    a, b = run(fast), run(slow)
    assert fast.model.grid_solver is None
    assert [c for c in a.series if c.startswith("pin_force")]
    for column in a.series:
        assert np.array_equal(a.series[column], b.series[column]), column
    assert a.summary["solver"]["steps"] == b.summary["solver"]["steps"]
    # CVODES driven directly (the default where it can be built): its Newton iterations
    # solve exactly and it runs up to order 5 with stability limit detection, so it
    # differs at the tolerance's order, in fewer steps
    monkeypatch.delenv(native_cvodes.ENVIRONMENT)
    fast.model.__dict__.pop("grid_solver", None)
    if fast.model.grid_solver is not None:
        direct = run(fast)
        assert np.abs(direct.series["platform_height"] - b.series["platform_height"]).max() \
            < 2e-6
        assert direct.summary["solver"]["steps"] < b.summary["solver"]["steps"]


@needs_compiler
def test_an_unusable_cache_folder_falls_back_to_the_virtual_machine(monkeypatch, tmp_path):
    blocked = tmp_path / "a-file"
    blocked.write_text("not a folder")
    monkeypatch.setenv(native.CACHE_ENVIRONMENT, str(blocked / "native"))
    model = compile_system(derive_equations(msd()), jit=True)
    assert model.native is None
    assert simulate(model, 1.0, 0.5).status == "complete"


@needs_compiler
def test_compiled_libraries_are_cached_and_reused(monkeypatch, tmp_path):
    monkeypatch.setenv(native.CACHE_ENVIRONMENT, str(tmp_path))
    first = compile_system(derive_equations(msd()), jit=True)
    libraries = sorted(p.name for p in tmp_path.iterdir())
    assert first.native is not None and libraries
    assert not [n for n in libraries if n.endswith(".part")]  # written whole, renamed
    second = compile_system(derive_equations(msd()), jit=True)
    assert sorted(p.name for p in tmp_path.iterdir()) == libraries  # nothing recompiled
    x = np.array([0.2, 0.1])
    assert np.array_equal(np.array(first.native(x, first.defaults, 0.0)),
                          np.array(second.native(x, second.defaults, 0.0)))
