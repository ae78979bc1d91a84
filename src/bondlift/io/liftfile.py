"""Reading and writing lift files: typed records described by their fields' metadata.

A lift file (see :mod:`bondlift.scissor.spec` for the lift itself) is YAML whose
sections are frozen dataclasses and whose leaves are their fields. Each field carries a
:class:`Key` in its metadata (built by :func:`quantity`, :func:`choice`, :func:`text`
or :func:`section`): its unit, an example, its bounds, the compiled-model parameter it
sets and a doc string. Everything else is generated from those keys:

- :func:`schema`: every leaf, full key path -> (unit, example), in file order;
- :func:`read_record`: the parser, with messages that name the full key path
  (``scissor_lift.link.lenght: unknown key 'lenght'; did you mean 'length'?``);
- :func:`record_to_dict`: the mapping written back (SI numbers);
- :func:`record_parameters`: the compiled-model parameters a record sets.

Every quantity is a plain number (taken as SI) or a string with units (``"0.5 mH"``);
the records hold floats in SI base units.

This module knows nothing of scissor lifts, so it sits beside ``core`` in the layers;
the lift's records, parser and writer (``LiftSpec``, ``parse_lift``, ``load_lift``,
``save_lift``, ...) live in :mod:`bondlift.scissor.spec`, the presets in
:mod:`bondlift.scissor.presets`.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable, Iterator, Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any

from bondlift.errors import ModelError, closest
from bondlift.io import yamlfile
from bondlift.units import to_si

KEY = "bondlift.key"
"""The field-metadata entry that holds a field's :class:`Key`."""


@dataclass(frozen=True)
class Key:
    """What one field of a file record is (kept in the dataclass field's metadata).

    Attributes
    ----------
    kind
        ``"quantity"`` (a number with units), ``"choice"`` (one of :attr:`choices`),
        ``"text"`` (read by :attr:`read`) or ``"section"`` (a nested record).
    unit
        The pint unit of a quantity (``"dimensionless"`` for a pure number), else None.
    example
        A value as the file would give it (``"4 m"``), for messages and the schema.
    minimum, maximum, strict
        Bounds of a quantity (SI); ``strict`` excludes the minimum itself.
    symbol, note
        How a two-sided bound is written in its message (``0 < eta <= 1`` and a note).
    parameter
        The compiled-model parameter this field sets, or None.
    when
        ``when(root)``: whether the parameter is part of the model for the whole record
        ``root`` (default: whenever the value is not None).
    fallback
        ``fallback(root)``: the parameter's value when the field's is None.
    doc
        What the field is, with its unit.
    choices
        The allowed values of a choice.
    prepare
        Applied to the raw file value first (e.g. ``inf`` -> None for a disabled time).
    read
        ``read(value, path)``: the whole reader of a text field (None when absent).
    write
        ``write(value)``: the value written to the file (default: the value itself).
    default_from
        ``default_from(values)``: the default of an absent leaf from the leaves already
        read in its section.
    record
        The dataclass of a section.
    keep_none
        Write the absent (None) leaves of a section too.
    at_root
        The section is a top-level section of the file, not one below its record.
    alias
        A short name for the leaf in overrides (``link_length``), or "".
    name
        The key in the file where it is not the field's name (``from``, a Python word).
    """

    kind: str
    unit: str | None = None
    example: str = ""
    minimum: float | None = None
    maximum: float | None = None
    strict: bool = False
    symbol: str = ""
    note: str = ""
    parameter: str | None = None
    when: Callable[[Any], bool] | None = None
    fallback: Callable[[Any], float] | None = None
    doc: str = ""
    choices: tuple[str, ...] = ()
    prepare: Callable[[Any], Any] | None = None
    read: Callable[[Any, str], Any] | None = None
    write: Callable[[Any], Any] | None = None
    default_from: Callable[[Mapping[str, Any]], Any] | None = None
    record: type | None = None
    keep_none: bool = False
    at_root: bool = False
    alias: str = ""
    name: str = ""


