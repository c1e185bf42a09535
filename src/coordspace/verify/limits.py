r"""A dense audit of every limit of the scenario, in continuous time, from the CSV alone.

For each robot and joint the audit checks, on the interpolated motion of
:mod:`coordspace.verify.interpolation` (the samples and ``per_interval − 1`` instants between
each two of them, plus the exact extremum of the Hermite velocity on every interval):

* torque: τ against its bounds, shrunk by the DC-motor torque–speed line where the arm has
  no-load speeds, :math:`|\tau| \le \tau_{max}(1 - |\dot q|/\omega_0)`;
* velocity and acceleration: q̇ and q̈ against their bounds;
* position: q against its limits;
* path speed: the end effector's Cartesian speed :math:`|J(q)\,\dot q|` against the robot's
  path-speed limit V (the same as :math:`L\,\dot s \le V` on the path).

Each check gives a **ratio**, 1 on the limit: value / bound on the value's side (bounds contain
0), the torque's ratio divided by the torque–speed factor, and for positions the distance from
the middle of the range over half its width. A limit passes when its largest ratio is at most
1 + ``tolerance``.

Tolerance. At the samples the file holds the planner's values to 17 significant digits, and a
time-optimal plan sits *on* its active limits (ratio 1 to ~1e-13), so only rounding separates
them: ``tolerance`` (default 1e-6) leaves seven orders of magnitude for rounding and still
catches a torque 1e-5 too large. Between samples the verifier's interpolant is not the
planner's motion. τ and q̈, linear, stay within their samples' values (convex combinations),
but the Hermite velocity overshoots the true one where the acceleration jumps: on the demo
with velocity limits that bind (3 and 4 rad/s), by 1.3e-3 of the limit at 250 Hz, 1.6e-4 at
1000 Hz and 4.5e-5 at 4000 Hz. ``interpolation_tolerance`` (default 1e-3) accepts what a
1000 Hz export costs and flags the 250 Hz one: a controller that interpolates that file
would command 0.13 % over the limit.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from coordspace.robots.arm import PlanarArm
from coordspace.scenario import RobotTask
from coordspace.verify.interpolation import DenseMotion, dense_motion, velocity_extrema
from coordspace.verify.plan_file import PlannedMotion

__all__ = ["LIMIT_KINDS", "LimitAudit", "LimitRatio", "audit_limits"]

#: The kinds of limits, in the order the audit reports them.
LIMIT_KINDS = ("torque", "velocity", "acceleration", "position", "path_speed")

_UNITS = {"torque": "N m", "velocity": "rad/s", "acceleration": "rad/s²", "position": "rad",
          "path_speed": "m/s"}


@dataclass(frozen=True)
class LimitRatio:
    """The largest ratio to one kind of limit, and where it occurs.

    Attributes:
        kind: One of :data:`LIMIT_KINDS`.
        ratio: The largest ratio (1 on the limit), at the samples and between them.
        t: When [s].
        robot: Robot index, 0 or 1.
        robot_name: The robot's name.
        joint: Joint index (0-based), None for the path speed.
        value: The value there (τ [N m], q̇ [rad/s], q̈ [rad/s²], q [rad] or speed [m/s]).
        limit: The bound it is compared with there (the torque–speed line's, for torques).
        at_sample: Whether ``t`` is one of the CSV's samples.
        sample_ratio: The largest ratio at the samples.
        between_ratio: The largest ratio strictly between samples (0 when none is checked).
    """

    kind: str
    ratio: float
    t: float
    robot: int
    robot_name: str
    joint: int | None
    value: float
    limit: float
    at_sample: bool
    sample_ratio: float
    between_ratio: float

    @property
    def where(self) -> str:
        """E.g. ``joint 1 of robot 1 (left)`` or ``robot 2 (right)``."""
        who = f"robot {self.robot + 1} ({self.robot_name})"
        return who if self.joint is None else f"joint {self.joint + 1} of {who}"

    def describe(self) -> str:
        """One line: kind, ratio, where and when."""
        unit = _UNITS[self.kind]
        place = "at a sample" if self.at_sample else "between samples"
        return (f"{self.kind.replace('_', ' ')}: largest ratio {self.ratio:.9f} ({self.where}, "
                f"t = {self.t:.6f} s, {place}: {self.value:.9g} {unit} against "
                f"{self.limit:.9g} {unit}); at the samples {self.sample_ratio:.9f}")


@dataclass(frozen=True)
class LimitAudit:
    """The largest ratio to each kind of limit that the scenario sets.

    Attributes:
        ratios: One :class:`LimitRatio` per kind present, in :data:`LIMIT_KINDS` order.
        tolerance: Relative tolerance at the samples.
        interpolation_tolerance: Relative tolerance between samples.
        instants: Instants checked per robot.
    """

    ratios: tuple[LimitRatio, ...]
    tolerance: float
    interpolation_tolerance: float
    instants: int

    def passes(self, result: LimitRatio) -> bool:
        """Whether one kind's ratios are within the tolerances."""
        return (result.sample_ratio <= 1 + self.tolerance
                and result.between_ratio <= 1 + self.interpolation_tolerance)

    @property
    def passed(self) -> bool:
        """Whether every limit holds within its tolerance."""
        return all(self.passes(r) for r in self.ratios)

    @property
    def violations(self) -> tuple[LimitRatio, ...]:
        """The kinds whose ratios exceed the tolerances."""
        return tuple(r for r in self.ratios if not self.passes(r))

    def by_kind(self, kind: str) -> LimitRatio | None:
        """The result for ``kind``, or None when the scenario sets no such limit."""
        if kind not in LIMIT_KINDS:
            raise ValueError(f"kind must be one of {', '.join(LIMIT_KINDS)}, got {kind!r}")
        return next((r for r in self.ratios if r.kind == kind), None)

    @property
    def max_ratio(self) -> float:
        """The largest ratio of all."""
        return max(r.ratio for r in self.ratios)


def _side_ratio(value: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """Ratio of value to the bound on its side (bounds contain 0) and that bound."""
    bound = np.where(value >= 0, upper, lower)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(value == 0, 0.0, value / bound)
    return np.where(np.isnan(ratio), np.inf, ratio), bound


def _bounds(pairs) -> tuple[np.ndarray, np.ndarray]:
    arr = np.asarray(pairs, dtype=float)
    return arr[:, 0], arr[:, 1]


def _robot_ratios(task: RobotTask, dense: DenseMotion, vertex_t, vertex_dq):
    """{kind: (ratio, value, limit, t, at_sample)} for one robot, ratio of shape (M, n)."""
    arm: PlanarArm = task.arm
    out = {}
    lower, upper = arm.torque_lower, arm.torque_upper
    ratio, bound = _side_ratio(dense.tau, lower, upper)
    if arm.no_load_speeds is not None:
        scale = 1.0 - np.abs(dense.dq) / np.asarray(arm.no_load_speeds)
        with np.errstate(divide="ignore"):
            ratio = np.where(scale > 0, ratio / scale, np.inf)
        bound = bound * np.clip(scale, 0.0, None)
    out["torque"] = (ratio, dense.tau, bound, dense.t, dense.at_sample)
    if arm.joint_velocity_limits is not None:
        lo, hi = _bounds(arm.joint_velocity_limits)
        values = np.concatenate((dense.dq, vertex_dq))
        times = np.concatenate((np.broadcast_to(dense.t[:, None], dense.dq.shape), vertex_t))
        ratio, bound = _side_ratio(values, lo, hi)
        at = np.concatenate((np.broadcast_to(dense.at_sample[:, None], dense.dq.shape),
                             np.zeros(vertex_dq.shape, dtype=bool)))
        out["velocity"] = (ratio, values, bound, times, at)
    if arm.joint_acceleration_limits is not None:
        lo, hi = _bounds(arm.joint_acceleration_limits)
        ratio, bound = _side_ratio(dense.ddq, lo, hi)
        out["acceleration"] = (ratio, dense.ddq, bound, dense.t, dense.at_sample)
    if arm.joint_limits is not None:
        lo, hi = _bounds(arm.joint_limits)
        middle, half = (lo + hi) / 2, (hi - lo) / 2
        ratio = np.abs(dense.q - middle) / half
        out["position"] = (ratio, dense.q, np.where(dense.q >= middle, hi, lo), dense.t,
                           dense.at_sample)
    if task.path_speed_limit is not None:
        speed = np.linalg.norm(np.einsum("kij,kj->ki", arm.jacobian(dense.q), dense.dq), axis=1)
        limit = np.full_like(speed, task.path_speed_limit)
        out["path_speed"] = (speed[:, None] / task.path_speed_limit, speed[:, None],
                             limit[:, None], dense.t, dense.at_sample)
    return out


def audit_limits(
    motion: PlannedMotion,
    *,
    tolerance: float = 1e-6,
    interpolation_tolerance: float = 1e-3,
    per_interval: int = 16,
) -> LimitAudit:
    """Check every limit at the samples and between them.

    Args:
        motion: The plan.
        tolerance: Relative tolerance at the samples.
        interpolation_tolerance: Relative tolerance between samples (see the module's notes).
        per_interval: Instants per sample interval (the samples included).

    Returns:
        The largest ratio to each kind of limit.
    """
    best: dict[str, LimitRatio] = {}
    instants = 0
    for r, (task, robot) in enumerate(zip(motion.scenario.robots, motion.robots, strict=True)):
        dense = dense_motion(motion.t, robot, per_interval)
        instants = len(dense.t)
        vertex_t, vertex_dq = velocity_extrema(motion.t, robot)
        for kind, (ratio, values, bounds, times, at) in _robot_ratios(
                task, dense, vertex_t, vertex_dq).items():
            ratio = ratio.reshape(len(ratio), -1)
            shape = ratio.shape
            times = np.broadcast_to(times.reshape(len(ratio), -1), shape)
            at = np.broadcast_to(at.reshape(len(ratio), -1), shape)
            i, j = np.unravel_index(int(np.argmax(ratio)), shape)
            between = ratio[~at]
            found = LimitRatio(
                kind, float(ratio[i, j]), float(times[i, j]), r, task.name,
                None if kind == "path_speed" else int(j),
                float(np.broadcast_to(values.reshape(len(ratio), -1), shape)[i, j]),
                float(np.broadcast_to(bounds.reshape(len(ratio), -1), shape)[i, j]),
                bool(at[i, j]), float(ratio[at].max()),
                float(between.max()) if between.size else 0.0)
            old = best.get(kind)
            if old is not None:
                top = found if found.ratio > old.ratio else old
                found = dataclasses.replace(
                    top, sample_ratio=max(found.sample_ratio, old.sample_ratio),
                    between_ratio=max(found.between_ratio, old.between_ratio))
            best[kind] = found
    ratios = tuple(best[k] for k in LIMIT_KINDS if k in best)
    return LimitAudit(ratios, tolerance, interpolation_tolerance, instants)
