"""A self-contained HTML report of one or more lift runs.

One file, no external CSS, JS or images: plots and animations are embedded as base64
``data:`` URIs, every piece of text is escaped with :func:`html.escape`, and the file is
written atomically.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from bondlift.io.files import atomic_write

# metric name -> (description, unit); the order is the order of the metrics table. The
# extremes are those of the continuous solution (bondlift.numerics.dense), with their time
# in ``time_of_<metric>`` where the summary has it.
METRICS: dict[str, tuple[str, str]] = {
    "peak_motor_torque": ("peak motor torque", "N·m"),
    "rms_motor_torque": ("RMS motor torque over the run", "N·m"),
    "peak_motor_current": ("peak motor current", "A"),
    "rms_motor_current": ("RMS motor current over the run", "A"),
    "peak_motor_voltage": ("peak motor voltage", "V"),
    "peak_motor_speed": ("peak motor speed", "rad/s"),
    "peak_electrical_power": ("peak electrical power", "W"),
    "peak_platform_speed": ("peak platform speed", "m/s"),
    "overshoot": ("overshoot (% of the move)", "%"),
    "settling_time_2pct": ("settling time, 2 % band", "s"),
    "final_error": ("final height error", "m"),
    "energy_drawn": ("energy drawn from the supply", "J"),
    "itae": ("ITAE, integral of t |height error|", "m·s²"),
    "peak_cylinder_pressure": ("peak cylinder pressure", "Pa"),
    "peak_cylinder_force": ("peak cylinder force along its line", "N"),
    "peak_pump_power": ("peak hydraulic pump power p Q", "W"),
    "peak_descent_speed": ("peak descent speed of the platform", "m/s"),
    "descent_speed_after_rupture": ("peak descent speed after the hose rupture", "m/s"),
    "height_at_peak_cylinder_pressure": ("platform height at the peak cylinder pressure",
                                         "m"),
    "peak_rod_pressure": ("peak rod-side pressure (double acting)", "Pa"),
    "lowest_rod_pressure": ("lowest rod-side pressure (double acting; < 0 a suction)",
                            "Pa"),
    "pump_energy": ("work of the pump, integral of p Q", "J"),
}
# keys of a summary that are not metrics (shown elsewhere)
_NOT_METRICS = {"warnings", "status", "scenario", "lift", "formulation", "application",
                "partial"}
# run statuses shown as good (bondlift.numerics.result.Result.status and synonyms)
_GOOD_STATUS = {"complete", "ok", "success", "succeeded"}

MIME = {".png": "image/png", ".gif": "image/gif", ".svg": "image/svg+xml",
        ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}

STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 62em;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { border-bottom: 2px solid #446; padding-bottom: .2em; }
h2 { margin-top: 2em; border-bottom: 1px solid #bbb; }
table { border-collapse: collapse; margin: .6em 0 1.2em; }
th, td { border: 1px solid #ccc; padding: .25em .7em; text-align: left; }
th { background: #eef; }
td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
td.when { white-space: nowrap; }
td.key { font-family: monospace; }
.warnings { background: #fff4d6; border-left: 5px solid #e0a000; padding: .5em 1em;
            margin: .8em 0; }
.warnings li { color: #7a4b00; }
.ok { color: #1d6b2a; font-weight: bold; }
.bad { color: #a3161b; font-weight: bold; }
figure { margin: 1em 0; }
figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { font-size: .9em; color: #555; }
.meta { color: #666; font-size: .9em; }
"""


def _text(value: Any) -> str:
    return html.escape(str(value), quote=True)


def format_value(value: Any) -> str:
    """A readable, unescaped text form of a parameter or metric value.

    Parameters
    ----------
    value
        A number, flag, text, list or ``None``.
    """
    if value is None:
        return "n/a"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        if math.isnan(value):
            return "NaN"
        return f"{value:.6g}"
    if isinstance(value, (list, tuple)):
        return ", ".join(format_value(item) for item in value)
    return str(value)


def flatten(parameters: Mapping[str, Any], prefix: str = "") -> list[tuple[str, Any]]:
    """``[("a.b.c", value), ...]`` for a nested dict; lists of dicts get index keys.

    Parameters
    ----------
    parameters
        A nested mapping (dicts, lists of dicts, values).
    prefix
        Key prefix of every row (used by the recursion).
    """
    rows: list[tuple[str, Any]] = []
    for key, value in parameters.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            rows += flatten(value, f"{name}.") if value else [(name, "{}")]
        elif isinstance(value, (list, tuple)) and any(isinstance(v, Mapping) for v in value):
            for index, item in enumerate(value):
                if isinstance(item, Mapping):
                    rows += flatten(item, f"{name}.{index}.")
                else:
                    rows.append((f"{name}.{index}", item))
        else:
            rows.append((name, value))
    return rows


