"""Linearisation of a compiled model at an operating point: exact state-space matrices.

:func:`linearize` evaluates the exact (symbolic, CasADi) Jacobians of a
:class:`~bondlift.numerics.compiled.CompiledModel` at an operating point
``(t, x, p)`` and returns a :class:`LinearSystem`::

    dx/dt = A dx + B du        dy = C dx + D du

with ``A = dF/dx``, ``C = dg/dx`` (``F`` the right-hand side of the integrated states,
``g`` the outputs). A model has no input vector of its own, so each input is declared
by a :class:`LinearInput`:

- a **parameter** input: ``B = s dF/dp_k`` and ``D = s dg/dp_k`` for the parameter
  ``p_k`` (scale ``s``): e.g. the reference height of a controller, a source's amplitude
  (which enters the equations after its switching time); several parameters moved
  together (``B = s sum_k dF/dp_k``), e.g. both ends of a reference profile, which shifts
  the whole profile;
- a **rate perturbation**: ``du`` (times ``s``) added to the rate of one integrated
  state: an effort added at the 1-junction of an inertia (the momentum rate), or a
  flow at the 0-junction of a capacitor (the displacement rate). ``D = 0``.

The states are the integrated ones (:attr:`CompiledModel.state_names`): with ideal
constraints and coordinate partitioning (:mod:`bondlift.numerics.partition`) only the
independent states, so the linear model has the minimal number of states.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any

import casadi as ca
import numpy as np
import scipy.linalg
from numpy.typing import ArrayLike

from bondlift.errors import BondliftError, ModelError, SimulationError, did_you_mean
from bondlift.numerics.compiled import CompiledModel
from bondlift.numerics.equilibrium import equilibrium
from bondlift.numerics.simulate import simulate


@dataclass(frozen=True)
class LinearInput:
    """One input of a linearisation.

    Attributes
    ----------
    name
        The input's name in the linear system (e.g. ``"reference_height"``).
    parameter
        Parameter of the model the input perturbs: ``B = scale dF/dp`` and
        ``D = scale dg/dp``; or a tuple of parameters moved together by the input (the
        columns are summed).
    state
        Instead of ``parameter``: the integrated state whose rate the input is added to
        (``B = scale e_state``, ``D = 0``).
    scale
        Model units per input unit (``du_model = scale du``).
    unit
        Unit of the input (for labels), e.g. ``"m"``, ``"V"``, ``"N"``.
    description
        What the input is physically, and how it is realised.
    """

    name: str
    parameter: str | tuple[str, ...] | None = None
    state: str | None = None
    scale: float = 1.0
    unit: str = ""
    description: str = ""

    @property
    def parameters(self) -> tuple[str, ...]:
        """The parameters the input moves (empty for a rate perturbation)."""
        if self.parameter is None:
            return ()
        return (self.parameter,) if isinstance(self.parameter, str) else tuple(self.parameter)

    def __post_init__(self) -> None:
        if (self.parameter is None) == (self.state is None):
            raise ModelError("give exactly one of parameter= or state=",
                             f"linear input {self.name!r}")
        if not math.isfinite(self.scale) or self.scale == 0:
            raise ModelError(f"scale must be finite and non-zero, got {self.scale!r}",
                             f"linear input {self.name!r}")

    @classmethod
    def parse(cls, text: str) -> LinearInput:
        """An input from command-line text.

        ``PARAM`` (a parameter input named after it), ``NAME=PARAM``, ``NAME=P1+P2``
        (parameters moved together) or ``NAME=rate:STATE`` (a rate perturbation).

        Parameters
        ----------
        text
            The text, e.g. ``"F0"``, ``"push=rate:mass.p"``.
        """
        name, _, spec = text.partition("=")
        name, spec = name.strip(), (spec or name).strip()
        if not name or not spec:
            raise ModelError("write PARAM, NAME=PARAM, NAME=P1+P2 or NAME=rate:STATE",
                             f"input {text!r}")
        if spec.startswith("rate:"):
            return cls(name, state=spec[len("rate:"):].strip())
        parts = tuple(part.strip() for part in spec.split("+"))
        return cls(name, parameter=parts[0] if len(parts) == 1 else parts)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready description of the input."""
        kind = {"parameters": list(self.parameters)} if self.parameter is not None else \
            {"rate_of_state": self.state}
        return {"name": self.name, **kind, "scale": self.scale, "unit": self.unit,
                "description": self.description}


