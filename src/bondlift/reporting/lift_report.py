"""The HTML report of lift runs, built from the :class:`~bondlift.scissor.outputs.Artifacts`
they wrote (never from the files found in a folder).

Sections: how the report was made (bondlift version, date, command line, and per run
its formulation, solver and tolerances), the lift's parameters with their units and
sources, any further sections (the demo's comparisons and sizing), then one section
per run: warnings (only if any), the summary metrics, the pin-force envelope, the
figures by role and the animation.
"""

from __future__ import annotations

import csv
import html
import shlex
import sys
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from bondlift.io.files import atomic_write
from bondlift.reporting.outputs import caption
from bondlift.reporting.pin_forces import pin_force_envelope
from bondlift.reporting.report import (
    figure_html,
    flatten,
    metrics_table,
    page_html,
    status_html,
    table_html,
    warnings_html,
)
from bondlift.scissor.outputs import Artifacts
from bondlift.scissor.spec import _SCHEMA, LiftSpec, lift_to_dict

_UNIT_TEXT = {"dimensionless": "–", "m/s^2": "m/s²", "kg*m^2": "kg·m²", "N*m": "N·m",
              "N*m/A": "N·m/A", "N*s/m": "N·s/m", "N*m*s/rad": "N·m·s/rad", "ohm": "Ω"}
_NOT_PARAMETERS = ("scissor_lift.description", "scissor_lift.sources")


@dataclass(frozen=True)
class RunMetadata:
    """How a report came about.

    Attributes
    ----------
    version
        The bondlift version.
    date
        When the runs were made (ISO 8601, UTC, to the second).
    command
        The command line, as it could be typed again.
    """

    version: str
    date: str
    command: str

    @classmethod
    def now(cls, argv: Sequence[str] | None = None) -> RunMetadata:
        """The metadata of this process: its version, the time now, ``argv`` (default
        ``sys.argv``)."""
        from bondlift import __version__

        words = list(sys.argv if argv is None else argv)
        if words:
            words[0] = Path(words[0]).name
        stamp = datetime.now(UTC).replace(microsecond=0).isoformat()
        return cls(__version__, stamp, shlex.join(words))


@dataclass(frozen=True)
class Section:
    """A section of the report before the runs.

    Attributes
    ----------
    title
        Heading.
    paragraphs
        Text, one string per paragraph (escaped when rendered).
    tables
        HTML of tables (:func:`bondlift.reporting.report.table_html`).
    figures
        (PNG path, caption) pairs.
    """

    title: str
    paragraphs: tuple[str, ...] = ()
    tables: tuple[str, ...] = ()
    figures: tuple[tuple[Path, str], ...] = field(default_factory=tuple)

    def html(self) -> str:
        parts = [f"<h2>{_escape(self.title)}</h2>"]
        parts += [f"<p>{_escape(text)}</p>" for text in self.paragraphs]
        parts += [table for table in self.tables if table]
        parts += [figure_html(path, text) for path, text in self.figures]
        return "\n".join(parts)


def _escape(text: str) -> str:
    return html.escape(text, quote=True)


def unit_text(unit: str | None) -> str:
    """A schema unit as shown in the report (``m/s^2`` -> ``m/s²``, none -> ``""``).

    Parameters
    ----------
    unit
        A unit as the lift-file schema writes it, or ``None``.
    """
    if unit is None:
        return ""
    return _UNIT_TEXT.get(unit, unit)


def parameter_rows(spec: LiftSpec) -> list[tuple[str, Any, str]]:
    """(key, value, unit) of every lift parameter, units from the lift-file schema.

    Parameters
    ----------
    spec
        The lift.
    """
    rows = []
    for key, value in flatten(lift_to_dict(spec)):
        if key in _NOT_PARAMETERS:
            continue
        unit, _ = _SCHEMA.get(key, (None, ""))
        rows.append((key, value, unit_text(unit)))
    return rows


