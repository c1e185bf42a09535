"""Scenario files (YAML) → validated :class:`~coordspace.scenario.Scenario` objects.

Every error is a :class:`~coordspace.exceptions.ScenarioError` (or one of the path errors,
prefixed with the field) that names the field path and the bad value and says what is valid,
e.g. ``robots[1].links[0].mass: must be > 0 [kg], got -2.0``. Unknown keys are errors, with a
"did you mean" where a valid key is close. See ``data/two_scara.yaml`` for the schema of
planar robots, :mod:`coordspace.io.scenario3d` for arms from URDF along 3-D tool paths.
"""

from __future__ import annotations

import math
from importlib import resources
from pathlib import Path

from coordspace.defaults import GRIDPOINTS
from coordspace.exceptions import (
    CoordspaceError,
    JointLimitError,
    ModelError,
    PathError,
    ScenarioError,
    SingularityError,
    UnreachableError,
)
from coordspace.io.fields import MAX_NAME_LENGTH, FieldReader, key_text
from coordspace.io.yaml_safe import MAX_ALIAS_NODES, MAX_FILE_BYTES, MAX_NODES, read_yaml_file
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
#: Largest accepted coordination.gridpoints.
MAX_GRIDPOINTS = 10_000_000


def _point(value: object, field: str, source: str | None) -> tuple[float, float]:
    ok = (isinstance(value, list) and len(value) == 2
          and all(isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                  for v in value))
    if not ok:
        raise ScenarioError(field, value, "must be a point [x, y] of two numbers [m]", source)
    return float(value[0]), float(value[1])


def _model_error(exc: ModelError, prefix: str, source: str | None) -> ScenarioError:
    return ScenarioError(f"{prefix}.{exc.field}", exc.value, exc.expected, source)


def _blend_radius(r: FieldReader) -> float:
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
    r = FieldReader(data, where, _PATH_KEYS, source)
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


def _read_plain_path(r: FieldReader, where: str, source: str | None) -> CartesianPath:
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
                a = FieldReader(arg, f"{field}.arc", ("via", "to"), source)
                moves.append(("arc", _point(a.get("via"), a.path("via"), source),
                              _point(a.get("to"), a.path("to"), source)))
            else:
                raise ScenarioError(f"{field}.{key_text(kind)}", kind,
                                    "must be 'line' or 'arc'", source)
        if not moves:
            raise r.error(r.path("moves"), [], "must list at least one move")
        return CartesianPath.from_moves(start, moves)
    except PathError as exc:
        raise ScenarioError(where, None, "", source, message=f"{where}: {exc}") from None


def _read_robot(data: object, i: int, gravity: float, tolerance: float,
                source: str | None) -> RobotTask:
    where = f"robots[{i}]"
    r = FieldReader(data, where, _ROBOT_KEYS, source)
    name = r.name("name", f"robot {i + 1}")
    raw_links = r.sequence("links")
    if not raw_links:
        raise r.error(r.path("links"), raw_links, "must list at least one link")
    links = []
    for j, raw in enumerate(raw_links):
        lr = FieldReader(raw, f"{where}.links[{j}]", _LINK_KEYS, source)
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


def _is_3d(robots: list) -> bool:
    """Whether a robots list names arms from URDF (``model`` or ``urdf``)."""
    return any(isinstance(r, dict) and ("model" in r or "urdf" in r) for r in robots)


def scenario_from_dict(data: object, source: str | None = None) -> Scenario:
    """Build a validated scenario from parsed YAML data.

    Args:
        data: The mapping read from a scenario file.
        source: File name used as a prefix in error messages.

    Raises:
        ScenarioError: A field is missing, unknown or invalid.
        UnreachableError, SingularityError, JointLimitError: A path is not feasible for its arm.
    """
    r = FieldReader(data, "", _TOP_KEYS, source)
    gravity = r.number("gravity", 0.0, low=0)
    margin = r.number("safety_margin", 0.0, low=0)
    robots = r.sequence("robots")
    if len(robots) != 2:
        raise r.error("robots", f"{len(robots)} robots", "must list exactly two robots")
    if _is_3d(robots):  # arms from URDF along 3-D tool paths (pinocchio: imported here)
        from coordspace.io.scenario3d import SINGULARITY_TOLERANCE_3D, read_robot3d

        kinds = [_is_3d([raw]) for raw in robots]
        if kinds[0] != kinds[1]:
            raise r.error("robots[1]", "a URDF arm" if kinds[1] else "a planar arm",
                          "must be of the same kind as robots[0] (both planar: links; both "
                          "from URDF: model or urdf)")
        tolerance = r.number("singularity_tolerance", SINGULARITY_TOLERANCE_3D, low=0)
        tasks = tuple(read_robot3d(raw, i, gravity, tolerance, source)
                      for i, raw in enumerate(robots))
    else:
        tolerance = r.number("singularity_tolerance", SINGULARITY_TOLERANCE, low=0, high=1)
        tasks = tuple(_read_robot(raw, i, gravity, tolerance, source)
                      for i, raw in enumerate(robots))
    if tasks[0].name == tasks[1].name:
        raise r.error("robots[1].name", tasks[1].name, "must differ from robots[0].name")
    coord = Coordination()
    if r.data.get("coordination") == "auto":
        pass  # the planner chooses the curve (also the default without a curve)
    elif "coordination" in r.data and r.data["coordination"] is not None:
        c = FieldReader(r.data["coordination"], "coordination", _COORD_KEYS, source)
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
    to themselves), is refused before its values are built (see
    :mod:`coordspace.io.yaml_safe`).

    Raises:
        ScenarioError: The file is missing, too large, not valid YAML, or a field is invalid.
        UnreachableError, SingularityError, JointLimitError: A path is not feasible for its arm.
    """
    return scenario_from_dict(read_yaml_file(path), str(Path(path)))


def demo_scenario_path(three_d: bool = False) -> Path:
    """Path of an embedded demo scenario (package data).

    ``two_scara.yaml`` (the planar demo), or ``two_ur5e.yaml`` with ``three_d`` (two UR5e
    arms from URDF on one table, the 3-D demo).
    """
    name = "two_ur5e.yaml" if three_d else "two_scara.yaml"
    return Path(str(resources.files("coordspace") / "data" / name))

