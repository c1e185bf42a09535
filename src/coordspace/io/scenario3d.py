"""The 3-D part of scenario files: arms from URDF along 3-D tool paths with orientation.

A robot is 3-D when it names a ``model`` (bundled, :func:`coordspace.robots.models.bundled_models`)
or a ``urdf`` file (relative to the scenario file); both robots must be of one kind. Its keys::

    - name: left
      model: ur5e                 # or  urdf: models/my_arm.urdf  (+ tcp_frame: tool0)
      base: {xyz: [0.0, 0.0, 0.0], rpy: [0.0, 0.0, 0.0]}        # [m], [rad]
      configuration: {shoulder: left, elbow: up, wrist: noflip}  # or  initial: [q1, ..., q6]
      torque_limits: [150, 150, 150, 28, 28, 28]                 # optional: the model's
      joint_velocity_limits: [3.14, 3.14, 3.14, 3.14, 3.14, 3.14]
      joint_limits: [[-6.28, 6.28], ...]                         # optional: the model's
      path_speed_limit: 1.0       # [m/s] of the tool point
      capsules: [{link: wrist_3_link, a: [0, 0, 0], b: [0, 0, 0.1], radius: 0.05}]  # optional
      path:
        orientation: {rpy: [3.14159, 0.0, 0.0]}   # or {rpys: [[..], ...]}, one per waypoint
        waypoints: [[0.45, -0.30, 0.20], [0.45, 0.35, 0.20]]     # [m], world frame
        blend_radius: 0.0         # or  start: [x, y, z] and moves: [{line: [..]}, {arc: {via, to}}]

Gravity acts along −z of the world (the scenario's ``gravity``). Errors name the field path,
the value and what is valid, as for planar robots.
"""

from __future__ import annotations

from pathlib import Path

from coordspace.exceptions import (
    JointLimitError,
    ModelError,
    PathError,
    ScenarioError,
    SingularityError,
    UnreachableError,
)
from coordspace.io.fields import FieldReader
from coordspace.paths.joint3d import SINGULARITY_TOLERANCE_3D
from coordspace.paths.orientation import Orientation
from coordspace.paths.path3d import Path3D
from coordspace.robots.capsules import capsules_from_records
from coordspace.robots.models import load_model
from coordspace.robots.urdf import UrdfArm
from coordspace.scenario import RobotTask

__all__ = ["ROBOT_KEYS", "SINGULARITY_TOLERANCE_3D", "read_robot3d"]

ROBOT_KEYS = (
    "name", "model", "urdf", "tcp_frame", "base", "configuration", "initial", "torque_limits",
    "joint_velocity_limits", "joint_limits", "joint_acceleration_limits", "no_load_speeds",
    "viscous_friction", "coulomb_friction", "path_speed_limit", "capsules", "path",
)
_BASE_KEYS = ("xyz", "rpy")
_CONFIGURATION_KEYS = ("shoulder", "elbow", "wrist")
_BRANCHES = {"shoulder": ("left", "right"), "elbow": ("up", "down"),
             "wrist": ("flip", "noflip")}
_PATH_KEYS = ("orientation", "waypoints", "start", "moves", "blend_radius")
_ORIENTATION_KEYS = ("rpy", "rpys")
_LIMIT_KEYS = ("torque_limits", "joint_velocity_limits", "joint_limits",
               "joint_acceleration_limits", "no_load_speeds", "viscous_friction",
               "coulomb_friction")