@dataclass(frozen=True)
class OperatingPoint:
    """Where a model was linearised.

    Attributes
    ----------
    time
        Time t (s) at which the Jacobians were evaluated.
    state
        The integrated states' values (SI), by name.
    parameters
        The parameter overrides in force (SI), by name (the compiled defaults otherwise).
    rates
        The right-hand side ``F(t, x, p)`` there, by state name: zero at an equilibrium.
    outputs
        The outputs' values there (SI), by name.
    description
        How the point was chosen (e.g. "static equilibrium at 5 m").
    extra
        Application quantities at the point (e.g. the platform height, m).
    """

    time: float
    state: Mapping[str, float]
    parameters: Mapping[str, float] = field(default_factory=dict)
    rates: Mapping[str, float] = field(default_factory=dict)
    outputs: Mapping[str, float] = field(default_factory=dict)
    description: str = ""
    extra: Mapping[str, float] = field(default_factory=dict)
    notes: tuple[str, ...] = ()

    @property
    def largest_rate(self) -> float:
        """max |F| over the states (SI units of each rate): 0 at an equilibrium."""
        return max((abs(v) for v in self.rates.values()), default=0.0)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form."""
        return {"time": self.time, "description": self.description,
                "state": {k: _number(v) for k, v in self.state.items()},
                "parameters": {k: _number(v) for k, v in self.parameters.items()},
                "rates": {k: _number(v) for k, v in self.rates.items()},
                "outputs": {k: _number(v) for k, v in self.outputs.items()},
                **{k: _number(v) for k, v in self.extra.items()},
                "notes": list(self.notes)}


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """A linear time-invariant model ``x' = A x + B u``, ``y = C x + D u``.

    The variables are deviations from an operating point; the names of the states,
    inputs and outputs come with the matrices.

    Attributes
    ----------
    states, inputs, outputs
        Names, in the order of the matrices' rows and columns.
    A, B, C, D
        The state-space matrices (SI units of the named quantities; time in s).
    operating_point
        The :class:`OperatingPoint` of the linearisation.
    input_details
        The :class:`LinearInput` of each input.
    """

    states: tuple[str, ...]
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    operating_point: OperatingPoint
    input_details: tuple[LinearInput, ...] = ()

    @cached_property
    def eigenvalues(self) -> np.ndarray:
        """Eigenvalues of A (the poles, 1/s), by increasing modulus, then imaginary part."""
        values = np.linalg.eigvals(self.A) if self.A.size else np.zeros(0, complex)
        order = np.lexsort((values.imag, np.abs(values)))
        return values[order].astype(complex)

    @property
    def poles(self) -> np.ndarray:
        """The same as :attr:`eigenvalues` (1/s)."""
        return self.eigenvalues

    @property
    def natural_frequencies_hz(self) -> np.ndarray:
        """Undamped natural frequency ``|s| / (2 pi)`` of each eigenvalue (Hz)."""
        return np.abs(self.eigenvalues) / (2 * np.pi)

    @property
    def damping_ratios(self) -> np.ndarray:
        """Damping ratio ``-Re(s) / |s|`` of each eigenvalue (NaN for s = 0)."""
        modulus = np.abs(self.eigenvalues)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(modulus > 0, -self.eigenvalues.real / modulus, np.nan)

    @property
    def stable(self) -> bool:
        """Whether every eigenvalue has a negative real part."""
        return bool(np.all(self.eigenvalues.real < 0))

    def input_index(self, name: str) -> int:
        """Column of the input ``name`` in B and D."""
        return _index(self.inputs, name, "input")

    def output_index(self, name: str) -> int:
        """Row of the output ``name`` in C and D."""
        return _index(self.outputs, name, "output")

    def frequency_response(self, input: str, output: str,
                           frequencies_hz: ArrayLike) -> np.ndarray:
        """``G(j w) = C (j w I - A)^-1 B + D`` from ``input`` to ``output`` (complex, output
        units per input unit) at ``frequencies_hz`` (Hz)."""
        column, row = self.input_index(input), self.output_index(output)
        b, c, d = self.B[:, column], self.C[row, :], self.D[row, column]
        eye = np.eye(len(self.states))
        return np.array([c @ np.linalg.solve(2j * np.pi * f * eye - self.A, b) + d
                         for f in np.asarray(frequencies_hz, float)])

    def dc_gain(self, input: str, output: str) -> float:
        """Static gain ``D - C A^-1 B`` from ``input`` to ``output`` (needs A regular)."""
        column, row = self.input_index(input), self.output_index(output)
        return float(self.D[row, column]
                     - self.C[row, :] @ np.linalg.solve(self.A, self.B[:, column]))

    def step_response(self, input: str, time: ArrayLike,
                      amplitude: float = 1.0) -> np.ndarray:
        """Outputs (deviations, one row per output) for a step of ``amplitude`` (input
        units) in ``input`` at ``time[0]``, from rest, on the increasing ``time`` (s).

        Exact for the linear model: each interval is advanced by the matrix exponential
        of ``[[A, B u], [0, 0]]``.
        """
        times = np.asarray(time, float)
        column = self.input_index(input)
        n = len(self.states)
        forced = self.B[:, column] * amplitude
        x = np.zeros(n)
        outputs = np.empty((len(self.outputs), len(times)))
        cache: dict[float, np.ndarray] = {}
        for k, tk in enumerate(times):
            if k:
                h = round(float(tk - times[k - 1]), 15)
                if h not in cache:
                    block = np.zeros((n + 1, n + 1))
                    block[:n, :n], block[:n, n] = self.A * h, forced * h
                    cache[h] = scipy.linalg.expm(block)
                step = cache[h]
                x = step[:n, :n] @ x + step[:n, n]
            outputs[:, k] = self.C @ x + self.D[:, column] * amplitude
        return outputs

    def to_scipy(self):
        """The system as a :class:`scipy.signal.StateSpace` (continuous time)."""
        from scipy.signal import StateSpace

        return StateSpace(self.A, self.B, self.C, self.D)

    def to_control(self):
        """The system as a python-control ``StateSpace``, with the names of the states,
        inputs and outputs (python-control allows no ``.`` in a name: each ``.`` becomes
        ``_``, e.g. ``motor.armature_inductance.p`` -> ``motor_armature_inductance_p``).

        Raises
        ------
        BondliftError
            python-control is not installed (``pip install control``).
        """
        try:
            import control
        except ImportError:
            raise BondliftError("python-control is not installed; install it with "
                                "'pip install control' (or bondlift's 'test' extra), or "
                                "use to_scipy()", "LinearSystem.to_control") from None
        return control.ss(self.A, self.B, self.C, self.D, states=_signal_names(self.states),
                          inputs=_signal_names(self.inputs),
                          outputs=_signal_names(self.outputs))

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready form: names, matrices (lists of rows), eigenvalues as
        ``{"real", "imag"}``, natural frequencies (Hz), damping ratios (NaN as None) and
        the operating point."""
        return {
            "states": list(self.states),
            "inputs": list(self.inputs),
            "outputs": list(self.outputs),
            "A": _matrix(self.A), "B": _matrix(self.B),
            "C": _matrix(self.C), "D": _matrix(self.D),
            "eigenvalues": [{"real": float(v.real), "imag": float(v.imag)}
                            for v in self.eigenvalues],
            "natural_frequencies_hz": [_number(v) for v in self.natural_frequencies_hz],
            "damping_ratios": [_number(v) for v in self.damping_ratios],
            "stable": self.stable,
            "input_details": [i.to_dict() for i in self.input_details],
            "operating_point": self.operating_point.to_dict(),
        }


