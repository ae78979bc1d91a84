"""One explorer session: the base lift, the designs asked for and the API's answers.

A design is the base lift with overrides (keys and values as a study's ``--set``:
:func:`~bondlift.scissor.spec.with_overrides`), checked as the command line checks them;
its run comes from the :class:`~bondlift.explorer.worker.SimulationWorker`. The
answers are plain data (JSON-ready): the series and summary of ``timeseries.csv`` and
``summary.json`` of ``bondlift simulate``, optionally thinned to every k-th output
point for drawing.
"""

from __future__ import annotations

import math
import threading
import time
from collections import OrderedDict
from collections.abc import Mapping
from typing import Any

import numpy as np

from bondlift.errors import BondliftError, ModelError
from bondlift.explorer.controls import controls
from bondlift.explorer.worker import SimulationWorker
from bondlift.scissor.spec import LiftSpec, lift_text, parse_lift, with_overrides

MAX_OVERRIDES = 200
"""Overrides one request may give."""
MAX_TEXT = 200
"""Characters of one override key or value."""
CACHED_RUNS = 64
"""Designs whose runs are kept, so going back to one answers at once."""
SIZING_POINTS = 9
"""Link lengths of the sizing curve by default."""
MAX_SIZING_POINTS = 41
"""Link lengths one sizing request may ask for."""


def checked_overrides(overrides: Any) -> dict[str, Any]:
    """The overrides of a request, as a mapping of key to number or text.

    Parameters
    ----------
    overrides
        The request's ``overrides`` (``None`` for none).

    Raises
    ------
    ModelError
        Not a mapping of short keys to numbers, text or booleans.
    """
    if overrides is None:
        return {}
    if not isinstance(overrides, Mapping):
        raise ModelError('give the overrides as an object, e.g. {"link.length": "4.3 m"}',
                         "overrides")
    if len(overrides) > MAX_OVERRIDES:
        raise ModelError(f"{len(overrides)} overrides, more than the limit of "
                         f"{MAX_OVERRIDES}", "overrides")
    checked: dict[str, Any] = {}
    for key, value in overrides.items():
        if not isinstance(key, str) or len(key) > MAX_TEXT:
            raise ModelError(f"a key is a lift-file key of at most {MAX_TEXT} characters "
                             "(e.g. link.length)", "overrides")
        ok = value is None or isinstance(value, bool | int | float) or \
            (isinstance(value, str) and len(value) <= MAX_TEXT)
        if not ok:
            raise ModelError(f"give a number or a quantity text (e.g. '4.3 m'), got "
                             f"{type(value).__name__}", key)
        if isinstance(value, float) and not math.isfinite(value):
            raise ModelError(f"must be a finite number, got {value!r}", key)
        checked[key] = value
    return checked


def extreme_rows(series: Mapping[str, np.ndarray], max_points: int) -> tuple[np.ndarray, int]:
    """Rows that keep every column's highest and lowest value in each stretch of rows.

    The output grid is cut into stretches of ``w`` consecutive rows; of each stretch
    the first row is kept, and for every column the rows of its largest and smallest
    (finite) value, and the last row. ``w`` starts at four times the stride that
    every-k-th thinning would take (room for a first row, a highest and a lowest per
    stretch and more) and grows until at most ``max_points`` rows remain. A short spike
    (a current or acceleration peak between every-k-th rows) is so drawn at its height.

    Parameters
    ----------
    series
        Column -> values on the output grid (NaN for an empty cell).
    max_points
        Most rows to keep (at least 2).

    Returns
    -------
    tuple
        ``(rows, w)``: the row indices kept (ascending) and the stretch length (rows).
    """
    columns = [np.asarray(v, float) for v in series.values()]
    count = len(columns[0]) if columns else 0
    if count <= max_points:
        return np.arange(count), 1
    table = np.column_stack(columns)
    width = max(2, math.ceil(4 * (count - 1) / max(1, max_points - 1)))
    while True:
        stretches = math.ceil(count / width)
        padded = np.full((stretches * width, table.shape[1]), np.nan)
        padded[:count] = table
        blocks = padded.reshape(stretches, width, table.shape[1])
        starts = np.arange(stretches) * width
        high = np.where(np.isnan(blocks), -np.inf, blocks).argmax(axis=1)
        low = np.where(np.isnan(blocks), np.inf, blocks).argmin(axis=1)
        rows = np.unique(np.concatenate([starts, (starts[:, None] + high).ravel(),
                                         (starts[:, None] + low).ravel(), [count - 1]]))
        rows = rows[rows < count]
        if len(rows) <= max_points or width >= count:
            return rows, width  # more rows than asked only if max_points < 2 columns + 2
        width = max(width + 1, math.ceil(width * len(rows) / max_points))


