"""The explorer's simulation process: compiled lifts kept warm, runs under a time limit.

The server never simulates in its own process: a design that makes the solver crawl
(a stiff pin, a tiny output step) would hold it. :class:`SimulationWorker` runs the
lift in a child process that keeps one compiled model per
:func:`~bondlift.scissor.simulation.lift_structure` (the studies' own cache,
:func:`~bondlift.scissor.studies.evaluate.prepared_for`), so a changed number only sets
parameters; a run that outlasts the time limit is stopped by ending the process, and a
fresh one is started (compiling again, from the native-code cache).

The messages between the two are tuples: to the child ``(kind, spec, options)`` with
``kind`` one of ``"warm"``, ``"simulate"``, ``"sizing"``; back ``("running",)`` once
the compiled model is ready (a new structure's functions compiled by a short move), then
``("done", answer)`` or ``("error", class name, message, where, partial)``: the time
limit counts from ``"running"``.
"""

from __future__ import annotations

import contextlib
import os
import socket
import subprocess
import sys
import threading
import time
import traceback
from collections.abc import Sequence
from multiprocessing.connection import Connection
from typing import Any

import bondlift.errors as error_types
from bondlift.errors import BondliftError, ModelError, SimulationError
from bondlift.scissor.spec import LiftSpec

TIME_LIMIT = 10.0
"""Seconds a run (or each design of a sizing curve) may take before it is stopped."""
COMPILE_LIMIT = 180.0
"""Seconds the worker may take to start, and to compile a lift structure it has not seen
together with that structure's first runs (which compile its output functions: the C
compiler runs once per structure and machine, then the cache answers)."""


class TimeLimitError(SimulationError):
    """A run took longer than the explorer's time limit and was stopped."""


class InternalError(BondliftError):
    """A bug met while running a design (not the design's fault); the worker goes on."""


def run_answer(spec: LiftSpec, lift_run: Any) -> dict[str, Any]:
    """What a run sends back: its series, summary document and column descriptions.

    Parameters
    ----------
    spec
        The lift that was run.
    lift_run
        Its :class:`~bondlift.scissor.simulation.LiftRun`.

    Returns
    -------
    dict
        ``series`` (column -> numpy array, SI, as ``timeseries.csv``), ``summary`` (as
        ``summary.json``), ``columns`` (as ``columns.json``).
    """
    from bondlift.scissor.outputs import column_descriptions, summary_document

    return {"series": dict(lift_run.series),
            "summary": summary_document(lift_run.summary, spec),
            "columns": column_descriptions(spec, lift_run.series)}


def _prepared(spec: LiftSpec) -> Any:
    from bondlift.numerics import native
    from bondlift.scissor.simulation import prepare
    from bondlift.scissor.studies.evaluate import prepared_for

    try:
        return prepared_for(spec)
    except ModelError as exc:
        if "prepare it separately" not in exc.message:
            raise
        # the cached model's coordinate partition does not suit this design: its own
        return prepare(spec, jit=native.wanted(True))


def every_column(spec: LiftSpec) -> list[str]:
    """Every time-series column a lift of ``spec``'s kind can have (a superset of its own).

    Parameters
    ----------
    spec
        The lift.
    """
    from bondlift.scissor.simulation import (
        ACTUATOR_COLUMNS,
        HYDRAULIC_COLUMNS,
        SERIES_COLUMNS,
        pin_force_columns,
    )

    return [*SERIES_COLUMNS, *ACTUATOR_COLUMNS, *HYDRAULIC_COLUMNS,
            *pin_force_columns(spec.stages, spec.scenario.formulation)]


_WARM: set[tuple] = set()  # the structures this worker has run both ways
WARM_DURATION = 0.05
"""Simulated time (s) of the short runs that compile a new structure's functions."""


def _warm(spec: LiftSpec, prepared: Any) -> None:
    """Compile the output and rate functions of a structure new to this worker.

    A structure's first runs compile them (native code: the C compiler, seconds); a
    short move of the same design, complete and quick, does it, as part of compiling,
    so the time limit is left for the run itself.
    """
    from bondlift.scissor.simulation import lift_structure, run, store_prepared
    from bondlift.scissor.spec import with_overrides

    structure = lift_structure(spec)
    if structure in _WARM:
        return
    scenario = spec.scenario
    short = min(scenario.duration, max(WARM_DURATION, 4 * scenario.output_step))
    brief = prepared.for_design(with_overrides(spec, {"scenario.duration": short}))
    # naming the columns (all of them) skips only the structural envelopes of the summary
    run(brief, columns=every_column(spec))
    run(brief)
    store_prepared(prepared)  # (compiled here: kept for later sessions and commands)
    _WARM.add(structure)


