"""Study files: one scenario, fields of it to vary, and the variants they make.

A study file (YAML)::

    scenario: two_scara.yaml            # relative to the study file, or an inline mapping
    vary:                               # field paths of the scenario
      robots[1].base[0]: {range: [0.85, 1.05, 5]}   # start, stop, count (inclusive)
      robots[1].base[1]: [-0.62, -0.57, -0.52]      # or an explicit list
      safety_margin: [0.0, 0.01]
    combine: product                    # product (default) | zip
    set: {coordination: auto}           # optional: one value per field, before every variant
    address: tcp://host:8786            # optional: a Dask scheduler

The variants are the product (the last parameter varies fastest, as
:func:`itertools.product`) or the zip of the lists. The study file is validated here, its
field paths against the scenario (after ``set``); the values are not: each variant's
scenario is validated by the scenario reader when it runs.
"""

from __future__ import annotations

import copy
import difflib
import hashlib
import json
import math
import re
import sys
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from coordspace.exceptions import ScenarioError, short_repr
from coordspace.io.fields import FieldReader
from coordspace.io.yaml_safe import read_yaml_file
from coordspace.study.fieldpath import (
    apply_value,
    check_field_path,
    field_path_text,
    parse_field_path,
)
from coordspace.study.spec_values import parameter_values, plain

__all__ = ["MAX_VARIANTS", "Parameter", "Study", "Variant", "load_study", "study_from_dict"]

#: Most variants a study may have without ``force`` (the CLI's ``--force``).
MAX_VARIANTS = 100_000

_STUDY_KEYS = ("scenario", "vary", "combine", "set", "address")
_COMBINE = ("product", "zip")
_SCHEMES = ("tcp", "tls", "ws", "wss", "inproc", "ucx")
_HOST = r"(?:[A-Za-z0-9](?:[A-Za-z0-9._-]*[A-Za-z0-9])?|\[[0-9A-Fa-f:.]+\])"
_ADDRESS = re.compile(rf"^(?P<scheme>[a-z]+)://(?P<host>{_HOST})(?::(?P<port>[0-9]{{1,5}}))?"
                      r"(?P<rest>/[A-Za-z0-9._/-]*)?$")


@dataclass(frozen=True)
class Parameter:
    """One varied field of the scenario.

    Attributes:
        name: The canonical field path, e.g. ``robots[1].base[0]``.
        keys: Its parts, e.g. ``("robots", 1, "base", 0)``.
        values: Its values, plain (float, int, str, bool, lists, mappings).
    """

    name: str
    keys: tuple[str | int, ...]
    values: tuple[object, ...]


@dataclass(frozen=True)
class Variant:
    """One scenario of a study.

    Attributes:
        index: Its place in the study's order, 0 to ``len(study) - 1``.
        values: (parameter name, value) for each parameter, in the order of ``vary``.
        scenario: A deep copy of the study's scenario mapping with ``set`` and the values
            applied (for :func:`~coordspace.io.scenario_from_dict`).
    """

    index: int
    values: tuple[tuple[str, object], ...]
    scenario: dict


@dataclass(frozen=True)
class Study:
    """A validated study: a scenario, the fields to vary, and how to combine them.

    Attributes:
        scenario: The scenario mapping as read (before ``set``).
        parameters: The varied fields, in the order of ``vary``.
        combine: ``"product"`` or ``"zip"``.
        fixed: ``set``, as (field path, value), in the order of the file.
        address: The Dask scheduler address, or None.
        source: The study file (for messages), None for a mapping.
        scenario_source: The scenario file; for an inline scenario the study file (the
            scenario reader resolves URDF paths relative to its folder); or None.
        digest: sha256 (hex) of a canonical JSON of the scenario mapping, ``fixed``, the
            parameters' names and values and ``combine`` (not ``address``): equal for the
            same study written with its mappings' keys in another order.
    """

    scenario: dict
    parameters: tuple[Parameter, ...]
    combine: str
    fixed: tuple[tuple[str, object], ...]
    address: str | None
    source: str | None
    scenario_source: str | None
    digest: str

    def __len__(self) -> int:
        """The number of variants (computed without building them)."""
        return _count(self.parameters, self.combine)

    def variant(self, index: int) -> Variant:
        """Variant ``index`` (0-based; negative counts from the end, as for a list).

        Raises:
            IndexError: ``index`` is outside ``-len(study)`` to ``len(study) - 1``.
        """
        n = len(self)
        if isinstance(index, bool) or not isinstance(index, int):
            raise TypeError(f"a variant index must be an int, got {short_repr(index)}")
        if not -n <= index < n:
            raise IndexError(f"variant {index} out of range (the study has {n} variants)")
        index %= n
        if self.combine == "zip":
            picks = [index] * len(self.parameters)
        else:
            picks, rest = [], index
            for p in reversed(self.parameters):
                rest, k = divmod(rest, len(p.values))
                picks.append(k)
            picks.reverse()
        scenario = copy.deepcopy(self.scenario)
        for name, value in self.fixed:
            apply_value(scenario, parse_field_path(name), value, name)
        values = []
        for p, k in zip(self.parameters, picks, strict=True):
            apply_value(scenario, p.keys, p.values[k], p.name)
            values.append((p.name, copy.deepcopy(p.values[k])))
        return Variant(index=index, values=tuple(values), scenario=scenario)

    def variants(self) -> Iterator[Variant]:
        """The variants, lazily, in index order."""
        for index in range(len(self)):
            yield self.variant(index)


