"""Exceptions of coordspace: one root, subclasses that carry the offending values.

Every error message says what was wrong, with which value, and what would be valid, so
that the command-line interface can print it as one line.
"""

from __future__ import annotations

import math
import reprlib
from collections.abc import Sequence
from pathlib import Path

__all__ = [
    "AnalyticMethodError",
    "AuditError",
    "BranchLostError",
    "CoordspaceError",
    "CurveCollisionError",
    "CurveError",
    "DelayError",
    "EndpointCollisionError",
    "EngineError",
    "FolderError",
    "InfeasibleError",
    "JacobianSingularityError",
    "JointLimitError",
    "ModelError",
    "NoCoordinationError",
    "PathError",
    "PlanFileError",
    "PlanningError",
    "PoseUnreachableError",
    "RegionGridError",
    "ResourceLimitError",
    "ScenarioError",
    "SceneError",
    "SimulationError",
    "SingularityError",
    "StudyIncompleteError",
    "UnreachableError",
    "WriterUnavailableError",
]


ECHO_LIMIT = 80
"""Characters of an offending value that an error message echoes at most."""

_REPR = reprlib.Repr()
_REPR.maxstring = _REPR.maxother = ECHO_LIMIT
_REPR.maxlist = _REPR.maxtuple = _REPR.maxdict = _REPR.maxset = 8
_REPR.maxlevel = 3


def short_repr(value: object, limit: int = ECHO_LIMIT) -> str:
    """``repr(value)`` cut to about ``limit`` characters (a huge value is never rendered)."""
    text = _REPR.repr(value)
    if len(text) > limit:
        text = text[: limit - 1] + "…"
    return text


class CoordspaceError(Exception):
    """Root of every error that coordspace raises on purpose."""


class ModelError(CoordspaceError, ValueError):
    """A model parameter has an invalid value.

    Attributes:
        field: Name of the parameter, e.g. ``links[0].mass``.
        value: The offending value.
        expected: What would be valid, e.g. ``must be > 0``.
    """

    def __init__(self, field: str, value: object, expected: str):
        self.field = field
        self.value = value
        self.expected = expected
        super().__init__(f"{field}: {expected}, got {short_repr(value)}")


class ScenarioError(ModelError):
    """A scenario field has an invalid value.

    Attributes:
        field: Path of the field in the scenario, e.g. ``robots[1].links[0].mass``.
        value: The offending value (as read).
        expected: What would be valid.
        source: The scenario file, when the scenario came from one.
    """

    def __init__(
        self,
        field: str,
        value: object,
        expected: str,
        source: str | None = None,
        message: str | None = None,
    ):
        super().__init__(field, value, expected)
        self.source = source
        text = message if message is not None else self.args[0]
        self.args = (f"{source}: {text}" if source else text,)


class PathError(CoordspaceError, ValueError):
    """A path is malformed (too few points, repeated waypoints, degenerate arc...)."""


class CurveError(CoordspaceError, ValueError):
    """A coordination curve, or the expression or points that define it, is invalid.

    Attributes:
        field: What is invalid, e.g. ``coordination.curve``, ``points[2]`` or ``sigma``.
        value: The offending value (an expression's text, a point, a value of s2...).
        expected: What would be valid, e.g. ``must be non-decreasing``.
        column: For a syntax error in an expression, the column (1-based) of the offending
            character in its text; otherwise None.
    """

    def __init__(
        self,
        field: str,
        value: object,
        expected: str,
        message: str | None = None,
        column: int | None = None,
    ):
        self.field = field
        self.value = value
        self.expected = expected
        self.column = column
        text = message if message is not None else f"{expected}, got {short_repr(value)}"
        super().__init__(f"{field}: {text}")


