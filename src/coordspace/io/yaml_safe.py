"""Hardened YAML reading for scenario files: a safe loader, size and alias limits.

The loader is PyYAML's safe loader (libyaml's parser where PyYAML has it) with YAML 1.2
floats, unique mapping keys and values Python cannot hold reported at their line. A file is
refused before its values are built when it is larger than :data:`MAX_FILE_BYTES`, holds more
than :data:`MAX_NODES` YAML nodes, or its aliases would add more than
:data:`MAX_ALIAS_NODES` nodes (or refer to themselves). Every failure is a
:class:`~coordspace.exceptions.ScenarioError` whose message starts with the file name.

The schema (what the values mean) is read by :mod:`coordspace.io.scenario_file`.
"""

from __future__ import annotations

import re
from collections.abc import Hashable
from pathlib import Path

import yaml

from coordspace.exceptions import ECHO_LIMIT, ScenarioError, short_repr

__all__ = ["MAX_ALIAS_NODES", "MAX_FILE_BYTES", "MAX_NODES", "read_yaml_file"]

#: Largest scenario file read [bytes]; a scenario is a few kilobytes.
MAX_FILE_BYTES = 10_000_000
#: Most YAML nodes (values, lists and mappings) in a scenario file; 10 000 waypoints for
#: each robot make 60 000.
MAX_NODES = 300_000
#: Most YAML nodes that aliases may add to a document in all (an alias repeats its
#: anchor's node with everything inside it); a scenario needs no more than a few small ones.
MAX_ALIAS_NODES = 10_000

# YAML 1.2 reads 1e-3, 1E+5, .5 and -2.5e-7 as floats; PyYAML's YAML 1.1 resolver wants a
# dot and a signed exponent (1.0e-3) and would read them as strings. This pattern accepts
# YAML 1.1's floats (including 1_000.5 and 1:30.5) and YAML 1.2's; a number without a dot
# or an exponent stays an integer, and quoted text stays a string.
_FLOAT = re.compile(r"""^(?:
      [-+]?(?:[0-9][0-9_]*\.[0-9_]*|\.[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)?
    | [-+]?[0-9][0-9_]*[eE][-+]?[0-9]+
    | [-+]?[0-9][0-9_]*(?::[0-5]?[0-9])+\.[0-9_]*
    | [-+]?\.(?:inf|Inf|INF)
    | \.(?:nan|NaN|NAN)
    )$""", re.X)
_FLOAT_TAG = "tag:yaml.org,2002:float"


def _construct_mapping(loader, node: yaml.MappingNode, deep: bool = False):
    """A mapping that rejects duplicate (and unhashable) keys instead of keeping the last."""
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if not isinstance(key, Hashable):
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping", node.start_mark,
                "found a key that is not a single value", key_node.start_mark)
        if key in seen:
            raise yaml.constructor.ConstructorError(
                None, None, f"duplicate key {short_repr(key)}", key_node.start_mark)
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


class _ScenarioConstructor:
    """Mixin: a value that Python cannot represent is a YAML error at its line."""

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep=deep)  # type: ignore[misc]
        except (ValueError, ArithmeticError) as exc:
            value = node.value if isinstance(node, yaml.ScalarNode) else ""
            if isinstance(value, str) and value.lstrip("+-").isdigit() and len(value) > 300:
                problem = f"the integer has {len(value.lstrip('+-'))} digits, too many"
            else:
                problem = f"cannot read the value {short_repr(value)}: {exc}"
            raise yaml.constructor.ConstructorError(None, None, problem,
                                                    node.start_mark) from None


def _scenario_loader(base: type) -> type:
    """A safe loader on ``base``: YAML 1.2 floats, unique keys, values checked."""
    loader = type(f"_Scenario{base.__name__}", (_ScenarioConstructor, base), {})
    loader.yaml_implicit_resolvers = {
        first: [(tag, _FLOAT if tag == _FLOAT_TAG else regexp) for tag, regexp in resolvers]
        for first, resolvers in base.yaml_implicit_resolvers.items()
    }
    loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_mapping)
    return loader


_PyLoader = _scenario_loader(yaml.SafeLoader)
#: The loader used: libyaml's parser where PyYAML has it (tens of times faster), else Python's.
_Loader = _scenario_loader(yaml.CSafeLoader) if getattr(yaml, "__with_libyaml__", False) \
    else _PyLoader


