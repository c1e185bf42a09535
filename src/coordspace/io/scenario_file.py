"""Scenario files (YAML) → validated :class:`~coordspace.scenario.Scenario` objects.

Every error is a :class:`~coordspace.exceptions.ScenarioError` (or one of the path errors,
prefixed with the field) that names the field path and the bad value and says what is valid,
e.g. ``robots[1].links[0].mass: must be > 0 [kg], got -2.0``. Unknown keys are errors, with a
"did you mean" where a valid key is close. See ``data/two_scara.yaml`` for the schema.
"""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Hashable
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from coordspace.defaults import GRIDPOINTS
from coordspace.exceptions import (
    ECHO_LIMIT,
    CoordspaceError,
    JointLimitError,
    ModelError,
    PathError,
    ScenarioError,
    SingularityError,
    UnreachableError,
    short_repr,
)
from coordspace.paths.blends import Blend, BlendedPath, blend_corners
from coordspace.paths.cartesian import CartesianPath
from coordspace.paths.joint import SINGULARITY_TOLERANCE
from coordspace.robots.arm import Link, PlanarArm
from coordspace.scenario import Coordination, RobotTask, Scenario

__all__ = [
    "MAX_ALIAS_NODES",
    "MAX_FILE_BYTES",
    "MAX_GRIDPOINTS",
    "MAX_NAME_LENGTH",
    "MAX_NODES",
    "demo_scenario_path",
    "load_scenario",
    "scenario_from_dict",
]

_TOP_KEYS = ("name", "gravity", "safety_margin", "singularity_tolerance", "robots", "coordination")
_ROBOT_KEYS = (
    "name", "base", "base_angle", "elbow", "links", "torque_limits", "joint_velocity_limits",
    "joint_limits", "path_speed_limit", "viscous_friction", "coulomb_friction", "path",
    "joint_acceleration_limits", "no_load_speeds",
)
_LINK_KEYS = ("length", "mass", "com", "inertia", "radius")
_PATH_KEYS = ("waypoints", "start", "moves", "blend_radius")
_COORD_KEYS = ("curve", "method", "gridpoints", "start_speed", "end_speed")
_METHODS = ("auto", "reachability", "integration", "dynamic_programming")
_MISSING = object()


#: Largest scenario file read [bytes]; a scenario is a few kilobytes.
MAX_FILE_BYTES = 10_000_000
#: Most YAML nodes (values, lists and mappings) in a scenario file; 10 000 waypoints for
#: each robot make 60 000.
MAX_NODES = 300_000
#: Most YAML nodes that aliases may add to a document in all (an alias repeats its
#: anchor's node with everything inside it); a scenario needs no more than a few small ones.
MAX_ALIAS_NODES = 10_000
#: Longest accepted name (of the scenario, of a robot) [characters].
MAX_NAME_LENGTH = 100
#: Largest accepted coordination.gridpoints.
MAX_GRIDPOINTS = 10_000_000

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


class _Reader:
    """Reads fields of one mapping, tracking the field path for error messages."""

    def __init__(self, data: object, where: str, allowed: tuple[str, ...], source: str | None):
        self.where, self.source = where, source
        if not isinstance(data, dict):
            raise self.error(where or "scenario", data, "must be a mapping of keys to values")
        self.data = data
        for key in data:
            if key not in allowed:
                name = _key_text(key)
                close = difflib.get_close_matches(name, allowed, n=1, cutoff=0.6)
                hint = f"; did you mean {close[0]!r}?" if close else ""
                field = self.path(name)
                raise ScenarioError(
                    field, key, "unknown key", source,
                    message=f"{field}: unknown key{hint} (valid keys: {', '.join(allowed)})",
                )

    def path(self, key: str) -> str:
        return f"{self.where}.{key}" if self.where else key

    def error(self, field: str, value: object, expected: str) -> ScenarioError:
        return ScenarioError(field, value, expected, self.source)

    def get(self, key: str, default: object = _MISSING) -> Any:
        if key in self.data and self.data[key] is not None:
            return self.data[key]
        if default is _MISSING:
            raise ScenarioError(self.path(key), None, "missing", self.source,
                                message=f"{self.path(key)}: required field is missing")
        return default

    def number(self, key: str, default: object = _MISSING, *, low: float | None = None,
               strict: bool = False, high: float | None = None) -> float:
        value = self.get(key, default)
        if value is default and default is not _MISSING:
            return value  # type: ignore[return-value]
        if (isinstance(value, bool) or not isinstance(value, (int, float))
                or not math.isfinite(value)):
            raise self.error(self.path(key), value, "must be a finite number")
        if low is not None and (value <= low if strict else value < low):
            raise self.error(self.path(key), value, f"must be {'>' if strict else '≥'} {low:g}")
        if high is not None and value >= high:
            raise self.error(self.path(key), value, f"must be < {high:g}")
        return float(value)

    def text(self, key: str, default: object = _MISSING) -> Any:
        value = self.get(key, default)
        if value is not default and not isinstance(value, str):
            raise self.error(self.path(key), value, "must be a string")
        return value

    def name(self, key: str, default: str) -> str:
        value = self.text(key, default)
        if not value.strip() or len(value) > MAX_NAME_LENGTH or not value.isprintable():
            raise self.error(self.path(key), value, f"must be a name of 1 to {MAX_NAME_LENGTH} "
                             "printable characters, on one line")
        return value

    def sequence(self, key: str, default: object = _MISSING) -> Any:
        value = self.get(key, default)
        if value is not default and not isinstance(value, list):
            raise self.error(self.path(key), value, "must be a list")
        return value