def _count(parameters: tuple[Parameter, ...], combine: str) -> int:
    if combine == "zip":
        return len(parameters[0].values) if parameters else 0
    return math.prod(len(p.values) for p in parameters)


def _resolve_scenario(value: object, source: str | None,
                      base_dir: Path) -> tuple[dict, str | None]:
    """The scenario mapping and its source (the file, or for an inline one the study's)."""
    if isinstance(value, dict):
        return copy.deepcopy(value), source
    if not isinstance(value, str) or not value.strip():
        raise ScenarioError("scenario", value, "must be a scenario file's path (relative to "
                            "the study file) or an inline scenario mapping", source)
    path = Path(value)
    resolved = path if path.is_absolute() else base_dir / path
    if not resolved.is_file():
        raise ScenarioError("scenario", value, "", source,
                            message=f"scenario: no such scenario file {str(resolved)!r} "
                                    f"({value!r}, relative to {str(base_dir)!r})")
    data = read_yaml_file(resolved)
    if not isinstance(data, dict):
        raise ScenarioError("scenario", value, "", source,
                            message=f"scenario: {str(resolved)!r} holds {short_repr(data)}, "
                                    "not a scenario mapping")
    return data, str(resolved)


def _paths(data: object, field: str, source: str | None) -> list[tuple[str, tuple, object]]:
    """(canonical name, keys, raw value) of each entry of ``set`` or ``vary``, in order."""
    if not isinstance(data, dict):
        raise ScenarioError(field, data, "must be a mapping of field paths (e.g. "
                            "robots[1].base[0]) to values", source)
    out: list[tuple[str, tuple, object]] = []
    for text, value in data.items():
        keys = parse_field_path(text, field, source)
        name = field_path_text(keys)
        for other, other_keys, _ in out:
            if other_keys == keys:
                raise ScenarioError(f"{field}.{name}", text, "", source,
                                    message=f"{field}.{name}: the same field as {other!r} "
                                            f"(written {text!r}); give each field once")
            if other_keys[:len(keys)] == keys or keys[:len(other_keys)] == other_keys:
                raise ScenarioError(f"{field}.{name}", text, "", source,
                                    message=f"{field}.{name}: overlaps {other} (one is part "
                                            "of the other); give one of them")
        out.append((name, keys, value))
    return out


def _address(value: object, source: str | None) -> str | None:
    if value is None:
        return None
    expected = (f"must be a Dask scheduler address scheme://host[:port] with scheme one of "
                f"{', '.join(_SCHEMES)}, e.g. tcp://10.0.0.5:8786")
    if not isinstance(value, str):
        raise ScenarioError("address", value, expected, source)
    match = _ADDRESS.match(value)
    if (match is None or match["scheme"] not in _SCHEMES
            or (match["rest"] and match["scheme"] != "inproc")):
        raise ScenarioError("address", value, expected, source)
    port = match["port"]
    if port is not None and not 1 <= int(port) <= 65535:
        raise ScenarioError("address", value, "its port must be from 1 to 65535", source)
    return value


def _combine(value: object, source: str | None) -> str:
    if value in _COMBINE:
        return value  # type: ignore[return-value]
    close = difflib.get_close_matches(value, _COMBINE, n=1) if isinstance(value, str) else []
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    raise ScenarioError("combine", value, f"must be product (every combination, the default) "
                        f"or zip (the lists side by side){hint}", source)


