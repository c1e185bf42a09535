r"""Is each robot at rest at every corner of its path? From the CSV's s and q̇ alone.

At a corner of robot r's path (``scenario.robots[r].joint_path.corners``, values of s where
θ′(s) jumps) the joint velocity θ′(s)·ṡ can stay continuous only if ṡ = 0: the robot must
be at rest there (DESIGN: corners are stops, unless a blend removes them).

**Where.** A step :math:`k \to k+1` *brackets* a corner c when c lies between
:math:`s_k` and :math:`s_{k+1}` (within 1e-12, the rounding of s); consecutive bracketing
steps are one *visit* (a robot that waits at its corner, s constant = c while the other
robot moves, brackets it on every step of the wait). The crossing instant is interpolated
linearly in s, and the velocity there linearly between the two samples; both are reported.

**Rule.** If the robot is at rest at some instant :math:`t^* \in [t_k, t_{k+1}]`, then each
joint's velocity reaches 0 from each end within the time the torque-limited acceleration
allows: :math:`|\dot q_{k,j}| \le A_j (t^* - t_k)` and :math:`|\dot q_{k+1,j}| \le A_j
(t_{k+1} - t^*)`, with :math:`A_j` the largest :math:`|\ddot q_j|` allowed anywhere in the
step (the widened range of :mod:`coordspace.verify.steps`). One t* serves every joint, so
with the *stopping times* :math:`T_k = \max_j |\dot q_{k,j}|/A_j`,

.. math::

    T_k + T_{k+1} \le h \quad (1 + 10^{-9}),

necessary and, for an instant to exist, sufficient; it needs no estimate of t* (linear
interpolation of s places t* poorly near a stop, where s is quadratic in t). The factor is
rounding. A robot that passes its corner at speed needs a stopping time of tens of ms, against
h = 1 ms at 1000 Hz. A robot waiting at its corner brackets it at every step, so every sample
of the wait is within :math:`A h` of rest, and check 2 (position–velocity) pins a constant q
to rest: :math:`|\dot q_k + \dot q_{k+1}| \le h\,w/4`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.verify.plan_file import PlannedMotion
from coordspace.verify.steps import StepRanges, step_ranges

__all__ = ["CORNER_S_TOLERANCE", "CornerCheck", "CornerVisit", "check_corners"]

#: How close to a corner s counts as at it (rounding of s ∈ [0, 1]).
CORNER_S_TOLERANCE = 1e-12
#: Relative slack on the stopping-time rule, for rounding.
_TIME_TOLERANCE = 1e-9


@dataclass(frozen=True)
class CornerVisit:
    """One robot's passage through (or wait at) one corner of its path, at its worst step.

    Attributes:
        robot: Robot index, 0 or 1.
        robot_name: The robot's name.
        corner: s of the corner.
        point: The corner's point on the robot's path [m], shape (2,) or (3,) (a 3-D tool
            path).
        k: First sample of the worst bracketing step (0-based; CSV line k + 2).
        steps: Number of consecutive steps that bracket the corner (> 1: the robot waits).
        t: Crossing instant, linear in s between the step's samples [s].
        s: The step's path parameters (s_k, s_{k+1}).
        velocity: Joint velocity at the crossing instant, linear between the samples [rad/s],
            shape (n,).
        sample_velocities: q̇ at the step's two samples [rad/s], shape (2, n).
        stopping_times: (T_k, T_{k+1}), the least times to rest from each sample [s].
        step: The step's length h [s].
    """

    robot: int
    robot_name: str
    corner: float
    point: np.ndarray
    k: int
    steps: int
    t: float
    s: tuple[float, float]
    velocity: np.ndarray
    sample_velocities: np.ndarray
    stopping_times: tuple[float, float]
    step: float

    @property
    def ratio(self) -> float:
        """(T_k + T_{k+1}) / h: at most 1 (within rounding) when the robot can be at rest."""
        return sum(self.stopping_times) / self.step

    @property
    def passed(self) -> bool:
        """Whether the robot can be at rest at the corner within the step."""
        return self.ratio <= 1 + _TIME_TOLERANCE

    def describe(self) -> str:
        """One line: robot, corner, when, and the velocity there."""
        point = ", ".join(f"{x:.4f}" for x in self.point)
        wait = f", waits {self.steps} steps" if self.steps > 1 else ""
        velocity = ", ".join(f"{v:.6g}" for v in self.velocity)
        return (f"robot {self.robot + 1} ({self.robot_name}) at its corner s = "
                f"{self.corner:.9g} ({point}) m{wait}: t ≈ {self.t:.6f} s (step "
                f"{self.k + 2}–{self.k + 3} of the CSV, s = {self.s[0]:.9g} → {self.s[1]:.9g}"
                f"), q̇ ≈ ({velocity}) rad/s; stopping times {self.stopping_times[0] * 1000:.4g}"
                f" + {self.stopping_times[1] * 1000:.4g} ms within the step "
                f"{self.step * 1000:.4g} ms")


@dataclass(frozen=True)
class CornerCheck:
    """Every visit of every robot to a corner of its path.

    Attributes:
        corners: Each robot's corners (s), shapes (C_r,).
        visits: One :class:`CornerVisit` per visit, in time order per robot.
    """

    corners: tuple[np.ndarray, np.ndarray]
    visits: tuple[CornerVisit, ...]

    @property
    def failures(self) -> tuple[CornerVisit, ...]:
        """The visits where the robot is not at rest."""
        return tuple(v for v in self.visits if not v.passed)

    @property
    def passed(self) -> bool:
        """Whether every robot is at rest at each of its corners (vacuous without corners)."""
        return not self.failures

    @property
    def worst(self) -> CornerVisit | None:
        """The visit with the largest ratio, or None when no robot has a corner."""
        return max(self.visits, key=lambda v: v.ratio, default=None)

    def describe(self) -> str:
        """One line: how many corners and visits, and the worst."""
        count = sum(len(c) for c in self.corners)
        head = ("corners (q̇ = 0 where s crosses a corner: stopping times from both samples "
                "fit in the step)")
        if count == 0:
            return f"{head}: no robot's path has a corner"
        worst = self.worst
        text = f"{head}: {count} corners, {len(self.visits)} visits"
        if worst is None:
            return text + " (none reached)"
        return text + f"; largest ratio {worst.ratio:.6g}: {worst.describe()}"

    def reasons(self) -> list[str]:
        """One line per visit where a robot is not at rest."""
        return [f"corner: not at rest (ratio {v.ratio:.6g}): {v.describe()}"
                for v in self.failures]


def _visit(motion: PlannedMotion, r: int, corner: float, steps: np.ndarray,
           band: StepRanges) -> CornerVisit:
    task, robot, t = motion.scenario.robots[r], motion.robots[r], motion.t
    limit = band.largest_magnitude[steps]  # (m, n)
    v0, v1 = np.abs(robot.dq[steps]), np.abs(robot.dq[steps + 1])
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = np.where(v0 > 0, v0 / limit, 0.0).max(axis=1)
        t1 = np.where(v1 > 0, v1 / limit, 0.0).max(axis=1)
    h = t[steps + 1] - t[steps]
    i = int(np.argmax((t0 + t1) / h))
    k = int(steps[i])
    s0, s1 = float(robot.s[k]), float(robot.s[k + 1])
    theta = 0.5 if s1 == s0 else float(np.clip((corner - s0) / (s1 - s0), 0.0, 1.0))
    velocity = (1 - theta) * robot.dq[k] + theta * robot.dq[k + 1]
    return CornerVisit(r, task.name, float(corner),
                       np.asarray(task.path.position(np.array([corner])))[0], k, len(steps),
                       float(t[k] + theta * (t[k + 1] - t[k])), (s0, s1), velocity,
                       robot.dq[k:k + 2].copy(), (float(t0[i]), float(t1[i])), float(h[i]))


def check_corners(motion: PlannedMotion,
                  ranges: tuple[StepRanges, StepRanges] | None = None) -> CornerCheck:
    """Check that each robot is at rest wherever its s crosses or sits at a corner.

    Args:
        motion: The plan.
        ranges: Each robot's :func:`~coordspace.verify.steps.step_ranges` (computed when
            None).

    Returns:
        Every visit to a corner, each judged by the stopping-time rule of the module notes.
    """
    corners = tuple(np.asarray(task.joint_path.corners, dtype=float).ravel()
                    for task in motion.scenario.robots)
    if not any(len(c) for c in corners):
        return CornerCheck(corners, ())  # type: ignore[arg-type]
    ranges = step_ranges(motion) if ranges is None else ranges
    visits = []
    for r, robot in enumerate(motion.robots):
        low = np.minimum(robot.s[:-1], robot.s[1:]) - CORNER_S_TOLERANCE
        high = np.maximum(robot.s[:-1], robot.s[1:]) + CORNER_S_TOLERANCE
        for corner in corners[r]:
            steps = np.flatnonzero((low <= corner) & (corner <= high))
            if not steps.size:
                continue
            # consecutive bracketing steps are one visit
            for group in np.split(steps, np.flatnonzero(np.diff(steps) > 1) + 1):
                visits.append(_visit(motion, r, corner, group, ranges[r]))
    visits.sort(key=lambda v: (v.robot, v.t))
    return CornerCheck(corners, tuple(visits))  # type: ignore[arg-type]