class UnreachableError(CoordspaceError, ValueError):
    """A Cartesian point lies outside the reachable annulus of an arm.

    Attributes:
        robot: Name of the robot.
        point: The point [m], shape (2,).
        distance: Its distance from the base [m].
        inner: Inner radius of the reachable annulus [m].
        outer: Outer radius of the reachable annulus [m].
        s: Path parameter of the point, when it lies on a path.
    """

    def __init__(
        self,
        robot: str,
        point: Sequence[float],
        distance: float,
        inner: float,
        outer: float,
        s: float | None = None,
    ):
        self.robot = robot
        self.point = (float(point[0]), float(point[1]))
        self.distance = float(distance)
        self.inner = float(inner)
        self.outer = float(outer)
        self.s = s
        at = f" at s = {s:.6g}" if s is not None else ""
        super().__init__(
            f"{robot}: point ({self.point[0]:.6g}, {self.point[1]:.6g}) m{at} is out of reach: "
            f"its distance from the base is {self.distance:.6g} m, the reachable annulus is "
            f"{self.inner:.6g} m ≤ r ≤ {self.outer:.6g} m"
        )


class SingularityError(CoordspaceError, ValueError):
    """A path comes too close to a kinematic singularity (|sin θ2| below a tolerance).

    Attributes:
        robot: Name of the robot.
        s: Path parameter where |sin θ2| is smallest.
        margin: The smallest |sin θ2| along the path.
        tolerance: The required minimum of |sin θ2|.
    """

    def __init__(self, robot: str, s: float, margin: float, tolerance: float,
                 message: str | None = None):
        self.robot = robot
        self.s = float(s)
        self.margin = float(margin)
        self.tolerance = float(tolerance)
        super().__init__(message or (
            f"{robot}: path passes near a singularity: |sin θ2| = {self.margin:.4g} at "
            f"s = {self.s:.6g}, must stay ≥ {self.tolerance:.4g} (keep the end effector away "
            "from the inner and outer edges of the workspace)"))


class JointLimitError(CoordspaceError, ValueError):
    """A joint leaves its position limits along a path.

    Attributes:
        robot: Name of the robot.
        joint: Joint index, 0-based.
        s_start: Start of the first violating interval of s.
        s_end: End of the first violating interval of s.
        value: The worst joint value inside that interval [rad].
        lower: Lower joint limit [rad].
        upper: Upper joint limit [rad].
    """

    def __init__(
        self,
        robot: str,
        joint: int,
        s_start: float,
        s_end: float,
        value: float,
        lower: float,
        upper: float,
    ):
        self.robot = robot
        self.joint = int(joint)
        self.s_start = float(s_start)
        self.s_end = float(s_end)
        self.value = float(value)
        self.lower = float(lower)
        self.upper = float(upper)
        super().__init__(
            f"{robot}: joint {self.joint + 1} leaves its limits [{self.lower:.6g}, "
            f"{self.upper:.6g}] rad for s in [{self.s_start:.6g}, {self.s_end:.6g}] "
            f"(reaching {self.value:.6g} rad)"
        )


class EndpointCollisionError(CoordspaceError, ValueError):
    """The start (s1 = s2 = 0) or goal (s1 = s2 = 1) configuration violates the margin.

    Attributes:
        where: ``"start"`` or ``"goal"``.
        robots: Names of robot 1 and robot 2.
        links: The closest link pair, (link of robot 1, link of robot 2), 0-based.
        distance: Capsule distance of that pair [m] (negative: penetration depth).
        safety_margin: The required clearance d0 [m].

    ``labels``: how the message names the pair (``capsule 6 (forearm_link)``); ``link k``
    without.
    """

    def __init__(
        self,
        where: str,
        robots: tuple[str, str],
        links: tuple[int, int],
        distance: float,
        safety_margin: float,
        labels: tuple[str, str] | None = None,
    ):
        self.where = where
        self.robots = robots
        self.links = links
        self.distance = float(distance)
        self.safety_margin = float(safety_margin)
        s = "0" if where == "start" else "1"
        if distance < 0:
            state = f"penetrate each other by {-distance * 1000:.3g} mm"
        else:
            state = (f"are only {distance * 1000:.3g} mm apart, less than the safety margin "
                     f"{safety_margin * 1000:.3g} mm")
        one, two = labels or (f"link {links[0] + 1}", f"link {links[1] + 1}")
        super().__init__(
            f"the {where} configuration (s1 = s2 = {s}) is in collision: {one} of robot 1 "
            f"({robots[0]}) and {two} of robot 2 ({robots[1]}) {state}; "
            f"move the {where} points of the paths apart"
        )