def _simulate(spec: LiftSpec, structure: bool, connection: Connection) -> dict[str, Any]:
    from bondlift.scissor.simulation import run

    prepared = _prepared(spec)
    _warm(spec, prepared)
    connection.send(("running",))
    lift_run = run(prepared) if structure else run(prepared, columns=every_column(spec))
    return run_answer(spec, lift_run)


def _sizing(spec: LiftSpec, lengths: Sequence[float], connection: Connection) -> list[dict]:
    from bondlift.scissor.studies.evaluate import evaluate

    _warm(spec, _prepared(spec))
    task = {"kind": "size"}
    # the first design compiles the study run's functions: it counts as compiling
    done = {0: evaluate(spec, {"link.length": float(lengths[0])}, task)} if lengths else {}
    connection.send(("running",))
    rows = []
    for index, length in enumerate(lengths):
        row = done.get(index) or evaluate(spec, {"link.length": float(length)}, task)
        rows.append({"link_length": float(length), "status": row["status"],
                     **{k: row["metrics"].get(k) for k in
                        ("peak_motor_torque", "rms_motor_torque", "peak_motor_current",
                         "static_holding_torque", "time_to_target")}})
    return rows


def _serve(connection: Connection) -> None:
    """The child's loop: answer each request until the pipe closes."""
    while True:
        try:
            kind, spec, options = connection.recv()
        except (EOFError, OSError):
            return
        try:
            if kind == "warm":
                _warm(spec, _prepared(spec))
                connection.send(("running",))
                answer: Any = None
            elif kind == "simulate":
                answer = _simulate(spec, options.get("structure", True), connection)
            else:
                answer = _sizing(spec, options["lengths"], connection)
            connection.send(("done", answer))
        except (BrokenPipeError, ConnectionResetError, EOFError):
            return  # the server went away (killed): nobody to answer
        except BondliftError as exc:
            partial = getattr(exc, "partial_run", None)
            connection.send(("error", type(exc).__name__, exc.message, exc.where,
                             run_answer(spec, partial) if partial is not None else None))
        except Exception as exc:  # a bug: say what it was, keep serving
            last = traceback.format_exception_only(type(exc), exc)[-1].strip()
            connection.send(("error", "InternalError", f"internal error: {last}",
                             "explorer", None))


def child_main(argv: Sequence[str]) -> int:
    """The child process: ``python -m bondlift.explorer.worker FD`` serves the socket FD.

    Parameters
    ----------
    argv
        The arguments: the file descriptor of the child's end of the socket pair.
    """
    connection = Connection(int(argv[0]))
    with contextlib.suppress(KeyboardInterrupt):  # the server is stopping
        _serve(connection)
    return 0