def _alias_problem(root: yaml.Node) -> tuple[str, yaml.Node | None] | None:
    """Why the aliases of a composed document are refused, and the anchor's node, or None.

    An alias makes its anchor's node appear again, with everything inside it, so that a few
    lines of nested aliases can stand for billions of nodes ("billion laughs"). The composed
    document is a graph in which an aliased node has several parents: the nodes that the
    aliases add are counted on it, each node visited once, nothing expanded.
    """
    if isinstance(root, yaml.ScalarNode):
        return None
    size: dict[int, int] = {}  # id(collection) → nodes in its expansion, itself included
    open_: set[int] = set()  # collections on the current path
    scalars: set[int] = set()
    shared: dict[int, yaml.Node] = {}
    repeated_scalars = 0
    stack: list[tuple[yaml.Node, bool]] = [(root, False)]
    while stack:
        node, leaving = stack.pop()
        key = id(node)
        children = (node.value if isinstance(node, yaml.SequenceNode)
                    else [c for pair in node.value for c in pair])
        if leaving:
            size[key] = 1 + sum(size.get(id(c), 1) for c in children)
            open_.discard(key)
            continue
        if key in open_:
            return "an alias refers to a node that contains it (a recursive structure)", node
        if key in size:
            shared[key] = node
            continue
        open_.add(key)
        stack.append((node, True))
        for child in children:
            if isinstance(child, yaml.ScalarNode):
                if id(child) in scalars:
                    repeated_scalars += 1
                scalars.add(id(child))
            else:
                stack.append((child, False))
    if not shared and not repeated_scalars:
        return None
    added = size[id(root)] - len(size) - len(scalars)
    if added <= MAX_ALIAS_NODES:
        return None
    biggest = max(shared.values(), key=lambda n: size[id(n)], default=None)
    holds = (f" (the anchored node here alone holds {size[id(biggest)]})"
             if biggest is not None else "")
    return (f"its aliases would add {added} nodes to the document, more than the "
            f"{MAX_ALIAS_NODES} accepted{holds}; a scenario needs no more than a few small "
            "aliases", biggest)


def read_yaml_file(path: str | Path) -> object:
    """The data of the YAML file at ``path``, read with the hardened loader.

    YAML numbers are read as YAML 1.2 reads them (``1e-3`` is a number; ``"1e-3"``, quoted,
    a string). A file larger than :data:`MAX_FILE_BYTES`, of more than :data:`MAX_NODES`
    YAML nodes, or whose aliases would add more than :data:`MAX_ALIAS_NODES` nodes (or refer
    to themselves), is refused before its values are built.

    Raises:
        ScenarioError: The file is missing, too large, unreadable, not UTF-8 or not valid
            YAML (the message starts with the file name).
    """
    path = Path(path)
    source = str(path)
    try:
        with path.open("rb") as f:
            raw = f.read(MAX_FILE_BYTES + 1)
            if len(raw) > MAX_FILE_BYTES:
                size = path.stat().st_size if path.is_file() else 0
                what = (f"is {size / 1e6:.3g} MB, larger" if size > MAX_FILE_BYTES
                        else "is larger")
                raise ScenarioError(
                    "file", source, "", message=f"{source}: the file {what} than the "
                    f"{MAX_FILE_BYTES / 1e6:g} MB a scenario file may have; is it the right "
                    "file?")
        text = raw.decode("utf-8")
    except FileNotFoundError:
        raise ScenarioError("file", source, "",
                            message=f"{source}: no such scenario file") from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ScenarioError("file", source, "", message=f"{source}: cannot read: {exc}") from None
    return _parse_yaml(text, source)


_NODE_EVENTS = (yaml.ScalarEvent, yaml.SequenceStartEvent, yaml.MappingStartEvent,
                yaml.AliasEvent)


def _count_nodes(text: str, loader: type, source: str) -> int:
    """Refuse a document of more than :data:`MAX_NODES` nodes, before building any.

    Returns the number of its aliases.

    Parsing events costs a fraction of building nodes and values from them, so that a huge
    document is refused in a fraction of a second per 100 000 nodes.
    """
    counter = loader(text)
    try:
        count = aliases = 0
        while counter.check_event():
            event = counter.get_event()
            if isinstance(event, _NODE_EVENTS):
                count += 1
                aliases += isinstance(event, yaml.AliasEvent)
                if count > MAX_NODES:
                    mark = event.start_mark
                    raise ScenarioError(
                        "file", source, "", message=f"{source}: more than {MAX_NODES} YAML "
                        f"values (numbers, strings, lists, mappings) by line {mark.line + 1}, "
                        "far more than a scenario needs; is it the right file?")
    finally:
        counter.dispose()
    return aliases


def _parse_yaml(text: str, source: str, loader: type | None = None) -> object:
    """The data of a YAML document, with its aliases checked before they are expanded."""
    loader = loader or _Loader
    reader = loader(text)
    try:
        aliases = _count_nodes(text, loader, source)
        node = reader.get_single_node()
        if node is None:
            return None
        problem = _alias_problem(node) if aliases else None
        if problem is not None:
            what, at = problem
            mark = at.start_mark if at is not None else None
            where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
            raise ScenarioError("file", source, "",
                                message=f"{source}: YAML aliases refused{where}: {what}")
        return reader.construct_document(node)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None) or getattr(exc, "context_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = " ".join((getattr(exc, "problem", None) or str(exc)).split())
        if len(problem) > 2 * ECHO_LIMIT:
            problem = problem[:2 * ECHO_LIMIT - 1] + "…"
        raise ScenarioError("file", source, "",
                            message=f"{source}: invalid YAML{where}: {problem}") from None
    except RecursionError:
        raise ScenarioError("file", source, "", message=f"{source}: invalid YAML: nested too "
                            "deeply (a scenario needs a few levels)") from None
    finally:
        reader.dispose()
