"""Workload: the passive 2-stage lift sinking under 90 % of its holding force.

The 2-stage lift of the paper's size (L = 4 m, links 45 kg, platform 550 kg,
slider 15 kg) starts at rest at H = 5 m; the slider force is held at 90 % of
the static holding force, and 0.5 s are simulated with output every 0.01 s
(:mod:`benchmarks.peers.lift_reference`).  The error of every tool is
``max |H(t) - H_ref(t)|`` (m) against the exact rigid-lift trajectory, an
energy quadrature in 30-digit arithmetic (not an ODE solution).

Tools, bondlift first (the ratio base):

* bondlift's parasitic model (compliant pins, k = 1e8 N/m) from
  :func:`bondlift.scissor.model.build_lift`, started from the static
  equilibrium of its pin gaps, CVODES at two tolerances.  Its error is
  dominated by the pin compliance (about F/k), not by the solver.
* bondlift's exact model (ideal pins; coordinate partitioning leaves 2 states, the lift
  angle and one momentum), CVODES Adams at the common tolerance, BDF at the loosest
  tolerance that meets the 1e-5 m bound, and Adams at a tight tolerance, each in
  CasADi's virtual machine and with native code (the right-hand side compiled to C, the
  default of ``bondlift simulate`` where a compiler is found);
* the hand-written reduced 1-DOF equation with scipy RK45, at the usual
  tolerance and at the loosest tolerance that is as accurate as bondlift;
* MuJoCo (tree + ``connect`` loop closures), the default-ish setting and an
  accurate one;
* Kane's method in ``sympy.physics.mechanics`` with ``lambdify`` and RK45.

``compile_s`` is the set-up time before the first run: bond-graph build,
derivation, compilation and equilibrium for bondlift; MJCF build and model
compilation for MuJoCo; derivation and code generation for Kane; closure
creation for scipy.  Each tool's first run is checked against the reference
(raising if it is off) before it is timed.

Work-precision (issue 18): bondlift exact with native code (CVODES Adams and BDF) and
the scipy peer (RK45 and DOP853) each run at several tolerances; error against wall time
is drawn into ``benchmarks/passive_lift_work_precision.png`` and, at every error level
both reach, the ratio of their times (each tool's curve interpolated in log-log) is a
row ``work-precision ratio at error E``: bondlift's time over the faster scipy method's.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from benchmarks.peers import lift_mujoco, lift_pydy, lift_scipy
from benchmarks.peers import lift_reference as lift
from benchmarks.timing import Measurement, median_time
from bondlift import compile_system, derive_equations, simulate
from bondlift.numerics.equilibrium import equilibrium
from bondlift.scissor.geometry import angle_at_height, static_slider_force
from bondlift.scissor.model import LiftDesign, build_lift

WORKLOAD = "passive_lift"
REFERENCE = "energy quadrature, mpmath 30 digits (benchmarks.peers.lift_reference)"
TIGHT_RTOL, TIGHT_ATOL = 1e-9, 1e-11
MUJOCO_TIMESTEPS = (2e-3, 1e-3, 5e-4)

Run = Callable[[], tuple[np.ndarray, np.ndarray]]


def _checked(label: str, height: np.ndarray, bound: float) -> float:
    """Error of ``height`` against the reference; raise if above ``bound`` (m)."""
    error = lift.max_error(height)
    if not error <= bound:
        raise RuntimeError(f"{label}: max |H - H_ref| = {error:.2e} m exceeds {bound:.0e} m")
    return error


def _design_and_holding_force() -> tuple[LiftDesign, float]:
    """The reference lift and the slider force that holds it at rest at H0 (N)."""
    design = LiftDesign(
        lift.STAGES, lift.L, lift.LINK_MASS, lift.PLATFORM_MASS, lift.SLIDER_MASS, gravity=lift.G
    )
    theta = angle_at_height(lift.H0, design.stages, design.length)
    return design, static_slider_force(theta, design.stages, design.platform_weight,
                                       design.links_weight)


def _bondlift_exact(jit: bool = False):
    """Build, derive and compile the exact lift (ideal pins); it starts at rest."""
    design, holding = _design_and_holding_force()
    graph = build_lift(design, lift.H0, slider_force=lift.FORCE_FRACTION * holding,
                       formulation="exact")
    model = compile_system(derive_equations(graph), jit=jit)
    return model, model.initial_state()


def exact_tools(repeats: int, jit: bool = False) -> list[Measurement]:
    """bondlift's exact lift (ideal pins, partitioned: 2 states), two solvers."""
    started = time.perf_counter()
    model, initial = _bondlift_exact(jit)
    compile_s = time.perf_counter() - started
    code = "native" if model.native is not None else "virtual machine"
    grid = lift.output_grid()
    measurements = []
    # BDF at the common rtol misses the 1e-5 m bound (1.2e-5 m on the 2-state partitioned
    # model): it runs at 3e-7, the loosest tolerance that meets it
    for method, rtol, atol in (("adams", lift.RTOL, lift.ATOL), ("cvodes", 3e-7, 3e-9),
                               ("adams", TIGHT_RTOL, TIGHT_ATOL)):

        def run(method=method, rtol=rtol, atol=atol):
            return simulate(model, lift.T_END, t_eval=grid, initial=initial, rtol=rtol,
                            atol=atol, method=method)

        label = (f"bondlift exact ({code}, CVODES {'Adams' if method == 'adams' else 'BDF'} "
                 f"{rtol:.0e})")
        _checked(label, run()["platform_height"], 1e-5)
        # runs of a fraction of a millisecond: as many as the work-precision rows take
        wall, result = median_time(run, max(repeats, WORK_PRECISION_REPEATS))
        error = _checked(label, result["platform_height"], 1e-5)
        measurements.append(Measurement(WORKLOAD, label, wall, compile_s, error,
                                        {"states": len(model.state_names), "code": code,
                                         "reference": REFERENCE}))
    return measurements