class NoCoordinationError(CoordspaceError):
    """No monotone collision-free coordination curve joins (0, 0) to (1, 1) (deadlock).

    Attributes:
        components: Descriptions of the blocking collision components.
        largest_feasible_margin: The largest safety margin [m] for which a monotone free
            curve exists at the map's resolution (negative: none exists even at zero margin).
        decided: True when the map proves that no such curve exists (a deadlock); False
            when it is too coarse to decide (a finer resolution may find one).
        status: ``"none"`` (decided) or ``"undecided"``.
    """

    def __init__(self, message: str, components: tuple = (), largest_feasible_margin=None,
                 decided: bool = True):
        self.components = components
        self.largest_feasible_margin = largest_feasible_margin
        self.decided = bool(decided)
        self.status = "none" if self.decided else "undecided"
        super().__init__(message)


class CurveCollisionError(CoordspaceError):
    """A coordination curve is not certified collision-free with the safety margin.

    Attributes:
        curve: Label of the curve.
        distance: Smallest sampled distance along it [m].
        lower_bound: Certified lower bound along it [m].
        s1: s1 where the distance is smallest.
        s2: s2 there.
        safety_margin: The required clearance d0 [m].

    ``labels``: how the message names the pair (``capsule 6 (forearm_link)``); ``link k``
    without.
    """

    def __init__(self, curve: str, distance: float, lower_bound: float, s1: float, s2: float,
                 links: tuple[int, int], safety_margin: float,
                 labels: tuple[str, str] | None = None):
        self.curve = curve
        self.distance = float(distance)
        self.lower_bound = float(lower_bound)
        self.s1, self.s2 = float(s1), float(s2)
        self.links = links
        self.safety_margin = float(safety_margin)
        what = ("collides" if distance <= safety_margin
                else "is not certified clear (its certified lower bound is "
                     f"{lower_bound * 1000:.3g} mm)")
        one, two = labels or (f"link {links[0] + 1}", f"link {links[1] + 1}")
        super().__init__(
            f"the coordination curve {curve} {what}: distance {distance * 1000:.3g} mm at "
            f"s1 = {s1:.4f}, s2 = {s2:.4f} ({one} of robot 1, {two} "
            f"of robot 2), safety margin {safety_margin * 1000:.3g} mm; choose a curve that "
            "avoids the collision region (coordspace map shows it)")


class AuditError(CoordspaceError):
    """A time-scaled motion fails its own continuous-time audit, so it is not exported.

    Attributes:
        method: The time-scaling method that produced it.
        failures: One line per failed check (limits, velocity jumps, rest at corners).
    """

    def __init__(self, method: str, failures: tuple[str, ...]):
        self.method = method
        self.failures = tuple(failures)
        super().__init__(
            f"the motion of method {method!r} fails its audit, so no plan is written: "
            + "; ".join(self.failures)
            + " (another method, e.g. method: integration, or a finer grid may pass)")


def _size(n_bytes: float) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.3g} {unit}"
    return f"{n_bytes:.0f} B"


