"""The values of a study's parameters: explicit lists and ``{range: [start, stop, count]}``.

Helpers of :mod:`coordspace.study.spec`; each error is a
:class:`~coordspace.exceptions.ScenarioError` naming the study's field, e.g.
``vary.robots[1].base[0].range``.
"""

from __future__ import annotations

import math

from coordspace.exceptions import ScenarioError, short_repr
from coordspace.io.fields import FieldReader

__all__ = ["MAX_RANGE_COUNT", "parameter_values", "plain", "range_values"]

#: Largest ``count`` of a range (with or without ``force``).
MAX_RANGE_COUNT = 1_000_000

_RANGE = "{range: [start, stop, count]}"


def plain(value: object, field: str, source: str | None) -> object:
    """``value`` as plain YAML data (tuples become lists), or an error naming ``field``.

    Raises:
        ScenarioError: Something other than null, a boolean, a number, a string, a list or
            a mapping with string keys.
    """
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    if isinstance(value, (list, tuple)):
        return [plain(v, field, source) for v in value]
    if isinstance(value, dict) and all(isinstance(k, str) for k in value):
        return {k: plain(v, field, source) for k, v in value.items()}
    raise ScenarioError(field, value, "must hold plain values (numbers, strings, booleans, "
                        "lists, mappings with text keys)", source)


def _same_key(value: object) -> object:
    """A key equal for values the scenario reader reads alike (1 and 1.0; not True and 1)."""
    if isinstance(value, bool) or value is None or isinstance(value, str):
        return (type(value).__name__, value)
    if isinstance(value, (int, float)):
        return ("number", float(value) if math.isfinite(value) else repr(float(value)))
    if isinstance(value, list):
        return ("list", tuple(_same_key(v) for v in value))
    return ("mapping", tuple(sorted((k, _same_key(v)) for k, v in value.items())))


def _refuse_duplicates(values: list, field: str, source: str | None) -> None:
    seen: dict[object, int] = {}
    for k, value in enumerate(values):
        key = _same_key(value)
        if key in seen:
            raise ScenarioError(field, value, "", source,
                                message=f"{field}: value {short_repr(value)} is listed twice "
                                        f"(items {seen[key]} and {k}); list each value once "
                                        "(a study would compute the same variant twice)")
        seen[key] = k


def _number(value: object, field: str, source: str | None) -> float:
    if (isinstance(value, bool) or not isinstance(value, (int, float))
            or not math.isfinite(value)):
        raise ScenarioError(field, value, "must be a finite number", source)
    return float(value)


def range_values(spec: object, field: str, source: str | None) -> list[float]:
    """The values of ``range: [start, stop, count]``: ``count`` evenly spaced, inclusive.

    Each is ``start + (stop − start)·k/(count − 1)`` rounded to 12 significant digits, so
    that ``[0.85, 1.05, 5]`` gives exactly 0.85, 0.9, 0.95, 1.0 and 1.05. ``count`` 1 gives
    ``[start]`` and needs ``stop == start`` (a different stop would be silently ignored).
    Integer ``start`` and ``stop`` whose difference ``count − 1`` divides give integers
    (``[500, 1000, 3]`` → 500, 750, 1000, for fields such as ``coordination.gridpoints``);
    otherwise the values are floats.

    Args:
        spec: The list ``[start, stop, count]``.
        field: Its field in the study, e.g. ``vary.safety_margin.range``.
        source: The study file.

    Raises:
        ScenarioError: Not three items, a start or stop that is not a finite number, a
            count that is not an integer from 1 to :data:`MAX_RANGE_COUNT`, count 1 with
            start ≠ stop, count > 1 with start = stop.
    """
    if not isinstance(spec, list) or len(spec) != 3:
        raise ScenarioError(field, spec, "must be [start, stop, count] (count values from "
                            "start to stop, both included)", source)
    start = _number(spec[0], f"{field}[0]", source)
    stop = _number(spec[1], f"{field}[1]", source)
    count = spec[2]
    if (isinstance(count, bool) or not isinstance(count, int)
            or not 1 <= count <= MAX_RANGE_COUNT):
        raise ScenarioError(f"{field}[2]", count, f"the count must be an integer from 1 to "
                            f"{MAX_RANGE_COUNT}", source)
    if count == 1:
        if stop != start:
            raise ScenarioError(field, spec, "count 1 gives the one value start, so stop must "
                                "equal start (or give a list of values)", source)
        return [spec[0] if _is_int(spec[0]) else start]
    if stop == start:
        raise ScenarioError(field, spec, f"start = stop would give {count} equal values; give "
                            "different start and stop, or count 1", source)
    if _is_int(spec[0]) and _is_int(spec[1]) and (spec[1] - spec[0]) % (count - 1) == 0:
        return [spec[0] + (spec[1] - spec[0]) // (count - 1) * k for k in range(count)]
    step = stop - start
    return [float(f"{start + step * k / (count - 1):.12g}") for k in range(count)]


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def parameter_values(value: object, field: str, source: str | None) -> tuple[object, ...]:
    """The values of one entry of ``vary``: an explicit list, or ``{range: [...]}``.

    Args:
        value: The entry's value as read.
        field: Its field in the study, e.g. ``vary.robots[1].base[0]``.
        source: The study file.

    Raises:
        ScenarioError: Not a non-empty list or a range mapping, an unknown key in the
            mapping, a bad range, a value listed twice, a value that is not plain data.
    """
    if isinstance(value, dict):
        r = FieldReader(value, field, ("range",), source)
        values = range_values(r.get("range"), r.path("range"), source)
        where = r.path("range")
    elif isinstance(value, (list, tuple)):
        if not value:
            raise ScenarioError(field, value, f"must list at least one value (or give "
                                f"{_RANGE})", source)
        values = [plain(v, f"{field}[{k}]", source) for k, v in enumerate(value)]
        where = field
    else:
        raise ScenarioError(field, value, f"must be a list of values or {_RANGE} (a single "
                            "value goes in set)", source)
    _refuse_duplicates(values, where, source)
    return tuple(values)
