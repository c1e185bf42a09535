r"""A clearance certificate along time: the robots never come closer than the safety margin.

At every sample the exact signed capsule distance d(t_k) between the two arms (every link
pair, capsule radii; :func:`coordspace.geometry.pairs.capsule_distance_pairs`). Between two
samples a guaranteed lower bound from how fast the links can move. A point of link i of a
planar arm moves at most at :math:`\sum_{j \le i} l_j |\dot\varphi_j|`, with
:math:`\varphi_j = \sum_{m \le j} q_m` the link's absolute angle, so the distance between the
robots changes at most at :math:`V = V_1 + V_2`, :math:`V_r = \sum_j l_j \bar\omega_j`. On an
interval of length h, with an acceleration bound :math:`A_j` of :math:`|\ddot\varphi_j|`,

.. math::

    |\dot\varphi_j(t)| \le \bar\omega_j = \tfrac12\big(|\dot\varphi_j(t_k)|
        + |\dot\varphi_j(t_{k+1})| + A_j h\big),
    \qquad
    d(t) \ge \tfrac12\big(d(t_k) + d(t_{k+1}) - V h\big),

the best bound from the two ends (d falls at most at rate V from either end). Where that
does not clear d0 but both samples do, the interval is bisected (up to 2¹⁴ parts): the
distance is evaluated on the Hermite motion inside it and the same bound applied to each
part, which halves the loss at every split. ``A_j`` is the
largest of :math:`|\ddot\varphi_j|` at the interval's two samples, of the mean acceleration
:math:`|\Delta\dot\varphi_j| / h` and of the cubic Hermite interpolant's accelerations at
both ends; so the bound holds for both of the verifier's models of the motion between samples
(:mod:`coordspace.verify.interpolation`): q̈ linear, and q the Hermite cubic of (q, q̇). The
planner's own accelerations jump at its knots, between samples; the tests check the bound
from a 250 Hz export against the planner's exact motion. The certificate passes only if the
lower bound exceeds the scenario's safety margin d0 on every interval.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.geometry.pairs import capsule_distance_pairs
from coordspace.verify.interpolation import _hermite
from coordspace.verify.plan_file import PlannedMotion

__all__ = ["ClearanceCertificate", "certify_clearance"]


@dataclass(frozen=True)
class ClearanceCertificate:
    """Capsule distance between the robots along time, and its guaranteed lower bound.

    Attributes:
        t: Sample instants [s], shape (N,).
        distance: Capsule distance at the samples [m], shape (N,) (negative: penetration).
        lower: Guaranteed lower bound on each interval [m], shape (N − 1,).
        links: Closest link pair at each sample, (link of robot 1, link of robot 2), 0-based,
            shape (N, 2).
        speed_bound: Bound V on the rate of change of the distance on each interval [m/s],
            shape (N − 1,).
        safety_margin: The scenario's required clearance d0 [m].
    """

    t: np.ndarray
    distance: np.ndarray
    lower: np.ndarray
    links: np.ndarray
    speed_bound: np.ndarray
    safety_margin: float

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
            return (f"clearance: the robots collide at t = {hit:.6f} s: link {i + 1} of robot 1 "
                    f"({names[0]}) and link {j + 1} of robot 2 ({names[1]}) {state}, within "
                    f"{margin}")
        a, b = self.interval_of_lower_bound
        return (f"clearance: not certified between t = {a:.6f} s and {b:.6f} s: guaranteed "
                f"lower bound {self.lower_bound * 1000:.3g} mm ≤ {margin} (export at a higher "
                "rate to tighten the bound)")


def _link_speed_bound(lengths: np.ndarray, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                      h: np.ndarray) -> np.ndarray:
    """Largest speed of any point of the arm on each interval [m/s], shape (N − 1,)."""
    phi, omega, alpha = (np.cumsum(x, axis=1) for x in (q, dq, ddq))  # absolute angles
    h = h[:, None]
    slope = (phi[1:] - phi[:-1]) / h
    # the Hermite cubic's accelerations at the interval's ends
    hermite0 = (6 * slope - 4 * omega[:-1] - 2 * omega[1:]) / h
    hermite1 = (-6 * slope + 2 * omega[:-1] + 4 * omega[1:]) / h
    accel = np.max(np.abs(np.stack((alpha[:-1], alpha[1:], (omega[1:] - omega[:-1]) / h,
                                    hermite0, hermite1))), axis=0)
    bound = (np.abs(omega[:-1]) + np.abs(omega[1:]) + accel * h) / 2
    return bound @ lengths


def certify_clearance(motion: PlannedMotion) -> ClearanceCertificate:
    """The capsule distance at every sample and a guaranteed lower bound between samples."""
    arms = motion.scenario.arms
    r1, r2 = motion.robots
    points1, points2 = arms[0].forward_kinematics(r1.q), arms[1].forward_kinematics(r2.q)
    result = capsule_distance_pairs(points1, arms[0].radii, points2, arms[1].radii)
    n2 = arms[1].n_joints
    links = np.stack((result.pair // n2, result.pair % n2), axis=1)
    h = np.diff(motion.t)
    speed = (_link_speed_bound(arms[0].lengths, r1.q, r1.dq, r1.ddq, h)
             + _link_speed_bound(arms[1].lengths, r2.q, r2.dq, r2.ddq, h))
    d = result.distance
    lower = np.minimum((d[:-1] + d[1:] - speed * h) / 2, np.minimum(d[:-1], d[1:]))
    d0 = motion.scenario.safety_margin
    for k in np.flatnonzero((lower <= d0) & (np.minimum(d[:-1], d[1:]) > d0)):
        lower[k] = _refined_bound(motion, k, float(d[k]), float(d[k + 1]), float(speed[k]), d0)
    return ClearanceCertificate(motion.t, d, lower, links, speed, d0)


def _refined_bound(motion: PlannedMotion, k: int, d_a: float, d_b: float, speed: float,
                   d0: float, depth: int = 14) -> float:
    """The bound on interval k by bisection, sampling the Hermite motion inside it.

    The speed bound of the whole interval holds on every part of it, so each split halves
    what the bound loses; splitting stops where the part is certified above d0.
    """
    arms = motion.scenario.arms
    h = motion.t[k + 1] - motion.t[k]

    def distance(theta: float) -> float:
        pts = []
        for arm, robot in zip(arms, motion.robots, strict=True):
            q, _ = _hermite(robot.q[k], robot.dq[k], robot.q[k + 1], robot.dq[k + 1], h, theta)
            pts.append(arm.forward_kinematics(np.asarray(q, dtype=float).reshape(1, -1)))
        return float(capsule_distance_pairs(pts[0], arms[0].radii, pts[1],
                                            arms[1].radii).distance[0])

    stack = [(0.0, 1.0, d_a, d_b, 0)]
    worst = np.inf
    while stack:
        a, b, da, db, level = stack.pop()
        bound = min((da + db - speed * (b - a) * h) / 2, da, db)
        if bound > d0 or level >= depth or min(da, db) <= d0:
            worst = min(worst, bound)
            continue
        m = (a + b) / 2
        dm = distance(m)
        stack += [(a, m, da, dm, level + 1), (m, b, dm, db, level + 1)]
    return worst