class ResourceLimitError(CoordspaceError):
    """A job would exceed a budget (memory, output size, plan duration) and was refused.

    Raised before any of the work is done, from an estimate.

    Attributes:
        what: What would be too large, e.g. ``the map at resolution 30000``.
        estimate: The estimate (bytes, or seconds for ``kind == "duration"``).
        limit: The budget it exceeds (same unit).
        kind: ``"memory"``, ``"output"`` or ``"duration"``.
        hint: How to stay within the budget.
    """

    def __init__(self, what: str, estimate: float, limit: float, kind: str, hint: str = ""):
        self.what = what
        self.estimate = float(estimate)
        self.limit = float(limit)
        self.kind = kind
        self.hint = hint
        if kind == "duration":
            size = f"lasts {estimate:.6g} s, longer than the limit of {limit:.6g} s"
        else:
            noun = "memory" if kind == "memory" else "output"
            size = f"would need about {_size(estimate)} of {noun}, above the limit of " \
                   f"{_size(limit)}"
        tail = f"; {hint}" if hint else ""
        super().__init__(f"{what} {size}{tail}; to go ahead anyway pass --force "
                         "(library: budget=Budget(force=True))")


class AnalyticMethodError(CoordspaceError, ValueError):
    """The paper's analytic GL1 cannot be applied to this scenario (wrong arm or path).

    Attributes:
        robot: Name of the robot.
        field: What is wrong, e.g. ``path.pieces[1]``.
        value: The offending value.
        expected: What GL1 needs.
    """

    def __init__(self, robot: str, field: str, value: object, expected: str):
        self.robot, self.value, self.expected = robot, value, expected
        self.field = field
        super().__init__(f"{robot}: {field} is {value!r}: {expected}")


class RegionGridError(CoordspaceError, ValueError):
    """Two region masks are on different grids.

    Attributes:
        shapes: The two mask shapes (R1, R2).
    """

    def __init__(self, first: tuple[int, int], second: tuple[int, int]):
        self.shapes = (first, second)
        super().__init__(f"regions are on different grids: {first} and {second}; "
                         "compute both at the same resolution")


class InfeasibleError(CoordspaceError):
    """No motion along the curve satisfies the limits.

    Attributes:
        sigma: Curve parameter where it fails.
        s1: Robot 1's path parameter there.
        s2: Robot 2's path parameter there.
        constraint: The constraint that cannot be met, e.g. "torque of joint 2 of robot 1".
        reason: What happens there (the message given by the solver).
    """

    def __init__(self, message: str, sigma: float, s1: float, s2: float, constraint: str):
        self.sigma = float(sigma)
        self.s1 = float(s1)
        self.s2 = float(s2)
        self.constraint = constraint
        self.reason = message
        super().__init__(
            f"no feasible motion along the curve at σ = {self.sigma:.6g} (s1 = {self.s1:.6g}, "
            f"s2 = {self.s2:.6g}): {constraint}: {message}")


class DelayError(CoordspaceError):
    """No start delay of one robot keeps the two solo optimal motions clear.

    Raised by the least-delay baseline; the planner records it as that candidate's failure.

    Attributes:
        leader: The robot that starts at once, 0-based.
        follower: The robot whose start is delayed, 0-based.
        delay: The largest delay tried [s].
        certified: False: no delay up to the leader's arrival is clear at the samples;
            True: a sampled-clear delay was found but its clearance could not be certified.
    """

    def __init__(self, leader: int, delay: float, certified: bool):
        self.leader = int(leader)
        self.follower = 1 - self.leader
        self.delay = float(delay)
        self.certified = bool(certified)
        if certified:
            text = (f"could not certify a delay of robot {self.follower + 1} (tried up to "
                    f"{self.delay:.6g} s)")
        else:
            text = (f"no start delay of robot {self.follower + 1} up to {self.delay:.6g} s keeps "
                    f"the solo motions clear (robot {self.leader + 1} cannot pass first)")
        super().__init__(text)