def _field(key: Key, default: Any) -> Any:
    if default is MISSING:
        return field(metadata={KEY: key})
    return field(default=default, metadata={KEY: key})


def quantity(*, unit: str, example: str, default: Any = MISSING,
             minimum: float | None = None, maximum: float | None = None,
             strict: bool = False, symbol: str = "", note: str = "",
             parameter: str | None = None, when: Callable[[Any], bool] | None = None,
             fallback: Callable[[Any], float] | None = None, doc: str = "",
             prepare: Callable[[Any], Any] | None = None,
             default_from: Callable[[Mapping[str, Any]], Any] | None = None,
             alias: str = "") -> Any:
    """A dataclass field holding a quantity in SI units.

    Parameters
    ----------
    unit, example, minimum, maximum, strict, symbol, note, parameter, when, fallback, doc
        See :class:`Key`.
    prepare, default_from, alias
        See :class:`Key`.
    default
        The value of an absent key; without it (or ``default_from``) the key is required.

    Returns
    -------
    dataclasses.Field
        The field, its :class:`Key` in its metadata.
    """
    return _field(Key("quantity", unit, example, minimum, maximum, strict, symbol, note,
                      parameter, when, fallback, doc, prepare=prepare,
                      default_from=default_from, alias=alias), default)


def choice(*, choices: tuple[str, ...], example: str, default: Any = MISSING,
           doc: str = "", prepare: Callable[[Any], Any] | None = None,
           write: Callable[[Any], Any] | None = None) -> Any:
    """A dataclass field holding one of ``choices`` (a text).

    Parameters
    ----------
    choices, example, doc, prepare, write
        See :class:`Key`.
    default
        The value of an absent key; without it the key is required.

    Returns
    -------
    dataclasses.Field
        The field, its :class:`Key` in its metadata.
    """
    return _field(Key("choice", example=example, doc=doc, choices=tuple(choices),
                      prepare=prepare, write=write), default)


def text(*, example: str, read: Callable[[Any, str], Any], default: Any = MISSING,
         doc: str = "", write: Callable[[Any], Any] | None = None, alias: str = "",
         name: str = "") -> Any:
    """A dataclass field read by its own reader (text, lists, whole numbers...).

    Parameters
    ----------
    example, read, doc, write, alias, name
        See :class:`Key`; ``read(value, path)`` gets None for an absent key.
    default
        The value when ``read`` returns None.

    Returns
    -------
    dataclasses.Field
        The field, its :class:`Key` in its metadata.
    """
    return _field(Key("text", example=example, doc=doc, read=read, write=write, alias=alias,
                      name=name), default)


def section(record: type, *, default: Any = MISSING, doc: str = "", keep_none: bool = False,
            at_root: bool = False, when: Callable[[Any], bool] | None = None) -> Any:
    """A dataclass field holding a nested record (a section of the file).

    Parameters
    ----------
    record
        The section's dataclass.
    default
        None makes the section optional.
    doc, keep_none, at_root
        See :class:`Key`.
    when
        ``when(root)``: whether the section's parameters belong to the model (default:
        always).

    Returns
    -------
    dataclasses.Field
        The field, its :class:`Key` in its metadata.
    """
    return _field(Key("section", doc=doc, record=record, keep_none=keep_none,
                      at_root=at_root, when=when), default)


def file_name(item: Any) -> str:
    """The key of the dataclass field ``item`` in the file (:attr:`Key.name` or its name).

    Parameters
    ----------
    item
        A dataclass field made by :func:`quantity`, :func:`choice`, :func:`text` or
        :func:`section`.
    """
    return key_of(item).name or item.name


def key_of(item: Any) -> Key:
    """The :class:`Key` of a dataclass field.

    Parameters
    ----------
    item
        A field made by :func:`quantity`, :func:`choice`, :func:`text` or :func:`section`.

    Returns
    -------
    Key
    """
    return item.metadata[KEY]


