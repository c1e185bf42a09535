"""Field paths of a scenario: ``robots[1].base[0]`` ↔ ``("robots", 1, "base", 0)``.

A field path is written as the scenario reader's error messages write it: a key, then any
number of ``.key`` and ``[index]`` parts (keys are identifiers, indices non-negative
integers). :func:`parse_field_path` reads one (never evaluating anything),
:func:`field_path_text` writes it back in canonical form, :func:`check_field_path` walks it
through a scenario mapping and says which part is unknown, and :func:`apply_value` sets the
value at it.
"""

from __future__ import annotations

import copy
import difflib

from coordspace.exceptions import ScenarioError, short_repr
from coordspace.io.scenario_schema import allowed_keys

__all__ = [
    "MAX_FIELD_PATH_LENGTH",
    "apply_value",
    "check_field_path",
    "field_path_text",
    "parse_field_path",
]

#: Longest accepted field path [characters].
MAX_FIELD_PATH_LENGTH = 200

_EXAMPLE = "a field path is like robots[1].base[0] or safety_margin"
_IDENT_START = "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ_"
_IDENT_CHARS = _IDENT_START + "0123456789"

Keys = tuple[str | int, ...]


def _malformed(text: str, problem: str, field: str, source: str | None) -> ScenarioError:
    return ScenarioError(field, text, problem, source,
                         message=f"{field}: {short_repr(text)} is not a field path: {problem} "
                                 f"({_EXAMPLE})")


def _identifier(text: str, pos: int) -> int:
    """The end of the identifier that starts at ``pos`` (``pos`` itself when none does)."""
    if pos >= len(text) or text[pos] not in _IDENT_START:
        return pos
    end = pos + 1
    while end < len(text) and text[end] in _IDENT_CHARS:
        end += 1
    return end


def parse_field_path(text: object, field: str = "field path",
                     source: str | None = None) -> Keys:
    """The keys and indices of a field path.

    Args:
        text: The field path, e.g. ``robots[1].base[0]``.
        field: What holds it, for the error message (e.g. ``vary``).
        source: The file it came from, for the error message.

    Returns:
        Its parts: strings for keys, ints for list indices, e.g. ``("robots", 1, "base", 0)``.

    Raises:
        ScenarioError: The text is not a string, or is not a field path (the message says
            where and why).
    """
    if not isinstance(text, str):
        raise ScenarioError(field, text, f"must be a field path (text; {_EXAMPLE})", source)
    if len(text) > MAX_FIELD_PATH_LENGTH:
        raise _malformed(text, f"longer than {MAX_FIELD_PATH_LENGTH} characters", field, source)
    end = _identifier(text, 0)
    if end == 0:
        problem = "it is empty" if not text else "it must start with a key"
        raise _malformed(text, problem, field, source)
    keys: list[str | int] = [text[:end]]
    pos = end
    while pos < len(text):
        char = text[pos]
        if char == ".":
            end = _identifier(text, pos + 1)
            if end == pos + 1:
                raise _malformed(text, f"a key must follow the '.' at column {pos + 1}",
                                 field, source)
            keys.append(text[pos + 1:end])
        elif char == "[":
            close = text.find("]", pos)
            if close < 0:
                raise _malformed(text, f"the '[' at column {pos + 1} is not closed by ']'",
                                 field, source)
            digits = text[pos + 1:close]
            if not digits.isascii() or not digits.isdigit():
                raise _malformed(text, f"index {digits!r} at column {pos + 2} must be an "
                                 "integer ≥ 0", field, source)
            keys.append(int(digits))
            end = close + 1
        else:
            raise _malformed(text, f"unexpected {char!r} at column {pos + 1} (expected '.' or "
                             "'[')", field, source)
        pos = end
    return tuple(keys)


def field_path_text(keys: Keys) -> str:
    """The canonical text of a field path: ``("robots", 1, "base", 0)`` → ``robots[1].base[0]``."""
    out = []
    for key in keys:
        if isinstance(key, int) and not isinstance(key, bool):
            out.append(f"[{key}]")
        else:
            out.append(f".{key}" if out else str(key))
    return "".join(out)