class PlanningError(CoordspaceError):
    """The planner (or one of its steps) found no coordination it can certify and time.

    Attributes:
        stage: The step that failed, e.g. ``"coordination diagram"`` or ``"planner"``.
        problem: What failed.
        candidates: (method, reason) of every candidate tried and rejected, in order; empty
            when the failure is not a choice among candidates.
    """

    def __init__(self, stage: str, problem: str,
                 candidates: tuple[tuple[str, str], ...] = ()):
        self.stage = stage
        self.problem = problem
        self.candidates = tuple(candidates)
        tried = ""
        if self.candidates:
            tried = " (tried: " + "; ".join(f"{m}: {r}" for m, r in self.candidates) + ")"
        super().__init__(f"{stage}: {problem}{tried}")


class PlanFileError(CoordspaceError, ValueError):
    """A plan folder or one of its files is missing or malformed.

    Attributes:
        path: The file (or folder) at fault.
        problem: What is wrong and what would be valid.
        line: 1-based line of the file, or None.
        column: 1-based column (CSV field) of the file, or None.
        column_name: Name of that CSV column (e.g. ``r2_q1``), or None.
    """

    def __init__(self, path: str | Path, problem: str, line: int | None = None,
                 column: int | None = None, column_name: str | None = None):
        self.path = str(path)
        self.problem = problem
        self.line = line
        self.column = column
        self.column_name = column_name
        where = ""
        if line is not None:
            where = f", line {line}"
            if column is not None:
                where += f", column {column}" + (f" ({column_name})" if column_name else "")
        super().__init__(f"{self.path}{where}: {problem}")


class FolderError(CoordspaceError):
    """An output folder cannot be written, or is not the complete output of one run.

    Attributes:
        path: The folder.
        problem: What is wrong and what to do.
    """

    def __init__(self, path: str | Path, problem: str):
        self.path = str(path)
        self.problem = problem
        super().__init__(f"{self.path}: {problem}")


class SimulationError(CoordspaceError):
    """The forward-dynamics integration of a plan's verification failed.

    Attributes:
        robot: Name of the robot.
        t: Instant [s] where the integrator stopped.
        reason: The integrator's message.
    """

    def __init__(self, robot: str, t: float, reason: str):
        self.robot, self.t, self.reason = robot, float(t), reason
        super().__init__(f"{robot}: the open-loop simulation failed at t = {t:.6g} s: {reason}")


class WriterUnavailableError(CoordspaceError, RuntimeError):
    """The movie writer a file's suffix needs is not installed.

    Attributes:
        writer: The writer, e.g. ``"ffmpeg"``.
        path: The file that was to be written.
    """

    def __init__(self, writer: str, path: str | Path):
        self.writer = writer
        self.path = str(path)
        super().__init__(f"{self.path}: writing {Path(path).suffix} needs {writer}, which is not "
                         f"installed: install {writer} or save as .gif (Pillow)")


class SceneError(CoordspaceError):
    """No scene of the kind was found within the attempts (:mod:`coordspace.scenes`).

    Attributes:
        kind: The kind asked for.
        seed: The seed.
        attempts: Draws tried.
        reasons: How many draws each reason rejected, e.g. ``{"components": 12}``.
    """

    def __init__(self, kind: str, seed: int, attempts: int, reasons: dict[str, int]):
        self.kind, self.seed, self.attempts, self.reasons = kind, seed, attempts, dict(reasons)
        why = ", ".join(f"{k} {v}" for k, v in sorted(reasons.items()))
        super().__init__(f"no {kind!r} scene from seed {seed} in {attempts} draws "
                         f"(rejected: {why})")


def _flat3(point) -> list:
    """The three coordinates of a point given as any nested sequence or array."""
    values = point.tolist() if hasattr(point, "tolist") else list(point)
    while len(values) == 1 and isinstance(values[0], (list, tuple)):
        values = list(values[0])
    if len(values) != 3:
        raise ValueError(f"a 3-D point needs 3 coordinates, got {values!r}")
    return values