def _check_size(parameters: tuple[Parameter, ...], combine: str, force: bool,
                source: str | None) -> None:
    if combine == "zip":
        lengths = {len(p.values) for p in parameters}
        if len(lengths) > 1:
            listed = ", ".join(f"{p.name}: {len(p.values)}" for p in parameters)
            raise ScenarioError("vary", listed, "", source,
                                message=f"vary: combine: zip needs lists of one length, got "
                                        f"{listed} (or use combine: product)")
    n = _count(parameters, combine)
    if n > sys.maxsize:
        raise ScenarioError("vary", n, "", source,
                            message=f"vary: the study has {n} variants, more than any run "
                                    "can go through")
    if n > MAX_VARIANTS and not force:
        sizes = " × ".join(str(len(p.values)) for p in parameters)
        raise ScenarioError("vary", n, "", source,
                            message=f"vary: the study has {n} variants ({sizes}), more than "
                                    f"the {MAX_VARIANTS} accepted; use --force to go ahead "
                                    "(library: force=True)")


def _digest(scenario: dict, fixed: tuple, parameters: tuple[Parameter, ...],
            combine: str) -> str:
    record = {"scenario": scenario, "set": sorted([name, value] for name, value in fixed),
              "vary": [[p.name, list(p.values)] for p in parameters], "combine": combine}
    text = json.dumps(_jsonable(record), sort_keys=True, separators=(",", ":"),
                      ensure_ascii=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _jsonable(value: object) -> object:
    """``value`` as JSON can write it with sorted keys (odd keys and values as text)."""
    if isinstance(value, dict):
        return {k if isinstance(k, str) else repr(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def study_from_dict(data: object, source: str | None = None, base_dir: str | Path | None = None,
                    force: bool = False) -> Study:
    """A validated study from the mapping of a study file.

    Args:
        data: The mapping (as read from YAML).
        source: The study file, for messages (and the source of an inline scenario).
        base_dir: The folder a scenario path is relative to; default the folder of
            ``source``, or the working directory.
        force: Accept more than :data:`MAX_VARIANTS` variants.

    Raises:
        ScenarioError: A key is unknown or missing, a value invalid, a field path unknown
            to the scenario, or the study too large; the message names the field
            (``vary.robots[1].base[0].range``, ``combine``...) and what is valid.
    """
    if not isinstance(data, dict):
        raise ScenarioError("study", data, "must be a mapping with scenario and vary (and "
                            "optionally combine, set, address)", source)
    r = FieldReader(data, "", _STUDY_KEYS, source)
    if base_dir is None:
        base_dir = Path(source).parent if source else Path.cwd()
    scenario, scenario_source = _resolve_scenario(r.get("scenario"), source, Path(base_dir))
    combine = _combine(r.get("combine", "product"), source)
    address = _address(r.get("address", None), source)
    varied = _paths(r.get("vary"), "vary", source)
    if not varied:
        raise ScenarioError("vary", {}, "must list at least one field path to vary", source)
    fixed = []
    base = copy.deepcopy(scenario)
    for name, keys, value in _paths(r.get("set", {}), "set", source):
        check_field_path(base, keys, f"set.{name}", source)
        value = plain(value, f"set.{name}", source)
        apply_value(base, keys, value, name)
        fixed.append((name, value))
    fixed_keys = {parse_field_path(name): name for name, _ in fixed}
    parameters = []
    for name, keys, value in varied:
        for set_keys, set_name in fixed_keys.items():
            if set_keys[:len(keys)] == keys:
                what = "the same field" if set_keys == keys else f"a part of it, {set_name},"
                raise ScenarioError(f"vary.{name}", name, "", source,
                                    message=f"vary.{name}: {what} is also in set; a field is "
                                            "either set (one value) or varied")
        check_field_path(base, keys, f"vary.{name}", source)
        parameters.append(Parameter(name=name, keys=keys,
                                    values=parameter_values(value, f"vary.{name}", source)))
    params = tuple(parameters)
    _check_size(params, combine, force, source)
    return Study(scenario=scenario, parameters=params, combine=combine, fixed=tuple(fixed),
                 address=address, source=source, scenario_source=scenario_source,
                 digest=_digest(scenario, tuple(fixed), params, combine))


def load_study(path: str | Path, force: bool = False) -> Study:
    """Read and validate a study file (YAML, read with the scenario reader's size limits).

    Args:
        path: The study file; a scenario path in it is relative to its folder.
        force: Accept more than :data:`MAX_VARIANTS` variants.

    Raises:
        ScenarioError: The file is missing, too large or not valid YAML, or the study is
            invalid (see :func:`study_from_dict`).
    """
    path = Path(path)
    if not path.is_file():
        raise ScenarioError("file", str(path), "", message=f"{path}: no such study file")
    return study_from_dict(read_yaml_file(path), str(path), path.parent, force=force)
