"""Figures of a linear analysis: poles, Bode diagrams, the small-step comparison, and the
poles over the stroke; and :func:`write_linear_analysis`, which writes them with
``linear.json``.

Every function returns a :class:`matplotlib.figure.Figure` made by
:func:`~bondlift.reporting.plots.new_figure` (its own Agg canvas, no pyplot state).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import ArrayLike

from bondlift.io.files import atomic_write
from bondlift.numerics.linear import LinearSystem
from bondlift.reporting.plots import new_figure, save_figure
from bondlift.scissor.linear import StepComparison

ZERO_POLE = 1e-9  # |s| (1/s) below which an eigenvalue counts as an integrator at 0
CLOSE_UP = 20.0  # the close-up shows the poles within this factor of the slowest |s|


def pole_figure(system: LinearSystem, title: str = "") -> Figure:
    """The eigenvalues of A in the s-plane: all of them, and a close-up of the slowest.

    The close-up shows those within a factor :data:`CLOSE_UP` of the smallest non-zero
    ``|s|``. Eigenvalues at 0 (the parasitic formulation's body positions, which no
    force depends on) are counted in the legend.

    Parameters
    ----------
    system
        The linear model.
    title
        Figure title (default: the operating point).
    """
    poles = system.eigenvalues
    zero = np.abs(poles) < ZERO_POLE
    moving = poles[~zero]
    slowest = moving[np.abs(moving) <= CLOSE_UP * np.abs(moving).min()] if len(moving) \
        else moving
    figure = new_figure(10, 4.2)
    panels = figure.subplots(1, 2)
    for axis, shown in zip(panels, (moving, slowest), strict=True):
        axis.scatter(shown.real, shown.imag, marker="x", s=40, color="C3",
                     label=f"{len(shown)} poles")
        if zero.any():
            axis.scatter([0.0], [0.0], marker="o", facecolors="none", edgecolors="C0",
                         s=60, label=f"{int(zero.sum())} at s = 0")
        axis.axvline(0.0, color="0.5", lw=0.8)
        axis.axhline(0.0, color="0.5", lw=0.8)
        axis.set_xlabel("real part (1/s)")
        axis.set_ylabel("imaginary part (rad/s)")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize=8)
    panels[0].set_title("all poles")
    panels[1].set_title("the slowest")
    for pole in slowest:
        panels[1].annotate(f"{abs(pole) / (2 * np.pi):.3g} Hz", (pole.real, pole.imag),
                      textcoords="offset points", xytext=(4, 4), fontsize=7)
    figure.suptitle(title or f"poles: {system.operating_point.description}")
    figure.tight_layout()
    return figure


def bode_figure(system: LinearSystem, output: str = "platform_height",
                inputs: Sequence[str] | None = None, title: str = "",
                frequencies_hz: ArrayLike | None = None) -> Figure:
    """Magnitude and phase from each input to ``output`` against frequency (Hz).

    The magnitude is in output units per input unit (dB of that ratio).

    Parameters
    ----------
    system
        The linear model.
    output
        The output (default the platform height, m).
    inputs
        Input names; default every input.
    title
        Figure title (default: the operating point).
    frequencies_hz
        Frequencies (Hz); default a decade below the slowest to a decade above the
        fastest pole.
    """
    names = list(system.inputs if inputs is None else inputs)
    frequencies = _frequency_grid(system) if frequencies_hz is None else \
        np.asarray(frequencies_hz, float)
    figure = new_figure(8, 6)
    magnitude, phase = figure.subplots(2, 1, sharex=True)
    unit = {i.name: i.unit for i in system.input_details}
    for name in names:
        response = system.frequency_response(name, output, frequencies)
        with np.errstate(divide="ignore"):
            magnitude.semilogx(frequencies, 20 * np.log10(np.abs(response)),
                               label=f"{name} ({unit.get(name, '-') or '-'})")
        phase.semilogx(frequencies, np.degrees(np.unwrap(np.angle(response))), label=name)
    magnitude.set_ylabel(f"|{output}/input| (dB)")
    phase.set_ylabel("phase (deg)")
    phase.set_xlabel("frequency (Hz)")
    for axis in (magnitude, phase):
        axis.grid(True, which="both", alpha=0.3)
    magnitude.legend(loc="best", fontsize=8)
    figure.suptitle(title or f"Bode, inputs to {output}: {system.operating_point.description}")
    figure.tight_layout()
    return figure


def step_figure(comparison: StepComparison, title: str = "") -> Figure:
    """The linear model's response to a small step beside the nonlinear model's.

    Below them, their difference in percent of the step.

    Parameters
    ----------
    comparison
        From :func:`~bondlift.scissor.linear.step_comparison`.
    title
        Figure title (default: the step and the largest difference).
    """
    figure = new_figure(8, 5.5)
    response, difference = figure.subplots(2, 1, sharex=True,
                                           gridspec_kw={"height_ratios": [3, 1]})
    scale = 1e3 if comparison.output == "platform_height" else 1.0
    unit = "mm" if scale == 1e3 else "SI"
    response.plot(comparison.time, comparison.nonlinear * scale, lw=2.2, color="C0",
                  label="nonlinear model")
    response.plot(comparison.time, comparison.linear * scale, lw=1.2, ls="--", color="C3",
                  label="linear model")
    response.set_ylabel(f"change of {comparison.output} ({unit})")
    response.legend(loc="best")
    relative = 100 * (comparison.linear - comparison.nonlinear) / abs(comparison.amplitude)
    difference.plot(comparison.time, relative, color="C2")
    difference.set_ylabel("linear - nonlinear\n(% of the step)")
    difference.set_xlabel("time after the step (s)")
    for axis in (response, difference):
        axis.grid(True, alpha=0.3)
    step = f"{comparison.amplitude * scale:g} {unit}" if scale == 1e3 else \
        f"{comparison.amplitude:g}"
    figure.suptitle(title or f"step of {comparison.input} by {step}: largest difference "
                    f"{100 * comparison.largest_difference:.3g}% of the step")
    figure.tight_layout()
    return figure


def height_sweep_figure(heights: ArrayLike, systems: Sequence[LinearSystem],
                        title: str = "") -> Figure:
    """Poles, natural frequencies and damping ratios against platform height.

    Parameters
    ----------
    heights
        Platform heights (m).
    systems
        The linearisation at each height.
    title
        Figure title.
    """
    figure = new_figure(12, 4.5)
    plane, frequency, damping = figure.subplots(1, 3)
    values = np.atleast_1d(np.asarray(heights, float))
    colour_range = (float(values.min()), float(values.max()) + 1e-12)
    points = None
    for height, system in zip(values, systems, strict=True):
        poles = system.eigenvalues
        keep = np.abs(poles) >= ZERO_POLE
        points = plane.scatter(poles[keep].real, poles[keep].imag, c=np.full(keep.sum(), height),
                               vmin=colour_range[0], vmax=colour_range[1], cmap="viridis",
                               marker="x", s=25)
        upper = keep & (poles.imag >= 0)  # one of each conjugate pair
        frequency.scatter(np.full(upper.sum(), height), system.natural_frequencies_hz[upper],
                          color="C0", s=12)
        damping.scatter(np.full(upper.sum(), height), system.damping_ratios[upper],
                        color="C1", s=12)
    if points is not None:
        figure.colorbar(points, ax=plane, label="platform height (m)")
    plane.set_xlabel("real part (1/s)")
    plane.set_ylabel("imaginary part (rad/s)")
    plane.set_xscale("symlog", linthresh=1.0)
    frequency.set_yscale("log")
    frequency.set_xlabel("platform height (m)")
    frequency.set_ylabel("natural frequency (Hz)")
    damping.set_xlabel("platform height (m)")
    damping.set_ylabel("damping ratio")
    for axis in (plane, frequency, damping):
        axis.grid(True, which="both", alpha=0.3)
    figure.suptitle(title or "poles against platform height")
    figure.tight_layout()
    return figure


def write_linear_analysis(out: str | Path, systems: Sequence[LinearSystem],
                          heights: ArrayLike | None = None,
                          comparison: StepComparison | None = None, *,
                          name: str = "", figures: bool = True,
                          formats: Sequence[str] = ("png",),
                          bode_output: str | None = None) -> list[Path]:
    """Write ``linear.json`` and the figures of a linear analysis into ``out``.

    Parameters
    ----------
    out
        Output folder (created).
    systems
        One linearisation, or one per height of ``heights``.
    heights
        The platform heights (m) of a sweep; ``None`` for one operating point.
    comparison
        The small-step comparison at the (first) operating point, or ``None``.
    name
        The lift's name, for titles and the JSON.
    figures
        Also draw ``poles``, ``bode`` (inputs to one output), ``step`` (with a
        comparison) and, for a sweep, ``poles_vs_height``.
    formats
        Image formats of the figures (``"png"``, ``"svg"``).
    bode_output
        The output of the Bode diagram; default ``platform_height`` where there is one,
        else the first output.

    Returns
    -------
    list of Path
        The files written, ``linear.json`` first.

    Notes
    -----
    ``linear.json`` of one operating point holds :meth:`LinearSystem.to_dict`'s keys
    (``states``, ``inputs``, ``outputs``, ``A``, ``B``, ``C``, ``D``, ``eigenvalues`` as
    ``{"real", "imag"}``, ``natural_frequencies_hz``, ``damping_ratios``,
    ``operating_point``, ...), plus ``lift`` and, with a comparison, ``step_comparison``.
    A sweep holds ``lift``, ``heights`` (m) and ``systems``: one such record per height.
    """
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    if heights is None:
        document = {"lift": name, **systems[0].to_dict()}
    else:
        document = {"lift": name, "heights": [float(h) for h in np.atleast_1d(heights)],
                    "systems": [s.to_dict() for s in systems]}
    if comparison is not None:
        document["step_comparison"] = {
            "input": comparison.input, "output": comparison.output,
            "amplitude": comparison.amplitude,
            "largest_difference_relative": comparison.largest_difference,
            "time": comparison.time.tolist(), "linear": comparison.linear.tolist(),
            "nonlinear": comparison.nonlinear.tolist()}
    path = folder / "linear.json"
    with atomic_write(path) as handle:
        json.dump(document, handle, indent=1)
    written = [path]
    if not figures:
        return written
    first = systems[0]
    label = f"{name}: " if name else ""
    written += save_figure(pole_figure(first, f"{label}poles, "
                                              f"{first.operating_point.description}"),
                           folder / "poles", formats)
    target = bode_output or ("platform_height" if "platform_height" in first.outputs else
                             (first.outputs[0] if first.outputs else None))
    if target is not None and first.inputs:
        written += save_figure(bode_figure(first, target,
                                           title=f"{label}inputs to {target}, "
                                                 f"{first.operating_point.description}"),
                               folder / "bode", formats)
    if comparison is not None:
        written += save_figure(step_figure(comparison), folder / "step", formats)
    if heights is not None and len(systems) > 1:
        written += save_figure(height_sweep_figure(heights, systems,
                                                   f"{label}poles against platform height"),
                               folder / "poles_vs_height", formats)
    return written


def _frequency_grid(system: LinearSystem, points: int = 400) -> np.ndarray:
    moduli = np.abs(system.eigenvalues)
    moduli = moduli[moduli >= ZERO_POLE]
    if not len(moduli):
        return np.logspace(-3, 3, points)
    low, high = moduli.min() / (2 * np.pi) / 10, moduli.max() / (2 * np.pi) * 10
    return np.logspace(np.log10(low), np.log10(high), points)