class PoseUnreachableError(UnreachableError):
    """A 3-D tool pose that an arm (or one branch of it) cannot reach.

    The 3-D counterpart of :class:`~coordspace.exceptions.UnreachableError` (a subclass, so
    ``except UnreachableError`` catches both); there is no reachable annulus, so ``inner``
    and ``outer`` are NaN.

    Attributes:
        robot: Name of the robot.
        point: The tool position [m], shape (3,).
        distance: Its distance from the arm's base origin [m].
        s: Path parameter of the pose, when it lies on a path.
        reason: Why it is out of reach (which branch, the residual of the Newton iteration...).
    """

    def __init__(self, robot: str, point: object, distance: float, reason: str,
                 s: float | None = None):
        self.robot = robot
        self.point = tuple(float(v) for v in _flat3(point))
        self.distance = float(distance)
        self.inner = self.outer = math.nan
        self.s = None if s is None else float(s)
        self.reason = reason
        at = f" at s = {s:.6g}" if s is not None else ""
        x, y, z = self.point
        CoordspaceError.__init__(
            self, f"{robot}: pose at ({x:.6g}, {y:.6g}, {z:.6g}) m{at} is out of reach "
            f"({self.distance:.6g} m from the base): {reason}")



class BranchLostError(PathError):
    """The continuation of the inverse kinematics along a path jumps (changes branch).

    Attributes:
        robot: Name of the robot.
        s: Path parameter where the jump was detected (the end of the grid step).
        step: The joint step ‖Δq‖∞ taken there [rad].
        expected: The step the path's θ′ predicts there, ‖½ (θ′_{k−1} + θ′_k) Δs‖∞ [rad].
    """

    def __init__(self, robot: str, s: float, step: float, expected: float):
        self.robot = robot
        self.s = float(s)
        self.step = float(step)
        self.expected = float(expected)
        super().__init__(
            f"{robot}: the inverse kinematics loses its branch at s = {self.s:.6g}: the joints "
            f"move by {self.step:.4g} rad in one step of the path where its θ′ predicts "
            f"{self.expected:.4g} rad (a reorientation faster than the grid resolves, or a "
            "nearby singularity; slow the path's turn there or start on another branch)")



class JacobianSingularityError(SingularityError):
    """A 3-D path comes too close to a singularity: σ_min(J) below the tolerance.

    A :class:`~coordspace.exceptions.SingularityError` whose margin is the smallest singular
    value of the arm's TCP Jacobian.

    Attributes:
        robot: Name of the robot.
        s: Path parameter where σ_min is smallest.
        margin: The smallest σ_min along the path [m].
        tolerance: The required minimum [m].
    """

    def __init__(self, robot: str, s: float, margin: float, tolerance: float):
        super().__init__(
            robot, s, margin, tolerance,
            f"{robot}: path passes near a singularity: the smallest singular value of the "
            f"Jacobian is {margin:.4g} at s = {float(s):.6g}, must stay ≥ {tolerance:.4g} (keep "
            "the wrist away from straight (θ5 = 0), the elbow from stretched or folded, and the "
            "wrist centre off the shoulder axis)")


class EngineError(CoordspaceError):
    """A study's execution engine cannot be started (Dask missing, no scheduler there)."""


class StudyIncompleteError(CoordspaceError):
    """Some variants of a study could not be run (a worker died, a task could not be sent).

    Every other variant's row is stored; running the study again computes the missing ones.

    Attributes:
        failures: (variant index, what went wrong) per missing variant.
        result: The rows that were computed (a ``coordspace.study.StudyResult``).
    """

    def __init__(self, failures: list[tuple[int, str]], result, where: str):
        self.failures, self.result = failures, result
        first = failures[0]
        super().__init__(
            f"{len(failures)} of {result.total} variants could not be run (variant "
            f"{first[0]}: {first[1]}); the other rows are stored{where}: run the study again "
            "to compute the missing ones")