WORK_PRECISION_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
WORK_PRECISION_REPEATS = 25
PLOT = Path(__file__).resolve().parent / f"{WORKLOAD}_work_precision.png"


def work_precision(repeats: int) -> tuple[dict[str, list[tuple[float, float]]], dict]:
    """(error m, wall s) of each tool at every rtol of :data:`WORK_PRECISION_RTOLS`.

    atol = rtol / 100 (the angle and momentum are of order 1). Runs alternate tool by
    tool at each tolerance, so a change in the machine's load shows in all alike.
    """
    model, initial = _bondlift_exact(jit=True)
    grid = lift.output_grid()
    runners: dict[str, Callable[[float], Run]] = {}
    for method, name in (("adams", "Adams"), ("cvodes", "BDF")):
        code = "native" if model.native is not None else "virtual machine"

        def bondlift_run(rtol, method=method):
            def once():
                result = simulate(model, lift.T_END, t_eval=grid, initial=initial, rtol=rtol,
                                  atol=rtol / 100, method=method)
                return result.time, result["platform_height"]
            return once

        runners[f"bondlift exact ({code}, CVODES {name})"] = bondlift_run
    for method in ("RK45", "DOP853"):
        runners[f"scipy {method} reduced 1-DOF"] = \
            lambda rtol, method=method: lift_scipy.build_scipy(rtol, rtol / 100, method)
    points: dict[str, list[tuple[float, float]]] = {label: [] for label in runners}
    for rtol in WORK_PRECISION_RTOLS:
        for label, make in runners.items():
            run = make(rtol)
            run()  # warm
            # runs of a millisecond: enough of them that the median is not a load spike
            wall, (_, height) = median_time(run, max(repeats, WORK_PRECISION_REPEATS))
            points[label].append((lift.max_error(height), wall))
    return points, {"rtols": WORK_PRECISION_RTOLS, "atol": "rtol / 100"}


def _time_at_error(curve: list[tuple[float, float]], error: float) -> float | None:
    """Wall time of a tool at ``error`` (m), interpolated in log-log; None outside it."""
    ordered = sorted(curve)
    errors = np.log([e for e, _ in ordered])
    if not ordered[0][0] <= error <= ordered[-1][0]:
        return None
    return float(np.exp(np.interp(np.log(error), errors, np.log([w for _, w in ordered]))))


