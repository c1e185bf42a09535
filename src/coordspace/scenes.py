"""Seeded two-SCARA scenes for tests and benchmarks, tagged with their component count.

A scene is a random :class:`~coordspace.scenario.Scenario` of two horizontal two-link arms
(SCARA) whose end-effector paths cross, with the number of collision components of its
coordination space. Two kinds:

- ``"single"``: two straight paths that cross once, near the same fraction of their
  lengths, so that the straight coordination s2 = s1 collides. Exactly one component, and
  a monotone collision-free curve exists.
- ``"multi"``: robot 1's path swings across robot 2's straight path several times: an S
  of two arcs crossing it twice (``"s"``), a zig-zag polyline of three to five waypoints
  with corners (``"3wp"``, ``"4wp"``, ``"5wp"``) or one wide arc crossing it twice
  (``"arc"``). At least two components, and a monotone collision-free curve exists.

The recipe of a draw (after ``benchmarks/bench_planner.py``): links 0.4–0.55 m and
0.3–0.45 m with masses 3–6 kg and 1.5–3 kg and radii 30 and 25 mm, torque limits (25, 7) N m
scaled by 0.6–1.6, joint speed limits (6, 8) rad/s, joint position limits ±2.8 rad, each
arm's elbow branch at random; path speed limits 1.5–5 m/s; a safety margin of 0, 5 or
10 mm. Robot 1's base is at the origin, robot 2's faces it from beyond the paths' centre x.

- single: x at 50–70% of robot 1's reach, robot 2's base at 50–70% of its reach from x;
  two lines of 0.35–0.6 m through x at 45–170° to each other, x at 30–70% of robot 1's
  line and within 8% of the same fraction of robot 2's (so s2 = s1 meets the crossing).
- multi: x and robot 2's base 6–15 cm past each arm's first link (each elbow stays on its
  own side), robot 2's base within 0.4 rad of the line of robot 1's base and x. Robot 2
  runs along an axis through x across that line (±0.3 rad; path tilted ±0.15 rad, shifted
  ±2 cm); robot 1 runs the other way, 0.4–0.6 m along the axis, and swings 7–14 cm to
  either side of it. Each swing to robot 2's side gives one component; while robot 1 is on
  its own side robot 2 may pass, so a monotone curve exists.

A draw is rejected and redrawn (at most :data:`MAX_ATTEMPTS` times, then
:class:`SceneError`) when a path comes within 2% of an arm's reach of the edges of its
workspace, is unreachable, passes near a singularity or leaves the joint limits, when the
start or goal poses collide, when no monotone collision-free curve is certified, when the
component count does not fit the kind, when the solo optima started together are clear
(nothing to coordinate), or when the count differs on a map twice as fine (the tag must
not hang on the resolution). Components are those of
:func:`coordspace.cspace.map_coordination_space` at :data:`TAG_RESOLUTION`: the
8-connected components of the cells not certified free.

Everything comes from ``numpy.random.default_rng(seed)``: the same seed and kind give the
same scene (and the same label), run after run.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coordspace.cspace import CoordinationSpace, map_coordination_space
from coordspace.curves import SoloCurve
from coordspace.exceptions import CoordspaceError, ModelError, SceneError
from coordspace.geometry.pairs import capsule_distance_pairs
from coordspace.paths.cartesian import CartesianPath
from coordspace.robots.arm import Link, PlanarArm
from coordspace.scenario import RobotTask, Scenario
from coordspace.timing import time_scale

__all__ = [
    "KINDS",
    "MAX_ATTEMPTS",
    "TAG_RESOLUTION",
    "Scene",
    "SceneError",
    "diagonal_collides",
    "random_scene",
    "scenes",
    "solo_optima_collide",
]

#: The kinds of scene: one collision component, or several.
KINDS = ("single", "multi")

#: Grid points per axis of the map whose components tag a scene.
TAG_RESOLUTION = 120

#: Draws a scene may take before :func:`random_scene` gives up.
MAX_ATTEMPTS = 200

#: Samples of the straight coordination s2 = s1 in :func:`diagonal_collides`.
DIAGONAL_SAMPLES = 2001

_MULTI_FAMILIES = ("s", "zigzag", "arc")
_ENDS = np.array([0.0, 1.0])


@dataclass(frozen=True)
class Scene:
    """A seeded two-SCARA scenario and its tag.

    Attributes:
        scenario: The scenario (robots "left" and "right", their paths and limits).
        kind: ``"single"`` (one collision component) or ``"multi"`` (two or more).
        components: Number of collision components of the coordination space: the
            8-connected components of the cells not certified free on the map at
            ``resolution`` (the same count on a map twice as fine).
        seed: The seed that :func:`random_scene` drew it from.
        label: ``"{kind}-{family}-s{seed}"``, e.g. ``"multi-3wp-s2031"``; the family is
            ``line`` (single), ``s``, ``3wp``–``5wp`` or ``arc``.
        attempts: Draws it took (``attempts − 1`` were rejected).
        resolution: Grid points per axis of the map that gave ``components``.
    """

    scenario: Scenario
    kind: str
    components: int
    seed: int
    label: str
    attempts: int = 1
    resolution: int = TAG_RESOLUTION


def _check_kind(kind: object) -> str:
    if not isinstance(kind, str) or kind not in KINDS:
        raise ModelError("kind", kind, f"must be one of {', '.join(map(repr, KINDS))}")
    return kind


def _unit(angle: float) -> np.ndarray:
    return np.array([math.cos(angle), math.sin(angle)])


def _links(rng: np.random.Generator) -> tuple[Link, Link]:
    """Two random SCARA links: 0.4–0.55 m of 3–6 kg, then 0.3–0.45 m of 1.5–3 kg."""
    l1, l2 = rng.uniform(0.4, 0.55), rng.uniform(0.3, 0.45)
    m1, m2 = rng.uniform(3, 6), rng.uniform(1.5, 3)
    return Link(float(l1), float(m1), radius=0.03), Link(float(l2), float(m2), radius=0.025)


def _arm(name: str, links: tuple[Link, Link], base: np.ndarray, angle: float,
         rng: np.random.Generator, torque_scale: float) -> PlanarArm:
    """A SCARA arm of ``links`` at ``base`` [m], its x axis at ``angle`` [rad]."""
    return PlanarArm(
        links=links, torque_limits=(25.0 * torque_scale, 7.0 * torque_scale),
        base=(float(base[0]), float(base[1])), base_angle=float(angle),
        elbow=str(rng.choice(["positive", "negative"])), joint_limits=((-2.8, 2.8), (-2.8, 2.8)),
        joint_velocity_limits=(6.0, 8.0), name=name)


def _single_paths(x: np.ndarray, rng: np.random.Generator):
    """Two straight paths crossing at ``x`` near the same fraction of their lengths."""
    angle1 = rng.uniform(0, 2 * math.pi)  # crossing at 45–170°: the starts apart
    u1 = _unit(angle1)
    u2 = _unit(angle1 + rng.uniform(0.8, 3.0) * (1 if rng.random() < 0.5 else -1))
    length1, length2 = rng.uniform(0.35, 0.6, 2)
    c1 = rng.uniform(0.3, 0.7)
    c2 = float(np.clip(c1 + rng.uniform(-0.08, 0.08), 0.25, 0.75))
    p1 = CartesianPath.from_waypoints([x - c1 * length1 * u1, x + (1 - c1) * length1 * u1])
    p2 = CartesianPath.from_waypoints([x - c2 * length2 * u2, x + (1 - c2) * length2 * u2])
    return "line", p1, p2


def _multi_paths(x: np.ndarray, base2: np.ndarray, rng: np.random.Generator):
    """Robot 1's curved path about an axis through ``x`` and robot 2's line along it.

    The axis runs across the line of the bases; robot 2 runs along it, robot 1's way (the
    components near the diagonal) or the other way (off it), at random.
    Robot 1's path swings to robot 2's side of the axis (lateral offset > 0) and back to its
    own: each swing to robot 2's side makes one collision component, the stretches on robot
    1's side leave free strips (robot 1 waits there while robot 2 passes).
    """
    family = _MULTI_FAMILIES[int(rng.integers(len(_MULTI_FAMILIES)))]
    w = (base2 - x) / np.linalg.norm(base2 - x)  # towards robot 2
    u = _unit(math.atan2(w[1], w[0]) + (math.pi / 2 + rng.uniform(-0.3, 0.3))
              * (1 if rng.random() < 0.5 else -1))  # the axis, robot 1's direction
    n = w - (w @ u) * u
    n /= np.linalg.norm(n)  # lateral: towards robot 2
    length = rng.uniform(0.4, 0.6)
    h = rng.uniform(0.07, 0.14)  # swing [m]

    def at(t: float, lateral: float) -> np.ndarray:
        return x + t * length * u + lateral * n

    if family == "s":  # two arcs of opposite bend, crossing the axis twice
        d = rng.uniform(0.03, 0.07)
        p1 = CartesianPath.from_moves(at(-0.5, d), [("arc", at(-0.25, -h), at(0.0, d)),
                                                    ("arc", at(0.25, h), at(0.5, d))])
    elif family == "zigzag":  # 3–5 corners at alternating sides, robot 2's side first
        k = int(rng.integers(3, 6))
        lateral = np.where(np.arange(k) % 2 == 0, 1.0, -1.0) * h * rng.uniform(0.6, 1.0, k)
        p1 = CartesianPath.from_waypoints([at(t, lat) for t, lat in
                                           zip(np.linspace(-0.5, 0.5, k), lateral, strict=True)])
        family = f"{k}wp"
    else:  # one wide arc bulging to robot 1's side, its ends on robot 2's side
        p1 = CartesianPath.from_moves(at(-0.5, rng.uniform(0.03, 0.08)), [
            ("arc", at(rng.uniform(-0.1, 0.1), -h), at(0.5, rng.uniform(0.03, 0.08)))])
    tilt = _unit(rng.uniform(-0.15, 0.15))
    along = np.array([u[0] * tilt[0] - u[1] * tilt[1], u[0] * tilt[1] + u[1] * tilt[0]])
    centre = x + rng.uniform(-0.02, 0.02) * n
    half = rng.uniform(0.45, 0.6) * length
    ends = [centre - half * along, centre + half * along]
    if rng.random() < 0.5:  # robot 2 the other way: the components off the diagonal
        ends.reverse()
    p2 = CartesianPath.from_waypoints(ends)
    return family, p1, p2


def _draw(rng: np.random.Generator, kind: str) -> tuple[str, Scenario]:
    """One candidate scenario of ``kind`` (may be unreachable: the caller checks)."""
    torque_scale = rng.uniform(0.6, 1.6)
    links1, links2 = _links(rng), _links(rng)
    if kind == "single":  # the centre at 50–70% of each arm's reach
        r1, r2 = (rng.uniform(0.5, 0.7) * (a.length + b.length) for a, b in (links1, links2))
        away = rng.uniform(-1.0, 1.0)
    else:  # the centre 6–15 cm past each arm's first link: the elbows stay on their side
        r1, r2 = (a.length + rng.uniform(0.06, 0.15) for a, _ in (links1, links2))
        away = rng.uniform(-0.4, 0.4)
    x = r1 * _unit(rng.uniform(-1, 1))
    base2 = x + r2 * _unit(math.atan2(x[1], x[0]) + away)
    if np.linalg.norm(base2) < 0.5:
        raise _Reject("bases")
    family, p1, p2 = _single_paths(x, rng) if kind == "single" else _multi_paths(x, base2, rng)
    left = _arm("left", links1, np.zeros(2), math.atan2(x[1], x[0]), rng, torque_scale)
    right = _arm("right", links2, base2, math.atan2(*(x - base2)[::-1]), rng, torque_scale)
    speeds = rng.uniform(1.5, 5.0, 2)
    margin = float(rng.choice([0.0, 0.005, 0.01]))
    sc = Scenario((RobotTask(left, p1, float(speeds[0])), RobotTask(right, p2, float(speeds[1]))),
                  safety_margin=margin, name=f"{kind}-{family}")
    return family, sc


class _Reject(Exception):
    """A draw fails one of the checks (``args[0]`` names it)."""


def diagonal_collides(scenario: Scenario, samples: int = DIAGONAL_SAMPLES) -> bool:
    """Whether the straight coordination s2 = s1 violates the safety margin.

    Args:
        scenario: The scenario.
        samples: Points s in [0, 1] sampled along the diagonal.

    Returns:
        True when a sample has d(s, s) ≤ margin (a certain collision); False when none has.
    """
    s = np.linspace(0.0, 1.0, samples)
    space = CoordinationSpace(scenario)
    return bool(np.min(space.distance(s, s).distance) <= space.safety_margin)


def solo_optima_collide(scenario: Scenario, samples: int = DIAGONAL_SAMPLES) -> bool:
    """Whether both robots on their solo time-optimal motions, started together, collide.

    Sampled at ``samples`` instants over the longer motion (a sample at or below the
    margin is a collision). Scenes where they do not need no coordination at all (the
    answer is T_lb = max(T1*, T2*)), so every scene is drawn until they do.
    """
    trajectories = [time_scale(scenario, SoloCurve(r)) for r in (0, 1)]
    t = np.linspace(0.0, max(tr.duration for tr in trajectories), samples)
    s = [tr.at_time(np.minimum(t, tr.duration)).robots[r].s
         for r, tr in enumerate(trajectories)]
    space = CoordinationSpace(scenario)
    return bool(space.distance(s[0], s[1]).distance.min() <= space.safety_margin)


def _prefilter(sc: Scenario) -> None:
    """Cheap checks before the joint paths (both checked exactly later).

    The paths keep 2% of the reach inside each arm's annulus, and the start and goal poses
    clear each other.
    """
    poses = []
    for task in sc.robots:
        arm = task.arm
        inner, outer = arm.reach
        r = np.linalg.norm(task.path.position(np.linspace(0.0, 1.0, 65)) - np.array(arm.base),
                           axis=1)
        if r.max() > 0.98 * outer or r.min() < inner + 0.02 * outer:
            raise _Reject("reach")
        poses.append(arm.forward_kinematics(arm.inverse_kinematics(task.path.position(_ENDS))))
    d = capsule_distance_pairs(poses[0], sc.arms[0].radii, poses[1], sc.arms[1].radii).distance
    if np.min(d) <= sc.safety_margin:
        raise _Reject("endpoints")


def _tag(sc: Scenario, kind: str, resolution: int) -> int:
    """The component count of ``sc``, or :class:`_Reject` when it does not fit ``kind``."""
    _prefilter(sc)
    try:
        sc.joint_paths  # noqa: B018 - reachable, clear of singularities and joint limits
        CoordinationSpace(sc).check_endpoints()
    except CoordspaceError as exc:
        raise _Reject(type(exc).__name__) from exc
    cmap = map_coordination_space(sc, resolution=resolution)
    count = len(cmap.components)
    if not cmap.monotone.exists:
        raise _Reject("monotone")
    if (count != 1) if kind == "single" else (count < 2):
        raise _Reject("components")
    if kind == "single" and not diagonal_collides(sc):
        raise _Reject("diagonal")
    if not solo_optima_collide(sc):
        raise _Reject("compatible")
    if len(map_coordination_space(sc, resolution=2 * resolution).components) != count:
        raise _Reject("resolution")
    return count


def random_scene(seed: int, kind: str, resolution: int = TAG_RESOLUTION) -> Scene:
    """The scene of ``kind`` drawn from ``seed``: the first draw that passes every check.

    Args:
        seed: Seed of ``numpy.random.default_rng``.
        kind: ``"single"`` or ``"multi"`` (see the module's docstring).
        resolution: Grid points per axis of the map that tags the scene (confirmed at twice
            as many).

    Raises:
        ModelError: ``kind`` is not one of :data:`KINDS`, or ``seed`` not an integer ≥ 0.
        SceneError: No draw passed in :data:`MAX_ATTEMPTS`.
    """
    _check_kind(kind)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ModelError("seed", seed, "must be an integer ≥ 0")
    rng = np.random.default_rng(seed)
    reasons: dict[str, int] = {}
    for attempt in range(1, MAX_ATTEMPTS + 1):
        try:
            family, sc = _draw(rng, kind)
            count = _tag(sc, kind, resolution)
        except (_Reject, CoordspaceError) as exc:
            why = exc.args[0] if isinstance(exc, _Reject) else type(exc).__name__
            reasons[why] = reasons.get(why, 0) + 1
            continue
        return Scene(sc, kind, count, int(seed), f"{kind}-{family}-s{seed}", attempt, resolution)
    raise SceneError(kind, int(seed), MAX_ATTEMPTS, reasons)


def scenes(count: int, kind: str, seed: int = 2026,
           resolution: int = TAG_RESOLUTION) -> list[Scene]:
    """``count`` scenes of ``kind``, from the seeds ``seed``, ``seed + 1`` and so on.

    Each is :func:`random_scene` of its own seed, so any one is rebuilt from its label.

    Args:
        count: Number of scenes, ≥ 0.
        kind: ``"single"`` or ``"multi"``.
        seed: Seed of the first scene.
        resolution: Grid points per axis of the tagging map.

    Raises:
        ModelError: ``kind`` is unknown, ``count`` is not an integer ≥ 0 or ``seed`` not
            an integer ≥ 0.
        SceneError: A seed gave no scene within :data:`MAX_ATTEMPTS` draws.
    """
    _check_kind(kind)
    if isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 0:
        raise ModelError("count", count, "must be an integer ≥ 0")
    return [random_scene(seed + i, kind, resolution) for i in range(int(count))]