def linearize(model: CompiledModel, state: np.ndarray | Mapping[str, float] | None = None,
              *, parameters: Mapping[str, float] | None = None, time: float = 0.0,
              inputs: Sequence[LinearInput | str] = (), outputs: Sequence[str] | None = None,
              description: str = "", extra: Mapping[str, float] | None = None,
              notes: Sequence[str] = ()) -> LinearSystem:
    """Linearise ``model`` at ``(time, state, parameters)`` with exact Jacobians.

    Parameters
    ----------
    model
        The compiled model.
    state
        The integrated state vector (SI, in :attr:`CompiledModel.state_names` order), or
        overrides of the model's initial state by name; default the initial state.
        Find an equilibrium first (:func:`bondlift.numerics.equilibrium.equilibrium`)
        for a linearisation about rest.
    parameters
        Parameter overrides (SI).
    time
        Time t (s) at which the right-hand side is evaluated: after a source's switching
        time for its amplitude to act as an input.
    inputs
        :class:`LinearInput` records, or parameter names (an input of that name, scale 1).
    outputs
        Names of outputs (:attr:`CompiledModel.output_names`) or integrated states;
        default every output of the model.
    description, extra, notes
        Recorded in the :class:`OperatingPoint`.

    Returns
    -------
    LinearSystem

    Raises
    ------
    ModelError
        An unknown parameter, state or output name (with a close match), a state vector
        of the wrong length, or a non-finite Jacobian at the point (e.g. a singular
        configuration).
    """
    records = tuple(i if isinstance(i, LinearInput) else LinearInput(str(i), parameter=str(i))
                    for i in inputs)
    names = list(model.output_names if outputs is None else outputs)
    _check_unique([r.name for r in records], "input")
    _check_unique(names, "output")
    p = model.parameter_vector(parameters)
    x = _state_vector(model, state, parameters)
    jacobians = _jacobian_function(model, tuple(names))
    rates, values, a, fp, cx, gp = (np.array(v, float)
                                    for v in jacobians(float(time), x, p))
    n = len(model.state_names)
    a = a.reshape(n, n)
    b = np.zeros((n, len(records)))
    d = np.zeros((len(names), len(records)))
    for column, record in enumerate(records):
        if record.parameter is not None:
            for parameter in record.parameters:
                k = _index(model.parameter_names, parameter, "parameter",
                           f"linear input {record.name!r}")
                b[:, column] += record.scale * fp[:, k]
                d[:, column] += record.scale * gp[:, k]
        else:
            if record.state in model.dependent_state_names:
                raise ModelError("this momentum is recovered from the ideal constraints, it "
                                 "has no rate of its own; perturb an independent state ("
                                 f"{', '.join(model.state_names)}) or a parameter",
                                 f"linear input {record.name!r}")
            k = _index(model.state_names, str(record.state), "state",
                       f"linear input {record.name!r}")
            b[k, column] = record.scale
    for label, matrix in (("A", a), ("B", b), ("C", cx), ("D", d)):
        if not np.all(np.isfinite(matrix)):
            raise ModelError(f"the Jacobian {label} is not finite at this point (a singular "
                             "configuration, or a non-smooth function exactly at a switch); "
                             "choose another operating point", "linearize")
    point = OperatingPoint(
        float(time), dict(zip(model.state_names, map(float, x), strict=True)),
        {k: float(v) for k, v in (parameters or {}).items()},
        dict(zip(model.state_names, map(float, rates.ravel()), strict=True)),
        dict(zip(names, map(float, values.ravel()), strict=True)),
        description, dict(extra or {}), tuple(notes))
    return LinearSystem(tuple(model.state_names), tuple(r.name for r in records),
                        tuple(names), a, b, cx.reshape(len(names), n), d, point, records)