def _path(prefix: str, name: str) -> str:
    return f"{prefix}.{name}" if prefix else name


# ------------------------------------------------------------------ messages
def _hint(key: Any, allowed: list[str]) -> str:
    close = closest(key, allowed)
    return f"; did you mean {close!r}?" if close else f"; allowed: {', '.join(allowed)}"


def missing_key(path: str, key: Key) -> ModelError:
    """The error of a required leaf that is absent, with an example to add.

    Parameters
    ----------
    path
        Full key path of the leaf.
    key
        Its metadata (unit and example).

    Returns
    -------
    ModelError
    """
    name = path.rsplit(".", 1)[-1]
    unit = key.unit
    what = f" (in {unit})" if unit and unit != "dimensionless" else ""
    return ModelError(f"missing required key{what}; add e.g. '{name}: {key.example}'", path)


# ------------------------------------------------------------------ schema
def schema(record: type, prefix: str) -> dict[str, tuple[str | None, str]]:
    """Every leaf of ``record`` below ``prefix``: full key path -> (unit, example).

    Parameters
    ----------
    record
        The dataclass of the section.
    prefix
        The section's key path (``scissor_lift``).

    Returns
    -------
    dict
        In file order; a section marked ``at_root`` follows the record's own leaves,
        under its own name.
    """
    leaves: dict[str, tuple[str | None, str]] = {}
    later: dict[str, tuple[str | None, str]] = {}
    for item in fields(record):
        key = key_of(item)
        if key.kind == "section":
            assert key.record is not None
            if key.at_root:
                later.update(schema(key.record, item.name))
            else:
                leaves.update(schema(key.record, _path(prefix, item.name)))
        else:
            leaves[_path(prefix, file_name(item))] = (key.unit, key.example)
    return {**leaves, **later}


def child_names(record: type) -> list[str]:
    """The keys directly in the section of ``record``, in file order.

    Parameters
    ----------
    record
        The dataclass of the section.

    Returns
    -------
    list of str
    """
    return [file_name(item) for item in fields(record) if not key_of(item).at_root]


# ------------------------------------------------------------------ reading
def plain(value: Any) -> Any:
    """Numbers of any kind as float; everything else unchanged.

    Parameters
    ----------
    value
        A file value: numpy numbers and number text such as YAML's ``1e8`` (which PyYAML
        reads as a string) become floats.

    Returns
    -------
    object
    """
    if isinstance(value, numbers.Real) and not isinstance(value, bool | int | float):
        return float(value)
    if isinstance(value, str):
        try:
            return float(value.strip())
        except ValueError:
            return value
    return value


def mapping_at(data: Mapping, name: str, prefix: str, allowed: list[str], *,
               required: bool = True) -> dict | None:
    """``data[name]`` as a mapping whose keys are all in ``allowed``; None if absent.

    Parameters
    ----------
    data
        The enclosing mapping.
    name
        The section's key.
    prefix
        The enclosing section's key path ("" at the top).
    allowed
        The keys the section may have.
    required
        Refuse an absent section.

    Returns
    -------
    dict or None
    """
    path = _path(prefix, name)
    value = data.get(name)
    if value is None:
        if required:
            raise ModelError(f"missing section; add '{name}:' with {', '.join(allowed)}", path)
        return None
    if not isinstance(value, Mapping):
        raise ModelError(f"expected a mapping (key: value), got {type(value).__name__} "
                         f"{_quoted(value)}", path)
    check_keys(value, path, allowed)
    return dict(value)


def check_keys(data: Mapping, prefix: str, allowed: list[str]) -> None:
    """Refuse a key not in ``allowed``, suggesting the closest one.

    Parameters
    ----------
    data
        A section's mapping.
    prefix
        Its key path.
    allowed
        The keys it may have.

    Raises
    ------
    ModelError
        ``unknown key 'lenght'; did you mean 'length'?`` at the key's full path.
    """
    for name in data:
        if name not in allowed:
            raise ModelError(f"unknown key {name!r}{_hint(name, allowed)}",
                             _path(prefix, str(name)))