def thinned(series: Mapping[str, np.ndarray], max_points: int | None,
            extremes: bool = False) -> tuple[dict, int, bool]:
    """Rows of ``series`` (first and last kept) so at most ``max_points`` remain.

    Every k-th row, or with ``extremes`` the rows of :func:`extreme_rows`. The rows
    kept are rows of ``timeseries.csv`` unchanged; NaN (no motor) becomes ``None``.

    Parameters
    ----------
    series
        Column -> values on the output grid.
    max_points
        Most rows to keep (at least 2), or ``None`` for all.
    extremes
        Keep each column's highest and lowest value of every stretch of rows instead
        of every k-th row.

    Returns
    -------
    tuple
        ``({column: list}, k, by_extremes)``: k is the stride (rows), or where the rows
        are those of :func:`extreme_rows` (``by_extremes``) the stretch length (rows).
        Every k-th row is sent where the extremes would be more than ``max_points``
        rows (``max_points`` under two per column).
    """
    count = len(next(iter(series.values()))) if series else 0
    stride = 1
    by_extremes = False
    if extremes and max_points is not None and count > max_points:
        rows, stride = extreme_rows(series, max_points)
        by_extremes = len(rows) <= max_points
    if not by_extremes:
        stride = 1
        if max_points is not None and count > max_points:
            stride = math.ceil((count - 1) / (max_points - 1))
        rows = np.arange(0, count, stride)
        if count and rows[-1] != count - 1:
            rows = np.append(rows, count - 1)
    lists = {}
    for name, values in series.items():
        picked = np.asarray(values, float)
        picked = picked[rows] if len(rows) < len(picked) else picked
        if np.isfinite(picked).all():
            lists[name] = picked.tolist()
        else:
            lists[name] = [v if math.isfinite(v) else None for v in picked.tolist()]
    return lists, stride, by_extremes


def mechanism(spec: LiftSpec, series: Mapping[str, list]) -> dict[str, Any]:
    """What the page needs to draw the lift at each sent row.

    Parameters
    ----------
    spec
        The lift.
    series
        The sent rows (``link_angle`` among them).

    Returns
    -------
    dict
        ``stages``, ``link_length`` (m), ``max_height`` (m), ``load_position`` (m), and for
        an actuator line ``actuator``: ``[[x...], [z...]]`` of each end (m) per row.
    """
    drawing: dict[str, Any] = {"stages": spec.stages, "link_length": spec.link.length,
                               "max_height": spec.max_height,
                               "load_position": spec.platform.load_position
                               if spec.platform.load_position is not None
                               else spec.link.length / 2}
    placement = spec.drive.placement
    angles = series.get("link_angle")
    if placement is not None and angles is not None:
        theta = np.array([np.nan if v is None else v for v in angles], float)
        ends = []
        for point in (placement.start, placement.end):
            x, z, _, _ = point.position(spec.stages, spec.link.length, theta)
            ends.append([np.round(x, 6).tolist(), np.round(z, 6).tolist()])
        drawing["actuator"] = ends
    return drawing


def motor_limits(spec: LiftSpec) -> dict[str, Any]:
    """The motor's envelopes for the torque-speed plane (empty without a motor drive).

    Parameters
    ----------
    spec
        The lift.

    Returns
    -------
    dict
        ``rated_torque`` (N m) and, where the lift has them, ``peak`` and ``continuous``:
        ``{"speed": [...] (rad/s), "torque": [...] (N m)}``
        (:func:`~bondlift.scissor.ratings.torque_speed_envelope`).
    """
    from bondlift.scissor.ratings import torque_speed_envelope

    if spec.drive.type != "motor" or spec.drive.motor is None or spec.controller is None:
        return {}
    envelope = torque_speed_envelope(spec)
    limits: dict[str, Any] = {"rated_torque": spec.drive.motor.rated_torque}
    for name, speed, torque in (("peak", envelope.peak_speed, envelope.peak_torque),
                                ("continuous", envelope.continuous_speed,
                                 envelope.continuous_torque)):
        if speed is not None and torque is not None:
            finite = np.isfinite(torque)
            limits[name] = {"speed": speed[finite].tolist(), "torque": torque[finite].tolist()}
    return limits