def data_uri(path: str | Path) -> str:
    """``data:<mime>;base64,...`` of an image file (PNG, GIF, SVG, JPEG).

    Parameters
    ----------
    path
        The image file.
    """
    file = Path(path)
    mime = MIME.get(file.suffix.lower())
    if mime is None:
        raise ValueError(f"cannot embed {file}: unknown image type {file.suffix!r}")
    return f"data:{mime};base64,{base64.b64encode(file.read_bytes()).decode('ascii')}"


def figure_html(path: str | Path, caption: str | None = None) -> str:
    """An embedded image with its caption (default: the file name in words).

    Parameters
    ----------
    path
        The image file, embedded as a data URI.
    caption
        The caption; ``None`` for the file name in words.
    """
    path = Path(path)
    caption = caption if caption is not None else path.stem.replace("_", " ")
    return (f'<figure><img src="{data_uri(path)}" alt="{_text(caption)}">'
            f"<figcaption>{_text(caption)}</figcaption></figure>")


_figure = figure_html


def table_html(header: Sequence[str] | None, rows: Iterable[Sequence[Any]],
               numeric: Sequence[bool] | None = None) -> str:
    """An HTML table of ``rows``; ``""`` when there are none (no empty table).

    Parameters
    ----------
    header
        Column names, or ``None`` for a table of key-value rows without one.
    rows
        The rows, values shown with :func:`format_value` (escaped).
    numeric
        Per column, right-align it (default: columns whose first value is a number).
    """
    rows = [list(row) for row in rows]
    if not rows:
        return ""
    if numeric is None:
        numeric = [isinstance(v, int | float) and not isinstance(v, bool) for v in rows[0]]
    head = "" if header is None else \
        "<tr>" + "".join(f"<th>{_text(name)}</th>" for name in header) + "</tr>"
    cells = ('<td class="num">' if right else "<td>" for right in numeric)
    opening = list(cells)
    body = "".join(
        "<tr>" + "".join(f"{start}{_text(format_value(value))}</td>"
                         for value, start in zip(row, opening, strict=True)) + "</tr>"
        for row in rows)
    return f"<table>{head}{body}</table>"


def parameters_table(parameters: Mapping[str, Any],
                     units: Mapping[str, str] | None = None) -> str:
    """The flattened parameters as a table: ``key.path | value [| unit]``.

    Parameters
    ----------
    parameters
        The parameters (nested, flattened with :func:`flatten`).
    units
        Unit by flattened key; given, a unit column is added.
    """
    rows = flatten(parameters)
    if not rows:
        return ""
    if units is None:
        body = "".join(f'<tr><td class="key">{_text(key)}</td>'
                       f"<td>{_text(format_value(value))}</td></tr>" for key, value in rows)
        return f"<table><tr><th>parameter</th><th>value</th></tr>{body}</table>"
    body = "".join(f'<tr><td class="key">{_text(key)}</td>'
                   f'<td class="num">{_text(format_value(value))}</td>'
                   f"<td>{_text(units.get(key, ''))}</td></tr>" for key, value in rows)
    return f"<table><tr><th>parameter</th><th>value</th><th>unit</th></tr>{body}</table>"


def _parameters_table(parameters: Mapping[str, Any]) -> str:
    return parameters_table(parameters) or "<p>No parameters given.</p>"


def metrics_table(summary: Mapping[str, Any], exclude: Iterable[str] = ()) -> str:
    """The summary's metrics, known ones first with meaning and unit; or ``""``.

    Parameters
    ----------
    summary
        The run's summary: metric name to value.
    exclude
        Metric names left out.
    """
    skipped = set(exclude)
    return _metrics_table({k: v for k, v in summary.items() if k not in skipped})


