"""What the FMU of a lift or a netlist exposes (:class:`~bondlift.fmu.interface.ExportedModel`).

A lift (:func:`lift_model`): the compiled lift of
:func:`~bondlift.scissor.simulation.prepare`, its parameters with the units of the lift
file's keys, the inputs of its linearisation
(:func:`~bondlift.scissor.linear.lift_inputs`: reference height, disturbance voltage,
payload force, slider force as the lift has them), its ``timeseries.csv`` columns as
outputs (pin forces included; units and meanings from
:func:`~bondlift.scissor.outputs.column_descriptions`), and its starting static
equilibrium (:func:`~bondlift.scissor.simulation.starting_state`: the states of
:func:`~bondlift.scissor.simulation.equilibrium_unknowns`, at t = -1 s), found again by
the FMU for the parameters it is given.

A netlist (:func:`netlist_model`): its compiled model, its ``outputs:``, the inputs
asked for (parameters or rate perturbations, as ``bondlift linearize --input``), the
units its ``parameters:`` are written in, and its ``simulate:`` options as the default
experiment.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from bondlift.core.equations import derive_equations
from bondlift.errors import BondliftError
from bondlift.fmu.description import unit_exponents
from bondlift.fmu.interface import Equilibrium, Experiment, ExportedModel
from bondlift.io.liftfile import KEY, record_fields
from bondlift.io.netlist import Netlist
from bondlift.io.yamlfile import load_yaml, read_text
from bondlift.numerics.compiled import compile_system
from bondlift.numerics.linear import LinearInput
from bondlift.scissor.linear import lift_inputs
from bondlift.scissor.outputs import column_descriptions
from bondlift.scissor.simulation import (
    SINGULAR_STOPS,
    PreparedLift,
    equilibrium_unknowns,
    prepare,
    timeseries_columns,
)
from bondlift.scissor.spec import LiftSpec
from bondlift.units import is_quantity_text, registry

EQUILIBRIUM_TIME = -1.0  # s: starting_state balances the rates before the reference moves


def lift_model(lift: LiftSpec | PreparedLift) -> ExportedModel:
    """The FMU view of a lift.

    Parameters
    ----------
    lift
        The lift, or the lift already prepared (compiled, with its equilibrium).
    """
    prepared = lift if isinstance(lift, PreparedLift) else prepare(lift, jit=False)
    spec, model = prepared.spec, prepared.model
    outputs = tuple(c for c in timeseries_columns(spec)[1:] if c in model.output_names)
    units, meanings = lift_parameter_units(spec)
    for column, entry in column_descriptions(spec, outputs).items():
        units[column] = entry.get("unit", "")
        meanings[column] = entry.get("meaning", "")
    free, balanced = equilibrium_unknowns(model)
    scenario = spec.scenario
    first = (spec.description or "").strip().splitlines()
    return ExportedModel(
        name=spec.name,
        description=f"bondlift scissor lift {spec.name!r} ({spec.stages} stage(s), "
                    f"{scenario.formulation} pins, {spec.drive.type} drive)"
                    + (f": {first[0]}" if first else ""),
        model=model,
        experiment=Experiment(scenario.duration, scenario.output_step, scenario.rtol,
                              scenario.atol),
        outputs=outputs, inputs=lift_inputs(prepared), parameters=dict(prepared.parameters),
        start_state=prepared.initial_state,
        equilibrium=Equilibrium(tuple(free), tuple(balanced), EQUILIBRIUM_TIME,
                                dict(prepared.hold_parameters)),
        units=units, descriptions=meanings, stops=SINGULAR_STOPS)


def lift_parameter_units(spec: LiftSpec) -> tuple[dict[str, str], dict[str, str]]:
    """Unit and meaning of each compiled-model parameter a lift-file key sets.

    Parameters
    ----------
    spec
        The lift (its record type carries the keys).
    """
    units: dict[str, str] = {}
    meanings: dict[str, str] = {}
    for path, item in record_fields(type(spec)):
        key = item.metadata.get(KEY)
        if key is None or key.parameter is None:
            continue
        if key.unit and key.unit != "dimensionless":
            units[key.parameter] = key.unit
        meanings[key.parameter] = f"{path}: {key.doc}" if key.doc else path
    return units, meanings


def netlist_model(netlist: Netlist, inputs: Sequence[LinearInput | str] = (),
                  outputs: Sequence[str] | None = None) -> ExportedModel:
    """The FMU view of a netlist.

    Parameters
    ----------
    netlist
        The parsed netlist.
    inputs
        :class:`~bondlift.numerics.linear.LinearInput` records or their command-line text
        (``PARAM``, ``NAME=PARAM``, ``NAME=P1+P2``, ``NAME=rate:STATE``).
    outputs
        Output names; default the netlist's ``outputs:`` (else every state).
    """
    options = netlist.simulation
    model = compile_system(derive_equations(netlist.graph), prefer=options.prefer_states,
                           pivoting=options.pivoting)
    records = tuple(i if isinstance(i, LinearInput) else LinearInput.parse(i) for i in inputs)
    chosen = tuple(outputs if outputs is not None else netlist.outputs or model.state_names)
    name = netlist.graph.name
    step = options.dt_out if options.dt_out is not None else options.t_end / 500
    return ExportedModel(
        name=name, description=f"bondlift bond graph {name!r}", model=model,
        experiment=Experiment(options.t_end, step, options.rtol, options.atol),
        outputs=chosen, inputs=records, units=netlist_parameter_units(netlist))


def netlist_parameter_units(netlist: Netlist) -> dict[str, str]:
    """The SI unit of each top-level parameter the netlist writes with units.

    ``m: 2.0 kg`` gives ``kg``, ``c: "1.5 N*s/m"`` ``N*s/m`` (a coherent SI unit as
    written), ``"0.5 mH"`` the SI base units of its value (``kg*m**2/A**2/s**2``). A
    parameter given as a plain number has no unit.

    Parameters
    ----------
    netlist
        The parsed netlist (its source text is read again for the units).
    """
    try:
        data = load_yaml(read_text(netlist.source)) if netlist.source else None
    except BondliftError:  # read once already; without its file the units stay unknown
        return {}
    parameters = data.get("parameters") if isinstance(data, dict) else None
    units = {}
    for name, value in (parameters or {}).items():
        if isinstance(value, str) and is_quantity_text(value):
            written = value.split(None, 1)[1].strip()
            if unit_exponents(written) is not None:  # coherent SI as written: "N/m", "ohm"
                units[str(name)] = written
                continue
            quantity: Any = registry().Quantity(value).to_base_units()
            text = format(quantity.units, "~C")
            if text:
                units[str(name)] = text
    return units