def read_quantity(value: Any, path: str, key: Key) -> float:
    """A file value as an SI float, checked against the bounds of ``key``.

    Parameters
    ----------
    value
        A number (SI) or a string with units.
    path
        The leaf's full key path, for messages.
    key
        Its metadata: unit and bounds.

    Returns
    -------
    float
    """
    unit = key.unit
    number = to_si(plain(value), path, unit)
    shown = "" if unit == "dimensionless" else f" {unit}"
    if not math.isfinite(number):
        raise ModelError(f"must be a finite number, got {_quoted(value)}", path)
    low, high = key.minimum, key.maximum
    if high is not None:
        below = low is not None and (number <= low if key.strict else number < low)
        if below or number > high:
            relation = "<" if key.strict else "<="
            raise ModelError(f"must lie in {low:g} {relation} {key.symbol or path} <= "
                             f"{high:g}{key.note}, got {number:g}", path)
    elif low is not None:
        if key.strict and not number > low:
            what = "positive" if low == 0 else f"above {low:g}{shown}"
            raise ModelError(f"must be {what}, got {number:g}{shown} (SI)", path)
        if not key.strict and number < low:
            what = "not be negative" if low == 0 else f"be at least {low:g}{shown}"
            raise ModelError(f"must {what}, got {number:g}{shown} (SI)", path)
    return number


def read_choice(value: Any, path: str, key: Key) -> str:
    """A file value that must be one of ``key.choices``.

    Parameters
    ----------
    value
        The file value.
    path
        The leaf's full key path, for messages.
    key
        Its metadata: the choices.

    Returns
    -------
    str
    """
    if value not in key.choices:
        close = closest(value, key.choices)
        hint = f" (did you mean {close!r}?)" if close else ""
        raise ModelError(f"must be one of {' | '.join(key.choices)}, got {_quoted(value)}{hint}",
                         path)
    return str(value)


def _leaf(item: Any, data: Mapping, path: str, values: Mapping[str, Any]) -> Any:
    key = key_of(item)
    value = data.get(file_name(item))
    if key.prepare is not None:
        value = key.prepare(value)
    if key.kind == "text":
        assert key.read is not None
        value = key.read(value, path)
        return item.default if value is None and item.default is not MISSING else value
    if value is None:
        if key.default_from is not None:
            return key.default_from(values)
        if item.default is MISSING:
            raise missing_key(path, key)
        return item.default
    if key.kind == "choice":
        return read_choice(value, path, key)
    return read_quantity(value, path, key)


def read_record(record: type, data: Mapping, prefix: str, **given: Any) -> Any:
    """The record ``record`` from the file mapping ``data`` of its section at ``prefix``.

    Parameters
    ----------
    record
        The section's dataclass.
    data
        Its mapping, keys already checked (:func:`mapping_at`).
    prefix
        Its key path.
    **given
        Fields read elsewhere (the ``at_root`` sections).

    Returns
    -------
    object
        The record. Nested sections are read from their own mappings, in field order;
        after construction the record's own ``check(where)`` method, if it has one,
        checks what involves several fields.

    Raises
    ------
    ModelError, UnitError
        With ``where`` the full key path of the offending leaf.
    """
    values: dict[str, Any] = {}
    for item in fields(record):
        key = key_of(item)
        if item.name in given:
            values[item.name] = given[item.name]
        elif key.kind == "section":
            assert key.record is not None
            inner = mapping_at(data, item.name, prefix, child_names(key.record),
                               required=item.default is MISSING)
            values[item.name] = (item.default if inner is None else
                                 read_record(key.record, inner, _path(prefix, item.name)))
        else:
            values[item.name] = _leaf(item, data, _path(prefix, file_name(item)), values)
    made = record(**values)
    check = getattr(made, "check", None)
    if check is not None:
        check(prefix)
    return made