def matched_ratios(points: dict[str, list[tuple[float, float]]],
                   levels: tuple[float, ...] = (1e-5, 1e-6, 1e-7, 1e-8)) -> list[dict]:
    """bondlift's time over the faster scipy method's at each error level both reach."""
    rows = []
    for level in levels:
        times = {label: _time_at_error(curve, level) for label, curve in points.items()}
        ours = {k: v for k, v in times.items() if k.startswith("bondlift") and v is not None}
        peers = {k: v for k, v in times.items() if k.startswith("scipy") and v is not None}
        if ours and peers:
            best_ours, best_peer = min(ours, key=ours.__getitem__), min(peers,
                                                                        key=peers.__getitem__)
            rows.append({"error": level, "bondlift": best_ours, "bondlift_s": ours[best_ours],
                         "peer": best_peer, "peer_s": peers[best_peer],
                         "ratio": ours[best_ours] / peers[best_peer]})
    return rows


def plot_work_precision(points: dict[str, list[tuple[float, float]]], path: Path) -> Path:
    """Error against wall time of every tool, log-log, into ``path`` (PNG)."""
    from bondlift.reporting.plots import new_figure

    figure = new_figure(6.4, 4.4)
    axis = figure.subplots()
    for label, curve in points.items():
        errors, walls = zip(*curve, strict=True)
        axis.loglog(np.array(walls) * 1e3, errors, "o-" if "bondlift" in label else "s--",
                    label=label, lw=1.2, ms=4)
    from matplotlib.ticker import FuncFormatter

    def plain(value: float, _position: int, marks: tuple[int, ...] = (1,)) -> str:
        leading = round(value / 10 ** np.floor(np.log10(value)))
        return f"{value:g}" if leading in marks else ""

    # plain milliseconds (0.2, 0.3, 0.5, 1), not overlapping powers of ten
    axis.xaxis.set_major_formatter(FuncFormatter(plain))
    axis.xaxis.set_minor_formatter(FuncFormatter(lambda v, p: plain(v, p, (2, 3, 5))))
    axis.set_xlabel("wall time per run (ms, median)")
    axis.set_ylabel("max |H - H_ref| (m)")
    axis.set_title("Passive 2-stage lift, 0.5 s fall: work against precision")
    axis.grid(True, which="both", alpha=0.3)
    axis.legend(fontsize="small")
    figure.tight_layout()
    figure.savefig(path, dpi=120)
    return path


def work_precision_rows(repeats: int) -> list[Measurement]:
    """The work-precision sweep as rows: every point, then the ratios at matched error."""
    points, settings = work_precision(repeats)
    plot = plot_work_precision(points, PLOT)
    rows = [Measurement(WORKLOAD, f"work-precision {label} (rtol {rtol:.0e})", wall, 0.0,
                        error, {"rtol": rtol, **settings, "plot": plot.name,
                                "reference": REFERENCE})
            for label, curve in points.items()
            for rtol, (error, wall) in zip(WORK_PRECISION_RTOLS, curve, strict=True)]
    for ratio in matched_ratios(points):
        rows.append(Measurement(WORKLOAD, f"work-precision ratio at error {ratio['error']:.0e}",
                                ratio["bondlift_s"], 0.0, ratio["error"],
                                {**ratio, "note": "bondlift time / scipy time at the same "
                                 "error, each curve interpolated in log-log"}))
    return rows


def _bondlift_model():
    """Build, derive and compile the parasitic lift; equilibrium start state."""
    design, holding = _design_and_holding_force()
    graph = build_lift(
        design, lift.H0, slider_force=f"F_hold*(1 - {1 - lift.FORCE_FRACTION!r}*step(0))"
    )
    graph.parameter("F_hold", holding)
    model = compile_system(derive_equations(graph))
    gaps = [s for s in model.state_names if s.endswith(".q")]
    momenta = [s for s in model.state_names if s.endswith(".p")]
    initial = equilibrium(model, model.initial_state(), gaps, momenta, t=-1.0)
    return model, initial