def operating_state(model: CompiledModel, *, parameters: Mapping[str, float] | None = None,
                    time: float = 0.0, rest: bool = False, rtol: float = 1e-9,
                    atol: float = 1e-11) -> np.ndarray:
    """A state to linearise at: the initial state, run up to ``time``, or a rest state.

    Parameters
    ----------
    model
        The compiled model.
    parameters
        Parameter overrides (SI).
    time
        Simulate from the initial state up to ``time`` (s) first (0: the initial state).
    rest
        Then adjust every state so that every rate vanishes at ``time`` (Gauss-Newton,
        :func:`~bondlift.numerics.equilibrium.equilibrium`; minimum-norm where the rest
        states are not unique).
    rtol, atol
        Tolerances of the run.

    Raises
    ------
    ModelError
        A negative time, or no rest state found.
    SimulationError
        The run fails before ``time``.
    """
    if not time >= 0:
        raise ModelError(f"must be a time >= 0 s, got {time!r}", "operating point")
    state = model.initial_state(parameters)
    if time > 0:
        result = simulate(model, time, time / 100, parameters=parameters, initial=state,
                          rtol=rtol, atol=atol)
        if result.status != "complete":
            raise SimulationError(f"the run stopped at t = {result.time[-1]:.4g} s "
                                  f"({result.status})", "operating point")
        state = np.asarray(result.states[-1], float)
    if rest:
        names = list(model.state_names)
        state = equilibrium(model, state, names, names, parameters=parameters, t=time)
    return state


