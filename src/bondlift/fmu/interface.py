"""What an FMU exposes: a compiled model with its inputs, outputs, units and start.

An :class:`ExportedModel` is everything :func:`bondlift.fmu.export_fmu` needs beside
the compiled model itself: which outputs the FMU has, how its inputs enter (the
:class:`~bondlift.numerics.linear.LinearInput` records of a linearisation: a parameter
moved by the input, or a rate the input is added to), the units and meanings of the
variables, the state it starts from and how that start is found again when parameters
change (:class:`Equilibrium`), and the default experiment.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from bondlift.errors import ModelError
from bondlift.numerics.compiled import CompiledModel, StopEvent
from bondlift.numerics.linear import LinearInput

INPUT_PREFIX = "input."
"""FMU inputs are named after their linear input, with this prefix (``input.payload_force``):
the linear inputs have names of their own, which may be those of outputs too
(``reference_height``)."""


@dataclass(frozen=True)
class Equilibrium:
    """How the FMU finds its static start, as :func:`~bondlift.scissor.simulation.starting_state`.

    Attributes
    ----------
    free
        States adjusted (pin gaps, armature flux linkage, oil volumes).
    balanced
        States whose rates must vanish.
    time
        Time at which the rates are evaluated (s): before the reference moves.
    parameters
        Parameter values (SI) that hold for the equilibrium only (a force drive's
        ``drive_hold``).
    """

    free: tuple[str, ...]
    balanced: tuple[str, ...]
    time: float = 0.0
    parameters: Mapping[str, float] = field(default_factory=dict)


@dataclass(frozen=True)
class Experiment:
    """The default experiment of the FMU.

    Attributes
    ----------
    stop_time, step_size
        Run length and communication step (s).
    rtol, atol
        Tolerances of the co-simulation integrator (relative, and absolute in SI).
    """

    stop_time: float
    step_size: float
    rtol: float = 1e-6
    atol: float = 1e-8


@dataclass(frozen=True)
class ExportedModel:
    """A compiled model as an FMU sees it.

    Attributes
    ----------
    name
        Model name (the FMU's ``modelName``; its ``modelIdentifier`` is made from it).
    description
        What the model is.
    model
        The compiled model.
    experiment
        The default experiment.
    outputs
        Output names of ``model`` (:attr:`CompiledModel.output_names`) or its states.
    inputs
        How each input enters the model.
    parameters
        Parameter values (SI) overriding the compiled defaults: the start values.
    start_state
        The state the FMU starts from for its start values (SI); default the model's
        initial state.
    equilibrium
        The static equilibrium found at initialisation, or ``None``.
    units
        Unit (pint text, SI) of parameters, outputs and inputs, by name.
    descriptions
        Meaning of parameters, outputs and inputs, by name.
    stops
        Events that end the run (a lift's approach to its singular flat or vertical
        configuration): the FMU terminates there, as bondlift stops.
    """

    name: str
    description: str
    model: CompiledModel
    experiment: Experiment
    outputs: tuple[str, ...] = ()
    inputs: tuple[LinearInput, ...] = ()
    parameters: Mapping[str, float] = field(default_factory=dict)
    start_state: np.ndarray | None = None
    equilibrium: Equilibrium | None = None
    units: Mapping[str, str] = field(default_factory=dict)
    descriptions: Mapping[str, str] = field(default_factory=dict)
    stops: tuple[StopEvent, ...] = ()

    def __post_init__(self) -> None:
        model, where = self.model, f"FMU of {self.name!r}"
        if not model.state_names:
            raise ModelError("the model has no state to integrate; an FMU needs one", where)
        known = set(model.output_names) | set(model.state_names)
        for name in self.outputs:
            if name not in known:
                raise ModelError(f"unknown output {name!r}; use an output or a state of "
                                 "the model", where)
        for record in self.inputs:
            for parameter in record.parameters:
                if parameter not in model.parameter_names:
                    raise ModelError(f"unknown parameter {parameter!r}",
                                     f"{where}: input {record.name!r}")
            if record.state is not None and record.state not in model.state_names:
                raise ModelError(f"{record.state!r} is not an integrated state (states: "
                                 f"{', '.join(model.state_names)})",
                                 f"{where}: input {record.name!r}")
        if self.equilibrium is not None:
            for name in (*self.equilibrium.free, *self.equilibrium.balanced):
                if name not in model.state_names:
                    raise ModelError(f"{name!r} is not an integrated state",
                                     f"{where}: equilibrium")
        names = [*model.parameter_names, *model.state_names,
                 *(INPUT_PREFIX + i.name for i in self.inputs),
                 *(o for o in self.outputs if o not in model.state_names)]
        repeated = sorted({n for n in names if names.count(n) > 1})
        if repeated:
            raise ModelError(f"variable names used twice: {', '.join(repeated)}", where)

    @property
    def identifier(self) -> str:
        """The ``modelIdentifier``: a C identifier made from the name."""
        cleaned = re.sub(r"\W", "_", self.name, flags=re.ASCII).strip("_") or "model"
        return "bondlift_" + cleaned

    @property
    def parameter_values(self) -> np.ndarray:
        """The start values of the parameters (SI), in the model's order."""
        return self.model.parameter_vector(self.parameters)

    @property
    def state_values(self) -> np.ndarray:
        """The start values of the states (SI), in the model's order."""
        if self.start_state is not None:
            return np.asarray(self.start_state, float)
        return self.model.initial_state(self.parameters)