def _metrics_table(summary: Mapping[str, Any]) -> str:
    # the known metrics first, in order, with units; then anything else (e.g. the solver
    # statistics, a nested dict shown as solver.steps, ...) without units
    # a metric that does not apply (None: a motor's torque on a hydraulic lift) is left out
    entries = [(name, summary[name]) for name in METRICS
               if name in summary and summary[name] is not None]
    times = {f"time_of_{name}" for name in METRICS}
    extra = {k: v for k, v in summary.items()
             if k not in METRICS and k not in _NOT_METRICS and k not in times
             and not k.startswith("time_of_")}
    entries += flatten(extra)
    if not entries:
        return ""
    rows = []
    for name, value in entries:
        description, unit = METRICS.get(name, ("", ""))
        when = summary.get(f"time_of_{name}")
        at = f"t = {when:.4g} s" if isinstance(when, int | float) else ""
        rows.append(f'<tr><td class="key">{_text(name)}</td><td>{_text(description)}</td>'
                    f'<td class="num">{_text(format_value(value))}</td>'
                    f'<td>{_text(unit)}</td><td class="when">{_text(at)}</td></tr>')
    return ("<table><tr><th>metric</th><th>meaning</th><th>value</th><th>unit</th>"
            "<th>when</th></tr>" + "".join(rows) + "</table>")


def warnings_html(warnings: Iterable[Any]) -> str:
    """The warnings as a highlighted list; ``""`` when there are none.

    Parameters
    ----------
    warnings
        The warning texts (escaped).
    """
    items = [f"<li>{_text(warning)}</li>" for warning in warnings]
    if not items:
        return ""
    return ('<div class="warnings"><strong>Warnings</strong><ul>' + "".join(items)
            + "</ul></div>")


_warnings = warnings_html


def status_html(status: Any) -> str:
    """The run status, green when good, red otherwise.

    Parameters
    ----------
    status
        The run status (``complete``, ``ok``, ``failed``, ...).
    """
    status_class = "ok" if str(status).lower() in _GOOD_STATUS else "bad"
    return f'<span class="{status_class}">{_text(status)}</span>'


def _run_section(name: str, run: Mapping[str, Any]) -> str:
    summary = run.get("summary") or {}
    status = summary.get("status")
    parts = [f"<h2>Run: {_text(name)}</h2>"]
    meta = []
    if summary.get("scenario") is not None:
        meta.append(f"scenario <strong>{_text(summary['scenario'])}</strong>")
    if status is not None:
        meta.append(f"status {status_html(status)}")
    if meta:
        parts.append(f"<p>{', '.join(meta)}</p>")
    parts.append(warnings_html(summary.get("warnings") or []))
    parts.append(_metrics_table(summary))
    for path in run.get("figures") or []:
        parts.append(_figure(Path(path)))
    animation = run.get("animation")
    if animation is not None:
        parts.append(_figure(Path(animation), "animation of the mechanism"))
    return "\n".join(part for part in parts if part)


def page_html(title: str, body: Iterable[str]) -> str:
    """A complete HTML document: ``title`` as heading, then the non-empty ``body`` parts.

    Parameters
    ----------
    title
        The page title and heading.
    body
        HTML parts of the page; empty ones are left out.
    """
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_text(title)}</title><style>{STYLE}</style></head><body>",
        f"<h1>{_text(title)}</h1>",
        *(part for part in body if part),
        "</body></html>\n",
    ]
    return "\n".join(parts)


def render_report(title: str, runs: Mapping[str, Mapping[str, Any]],
                  parameters: Mapping[str, Any], images: Iterable[Path] | None = None) -> str:
    """The HTML text of :func:`write_report` (deterministic: no time stamp).

    Parameters
    ----------
    title, runs, parameters, images
        As for :func:`write_report`.
    """
    body = ['<p class="meta">Generated by bondlift.</p>', "<h2>Parameters</h2>",
            _parameters_table(parameters)]
    images = list(images or [])
    if images:
        body.append("<h2>Figures</h2>")
        body += [figure_html(Path(path)) for path in images]
    body += [_run_section(name, run) for name, run in runs.items()]
    return page_html(title, body)


def write_report(path: str | Path, title: str, runs: Mapping[str, Mapping[str, Any]],
                 parameters: Mapping[str, Any], images: list[Path] | None = None) -> Path:
    """Write a single self-contained HTML report.

    Parameters
    ----------
    path
        Output ``.html`` (written atomically).
    title
        Report title.
    runs
        ``{name: {"summary": summary, "figures": [png, ...], "animation": gif or None}}``;
        ``summary`` holds the metrics (SI; overshoot in percent; ``None`` when not
        applicable), ``warnings``, ``status`` (``"complete"`` shown as good, anything
        else highlighted) and ``scenario``; further keys (e.g. ``solver`` statistics) are
        listed after the metrics.
    parameters
        The lift description, a nested dict; shown flattened as ``key.path | value``.
    images
        Further images shown before the runs (e.g. a comparison plot).

    Returns
    -------
    Path
        ``path``.
    """
    text = render_report(title, runs, parameters, images)
    target = Path(path)
    with atomic_write(target, "w", encoding="utf-8") as handle:
        handle.write(text)
    return target