class SimulationWorker:
    """A child process that runs lifts, one request at a time, under a time limit.

    Parameters
    ----------
    base
        The lift compiled when the worker starts (so the first request is quick).
    time_limit
        Seconds a run may take (s); longer runs are stopped, the worker restarted.
    compile_limit
        Seconds allowed to start the worker and compile a new lift structure (s).
    """

    def __init__(self, base: LiftSpec, *, time_limit: float = TIME_LIMIT,
                 compile_limit: float = COMPILE_LIMIT) -> None:
        self.base = base
        self.time_limit = float(time_limit)
        self.compile_limit = float(compile_limit)
        self._lock = threading.Lock()
        self._process: subprocess.Popen | None = None
        self._connection: Connection | None = None
        self.restarts = 0
        self._warming = False

    # ------------------------------------------------------------ life cycle
    def start(self) -> None:
        """Start the child process and have it compile :attr:`base` (returns at once)."""
        with self._lock:
            self._start()

    def _start(self) -> None:
        # a fresh interpreter (no fork of a threaded server; unlike multiprocessing's
        # spawn, it never re-runs the caller's main script), talking over a socket pair
        ours, theirs = socket.socketpair()
        process = subprocess.Popen(
            [sys.executable, "-m", "bondlift.explorer.worker", str(theirs.fileno())],
            pass_fds=(theirs.fileno(),), stdin=subprocess.DEVNULL, env=dict(os.environ))
        theirs.close()
        self._process, self._connection = process, Connection(ours.detach())
        self._connection.send(("warm", self.base, {}))
        self._warming = True

    def _stop(self) -> None:
        process, connection = self._process, self._connection
        self._process = self._connection = None
        if connection is not None:
            connection.close()
        if process is not None and process.poll() is None:
            process.terminate()
            try:
                process.wait(5)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(5)

    def close(self) -> None:
        """End the child process."""
        with self._lock:
            self._stop()

    @property
    def alive(self) -> bool:
        """Whether the child process is running."""
        return self._process is not None and self._process.poll() is None

    # ------------------------------------------------------------ requests
    def simulate(self, spec: LiftSpec, structure: bool = True) -> dict[str, Any]:
        """Run ``spec`` as ``bondlift simulate`` does.

        Parameters
        ----------
        spec
            The lift.
        structure
            Also the summary's pin-force and link-load envelopes (``structure``, about
            half the run's time); without them the series and every other number are
            the same.

        Returns
        -------
        dict
            :func:`run_answer`.

        Raises
        ------
        TimeLimitError
            The run took longer than :attr:`time_limit` (s).
        SimulationError
            The solver failed or the mechanism neared a singular configuration;
            ``partial_run`` holds :func:`run_answer` of what was computed.
        BondliftError
            The design cannot be built (no static equilibrium, ...).
        """
        return self._call("simulate", spec, {"structure": bool(structure)}, self.time_limit)

    def sizing(self, spec: LiftSpec, lengths: Sequence[float]) -> list[dict]:
        """Peak and RMS motor torque of ``spec`` at each link length.

        Each design runs as a study's does
        (:func:`~bondlift.scissor.studies.evaluate.evaluate`); a design that fails has
        its reason in ``status``.

        Parameters
        ----------
        spec
            The lift.
        lengths
            Link lengths L (m).

        Returns
        -------
        list of dict
            Per length: ``link_length`` (m), ``status``, ``peak_motor_torque``,
            ``rms_motor_torque`` (N m), ``peak_motor_current`` (A),
            ``static_holding_torque`` (N m), ``time_to_target`` (s), ``None`` where not
            applicable.
        """
        return self._call("sizing", spec, {"lengths": [float(v) for v in lengths]},
                          self.time_limit * max(1, len(lengths)))

    def _call(self, kind: str, spec: LiftSpec, options: dict, limit: float) -> Any:
        with self._lock:
            if not self.alive:
                self._stop()
                self._start()
            if self._warming:  # the base lift's compile, started with the process
                self._warming = False
                reply = self._receive(self.compile_limit, "starting the simulation process")
                if reply[0] == "running":
                    self._receive(self.compile_limit, "starting the simulation process")
            assert self._connection is not None
            self._connection.send((kind, spec, options))
            self._receive(self.compile_limit, "compiling the lift")
            reply = self._receive(limit, "the run")
            return reply[1]

    def _receive(self, limit: float, phase: str) -> tuple:
        assert self._connection is not None
        deadline = time.monotonic() + limit
        try:
            ready = self._connection.poll(max(0.0, deadline - time.monotonic()))
            reply = self._connection.recv() if ready else None
        except (EOFError, OSError):
            code = self._process.poll() if self._process is not None else None
            self._restart()
            raise SimulationError(f"the simulation process ended unexpectedly (exit code "
                                  f"{code}) during {phase}; it has been restarted",
                                  "explorer") from None
        if reply is None:
            self._restart()
            raise TimeLimitError(
                f"{phase} took longer than the explorer's limit of {limit:g} s and was "
                "stopped (a very stiff or very long design?); change the design, or "
                "start 'bondlift explore' with a larger --time-limit", "explorer")
        if reply[0] == "error":
            _, name, message, where, partial = reply
            kind = InternalError if name == "InternalError" else \
                getattr(error_types, name, BondliftError)
            if not (isinstance(kind, type) and issubclass(kind, BondliftError)):
                kind = BondliftError
            error = kind(message, where)
            if partial is not None:
                error.partial_run = partial  # type: ignore[attr-defined]  # on SimulationError
            raise error
        return reply

    def _restart(self) -> None:
        self._stop()
        self.restarts += 1
        self._start()


if __name__ == "__main__":
    raise SystemExit(child_main(sys.argv[1:]))
