"""Pin forces of a run's time series, as numbers: columns by joint, resultants, peaks.

Kept apart from the plots (:mod:`bondlift.reporting.lift_plots` draws them) so that the
report, which tabulates them, needs no matplotlib.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

import numpy as np

Series = Mapping[str, np.ndarray]

PIN_FORCE = re.compile(r"^pin_force_(?P<joint>.+)_(?P<axis>[xy])$")


def pin_force_groups(series: Series) -> dict[str, dict[str, str]]:
    """``{joint: {"x": column, "y": column}}`` for every ``pin_force_<joint>_<axis>`` column.

    Joints keep the order of the columns (base to platform for a lift's time series); a
    joint may have one axis only (the platform roller carries vertical force only).

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    """
    joints: dict[str, dict[str, str]] = {}
    for name in series:
        match = PIN_FORCE.match(name)
        if match:
            joints.setdefault(match["joint"], {})[match["axis"]] = name
    return joints


def pin_force_magnitudes(series: Series) -> dict[str, np.ndarray]:
    """``{joint: |F| over time}`` (N), the resultant of each joint's components.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).
    """
    return {joint: np.sqrt(sum(np.asarray(series[c], dtype=float) ** 2
                               for c in axes.values()))
            for joint, axes in pin_force_groups(series).items()}


def pin_force_envelope(series: Series) -> list[dict[str, Any]]:
    """The largest resultant force of every joint over the output samples.

    Parameters
    ----------
    series
        The run's time series: column name to values (``timeseries.csv``'s columns).

    Returns
    -------
    list of dict
        Base to platform: ``joint``, ``peak`` (N), ``time`` (s) and ``height`` (m, the
        platform height then), ``minimum`` (N, the smallest resultant over the run).
    """
    if "time" not in series:
        raise KeyError("series has no column 'time'")
    time = np.asarray(series["time"], dtype=float)
    height = np.asarray(series["platform_height"], dtype=float) \
        if "platform_height" in series else None
    rows = []
    for joint, magnitude in pin_force_magnitudes(series).items():
        index = int(np.nanargmax(magnitude))
        rows.append({"joint": joint, "peak": float(magnitude[index]),
                     "time": float(time[index]),
                     "height": float(height[index]) if height is not None else float("nan"),
                     "minimum": float(np.nanmin(magnitude))})
    return rows