def _kind(value: object) -> str:
    """What a value of a scenario mapping is, in words."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, dict):
        return "a mapping"
    return f"a {type(value).__name__}"


def _where(keys: Keys) -> str:
    return field_path_text(keys) if keys else "the scenario"


def _unknown(key: str, here: Keys, allowed: tuple[str, ...]) -> str:
    close = difflib.get_close_matches(key, allowed, n=1, cutoff=0.6)
    hint = f"; did you mean {close[0]!r}?" if close else ""
    return (f"unknown part {key!r} of {_where(here)} (valid keys: {', '.join(allowed)}{hint})")


_ABSENT = object()


class _NoField(Exception):
    """A part of a field path that the scenario cannot hold (the message says why)."""


def _step(node: object, key: str | int, here: Keys, scenario: dict, last: bool) -> object:
    """The value at ``key`` of ``node`` (the value at ``here``); :class:`_NoField` if none."""
    if isinstance(key, int):
        if node is _ABSENT:
            raise _NoField(f"{_where(here)} is not in the scenario, so it has no entry [{key}] "
                           f"(give {_where(here)} as a whole)")
        if not isinstance(node, list):
            extra = f" (its keys: {', '.join(map(str, node))})" if isinstance(node, dict) else ""
            raise _NoField(f"{_where(here)} is {_kind(node)}, not a list{extra}")
        if key >= len(node):
            raise _NoField(f"index {key} out of range ({_where(here)} has {len(node)} "
                           f"entr{'y' if len(node) == 1 else 'ies'})")
        return node[key]
    allowed = allowed_keys(here, scenario)
    if node is _ABSENT:
        if allowed is None:
            raise _NoField(f"{_where(here)} is not in the scenario and is not a mapping of "
                           f"named fields (give {_where(here)} as a whole)")
        node = {}
    if isinstance(node, list):
        raise _NoField(f"{_where(here)} is a list of {len(node)}, not a mapping (index it: "
                       f"{_where(here)}[0])")
    if not isinstance(node, dict):
        raise _NoField(f"{_where(here)} is {_kind(node)} ({short_repr(node, 40)}), "
                       "not a mapping")
    if allowed is not None and key not in allowed:
        raise _NoField(_unknown(key, here, allowed))
    value = node.get(key, _ABSENT)
    if value is None and not last:
        return _ABSENT  # a null mapping reads as absent: setting a key inside creates it
    return value


def check_field_path(scenario: dict, keys: Keys, field: str,
                     source: str | None = None) -> None:
    """Check that a field path names a field the scenario can hold, or say which part not.

    A last part absent from its mapping is fine when the reader accepts that key there
    (e.g. ``robots[1].path.blend_radius``); an absent intermediate key the reader accepts
    (``coordination`` of ``coordination.curve``) would be created as a mapping; an index
    must lie inside its list.

    Args:
        scenario: The scenario mapping.
        keys: The field path (:func:`parse_field_path`).
        field: The field of the study that names it, for the message, e.g.
            ``vary.robots[1].base[0]``.
        source: The study file, for the message.

    Raises:
        ScenarioError: A part is unknown, an index is out of range, or the path goes through
            a value that is not a mapping or a list, e.g. ``vary.robots[1].bsae[0]: unknown
            part 'bsae' of robots[1] (valid keys: name, base, ...; did you mean 'base'?)``.
    """
    node: object = scenario
    try:
        for depth, key in enumerate(keys):
            node = _step(node, key, keys[:depth], scenario, depth == len(keys) - 1)
    except _NoField as exc:
        raise ScenarioError(field, field_path_text(keys), str(exc), source,
                            message=f"{field}: {exc}") from None


def apply_value(mapping: dict, keys: Keys, value: object, name: str) -> None:
    """Set the value at a field path, in place (creating absent or null mappings on the way).

    Args:
        mapping: The scenario mapping, changed in place.
        keys: The field path (:func:`parse_field_path`), checked by :func:`check_field_path`.
        value: The value; a deep copy of it is stored.
        name: The field path's text, for the error message.

    Raises:
        ScenarioError: The path goes through a value that is not a mapping or a list, or an
            index is out of range.
    """
    if not keys:
        raise ScenarioError(name, keys, "must name a field (an empty field path)")
    node: object = mapping
    for depth, key in enumerate(keys):
        last = depth == len(keys) - 1
        if isinstance(key, int):
            if not isinstance(node, list) or not 0 <= key < len(node):
                raise ScenarioError(name, field_path_text(keys[:depth]),
                                    f"must be a list with an entry [{key}]")
            if last:
                node[key] = copy.deepcopy(value)
            else:
                node = node[key]
            continue
        if not isinstance(node, dict):
            raise ScenarioError(name, field_path_text(keys[:depth]) or "the scenario",
                                "must be a mapping")
        if last:
            node[key] = copy.deepcopy(value)
        else:
            if node.get(key) is None:
                node[key] = {}
            node = node[key]
