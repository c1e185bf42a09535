"""Reading one mapping of a scenario file, with the field path in every error message.

:class:`FieldReader` checks a mapping's keys (an unknown key is an error, with a "did you
mean" where a valid key is close) and reads numbers, strings, names and lists from it; each
error is a :class:`~coordspace.exceptions.ScenarioError` naming the field path, the value and
what is valid. Shared by the planar and the 3-D parts of :mod:`.scenario_file`.
"""

from __future__ import annotations

import difflib
import math
from typing import Any

from coordspace.exceptions import ScenarioError, short_repr

__all__ = ["MAX_NAME_LENGTH", "MISSING", "FieldReader", "key_text"]

#: Marks a field without a default (required).
MISSING = object()
#: Longest accepted name (of the scenario, of a robot) [characters].
MAX_NAME_LENGTH = 100

class FieldReader:
    """Reads fields of one mapping, tracking the field path for error messages."""

    def __init__(self, data: object, where: str, allowed: tuple[str, ...], source: str | None):
        self.where, self.source = where, source
        if not isinstance(data, dict):
            raise self.error(where or "scenario", data, "must be a mapping of keys to values")
        self.data = data
        for key in data:
            if key not in allowed:
                name = key_text(key)
                close = difflib.get_close_matches(name, allowed, n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                field = self.path(name)
                raise ScenarioError(
                    field, key, "unknown key", source,
                    message=f"{field}: unknown key{hint} (valid keys: {', '.join(allowed)})",
                )

    def path(self, key: str) -> str:
        """The field path of ``key`` in this mapping, e.g. ``robots[0].path``."""
        return f"{self.where}.{key}" if self.where else key

    def error(self, field: str, value: object, expected: str) -> ScenarioError:
        """The error of ``field`` holding ``value``, and what would be valid."""
        return ScenarioError(field, value, expected, self.source)

    def get(self, key: str, default: object = MISSING) -> Any:
        """The value of ``key`` (``default`` when absent or null; required without one)."""
        if key in self.data and self.data[key] is not None:
            return self.data[key]
        if default is MISSING:
            raise ScenarioError(self.path(key), None, "missing", self.source,
                                message=f"{self.path(key)}: required field is missing")
        return default

    def number(self, key: str, default: object = MISSING, *, low: float | None = None,
               strict: bool = False, high: float | None = None) -> float:
        """A finite number, ≥ ``low`` (> with ``strict``) and < ``high`` where given."""
        value = self.get(key, default)
        if value is default and default is not MISSING:
            return value  # type: ignore[return-value]
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            raise self.error(self.path(key), value, "must be a finite number")
        if low is not None and (value <= low if strict else value < low):
            raise self.error(self.path(key), value, f"must be {'>' if strict else '≥'} {low:g}")
        if high is not None and value >= high:
            raise self.error(self.path(key), value, f"must be < {high:g}")
        return float(value)

    def text(self, key: str, default: object = MISSING) -> Any:
        """A string."""
        value = self.get(key, default)
        if value is not default and not isinstance(value, str):
            raise self.error(self.path(key), value, "must be a string")
        return value

    def name(self, key: str, default: str) -> str:
        """A name: 1 to :data:`MAX_NAME_LENGTH` printable characters on one line."""
        value = self.text(key, default)
        if not value.strip() or len(value) > MAX_NAME_LENGTH or not value.isprintable():
            raise self.error(self.path(key), value, f"must be a name of 1 to {MAX_NAME_LENGTH} "
                             "printable characters, on one line")
        return value

    def sequence(self, key: str, default: object = MISSING) -> Any:
        """A list."""
        value = self.get(key, default)
        if value is not default and not isinstance(value, list):
            raise self.error(self.path(key), value, "must be a list")
        return value


def key_text(key: object) -> str:
    """A mapping key as it appears in a field path (a long one cut short)."""
    text = key if isinstance(key, str) else short_repr(key)
    return text if len(text) <= 40 else text[:39] + "…"
