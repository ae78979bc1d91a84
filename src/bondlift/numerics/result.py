"""Simulation results: time, states, and any effort, flow or power by name."""

from __future__ import annotations

import csv
import json
import weakref
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from bondlift.errors import ModelError, did_you_mean
from bondlift.io.files import atomic_write
from bondlift.numerics.evaluation import at_points, over_points

if TYPE_CHECKING:
    from bondlift.numerics.compiled import CompiledModel


_COLUMNS: weakref.WeakKeyDictionary[CompiledModel, tuple[dict[str, int], dict[str, int]]] = \
    weakref.WeakKeyDictionary()


def _columns(model: CompiledModel) -> tuple[dict[str, int], dict[str, int]]:
    """Column of each state name and each output name of ``model`` (looked up per run,
    a search of hundreds of names otherwise), kept per model."""
    columns = _COLUMNS.get(model)
    if columns is None:
        columns = ({name: i for i, name in enumerate(model.state_names)},
                   {name: i for i, name in reversed(list(enumerate(model.output_names)))})
        _COLUMNS[model] = columns
    return columns


@dataclass(frozen=True, eq=False)
class Result:
    """The outcome of one simulation (its outputs are evaluated on demand, once).

    Attributes
    ----------
    time
        Output times (s), shape (N,).
    states
        State trajectories, shape (N, number of states), columns in ``state_names``.
    parameters
        The parameter vector used (SI), in ``model.parameter_names`` order.
    model
        The compiled model, used to evaluate outputs on demand.
    status
        ``"complete"``, ``"event"`` (a stop event fired) or ``"failed"`` (partial result).
    message
        Why the run stopped early, if it did.
    statistics
        Solver name, tolerances, step counts, wall time (s).

    Examples
    --------
    >>> result["mass.f"]           # any effort, flow, power, state or signal  # doctest: +SKIP
    """

    time: np.ndarray
    states: np.ndarray
    parameters: np.ndarray
    model: CompiledModel
    status: str = "complete"
    message: str = ""
    event: str | None = None
    statistics: dict[str, Any] = field(default_factory=dict)
    _outputs: np.ndarray | None = field(default=None, repr=False)

    @property
    def state_names(self) -> list[str]:
        return self.model.state_names

    @property
    def names(self) -> list[str]:
        """Every name that can be looked up."""
        return list(dict.fromkeys(["time", *self.state_names, *self.model.output_names]))

    def outputs(self) -> np.ndarray:
        """All outputs on the time grid, shape (N, number of outputs), computed once."""
        if self._outputs is not None:
            return self._outputs
        n = len(self.time)
        if n == 0:
            outputs = np.zeros((0, len(self.model.output_names)))
        else:
            mapped = over_points(self.model.output_function, n)
            values = at_points(mapped, self.time, self.parameters, self.states)
            outputs = values.T.reshape(n, -1)
        object.__setattr__(self, "_outputs", outputs)  # a cache, not a change of result
        return outputs

    def select(self, names: Sequence[str]) -> dict[str, np.ndarray]:
        """Several variables at once, evaluating only those outputs (fast for big models)."""
        states, outputs = _columns(self.model)
        wanted = tuple(n for n in dict.fromkeys(names) if n != "time" and n not in states)
        values: dict[str, np.ndarray] = {}
        if wanted and self._outputs is None and len(self.time):
            for name in wanted:
                if name not in outputs:
                    self[name]  # raises the helpful error
            mapped = self.model.output_subset(wanted, len(self.time))
            block = at_points(mapped, self.time, self.parameters,
                              self.states).T.reshape(len(self.time), -1)
            values = {name: block[:, i] for i, name in enumerate(wanted)}
        return {name: values[name] if name in values else self[name] for name in names}

    def __getitem__(self, name: str) -> np.ndarray:
        if name == "time":
            return self.time
        states, outputs = _columns(self.model)
        if name in states:
            return self.states[:, states[name]]
        if name in outputs and self._outputs is None and len(self.time):
            return self.select([name])[name]
        try:
            column = outputs[name]
        except KeyError:
            hint = did_you_mean(name, self.names)
            raise ModelError(f"no such variable in the result{hint}; use ELEMENT.e, .f, "
                             ".power, .p (I), .q (C), a signal or an integrator",
                             f"output {name!r}") from None
        return self.outputs()[:, column]

    def final(self, names: Sequence[str]) -> dict[str, float]:
        """Final values of ``names``."""
        return {name: float(self[name][-1]) for name in names} if len(self.time) else {}

    def to_csv(self, path: str | Path, columns: Sequence[str]) -> None:
        """Write ``time`` and ``columns`` to a CSV file (atomically)."""
        data = np.column_stack([self.time, *[self[name] for name in columns]]) \
            if len(self.time) else np.zeros((0, len(columns) + 1))
        with atomic_write(path, newline="") as handle:
            writer = csv.writer(handle)
            writer.writerow(["time", *columns])
            for row in data:
                writer.writerow([repr(float(v)) for v in row])

    def summary(self, columns: Sequence[str]) -> dict[str, Any]:
        """A JSON-ready summary: status, statistics and final values of ``columns``."""
        return {"model": self.model.name, "status": self.status,
                "message": self.message, "event": self.event,
                "statistics": self.statistics,
                "t_final": float(self.time[-1]) if len(self.time) else None,
                "final": self.final(columns)}

    def write_summary(self, path: str | Path, columns: Sequence[str]) -> None:
        """Write :meth:`summary` as JSON (atomically)."""
        with atomic_write(path) as handle:
            json.dump(self.summary(columns), handle, indent=2)
            handle.write("\n")