class ExplorerSession:
    """The base lift of ``bondlift explore``, its designs and their runs.

    Parameters
    ----------
    base
        The lift the explorer starts from.
    label
        Its source (``preset 'paper-2stage'``, a file name), put in front of error
        locations as the command line does.
    worker
        The simulation process (default: one for ``base``, started now).
    """

    def __init__(self, base: LiftSpec, label: str, worker: SimulationWorker | None = None,
                 ) -> None:
        self.base = base
        self.label = label
        self.worker = worker if worker is not None else SimulationWorker(base)
        if not self.worker.alive:
            self.worker.start()
        self.current = base
        self._runs: OrderedDict[tuple[LiftSpec, bool], dict[str, Any]] = OrderedDict()
        self._lock = threading.Lock()

    def close(self) -> None:
        """End the simulation process."""
        self.worker.close()

    # ------------------------------------------------------------ designs
    def design(self, overrides: Any) -> LiftSpec:
        """The base lift with ``overrides``, validated as the lift file is.

        Parameters
        ----------
        overrides
            ``{key: value}`` as :func:`checked_overrides` takes it.

        Raises
        ------
        BondliftError
            An unknown key or a value the lift file would reject, located after
            :attr:`label` as the command line's message is.
        """
        try:
            given = checked_overrides(overrides)
            return with_overrides(self.base, given) if given else self.base
        except BondliftError as exc:
            raise exc.located(self.label) from None

    def lift_file(self, overrides: Any = None) -> str:
        """The lift file of a design (default: the last one simulated) as YAML text.

        Parameters
        ----------
        overrides
            The design's overrides, or ``None`` for :attr:`current`.
        """
        spec = self.current if overrides is None else self.design(overrides)
        text = lift_text(spec)
        assert parse_lift(text) == spec, "the written lift file reads back to the design"
        return text

    def controls(self) -> list[dict[str, Any]]:
        """The controls of the base lift (:func:`~bondlift.explorer.controls.controls`)."""
        return controls(self.base)

    # ------------------------------------------------------------ runs
    def run(self, spec: LiftSpec, structure: bool = True) -> dict[str, Any]:
        """The worker's answer for ``spec`` (kept for :data:`CACHED_RUNS` designs).

        Parameters
        ----------
        spec
            The design.
        structure
            With the summary's structural envelopes (a kept full run also answers a
            request without them).
        """
        answer = None
        with self._lock:
            for key in ((spec, True), (spec, structure)):
                if key in self._runs:
                    self._runs.move_to_end(key)
                    answer = self._runs[key]
                    break
        if answer is None:
            answer = self.worker.simulate(spec, structure)
            with self._lock:
                self._runs[(spec, structure)] = answer
                while len(self._runs) > CACHED_RUNS:
                    self._runs.popitem(last=False)
        if structure or "structure" not in answer["summary"]:
            return answer
        return {**answer, "summary": {k: v for k, v in answer["summary"].items()
                                      if k != "structure"}}

    def simulate(self, overrides: Any, max_points: Any = None, structure: Any = True,
                 extremes: Any = False, columns: Any = None) -> dict[str, Any]:
        """The answer of ``POST /api/simulate``.

        Parameters
        ----------
        overrides
            The design's overrides.
        max_points
            Most rows of the series to send (every k-th output point, the last kept);
            ``None`` sends every row of ``timeseries.csv``.
        structure
            ``False`` leaves out the summary's pin-force and link-load envelopes
            (``structure``; the page's choice while a slider is dragged: about half the
            time); every other number is the same.
        extremes
            With ``max_points``: send the rows that keep each column's highest and
            lowest value of every stretch of rows (:func:`extreme_rows`, the page's
            choice: a short peak stays visible) instead of every k-th row.
        columns
            Names of the series columns to send (``time`` always sent; the page's
            choice while a slider is dragged: those its plots in view draw), or
            ``None`` for all; the values sent are the same.

        Returns
        -------
        dict
            ``series`` (column -> list, SI, ``None`` for an empty CSV cell), ``summary``
            (``summary.json``), ``warnings`` (the summary's), ``columns`` (unit and
            meaning of each column sent), ``rows`` (``total``, ``sent``, ``stride``: k,
            or the stretch length with ``extremes``; ``extremes``), ``mechanism``
            (:func:`mechanism`), ``limits`` (:func:`motor_limits`), ``seconds`` (time to
            answer, s).

        Raises
        ------
        BondliftError
            A bad design (:meth:`design`); ``SimulationError`` for a failed run (its
            ``partial_run`` holds what was computed), ``TimeLimitError`` for one stopped
            by the time limit.
        """
        started = time.perf_counter()
        limit = _max_points(max_points)
        for name, flag in (("structure", structure), ("extremes", extremes)):
            if not isinstance(flag, bool):
                raise ModelError(f"must be true or false, got {flag!r}", name)
        wanted = _columns(columns)
        spec = self.design(overrides)
        try:
            answer = self.run(spec, structure)
        except BondliftError as exc:
            partial = getattr(exc, "partial_run", None)
            located = exc.located(self.label)
            if partial is not None:
                located.partial_run = self.document(spec, partial, limit,  # type: ignore[attr-defined]
                                                    started, extremes)
            raise located from None
        self.current = spec
        if wanted is not None:
            unknown = sorted(name for name in wanted if name not in answer["series"])
            if unknown:
                raise ModelError(f"no column {unknown[0]!r} in this lift's series; its "
                                 f"columns are {', '.join(answer['series'])}", "columns")
            kept = [name for name in answer["series"] if name == "time" or name in wanted]
            answer = {**answer, "series": {name: answer["series"][name] for name in kept},
                      "columns": {name: answer["columns"][name] for name in kept
                                  if name in answer["columns"]}}
        return self.document(spec, answer, limit, started, extremes)

    def document(self, spec: LiftSpec, answer: Mapping[str, Any], max_points: int | None,
                 started: float, extremes: bool = False) -> dict[str, Any]:
        """The JSON-ready answer of one run (see :meth:`simulate`).

        Parameters
        ----------
        spec
            The design.
        answer
            The worker's answer (:func:`~bondlift.explorer.worker.run_answer`).
        max_points
            Most rows to send, or ``None``.
        started
            When the request arrived (``time.perf_counter``, s).
        extremes
            Rows of :func:`extreme_rows` rather than every k-th.
        """
        series, stride, by_extremes = thinned(answer["series"], max_points, extremes)
        total = len(next(iter(answer["series"].values()))) if answer["series"] else 0
        summary = answer["summary"]
        return {"lift": spec.name, "series": series, "summary": summary,
                "warnings": list(summary.get("warnings", [])), "columns": answer["columns"],
                "rows": {"total": total, "sent": len(series.get("time", [])),
                         "stride": stride, "extremes": by_extremes},
                "mechanism": mechanism(spec, series), "limits": motor_limits(spec),
                "seconds": time.perf_counter() - started}

    def sizing(self, overrides: Any, lengths: Any = None) -> dict[str, Any]:
        """The sizing curve: peak and RMS motor torque against link length.

        Parameters
        ----------
        overrides
            The design's overrides.
        lengths
            Link lengths (m, numbers); default :data:`SIZING_POINTS` from the shortest
            that reaches the higher of the two heights (with 5 % to spare) to 1.6 times
            the design's.

        Returns
        -------
        dict
            ``rows`` (:meth:`SimulationWorker.sizing`), ``link_length`` (the design's, m).
        """
        spec = self.design(overrides)
        if spec.drive.type != "motor":
            raise ModelError("the sizing curve is of motor torque: this lift has a "
                             f"{spec.drive.type} drive", f"{self.label}: drive.type")
        chosen = _lengths(spec, lengths)
        try:
            rows = self.worker.sizing(spec, chosen)
        except BondliftError as exc:
            raise exc.located(self.label) from None
        return {"rows": rows, "link_length": spec.link.length}