def read_timeseries(path: str | Path) -> dict[str, np.ndarray]:
    """A ``timeseries.csv`` back as columns (empty cells NaN).

    Parameters
    ----------
    path
        The ``timeseries.csv`` file.
    """
    with open(path, newline="", encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    header, body = rows[0], rows[1:]
    values = np.array([[float(v) if v else np.nan for v in row] for row in body], float)
    values = values.reshape(len(body), len(header))
    return {name: values[:, index] for index, name in enumerate(header)}


def _metadata_html(metadata: RunMetadata, spec: LiftSpec,
                   summaries: Mapping[str, Mapping[str, Any]]) -> str:
    about = table_html(None, [
        ("bondlift version", metadata.version), ("date (UTC)", metadata.date),
        ("command line", metadata.command), ("lift", spec.name),
        ("application", getattr(spec, "application", "lifting_table"))], numeric=(False, False))
    rows = []
    for name, summary in summaries.items():
        solver = summary.get("solver") or {}
        method = solver.get("solver", "")
        if solver.get("integrator"):  # the CVODES path: the native driver or CasADi's
            method = f"{method} ({solver['integrator']})"
        rows.append((name, summary.get("formulation", ""), method,
                     solver.get("rtol"), solver.get("atol"), solver.get("steps"),
                     solver.get("states"), solver.get("wall_time"),
                     summary.get("status", "")))
    runs = table_html(("run", "formulation", "solver", "rtol", "atol", "steps", "states",
                       "wall time (s)", "status"), rows,
                      numeric=(False, False, False, True, True, True, True, True, False))
    return "<h2>How this report was made</h2>\n" + about + "\n" + runs


def _parameters_html(spec: LiftSpec) -> str:
    parts = ["<h2>Lift parameters</h2>"]
    if spec.description:
        parts.append(f"<p>{_escape(spec.description)}</p>")
    parts.append(table_html(("parameter", "value", "unit"), parameter_rows(spec),
                            numeric=(False, True, False)))
    if spec.sources:
        parts.append("<p>Where the numbers come from:</p><ul>"
                     + "".join(f"<li>{_escape(source)}</li>" for source in spec.sources)
                     + "</ul>")
    return "\n".join(parts)


def _pin_table(artifacts: Artifacts) -> str:
    """The pin-force envelope over the output samples (a summary without ``structure``)."""
    if artifacts.timeseries is None or not artifacts.timeseries.exists():
        return ""
    rows = [(row["joint"], row["peak"] / 1e3, row["time"], row["height"], row["minimum"] / 1e3)
            for row in pin_force_envelope(read_timeseries(artifacts.timeseries))]
    table = table_html(("joint", "peak |F| (kN)", "at t (s)", "at H (m)",
                        "smallest |F| (kN)"), rows)
    if not table:
        return ""
    return ("<h3>Pin-force envelope</h3><p>The largest resultant force of every pin over "
            "the output samples (columns <code>pin_force_&lt;joint&gt;_x/_y</code>, "
            "described in <code>columns.json</code>: the force on the joint's second body "
            "by its first, global frame, N).</p>" + table)


def _extreme(entry: Mapping[str, Any] | None, scale: float) -> tuple[Any, Any, Any]:
    if not isinstance(entry, Mapping):
        return None, None, None
    value = entry.get("value", entry.get("magnitude"))
    return (None if value is None else value / scale, entry.get("position"), entry.get("time"))


def _structure_html(structure: Mapping[str, Any]) -> str:
    """Pin forces and link loads of the summary's ``structure`` (continuous solution)."""
    pins = structure.get("pin_forces") or {}
    pin_rows = [(joint, entry.get("max_force", 0.0) / 1e3, entry.get("time"),
                 entry.get("platform_height"))
                for joint, entry in pins.items() if isinstance(entry, Mapping)]
    links = structure.get("links") or {}
    link_rows = []
    for name, entry in links.items():
        if not isinstance(entry, Mapping):
            continue
        moment, at, when = _extreme(entry.get("max_bending_moment"), 1e3)
        axial, _, _ = _extreme(entry.get("max_axial_force"), 1e3)
        shear, _, _ = _extreme(entry.get("max_shear_force"), 1e3)
        link_rows.append((name, moment, at, when, axial, shear))
    parts = []
    pin_table = table_html(("joint", "peak resultant |F| (kN)", "at t (s)", "at H (m)"),
                           pin_rows, numeric=(False, True, True, True))
    if pin_table:
        parts.append("<h3>Pin forces</h3><p>The largest resultant force of every pin over the "
                     "move, from the continuous solution. The time-series columns "
                     "<code>pin_force_&lt;joint&gt;_x/_y</code> (see <code>columns.json</code>) "
                     "are the force on the joint's second body by its first, in the global "
                     "frame, in N.</p>" + pin_table)
    link_table = table_html(("link", "largest bending moment (kN·m)", "at a (m, from the "
                             "centre)", "at t (s)", "largest axial force (kN)",
                             "largest shear force (kN)"), link_rows,
                            numeric=(False, True, True, True, True, True))
    if link_table:
        parts.append("<h3>Link loads</h3><p>Largest bending moment, axial and shear force "
                     "along each link over the move (signed: the value at the extreme).</p>"
                     + link_table)
    return "\n".join(parts)


def run_section_html(name: str, artifacts: Artifacts) -> str:
    """The section of one run: status, warnings, metrics, pin forces, figures.

    Parameters
    ----------
    name
        The run's name, its section heading.
    artifacts
        What the run wrote (summary, data and figure files).
    """
    summary = artifacts.read_summary()
    parts = [f"<h2>Run: {_escape(name)}</h2>"]
    meta = []
    if summary.get("scenario"):
        meta.append(f"scenario <strong>{_escape(str(summary['scenario']))}</strong>")
    if summary.get("status") is not None:
        meta.append(f"status {status_html(summary['status'])}")
    if meta:
        parts.append(f"<p>{', '.join(meta)}</p>")
    parts.append(warnings_html(summary.get("warnings") or []))
    table = metrics_table(summary, exclude=("solver", "structure"))
    if table:
        parts.append("<h3>Summary</h3><p>Peaks, RMS values and integrals of the continuous "
                     "solution, with the time each peak occurs.</p>" + table)
    structure = summary.get("structure")
    loads = _structure_html(structure) if isinstance(structure, Mapping) else ""
    parts.append(loads or _pin_table(artifacts))
    for role, path in artifacts.figures.items():
        parts.append(figure_html(path, caption(role)))
    if artifacts.animation is not None:
        parts.append(figure_html(artifacts.animation, "animation of the mechanism"))
    return "\n".join(part for part in parts if part)


def render_lift_report(spec: LiftSpec, runs: Mapping[str, Artifacts], *,
                       metadata: RunMetadata, title: str | None = None,
                       sections: Iterable[Section] = ()) -> str:
    """The HTML text of :func:`write_lift_report`.

    Parameters
    ----------
    spec, runs, metadata, title, sections
        As for :func:`write_lift_report`.
    """
    summaries = {name: artifacts.read_summary() for name, artifacts in runs.items()}
    body = [_metadata_html(metadata, spec, summaries), _parameters_html(spec)]
    body += [section.html() for section in sections]
    body += [run_section_html(name, artifacts) for name, artifacts in runs.items()]
    return page_html(title or f"bondlift: {spec.name}", body)


def write_lift_report(path: str | Path, spec: LiftSpec, runs: Mapping[str, Artifacts], *,
                      metadata: RunMetadata, title: str | None = None,
                      sections: Iterable[Section] = ()) -> Path:
    """Write the self-contained HTML report of ``runs`` (atomically).

    Parameters
    ----------
    path
        Output ``.html``.
    spec
        The lift (its parameters table; a run of a variant of it has its own scenario
        in its summary).
    runs
        Run name -> the :class:`Artifacts` its outputs were written as; only the files
        they name are shown.
    metadata
        Version, date and command line.
    title
        Heading (default ``bondlift: <lift name>``).
    sections
        Further sections, shown before the runs.

    Returns
    -------
    Path
        ``path``.
    """
    text = render_lift_report(spec, runs, metadata=metadata, title=title, sections=sections)
    target = Path(path)
    with atomic_write(target, "w", encoding="utf-8") as handle:
        handle.write(text)
    return target