def _key_text(key: object) -> str:
    """A mapping key as it appears in a field path (a long one cut short)."""
    text = key if isinstance(key, str) else short_repr(key)
    return text if len(text) <= 40 else text[:39] + "…"


def _point(value: object, field: str, source: str | None) -> tuple[float, float]:
    ok = (isinstance(value, list) and len(value) == 2
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                  for v in value))
    if not ok:
        raise ScenarioError(field, value, "must be a point [x, y] of two numbers [m]", source)
    return float(value[0]), float(value[1])


def _model_error(exc: ModelError, prefix: str, source: str | None) -> ScenarioError:
    return ScenarioError(f"{prefix}.{exc.field}", exc.value, exc.expected, source)


def _blend_radius(r: _Reader) -> float:
    """``path.blend_radius`` [m]: a finite number ≥ 0 (0, the default, keeps the corners)."""
    field, value = r.path("blend_radius"), r.get("blend_radius", 0.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise r.error(field, value, "must be a number [m] (the corner blend radius)")
    if not math.isfinite(value):
        raise r.error(field, value, "must be a finite number [m] ≥ 0")
    if value < 0:
        raise r.error(field, value, "must be ≥ 0 [m] (0 keeps the corners, where the robot stops)")
    return float(value)


def _read_path(data: object, where: str,
               source: str | None) -> tuple[CartesianPath, BlendedPath | None]:
    """The path (blended when ``blend_radius`` > 0) and the record of its blends, if any."""
    r = _Reader(data, where, _PATH_KEYS, source)
    path = _read_plain_path(r, where, source)
    radius = _blend_radius(r)
    if radius == 0.0:
        return path, None
    try:
        blended = blend_corners(path, radius)
    except PathError as exc:
        field = r.path("blend_radius")
        raise ScenarioError(field, radius, "", source, message=f"{field}: {exc}") from None
    return blended.path, blended


def _corner_name(blend: Blend, where: str, data: dict) -> str:
    """The corner of a blend in the scenario's own terms, e.g. ``waypoints[1] [0.6, 0.1]``."""
    point = f"[{blend.point[0]:.6g}, {blend.point[1]:.6g}]"
    if "waypoints" in data:
        return f"the corner at {where}.waypoints[{blend.index}] {point}"
    return f"the corner at the end of {where}.moves[{blend.index - 1}] {point}"


def _in_blend(exc: UnreachableError | SingularityError, blended: BlendedPath | None,
              where: str, data: dict) -> str | None:
    """The explanation of a reach or singularity failure inside a blend arc, if it is one."""
    if blended is None or exc.s is None:
        return None
    blend = blended.blend_containing(exc.s)
    if blend is None:
        return None
    clipped = " (clipped)" if blend.clipped else ""
    return (f"s = {exc.s:.6g} lies on the blend of {_corner_name(blend, where, data)}, an arc "
            f"of radius {blend.effective_radius:.6g} m{clipped} for s in "
            f"[{blend.s_start:.6g}, {blend.s_end:.6g}]; use a smaller blend_radius")


def _read_plain_path(r: _Reader, where: str, source: str | None) -> CartesianPath:
    data = r.data
    has_wp, has_moves = "waypoints" in r.data, "moves" in r.data
    if has_wp == has_moves:
        raise ScenarioError(where, data, "needs either 'waypoints' or 'start' with 'moves'", source)
    try:
        if has_wp:
            if "start" in r.data:
                raise r.error(r.path("start"), r.data["start"], "is only used with 'moves'")
            raw = r.sequence("waypoints")
            if len(raw) < 2:
                raise r.error(r.path("waypoints"), raw, "must list at least two points")
            pts = [_point(p, f"{r.path('waypoints')}[{k}]", source) for k, p in enumerate(raw)]
            for k in range(1, len(pts)):
                if pts[k] == pts[k - 1]:
                    raise ScenarioError(
                        f"{r.path('waypoints')}[{k}]", list(pts[k]), "", source,
                        message=f"{r.path('waypoints')}[{k}]: repeats waypoint {k - 1} "
                                f"{list(pts[k])}; consecutive waypoints must differ",
                    )
            return CartesianPath.from_waypoints(pts)
        start = _point(r.get("start"), r.path("start"), source)
        moves = []
        for k, move in enumerate(r.sequence("moves")):
            field = f"{r.path('moves')}[{k}]"
            if not isinstance(move, dict) or len(move) != 1:
                raise ScenarioError(field, move, "must be {line: [x, y]} or "
                                                 "{arc: {via: [x, y], to: [x, y]}}", source)
            (kind, arg), = move.items()
            if kind == "line":
                moves.append(("line", _point(arg, f"{field}.line", source)))
            elif kind == "arc":
                a = _Reader(arg, f"{field}.arc", ("via", "to"), source)
                moves.append(("arc", _point(a.get("via"), a.path("via"), source),
                              _point(a.get("to"), a.path("to"), source)))
            else:
                raise ScenarioError(f"{field}.{_key_text(kind)}", kind,
                                    "must be 'line' or 'arc'", source)
        if not moves:
            raise r.error(r.path("moves"), [], "must list at least one move")
        return CartesianPath.from_moves(start, moves)
    except PathError as exc:
        raise ScenarioError(where, None, "", source, message=f"{where}: {exc}") from None


def _read_robot(data: object, i: int, gravity: float, tolerance: float,
                source: str | None) -> RobotTask:
    where = f"robots[{i}]"
    r = _Reader(data, where, _ROBOT_KEYS, source)
    name = r.name("name", f"robot {i + 1}")
    raw_links = r.sequence("links")
    if not raw_links:
        raise r.error(r.path("links"), raw_links, "must list at least one link")
    links = []
    for j, raw in enumerate(raw_links):
        lr = _Reader(raw, f"{where}.links[{j}]", _LINK_KEYS, source)
        kwargs = {"length": lr.number("length", low=0, strict=True),
                  "mass": lr.number("mass", low=0, strict=True)}
        for key in ("com", "inertia", "radius"):
            if key in lr.data:
                kwargs[key] = lr.number(key, low=0)
        try:
            links.append(Link(**kwargs))
        except ModelError as exc:
            raise _model_error(exc, lr.where, source) from None
    base = _point(r.get("base"), r.path("base"), source)
    elbow = r.text("elbow", "positive")
    if elbow not in ("positive", "negative"):
        raise r.error(r.path("elbow"), elbow, "must be 'positive' (θ2 > 0) or 'negative' (θ2 < 0)")
    kwargs = {
        "links": tuple(links), "torque_limits": r.get("torque_limits"), "base": base,
        "base_angle": r.number("base_angle", 0.0), "elbow": elbow, "gravity": gravity,
        "name": name,
    }
    for key in ("joint_limits", "joint_velocity_limits", "viscous_friction", "coulomb_friction",
                "joint_acceleration_limits", "no_load_speeds"):
        if key in r.data:
            kwargs[key] = r.get(key)
    try:
        arm = PlanarArm(**kwargs)
    except ModelError as exc:
        raise _model_error(exc, where, source) from None
    speed = r.number("path_speed_limit", None, low=0, strict=True)
    path, blended = _read_path(r.get("path"), r.path("path"), source)
    task = RobotTask(arm=arm, path=path, path_speed_limit=speed, singularity_tolerance=tolerance,
                     blended=blended)
    if arm.n_joints != 2:
        raise r.error(r.path("links"), len(links),
                      "must have exactly 2 links for an end-effector path (analytic IK)")
    try:
        task.joint_path  # noqa: B018 - validates reach, singularity and joint limits
    except (UnreachableError, SingularityError, JointLimitError) as exc:
        prefix = f"{source}: " if source else ""
        blend = (None if isinstance(exc, JointLimitError)
                 else _in_blend(exc, blended, r.path("path"), r.data["path"]))
        if blend is None:
            exc.args = (f"{prefix}{r.path('path')}: {exc}",)
        else:
            exc.args = (f"{prefix}{r.path('path')}.blend_radius: {exc}; {blend}",)
        raise
    return task


def scenario_from_dict(data: object, source: str | None = None) -> Scenario:
    """Build a validated scenario from parsed YAML data.

    Args:
        data: The mapping read from a scenario file.
        source: File name used as a prefix in error messages.

    Raises:
        ScenarioError: A field is missing, unknown or invalid.
        UnreachableError, SingularityError, JointLimitError: A path is not feasible for its arm.
    """
    r = _Reader(data, "", _TOP_KEYS, source)
    gravity = r.number("gravity", 0.0, low=0)
    margin = r.number("safety_margin", 0.0, low=0)
    tolerance = r.number("singularity_tolerance", SINGULARITY_TOLERANCE, low=0, high=1)
    robots = r.sequence("robots")
    if len(robots) != 2:
        raise r.error("robots", f"{len(robots)} robots", "must list exactly two robots")
    tasks = tuple(_read_robot(raw, i, gravity, tolerance, source) for i, raw in enumerate(robots))
    if tasks[0].name == tasks[1].name:
        raise r.error("robots[1].name", tasks[1].name, "must differ from robots[0].name")
    coord = Coordination()
    if r.data.get("coordination") == "auto":
        pass  # the planner chooses the curve (also the default without a curve)
    elif "coordination" in r.data and r.data["coordination"] is not None:
        c = _Reader(r.data["coordination"], "coordination", _COORD_KEYS, source)
        curve = c.text("curve", None)
        if curve == "auto":
            curve = None
        if curve is not None:
            from coordspace.curves import CoordinationCurve

            try:
                CoordinationCurve.from_expression(curve, "coordination.curve")
            except CoordspaceError as exc:
                prefix = f"{source}: " if source else ""
                exc.args = (f"{prefix}{exc}",)
                raise
        method = c.text("method", "auto")
        if method not in _METHODS:
            raise c.error("coordination.method", method, f"must be one of {', '.join(_METHODS)}")
        gridpoints = c.get("gridpoints", GRIDPOINTS)
        if (isinstance(gridpoints, bool) or not isinstance(gridpoints, int)
                or not 2 <= gridpoints <= MAX_GRIDPOINTS):
            raise c.error("coordination.gridpoints", gridpoints,
                          f"must be an integer from 2 to {MAX_GRIDPOINTS}")
        coord = Coordination(curve=curve, method=method, gridpoints=gridpoints,
                             start_speed=c.number("start_speed", 0.0, low=0),
                             end_speed=c.number("end_speed", 0.0, low=0))
    return Scenario(robots=tasks, safety_margin=margin, gravity=gravity,  # type: ignore[arg-type]
                    name=r.name("name", "scenario"), coordination=coord)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file.

    YAML numbers are read as YAML 1.2 reads them (``1e-3`` is a number; ``"1e-3"``, quoted,
    a string). A file larger than :data:`MAX_FILE_BYTES`, of more than :data:`MAX_NODES`
    YAML nodes, or whose aliases would add more than :data:`MAX_ALIAS_NODES` nodes (or refer
    to themselves), is refused before its values are built.

    Raises:
        ScenarioError: The file is missing, too large, not valid YAML, or a field is invalid.
        UnreachableError, SingularityError, JointLimitError: A path is not feasible for its arm.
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
    return scenario_from_dict(_parse_yaml(text, source), source)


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


def demo_scenario_path() -> Path:
    """Path of the embedded demo scenario ``two_scara.yaml`` (package data)."""
    return Path(str(resources.files("coordspace") / "data" / "two_scara.yaml"))

