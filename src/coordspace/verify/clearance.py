r"""A clearance certificate along time: the robots never come closer than the safety margin.

At every sample the exact signed capsule distance d(t_k) between the two arms: every pair of
the scenario's capsules (``capsule_points``, ``capsule_radii`` of the robot interface: a
planar arm's links, an arm from URDF's capsules on its links), by the 3-D capsule-set kernel
(:func:`coordspace.geometry.capsule_sets.capsule_set_distance_pairs`). Between two samples a
guaranteed lower bound from how fast the capsules can move: on each step every capsule point
of robot r moves at most at :math:`V_r` (:mod:`coordspace.verify.chain`: the joints' rates
bounded over the step times lever arms fixed in the links; for a planar arm
:math:`V_r = \sum_j l_j \bar\omega_j`, :math:`\bar\omega_j` bounding the link's absolute
angular rate), so the distance between the robots changes at most at :math:`V = V_1 + V_2`.
On an interval of length h,

.. math::

    d(t) \ge \tfrac12\big(d(t_k) + d(t_{k+1}) - V h\big),

the best bound from the two ends (d falls at most at rate V from either end). Where that
does not clear d0 but both samples do, the interval is bisected (up to 2¹⁴ parts): the
distance is evaluated on the Hermite motion inside it and the same bound applied to each
part, which halves the loss at every split. The rates' bounds hold for both of the
verifier's models of the motion between samples (:mod:`coordspace.verify.interpolation`):
q̈ linear, and q the Hermite cubic of (q, q̇). The planner's own accelerations jump at its
knots, between samples; the tests check the bound from a 250 Hz export against the
planner's exact motion. The certificate passes only if the lower bound exceeds the
scenario's safety margin d0 on every interval.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coordspace.geometry.capsule_sets import capsule_set_distance_pairs
from coordspace.verify.chain import capsule_speed_bound, speed_terms
from coordspace.verify.interpolation import _hermite
from coordspace.verify.plan_file import PlannedMotion
from coordspace.verify.tool import capsule_label

__all__ = ["ClearanceCertificate", "certify_clearance"]

#: Bisection depth of an interval whose bound does not clear d0 (2**depth parts at most).
REFINE_DEPTH = 14


@dataclass(frozen=True)
class ClearanceCertificate:
    """Capsule distance between the robots along time, and its guaranteed lower bound.

    Attributes:
        t: Sample instants [s], shape (N,).
        distance: Capsule distance at the samples [m], shape (N,) (negative: penetration).
        lower: Guaranteed lower bound on each interval [m], shape (N − 1,).
        links: Closest capsule pair at each sample, (capsule of robot 1, capsule of robot 2),
            0-based (a planar arm's capsule j is its link j), shape (N, 2).
        speed_bound: Bound V on the rate of change of the distance on each interval [m/s],
            shape (N − 1,).
        safety_margin: The scenario's required clearance d0 [m].
        labels: How messages name each robot's capsules (``link 1``, ``capsule 4
            (upper_arm_link)``); empty: ``link j``.
    """

    t: np.ndarray
    distance: np.ndarray
    lower: np.ndarray
    links: np.ndarray
    speed_bound: np.ndarray
    safety_margin: float
    labels: tuple[tuple[str, ...], tuple[str, ...]] = field(default=((), ()))

    def label(self, robot: int, capsule: int) -> str:
        """The name of capsule ``capsule`` (0-based) of robot ``robot`` (0 or 1)."""
        names = self.labels[robot]
        return names[capsule] if capsule < len(names) else f"link {capsule + 1}"

    @property
    def sampled_minimum(self) -> float:
        """Smallest distance at the samples [m]."""
        return float(self.distance.min())

    @property
    def time_of_sampled_minimum(self) -> float:
        """When the sampled distance is smallest [s]."""
        return float(self.t[int(np.argmin(self.distance))])

    @property
    def lower_bound(self) -> float:
        """Guaranteed lower bound of the distance over the whole motion [m]."""
        return float(self.lower.min())

    @property
    def interval_of_lower_bound(self) -> tuple[float, float]:
        """The sample interval [s] where the lower bound is smallest."""
        k = int(np.argmin(self.lower))
        return float(self.t[k]), float(self.t[k + 1])

    @property
    def passed(self) -> bool:
        """Whether the lower bound exceeds the safety margin everywhere."""
        return self.lower_bound > self.safety_margin

    @property
    def first_collision(self) -> float | None:
        """The first sample instant [s] where the distance is at most d0, or None."""
        bad = np.flatnonzero(self.distance <= self.safety_margin)
        return float(self.t[bad[0]]) if bad.size else None

    def reason(self, names: tuple[str, str]) -> str:
        """Why the certificate fails, in one line ('' when it passes)."""
        if self.passed:
            return ""
        margin = f"the safety margin {self.safety_margin * 1000:.3g} mm"
        hit = self.first_collision
        if hit is not None:
            k = int(np.flatnonzero(self.t == hit)[0])
            i, j = self.links[k]
            d = self.distance[k]
            state = (f"penetrate by {-d * 1000:.3g} mm" if d < 0
                     else f"are {d * 1000:.3g} mm apart")
            return (f"clearance: the robots collide at t = {hit:.6f} s: {self.label(0, i)} of "
                    f"robot 1 ({names[0]}) and {self.label(1, j)} of robot 2 ({names[1]}) "
                    f"{state}, within {margin}")
        a, b = self.interval_of_lower_bound
        return (f"clearance: not certified between t = {a:.6f} s and {b:.6f} s: guaranteed "
                f"lower bound {self.lower_bound * 1000:.3g} mm ≤ {margin} (export at a higher "
                "rate to tighten the bound)")


def _distances(arms, q1: np.ndarray, q2: np.ndarray):
    """Capsule distance [m] and closest pair codes at matched configurations (N, n)."""
    return capsule_set_distance_pairs(arms[0].capsule_points(q1), arms[0].capsule_radii,
                                      arms[1].capsule_points(q2), arms[1].capsule_radii)


def certify_clearance(motion: PlannedMotion) -> ClearanceCertificate:
    """The capsule distance at every sample and a guaranteed lower bound between samples."""
    arms = motion.scenario.arms
    r1, r2 = motion.robots
    result = _distances(arms, r1.q, r2.q)
    count2 = len(arms[1].capsule_radii)
    links = np.stack((result.pair // count2, result.pair % count2), axis=1)
    h = np.diff(motion.t)
    speed = sum(capsule_speed_bound(speed_terms(arm), r.q, r.dq, r.ddq, h)
                for arm, r in zip(arms, motion.robots, strict=True))
    d = result.distance
    lower = np.minimum((d[:-1] + d[1:] - speed * h) / 2, np.minimum(d[:-1], d[1:]))
    d0 = motion.scenario.safety_margin
    todo = np.flatnonzero((lower <= d0) & (np.minimum(d[:-1], d[1:]) > d0))
    if todo.size:
        lower[todo] = _refined_bounds(motion, todo, d, speed, d0)
    labels = tuple(tuple(capsule_label(arm, c) for c in range(len(arm.capsule_radii)))
                   for arm in arms)
    return ClearanceCertificate(motion.t, d, lower, links, speed, d0, labels)  # type: ignore[arg-type]


def _refined_bounds(motion: PlannedMotion, steps: np.ndarray, d: np.ndarray,
                    speed: np.ndarray, d0: float, depth: int = REFINE_DEPTH) -> np.ndarray:
    """The bounds on intervals ``steps`` by bisection, sampling the Hermite motion inside.

    The speed bound of the whole interval holds on every part of it, so each split halves
    what the bound loses; a part is split until it is certified above d0, or one of its ends
    is not above d0, or at ``depth``. All intervals' parts of one level are evaluated at once.
    """
    arms, robots, t = motion.scenario.arms, motion.robots, motion.t
    h = t[steps + 1] - t[steps]
    # the open parts: (row in steps, fractions a < b of the step, distances at a and b, level)
    row = np.arange(len(steps))
    a, b = np.zeros(len(steps)), np.ones(len(steps))
    da, db = d[steps].astype(float), d[steps + 1].astype(float)
    worst = np.full(len(steps), np.inf)
    for level in range(depth + 1):
        bound = np.minimum((da + db - speed[steps[row]] * (b - a) * h[row]) / 2,
                           np.minimum(da, db))
        leaf = (bound > d0) | (level >= depth) | (np.minimum(da, db) <= d0)
        np.minimum.at(worst, row[leaf], bound[leaf])
        keep = ~leaf
        if not np.any(keep):
            break
        row, a, b, da, db = row[keep], a[keep], b[keep], da[keep], db[keep]
        m = (a + b) / 2
        k = steps[row]
        qs = []
        for robot in robots:
            q, _ = _hermite(robot.q[k], robot.dq[k], robot.q[k + 1], robot.dq[k + 1],
                            h[row, None], m[:, None])
            qs.append(np.asarray(q, dtype=float))
        dm = _distances(arms, qs[0], qs[1]).distance
        row = np.concatenate((row, row))
        a, b = np.concatenate((a, m)), np.concatenate((m, b))
        da, db = np.concatenate((da, dm)), np.concatenate((dm, db))
    return worst