def _vector(r: FieldReader, key: str, size: int, default=None) -> list[float] | None:
    value = r.get(key, default)
    if value is default:
        return default
    field = r.path(key)
    if (not isinstance(value, list) or len(value) != size
            or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
        raise r.error(field, value, f"must be a list of {size} numbers")
    return [float(v) for v in value]


def _base(r: FieldReader) -> dict | None:
    if r.get("base", None) is None:
        return None
    b = FieldReader(r.data["base"], r.path("base"), _BASE_KEYS, r.source)
    return {"xyz": _vector(b, "xyz", 3, [0.0, 0.0, 0.0]),
            "rpy": _vector(b, "rpy", 3, [0.0, 0.0, 0.0])}


def _start(r: FieldReader) -> object:
    """The start of the inverse kinematics: branch flags or joint angles."""
    if "configuration" in r.data and "initial" in r.data:
        raise r.error(r.path("initial"), r.data["initial"],
                      "must not be given together with configuration (give one of them)")
    if r.get("initial", None) is not None:
        value = r.data["initial"]
        if (not isinstance(value, list) or not value
                or any(isinstance(v, bool) or not isinstance(v, (int, float)) for v in value)):
            raise r.error(r.path("initial"), value, "must be a list of joint angles [rad]")
        return [float(v) for v in value]
    if r.get("configuration", None) is None:
        return None
    c = FieldReader(r.data["configuration"], r.path("configuration"), _CONFIGURATION_KEYS,
                    r.source)
    flags = {}
    for key, valid in _BRANCHES.items():
        value = c.text(key, valid[0])
        if value not in valid:
            raise c.error(c.path(key), value, f"must be one of {', '.join(valid)}")
        flags[key] = value
    return flags


def _orientation(p: FieldReader) -> Orientation | None:
    if p.get("orientation", None) is None:
        return None
    o = FieldReader(p.data["orientation"], p.path("orientation"), _ORIENTATION_KEYS, p.source)
    if ("rpy" in o.data) == ("rpys" in o.data):
        raise o.error(o.where, o.data, "must give rpy: [roll, pitch, yaw] (fixed) or rpys: "
                      "one [roll, pitch, yaw] per waypoint [rad]")
    if "rpy" in o.data:
        return Orientation.fixed(_vector(o, "rpy", 3))
    return Orientation.per_waypoint(o.sequence("rpys"))


def _path(data: object, where: str, source: str | None) -> Path3D:
    p = FieldReader(data, where, _PATH_KEYS, source)
    try:
        orientation = _orientation(p)
        if "waypoints" in p.data:
            if "moves" in p.data or "start" in p.data:
                raise p.error(p.path("moves"), p.data.get("moves"),
                              "must not be given together with waypoints")
            return Path3D.from_waypoints(p.sequence("waypoints"),
                                         p.number("blend_radius", 0.0, low=0), orientation)
        if p.get("blend_radius", None) is not None:
            raise p.error(p.path("blend_radius"), p.data["blend_radius"],
                          "applies to waypoints only (3-D moves are not blended): give "
                          "waypoints, or drop blend_radius")
        moves = []
        for k, move in enumerate(p.sequence("moves")):
            m = FieldReader(move, f"{where}.moves[{k}]", ("line", "arc"), source)
            if len(m.data) != 1:
                raise m.error(m.where, move, "must be {line: [x, y, z]} or {arc: {via, to}}")
            if "line" in m.data:
                moves.append(("line", m.data["line"]))
            else:
                a = FieldReader(m.data["arc"], m.path("arc"), ("via", "to"), source)
                moves.append(("arc", a.get("via"), a.get("to")))
        return Path3D.from_moves(p.get("start"), moves, orientation)
    except PathError as exc:
        raise ScenarioError(where, None, "", source, message=f"{where}: {exc}") from None


def _arm(r: FieldReader, name: str, gravity: float, base_dir: Path) -> UrdfArm:
    kwargs = {"name": name, "gravity": gravity, "base": _base(r)}
    if r.get("tcp_frame", None) is not None:
        kwargs["tcp_frame"] = r.text("tcp_frame")
    for key in _LIMIT_KEYS:
        if r.get(key, None) is not None:
            kwargs[key] = r.data[key]
    if r.get("capsules", None) is not None:
        kwargs["capsules"] = capsules_from_records(r.sequence("capsules"), r.path("capsules"))
    if ("model" in r.data) == ("urdf" in r.data):
        raise r.error(r.path("model"), r.data.get("model"),
                      "give either model (a bundled model) or urdf (a file), not both")
    if "model" in r.data:
        return load_model(r.text("model"), **kwargs)
    urdf = Path(r.text("urdf"))
    return UrdfArm(urdf if urdf.is_absolute() else base_dir / urdf, **kwargs)


def _field_error(exc: ModelError, where: str, name: str, source: str | None) -> ScenarioError:
    """A model's error as the scenario field's: ``left.torque_limits`` → ``robots[0]…``."""
    field = exc.field
    for prefix in (f"{name}.", f"{where}."):
        if field.startswith(prefix):
            return ScenarioError(f"{where}.{field[len(prefix):]}", exc.value, exc.expected,
                                 source)
    if field.isidentifier():  # a key of the robot's mapping (model, urdf, ...)
        return ScenarioError(f"{where}.{field}", exc.value, exc.expected, source)
    return ScenarioError(where, None, "", source, message=f"{where}: {exc}")


def read_robot3d(data: object, i: int, gravity: float, tolerance: float,
                 source: str | None) -> RobotTask:
    """Robot ``i`` of a 3-D scenario: its arm from URDF, its tool path, and the joint path.

    Args:
        data: The robot's mapping.
        i: Its index (0 or 1), for the field paths.
        gravity: Along −z of the world [m/s²].
        tolerance: The least admissible smallest singular value of the Jacobian.
        source: The scenario file (URDF paths are relative to its folder).

    Raises:
        ScenarioError: A field is missing, unknown or invalid (the model's errors too,
            prefixed with the field path).
        UnreachableError, SingularityError, JointLimitError: The path is not feasible for
            the arm (prefixed with the path's field).
    """
    where = f"robots[{i}]"
    r = FieldReader(data, where, ROBOT_KEYS, source)
    name = r.name("name", f"robot {i + 1}")
    base_dir = Path(source).parent if source else Path.cwd()
    try:
        arm = _arm(r, name, gravity, base_dir)
    except ModelError as exc:
        raise _field_error(exc, where, name, source) from None
    speed = r.number("path_speed_limit", None, low=0, strict=True)
    path = _path(r.get("path"), r.path("path"), source)
    task = RobotTask(arm=arm, path=path, path_speed_limit=speed,  # type: ignore[arg-type]
                     singularity_tolerance=tolerance, start=_start(r))
    try:
        task.joint_path  # noqa: B018 - validates reach, branch, singularity and joint limits
    except (UnreachableError, SingularityError, JointLimitError, PathError) as exc:
        prefix = f"{source}: " if source else ""
        exc.args = (f"{prefix}{r.path('path')}: {exc}",)
        raise
    except ModelError as exc:
        raise _field_error(exc, where, name, source) from None
    return task