def _columns(value: Any) -> set[str] | None:
    if value is None:
        return None
    if not isinstance(value, list) or len(value) > MAX_OVERRIDES or not all(
            isinstance(name, str) and len(name) <= MAX_TEXT for name in value):
        raise ModelError('give the columns as a list of names, e.g. ["time", '
                         '"platform_height"]', "columns")
    return set(value)


def _max_points(value: Any) -> int | None:
    if value is None:
        return None
    if isinstance(value, bool) or not isinstance(value, int) or value < 2:
        raise ModelError(f"must be a whole number of at least 2, got {value!r}", "max_points")
    return value


def _lengths(spec: LiftSpec, lengths: Any) -> list[float]:
    if lengths is None:
        top = max(spec.scenario.initial_height, spec.scenario.target_height)
        low = 1.05 * top / spec.stages
        high = max(1.6 * spec.link.length, 1.5 * low)
        return [float(v) for v in np.linspace(low, high, SIZING_POINTS)]
    ok = isinstance(lengths, list) and 1 <= len(lengths) <= MAX_SIZING_POINTS and all(
        isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v) and v > 0
        for v in lengths)
    if not ok:
        raise ModelError(f"give 1 to {MAX_SIZING_POINTS} positive link lengths in m, e.g. "
                         "[3, 3.5, 4]", "lengths")
    return [float(v) for v in lengths]
