"""Plots of results. Functions return matplotlib figures; saving is separate."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display is assumed
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from bondlift.io.files import atomic_write  # noqa: E402
from bondlift.numerics.result import Result  # noqa: E402


def plot_result(result: Result, columns: Sequence[str], title: str | None = None) -> Figure:
    """One panel per column against time.

    Parameters
    ----------
    result
        A simulation result.
    columns
        Names to plot (efforts, flows, states, signals).
    title
        Figure title (default: the model name).

    Returns
    -------
    matplotlib.figure.Figure
    """
    count = max(len(columns), 1)
    figure, axes = plt.subplots(count, 1, sharex=True, figsize=(7, 1.9 * count + 0.8),
                                squeeze=False)
    for axis, name in zip(axes[:, 0], columns, strict=False):
        axis.plot(result.time, result[name], lw=1.4)
        axis.set_ylabel(name)
        axis.grid(True, alpha=0.3)
    axes[-1, 0].set_xlabel("time (s)")
    figure.suptitle(title or result.model.system.name)
    figure.tight_layout()
    return figure


def save_figure(figure: Figure, stem: str | Path,
                formats: Sequence[str] = ("png", "svg")) -> list[Path]:
    """Save ``figure`` as ``stem.png`` and ``stem.svg`` (atomically); close it."""
    paths = []
    for extension in formats:
        path = Path(f"{stem}.{extension}")
        with atomic_write(path, "wb") as handle:
            figure.savefig(handle, format=extension, dpi=120)
        paths.append(path)
    plt.close(figure)
    return paths