# ------------------------------------------------------------------ writing
def record_to_dict(record: Any, keep_none: bool = False) -> dict[str, Any]:
    """The file mapping of ``record`` (SI numbers), without its ``at_root`` sections.

    Parameters
    ----------
    record
        A record read by :func:`read_record` (or made directly).
    keep_none
        Write None leaves too; otherwise absent leaves (None, empty text or list) are
        left out.

    Returns
    -------
    dict
    """
    out: dict[str, Any] = {}
    for item in fields(record):
        key = key_of(item)
        value = getattr(record, item.name)
        if key.at_root:
            continue
        if key.kind == "section":
            if value is not None:
                out[item.name] = record_to_dict(value, key.keep_none)
            continue
        if key.write is not None:
            value = key.write(value)
        if (value is None and not keep_none) or (isinstance(value, str | tuple)
                                                 and not value):
            continue
        out[file_name(item)] = list(value) if isinstance(value, tuple) else value
    return out


def record_parameters(record: Any, root: Any) -> dict[str, float]:
    """The compiled-model parameters that ``record`` sets, in field order.

    Parameters
    ----------
    record
        A record, or a section of ``root``.
    root
        The whole record, given to :attr:`Key.when` and :attr:`Key.fallback`.

    Returns
    -------
    dict
        Every field with a :attr:`Key.parameter` whose :attr:`Key.when` holds for
        ``root``: its value (SI) or, for None, its :attr:`Key.fallback`.
    """
    parameters: dict[str, float] = {}
    for item in fields(record):
        key = key_of(item)
        value = getattr(record, item.name)
        if key.kind == "section":
            if value is not None and (key.when is None or key.when(root)):
                parameters.update(record_parameters(value, root))
            continue
        if key.parameter is None:
            continue
        wanted = key.when(root) if key.when is not None else value is not None
        if wanted:
            parameters[key.parameter] = _parameter_value(key, value, root)
    return parameters


def _parameter_value(key: Key, value: Any, root: Any) -> float:
    """A field's parameter value: its own, or its default derived from the others."""
    derived = value is None and key.fallback is not None
    try:
        number = float(key.fallback(root) if derived else value)  # type: ignore[misc]
    except (OverflowError, ZeroDivisionError):
        number = math.nan
    if not math.isfinite(number):
        raise ModelError(f"{'its default, derived from the other values,' if derived else 'it'}"
                         " is not a finite number: check the sizes given (a value "
                         "of an absurd magnitude?)", key.parameter or key.name or "?")
    return number


def record_fields(record: type, prefix: str = "") -> Iterator[tuple[str, Any]]:
    """(full key path, dataclass field) of every leaf of ``record``, in file order.

    Parameters
    ----------
    record
        The dataclass of the section.
    prefix
        Its key path.

    Yields
    ------
    tuple
    """
    for item in fields(record):
        key = key_of(item)
        if key.kind == "section" and key.record is not None:
            yield from record_fields(key.record, item.name if key.at_root
                                     else _path(prefix, item.name))
        else:
            yield _path(prefix, file_name(item)), item


def load_yaml(text: str) -> Any:
    """YAML text as Python data, read strictly.

    By :func:`bondlift.io.yamlfile.load_yaml`: duplicate keys, alias floods and deep
    nesting are refused.

    Parameters
    ----------
    text
        The YAML.

    Returns
    -------
    object

    Raises
    ------
    ModelError
        A syntax error, with its line, or input the strict loader refuses.
    """
    return yamlfile.load_yaml(text)


def _quoted(value: object) -> str:
    """``repr(value)``, cut to 60 characters: a message quotes an excerpt, not the input."""
    text = repr(value)
    return text if len(text) <= 60 else f"{text[:60]}... ({len(text)} characters)"
