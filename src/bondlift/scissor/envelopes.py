"""Structural envelopes of a lift run, from its continuous solution.

The pin resultants are monitored between output points like the drive quantities
(:mod:`bondlift.numerics.dense`), so their peaks are those of the motion; the links'
internal loads (:mod:`bondlift.scissor.loads`) are evaluated at the solution's nodes,
which the refinement placed where the pin forces and the drive change fast, and at the
times of the pin peaks.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from bondlift.numerics.compiled import CompiledModel
from bondlift.numerics.dense import DenseSolution, dense_solution, states_at
from bondlift.numerics.evaluation import at_points
from bondlift.numerics.result import Result
from bondlift.scissor.joints import JOINT_AXES, joint_names
from bondlift.scissor.loads import lift_loads
from bondlift.scissor.spec import LiftSpec

PIN_FLOOR = 1.0  # N: pin resultants below this count as zero for the dense tolerance
LOAD_COLUMNS = ("link_angle", "platform_height", "platform_velocity", "platform_acceleration")


def pin_resultants(stages: int, formulation: str) -> dict[str, str]:
    """Monitored quantity name ``pin_force_<joint>`` to the resultant's expression (N).

    Parameters
    ----------
    stages
        n.
    formulation
        ``"exact"`` or ``"parasitic"`` (which joints there are).
    """
    quantities = {}
    for joint in joint_names(stages, formulation):
        axes = JOINT_AXES.get(joint, "xy")
        terms = " + ".join(f"pin_force_{joint}_{axis}^2" for axis in axes)
        quantities[f"pin_force_{joint}"] = f"sqrt({terms})" if len(axes) > 1 \
            else f"abs(pin_force_{joint}_{axes})"
    return quantities


def structural_quantities(spec: LiftSpec) -> tuple[dict[str, str], dict[str, float]]:
    """What :func:`structural_summary` monitors between output points, and their floors.

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    quantities : dict
        ``platform_height`` and the pin resultants (:func:`pin_resultants`): name to
        expression text.
    floors : dict
        Name to the magnitude below which it counts as zero (N; m for the height).
    """
    quantities = {"platform_height": "platform_height",
                  **pin_resultants(spec.stages, spec.scenario.formulation)}
    floors = dict.fromkeys(quantities, PIN_FLOOR) | {"platform_height": 1e-6}
    return quantities, floors


@dataclass(frozen=True, eq=False)
class StructuralLoads:
    """The structural summary of a run and the nodes it was evaluated at.

    Attributes
    ----------
    summary
        JSON-ready, see :func:`structural_summary`.
    time, states
        The nodes (s) of the pin forces' dense solution and the pin peak times, with the
        model's state there: the pin forces are resolved on them.
    series
        Output columns at ``time`` (SI), by name: those the link loads need and the
        ``columns`` asked for, with ``time``.
    """

    summary: dict
    time: np.ndarray
    states: np.ndarray
    series: Mapping[str, np.ndarray]


def structural_summary(result: Result, spec: LiftSpec, *, rtol: float = 1e-4,
                       solver_rtol: float = 1e-6, solver_atol: float = 1e-8,
                       dense: DenseSolution | None = None,
                       columns: Sequence[str] = ()) -> StructuralLoads:
    """Pin-force envelopes and link-load extremes of a run, JSON-ready.

    Parameters
    ----------
    result
        The run (its compiled model, output times, states and parameters).
    spec
        The lift.
    rtol, solver_rtol, solver_atol
        The dense solution's tolerance (relative to each pin's largest resultant) and
        the integrator's, see :func:`~bondlift.numerics.dense.dense_solution`.
    dense
        The run's dense solution if already made: it must monitor
        :func:`structural_quantities` (among others, e.g. the drive's, so that both
        share one refinement); made here (of those only) if ``None``.
    columns
        Further output columns (names of the model's outputs) to evaluate at the nodes,
        returned in ``series`` (e.g. every column of the time series, for plots).

    Returns
    -------
    StructuralLoads
        Its ``summary``: ``pin_forces``, joint to ``{"max_force" (N), "time" (s),
        "platform_height" (m)}``;
        ``links``: link name to its extremes (:class:`~bondlift.scissor.loads.LinkLoads`
        without the distributions) and ``at_max_bending``, its axial force, shear force
        and bending moment (N, N, N m) at every station (m from the centre) at the instant
        of its largest bending moment; ``max_bending_moment``: the largest of all links
        (N m), with ``link``, ``time``, ``platform_height`` and ``position``.
    """
    quantities, floors = structural_quantities(spec)
    model, parameters = result.model, result.parameters
    if dense is None:
        dense = dense_solution(model, result.time, result.states, parameters, quantities,
                               rtol=rtol, floors=floors, solver_rtol=solver_rtol,
                               solver_atol=solver_atol)
    pins = [name for name in quantities if name.startswith("pin_force_")]
    peaks = {name: dense.peak(name) for name in pins}
    peak_times = np.array([e.time for e in peaks.values()])
    heights = dense.at("platform_height", peak_times)
    pin_forces = {}
    for (name, extreme), height in zip(peaks.items(), heights, strict=True):
        pin_forces[name.removeprefix("pin_force_")] = {
            "max_force": extreme.value, "time": extreme.time, "platform_height": float(height)}
    times, states = states_at(model, dense, peak_times, parameters,
                              solver_rtol=solver_rtol, solver_atol=solver_atol)
    series = _series_at(model, times, states, parameters, spec, columns)
    computed = lift_loads(series, spec)
    loads = computed.as_dict(distributions=False)
    for name, link in computed.links.items():
        # the link's loads along it at the instant of its largest bending moment
        row = int(np.argmin(np.abs(series["time"] - link.max_bending_moment.time)))
        loads["links"][name]["at_max_bending"] = {
            "time": float(series["time"][row]), "stations": link.stations.tolist(),
            "axial_force": link.axial_force[row].tolist(),
            "shear_force": link.shear_force[row].tolist(),
            "bending_moment": link.bending_moment[row].tolist()}
    summary = {"pin_forces": pin_forces, "links": loads["links"],
               "max_bending_moment": loads["max_bending_moment"], "inertia": loads["inertia"],
               "dense_nodes": len(dense.time)}
    return StructuralLoads(summary, times, states, series)


def _series_at(model: CompiledModel, times: np.ndarray, states: np.ndarray,
               parameters: np.ndarray, spec: LiftSpec,
               columns: Sequence[str] = ()) -> Mapping[str, np.ndarray]:
    needed = [*LOAD_COLUMNS, *(f"pin_force_{joint}_{axis}"
                               for joint in joint_names(spec.stages, spec.scenario.formulation)
                               for axis in JOINT_AXES.get(joint, "xy"))]
    names = tuple(dict.fromkeys([*(c for c in columns if c in model.output_names), *needed]))
    function = model.output_subset(names, len(times))
    values = at_points(function, times, parameters, states)
    return {"time": times, **{name: values[i] for i, name in enumerate(names)}}