def bondlift_tools(repeats: int) -> list[Measurement]:
    """bondlift's parasitic lift at the default and at a tight tolerance."""
    started = time.perf_counter()
    model, initial = _bondlift_model()
    compile_s = time.perf_counter() - started
    grid = lift.output_grid()
    measurements = []
    for rtol, atol in ((lift.RTOL, lift.ATOL), (TIGHT_RTOL, TIGHT_ATOL)):

        def run(rtol=rtol, atol=atol):
            return simulate(model, lift.T_END, t_eval=grid, initial=initial, rtol=rtol, atol=atol)

        label = f"bondlift parasitic (CVODES {rtol:.0e})"
        _checked(label, run()["platform_height"], 5e-5)
        wall, result = median_time(run, repeats)
        error = _checked(label, result["platform_height"], 5e-5)
        measurements.append(
            Measurement(
                WORKLOAD,
                label,
                wall,
                compile_s,
                error,
                {
                    "rtol": rtol,
                    "atol": atol,
                    "states": len(model.state_names),
                    "reference": REFERENCE,
                },
            )
        )
    return measurements


def peer_tool(
    label: str, build: Callable[[], Run], repeats: int, bound: float, **extra
) -> Measurement:
    """Build a peer (compile time), check its first run, then time it."""
    started = time.perf_counter()
    run = build()
    compile_s = time.perf_counter() - started
    _checked(label, run()[1], bound)
    wall, (_, height) = median_time(run, repeats)
    error = _checked(label, height, bound)
    return Measurement(WORKLOAD, label, wall, compile_s, error, {**extra, "reference": REFERENCE})


def mujoco_tool(
    label: str, integrator: str, constraints: str, timestep: float, repeats: int, bound: float
) -> Measurement:
    """A MuJoCo setting, timed at ``timestep``; errors at all ``MUJOCO_TIMESTEPS``."""
    sweep = {
        f"error_dt_{dt:g}": lift.max_error(
            lift_mujoco.build_mujoco(dt, integrator, constraints)()[1]
        )
        for dt in MUJOCO_TIMESTEPS
    }
    return peer_tool(
        label,
        lambda: lift_mujoco.build_mujoco(timestep, integrator, constraints),
        repeats,
        bound,
        integrator=integrator,
        constraints=constraints,
        timestep=timestep,
        **sweep,
    )


def measure(repeats: int = 5) -> list[Measurement]:
    """Run every tool on the workload; bondlift first (the ratio base)."""
    lift.reference()  # 30-digit quadrature, cached; keep it out of every timing
    matched = lift_scipy.MATCHED_RTOL, lift_scipy.MATCHED_ATOL
    return [
        *exact_tools(repeats),
        *exact_tools(repeats, jit=True),
        *bondlift_tools(repeats),
        peer_tool(
            f"scipy RK45 reduced 1-DOF (rtol {lift.RTOL:.0e})",
            lambda: lift_scipy.build_scipy(lift.RTOL, lift.ATOL, "RK45"),
            repeats,
            1e-6,
            method="RK45",
            rtol=lift.RTOL,
            atol=lift.ATOL,
        ),
        peer_tool(
            f"scipy RK45 reduced 1-DOF (rtol {matched[0]:.0e})",
            lambda: lift_scipy.build_scipy(*matched, "RK45"),
            repeats,
            2e-5,
            method="RK45",
            rtol=matched[0],
            atol=matched[1],
            note="loosest rtol as accurate as bondlift parasitic",
        ),
        mujoco_tool(
            "MuJoCo implicitfast 1 ms, default eq", "implicitfast", "default", 1e-3, repeats, 2e-3
        ),
        mujoco_tool("MuJoCo RK4 2 ms, stiff eq", "RK4", "stiff", 2e-3, repeats, 1e-6),
        peer_tool(
            f"sympy Kane + lambdify, RK45 ({lift.RTOL:.0e})",
            lambda: lift_pydy.build_pydy(lift.RTOL, lift.ATOL, "RK45"),
            repeats,
            1e-6,
            method="RK45",
            rtol=lift.RTOL,
            atol=lift.ATOL,
        ),
        *work_precision_rows(repeats),
    ]
