"""The designs of a study: grids and Latin hypercube samples of lift-file keys.

A *design* is a mapping ``{key: value}`` of lift-file overrides (keys as
:func:`~bondlift.scissor.spec.with_overrides` takes them, named as the user gave
them: ``link_length``, ``platform.mass``, ``controller.kp``); the study's base lift
with these overrides is the design's lift. Its *key* (a hash of the base lift, the
overrides and what is asked of the run) names it in the result store, so a design is
computed once however often the study is started.
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from bondlift.errors import ModelError
from bondlift.io.liftfile import key_of, read_quantity, record_fields
from bondlift.scissor.spec import (
    ALIASES,
    ROOT,
    LiftSpec,
    lift_to_dict,
    override_path,
    with_overrides,
)
from bondlift.units import to_si

Design = dict[str, float]

MAX_DESIGNS = 100_000
"""Designs in one study at the most: a grid's product of values, a sample's size, a
tuning's runs. Checked before anything is allocated; raise it with ``--max-designs N``
or the environment variable ``BONDLIFT_MAX_DESIGNS=N`` (docs/limits.md)."""

MAX_DESIGNS_VARIABLE = "BONDLIFT_MAX_DESIGNS"


def design_limit(given: int | None = None) -> int:
    """The most designs a study may have: ``given``, else the environment's, else the default.

    Parameters
    ----------
    given
        A limit from the command line (``--max-designs``), or ``None``.

    Returns
    -------
    int
        :data:`MAX_DESIGNS` unless ``given`` or ``BONDLIFT_MAX_DESIGNS`` says otherwise.

    Raises
    ------
    ModelError
        A limit that is not a whole number of at least 1.
    """
    where, value = ("--max-designs", given) if given is not None else \
        (MAX_DESIGNS_VARIABLE, os.environ.get(MAX_DESIGNS_VARIABLE))
    if value is None or value == "":
        return MAX_DESIGNS
    try:
        limit = int(value)
    except (TypeError, ValueError):
        raise ModelError(f"must be a whole number of designs, got {str(value)[:40]!r}",
                         where) from None
    if limit < 1:
        raise ModelError(f"must be at least 1, got {limit}", where)
    return limit


def check_design_count(count: int, limit: int, where: str) -> None:
    """Refuse ``count`` designs beyond ``limit``, saying how to raise it.

    Parameters
    ----------
    count
        Designs asked for.
    limit
        The most allowed (:func:`design_limit`).
    where
        The option that asked, for the message.

    Raises
    ------
    ModelError
        ``count > limit``.
    """
    if count > limit:
        raise ModelError(f"{count:,} designs is more than the limit of {limit:,}; give fewer "
                         f"values, or raise the limit with --max-designs N (or "
                         f"{MAX_DESIGNS_VARIABLE}=N) if you mean it", where)


@dataclass(frozen=True)
class Axis:
    """One varied key: grid values, or a range to sample.

    Attributes
    ----------
    key
        The lift-file key as given (``link_length``, ``platform.mass``).
    values
        Grid values (SI), or ``None`` for a range.
    low, high
        The sampled range (SI), or ``None`` for a grid.
    """

    key: str
    values: tuple[float, ...] | None = None
    low: float | None = None
    high: float | None = None


def _split(text: str, option: str) -> tuple[str, str]:
    key, sep, value = str(text).partition("=")
    if not sep or not key.strip() or not value.strip():
        raise ModelError(f"{text!r} is not KEY=VALUES (e.g. link_length=3:5:9)", option)
    return key.strip(), value.strip()


def _number(text: str, where: str) -> float:
    value = to_si(text.strip(), where)
    if not math.isfinite(value):
        raise ModelError(f"must be a finite number, got {text!r}", where)
    return value


def parse_grid(text: str, option: str = "--grid", limit: int | None = None) -> Axis:
    """``KEY=FROM:TO:N`` (N values, ends included), ``KEY=a,b,c`` or ``KEY=v``.

    Parameters
    ----------
    text
        The option's value.
    option
        The option, for messages.
    limit
        The most values (:func:`design_limit` by default), checked before they exist.

    Returns
    -------
    Axis
    """
    key, value = _split(text, option)
    where = f"{option} {key}"
    if ":" in value:
        parts = value.split(":")
        if len(parts) != 3:
            raise ModelError(f"{value!r} is not FROM:TO:N (e.g. 3:5:9)", where)
        try:
            count = int(parts[2])
        except ValueError:
            raise ModelError(f"N must be a whole number, got {parts[2]!r}", where) from None
        if count < 1:
            raise ModelError(f"N must be at least 1, got {count}", where)
        check_design_count(count, design_limit() if limit is None else limit, where)
        start, stop = _number(parts[0], where), _number(parts[1], where)
        values = np.linspace(start, stop, count) if count > 1 else np.array([start])
        return Axis(key, tuple(float(v) for v in values))
    items = value.split(",")
    check_design_count(len(items), design_limit() if limit is None else limit, where)
    return Axis(key, tuple(_number(v, where) for v in items))


def parse_range(text: str, option: str = "--vary") -> Axis:
    """``KEY=FROM:TO``: a range to sample.

    Parameters
    ----------
    text
        The option's value.
    option
        The option, for messages.

    Returns
    -------
    Axis
    """
    key, value = _split(text, option)
    where = f"{option} {key}"
    parts = value.split(":")
    if len(parts) != 2:
        raise ModelError(f"{value!r} is not FROM:TO (e.g. 3:5); with --samples each --vary "
                         "is a range", where)
    low, high = _number(parts[0], where), _number(parts[1], where)
    if not high > low:
        raise ModelError(f"TO must exceed FROM, got {value!r}", where)
    return Axis(key, low=low, high=high)


def grid_designs(axes: Sequence[Axis], limit: int | None = None) -> list[Design]:
    """Every combination of the axes' values (the first axis varies slowest).

    Parameters
    ----------
    axes
        The axes of the grid.
    limit
        The most designs (:func:`design_limit` by default): the product of the axes'
        sizes is checked before the combinations are made.

    Returns
    -------
    list of dict

    Raises
    ------
    ModelError
        More designs than ``limit``, a key varied twice, or no key.
    """
    _distinct(axes)
    sizes = [len(a.values or ()) for a in axes]
    check_design_count(math.prod(sizes), design_limit() if limit is None else limit,
                       " x ".join(f"{a.key} ({n})" for a, n in zip(axes, sizes, strict=True)))
    return [dict(zip((a.key for a in axes), combination, strict=True))
            for combination in itertools.product(*(a.values or () for a in axes))]


def sample_designs(axes: Sequence[Axis], samples: int, seed: int = 0,
                   limit: int | None = None) -> list[Design]:
    """``samples`` designs by Latin hypercube sampling of the axes' ranges.

    Reproducible: the same axes, count and ``seed`` give the same designs (so a rerun of
    an interrupted study finds its finished designs). ``stages`` is rounded to whole
    numbers.

    Parameters
    ----------
    axes
        The ranges.
    samples
        Number of designs.
    seed
        Seed of the sampler.
    limit
        The most designs (:func:`design_limit` by default).

    Returns
    -------
    list of dict
    """
    from scipy.stats import qmc

    _distinct(axes)
    if samples < 1:
        raise ModelError(f"must be at least 1, got {samples}", "--samples")
    check_design_count(samples, design_limit() if limit is None else limit, "--samples")
    if not 0 <= seed < 2**32:
        raise ModelError(f"must be a whole number from 0 to 2**32 - 1, got {seed}", "--seed")
    unit = qmc.LatinHypercube(d=len(axes), seed=seed).random(samples)
    scaled = qmc.scale(unit, [a.low for a in axes], [a.high for a in axes])
    designs = []
    for row in scaled:
        design = {}
        for axis, value in zip(axes, row, strict=True):
            design[axis.key] = float(round(value)) if axis.key == "stages" else float(value)
        designs.append(design)
    return designs


def _distinct(axes: Sequence[Axis]) -> None:
    if not axes:
        raise ModelError("give at least one key to vary", "command line")
    keys = [a.key for a in axes]
    for key in keys:
        if keys.count(key) > 1:
            raise ModelError("is varied twice; give each key once", key)


def check_keys(base: LiftSpec, keys: Sequence[str]) -> None:
    """Raise ModelError for a key the lift file does not have (with the closest one).

    Parameters
    ----------
    base
        The study's lift.
    keys
        The varied keys.
    """
    data = lift_to_dict(base)
    for key in keys:
        try:
            with_overrides(base, {key: _current(data, key)})
        except ModelError as exc:
            if exc.where == key and "unknown parameter" in exc.message:
                raise
        # any other complaint is about the value (shown per design)


def check_axes(base: LiftSpec, axes: Sequence[Axis], option: str = "--vary") -> None:
    """Refuse a varied key the lift does not have, or a range its key never accepts.

    A value refused by its own key (out of the key's bounds: ``bore=50:80:7`` is 50-80 m)
    is a mistake in the command, refused before any design runs; a value refused because
    of the other keys (a stroke the cylinder does not have at that attachment) is a
    design that fails, kept as such in the table.

    Parameters
    ----------
    base
        The study's lift.
    axes
        The varied keys with their values or ranges (SI).
    option
        The option that gave them, for messages.

    Raises
    ------
    ModelError
        An unknown key, or an end of an axis outside its key's bounds.
    """
    check_keys(base, [axis.key for axis in axes])
    leaves = dict(record_fields(LiftSpec, ROOT))
    for axis in axes:
        item = leaves.get(override_path(axis.key))
        if item is None or key_of(item).kind != "quantity":
            continue
        ends = (axis.values[0], axis.values[-1]) if axis.values else (axis.low, axis.high)
        for value in ends:
            if value is not None:
                try:
                    read_quantity(value, axis.key, key_of(item))  # its own bounds only
                except ModelError as exc:
                    raise ModelError(exc.message, f"{option} {axis.key}") from None


def _current(data: Mapping, key: str) -> object:
    """The base lift's value of ``key`` if it is there, else a placeholder number."""
    path = ALIASES.get(key, key)
    for root in (data.get("scissor_lift", {}), data):
        node = root
        for part in path.split("."):
            node = node.get(part) if isinstance(node, Mapping) else None
        if node is not None and not isinstance(node, Mapping):
            return node
    return 1.0


def design_key(base: LiftSpec, design: Mapping[str, float], task: Mapping) -> str:
    """A short hash that names a design: the base lift, its overrides and the task.

    Parameters
    ----------
    base
        The study's lift.
    design
        The design's overrides.
    task
        What is run for it.

    Returns
    -------
    str
    """
    text = json.dumps({"lift": lift_to_dict(base), "design": dict(sorted(design.items())),
                       "task": dict(sorted(task.items()))}, sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:20]