# ---------------------------------------------------------------------------- helpers
_FUNCTIONS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _jacobian_function(model: CompiledModel, names: tuple[str, ...]) -> ca.Function:
    """``(t, x, p) -> (F, g, dF/dx, dF/dp, dg/dx, dg/dp)`` for the outputs ``names``, cached
    per model (a sweep over operating points builds it once)."""
    cache = _FUNCTIONS.setdefault(model, {})
    if names not in cache:
        rows = []
        for name in names:
            if name in model.output_names:
                rows.append(model._outputs_expression[model.output_names.index(name)])
            elif name in model.state_names:
                rows.append(model.x[model.state_names.index(name)])
            else:
                _index([*model.output_names, *model.state_names], name, "output")
        selected = ca.vertcat(*rows) if rows else type(model.x)(0, 1)
        rhs = model.rhs_expression
        cache[names] = ca.Function(
            "linearization", [model.t, model.x, model.p],
            [rhs, selected, ca.jacobian(rhs, model.x), ca.jacobian(rhs, model.p),
             ca.jacobian(selected, model.x), ca.jacobian(selected, model.p)])
    return cache[names]


def _state_vector(model: CompiledModel, state, parameters) -> np.ndarray:
    if state is None or isinstance(state, Mapping):
        return model.initial_state(parameters, state)
    x = np.asarray(state, float).ravel()
    if x.shape != (len(model.state_names),):
        raise ModelError(f"expected {len(model.state_names)} values "
                         f"({', '.join(model.state_names)}), got {x.size}",
                         "linearize: state vector")
    return x


def _index(names: Sequence[str], name: str, kind: str, where: str = "") -> int:
    try:
        return list(names).index(name)
    except ValueError:
        raise ModelError(f"unknown {kind} {name!r}{did_you_mean(str(name), names)}",
                         where or "linearize") from None


def _check_unique(names: Sequence[str], kind: str) -> None:
    seen = set()
    for name in names:
        if name in seen:
            raise ModelError(f"{kind} named twice", f"linear {kind} {name!r}")
        seen.add(name)


def _signal_names(names: Sequence[str]) -> list[str]:
    """Names as python-control accepts them (no ``.``), kept distinct."""
    result: list[str] = []
    for name in names:
        candidate = name.replace(".", "_")
        while candidate in result:
            candidate += "_"
        result.append(candidate)
    return result


def _number(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


def _matrix(matrix: np.ndarray) -> list[list[float | None]]:
    return [[_number(v) for v in row] for row in np.asarray(matrix, float)]
