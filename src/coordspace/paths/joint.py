r"""Joint paths θ(s), θ'(s), θ''(s) of one arm, s ∈ [0, 1].

:class:`JointPath` follows a Cartesian path with the end effector (2-link arms): θ from the
analytic inverse kinematics, and exactly, with no finite differences,

.. math::

    \theta' = J^{-1} G', \qquad \theta'' = J^{-1}\bigl(G'' - \dot J(\theta, \theta')\,\theta'\bigr).

:class:`JointSpacePath` is piecewise linear in θ, for arms of any number of joints.
Both share :class:`ArmPath`: joint ranges, limit violations and joint points along s.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import (
    JointLimitError,
    PathError,
    SingularityError,
    UnreachableError,
)
from coordspace.paths.cartesian import CartesianPath
from coordspace.paths.joint_limits import JointLimitViolation, extremum_grid, limit_violations
from coordspace.robots.arm import PlanarArm, check_link_count

__all__ = ["ArmPath", "JointLimitViolation", "JointPath", "JointPathSample", "JointSpacePath"]

#: Default minimum of |sin θ2| along a Cartesian path.
SINGULARITY_TOLERANCE = 0.05
_SAMPLES = 2048


@dataclass(frozen=True)
class JointPathSample:
    """θ(s) [rad], θ'(s) [rad], θ''(s) [rad], each of shape (N, n) (or (n,) for scalar s)."""

    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


class ArmPath(ABC):
    """A path of one arm in joint space, parameterised by s ∈ [0, 1]."""

    arm: PlanarArm

    @abstractmethod
    def evaluate(self, s: np.ndarray) -> JointPathSample:
        """θ(s), θ'(s), θ''(s) for path parameters ``s`` in [0, 1], shape (N,) or scalar."""

    @property
    @abstractmethod
    def breakpoints(self) -> np.ndarray:
        """s at the junctions of smooth pieces (derivatives may jump there), from 0 to 1."""

    @property
    @abstractmethod
    def corners(self) -> np.ndarray:
        """s where the path's tangent is discontinuous."""

    def q(self, s: np.ndarray) -> np.ndarray:
        """θ(s) [rad], shape (N, n) or (n,)."""
        return self.evaluate(s).q

    def dq_ds(self, s: np.ndarray) -> np.ndarray:
        """θ'(s) = dθ/ds [rad], shape (N, n) or (n,)."""
        return self.evaluate(s).dq

    def d2q_ds2(self, s: np.ndarray) -> np.ndarray:
        """θ''(s) = d²θ/ds² [rad], shape (N, n) or (n,)."""
        return self.evaluate(s).ddq

    def points(self, s: np.ndarray) -> np.ndarray:
        """Joint points (base, elbows, end effector) along the path [m], shape (N, n+1, 2)."""
        return self.arm.forward_kinematics(self.q(s))

    @abstractmethod
    def point_speed_bound(self) -> float:
        """A safe upper bound L of the speed of any point of the arm per unit s [m].

        The distance between this arm and anything else changes by at most L |Δs|.
        """

    def _sample_grid(self) -> np.ndarray:
        return np.unique(np.concatenate((np.linspace(0.0, 1.0, _SAMPLES + 1), self.breakpoints)))

    def _extremum_grid(self) -> np.ndarray:
        """The sample grid with every interior extremum of every joint added (cached).

        See :func:`coordspace.paths.joint_limits.extremum_grid`.
        """
        cached = getattr(self, "_extremum_grid_cache", None)
        if cached is None:
            cached = self._extremum_grid_cache = extremum_grid(self)
        return cached

    def joint_ranges(self) -> np.ndarray:
        """Minimum and maximum of each joint along the path [rad], shape (n, 2).

        Extrema inside a smooth piece are located by root finding on θ'_j(s).
        """
        q = self.evaluate(self._extremum_grid()).q
        return np.stack((q.min(axis=0), q.max(axis=0)), axis=1)

    def joint_limit_violations(self) -> list[JointLimitViolation]:
        """Intervals of s where a joint leaves its limits (empty when the arm has none).

        In the order of the joints, and for each joint in increasing s. Each interval runs
        from the crossing of the limit where the joint leaves it to the crossing where it
        comes back (or to an end of the path), with the worst value reached inside.
        """
        return self._violations(first_only=False)

    def check_joint_limits(self) -> None:
        """Raise :class:`JointLimitError` for the first joint-limit violation, if any.

        The first is the first of :meth:`joint_limit_violations` (the lowest joint that
        leaves its limits, its first interval); only that one is located.
        """
        for v in self._violations(first_only=True):
            raise JointLimitError(self.arm.name, v.joint, v.s_start, v.s_end, v.value,
                                  v.lower, v.upper)

    def _violations(self, first_only: bool) -> list[JointLimitViolation]:
        return limit_violations(self, first_only)


class JointPath(ArmPath):
    """A 2-link arm whose end effector follows a Cartesian path, on the arm's elbow branch.

    Args:
        arm: A 2-link arm.
        path: The end-effector path.
        singularity_tolerance: Smallest admissible |sin θ2| along the path.
        check_limits: Raise :class:`JointLimitError` if the path leaves the joint limits.

    Raises:
        UnreachableError: Part of the path lies outside the reachable annulus (names s).
        SingularityError: |sin θ2| falls below ``singularity_tolerance`` (names s).
        JointLimitError: ``check_limits`` and a joint leaves its limits (names the s interval).
    """

    def __init__(
        self,
        arm: PlanarArm,
        path: CartesianPath,
        singularity_tolerance: float = SINGULARITY_TOLERANCE,
        check_limits: bool = True,
    ):
        check_link_count(arm, 2, "a Cartesian joint path")
        self.arm = arm
        self.path = path
        self.singularity_tolerance = float(singularity_tolerance)
        inner, outer = arm.reach
        self._r_min, self._r_max, self._s_rmin, self._s_rmax = path.distance_range(arm.base)
        if self._r_max > outer * (1 + 1e-12):
            self._unreachable(self._s_rmax, inner, outer)
        if self._r_min < inner * (1 - 1e-12):
            self._unreachable(self._s_rmin, inner, outer)
        margin, s_at = self.singularity_margin
        if margin < self.singularity_tolerance:
            raise SingularityError(arm.name, s_at, margin, self.singularity_tolerance)
        self._reference = self._unwrapped_reference()
        if check_limits:
            self.check_joint_limits()

    def _unreachable(self, s: float, inner: float, outer: float) -> None:
        p = self.path.position(s)
        raise UnreachableError(self.arm.name, p, float(np.linalg.norm(p - self.arm.base)),
                               inner, outer, s=s)

    def _unwrapped_reference(self) -> tuple[np.ndarray, np.ndarray]:
        grid = self._sample_grid()
        theta1 = self.arm.inverse_kinematics(self.path.position(grid))[:, 0]
        return grid, np.unwrap(theta1)

    @property
    def breakpoints(self) -> np.ndarray:
        """s at the junctions of the path's pieces."""
        return self.path.breakpoints

    @property
    def corners(self) -> np.ndarray:
        """s at the path's corners (tangent discontinuities)."""
        return self.path.corners

    @property
    def singularity_margin(self) -> tuple[float, float]:
        """Smallest |sin θ2| along the path, exactly, and the s where it occurs.

        cos θ2 is monotone in the distance r of the end effector from the base, so the
        extremes of |cos θ2| lie at the path's nearest or farthest point from the base.
        """
        l1, l2 = self.arm.lengths
        best = (math.inf, 0.0)
        for r, s in ((self._r_min, self._s_rmin), (self._r_max, self._s_rmax)):
            c = min(1.0, abs((r * r - l1 * l1 - l2 * l2) / (2 * l1 * l2)))
            sin = math.sqrt((1 - c) * (1 + c))
            best = min(best, (sin, s))
        return best

    @property
    def reach_margin(self) -> float:
        """Smallest distance [m] of the path from the edges of the reachable annulus."""
        inner, outer = self.arm.reach
        return min(outer - self._r_max, self._r_min - inner)

    def point_speed_bound(self) -> float:
        r"""A safe upper bound L of the speed of any point of the arm per unit s [m].

        Every point of the arm satisfies |dp/ds| ≤ L for all s in [0, 1], not only at samples.
        The end effector moves at exactly the path length :math:`L_p` per unit s; the elbow at
        :math:`l_1 |\theta_1'|`. In polar coordinates (r, φ) of the end effector about the base,
        :math:`\theta_1 = \varphi - \beta(r)` with, by the law of cosines,
        :math:`|\beta'(r)| = |r^2 - l_1^2 + l_2^2| / (2 l_1 l_2 r |\sin\theta_2|)`; since
        :math:`(r\varphi')^2 + r'^2 = L_p^2`, Cauchy–Schwarz gives
        :math:`|\theta_1'| \le L_p \sqrt{1/r^2 + \beta'(r)^2}`. This is bounded on each of 64
        chunks of every path piece with the chunk's exact range of r (and so of |sin θ2|).
        Points of link 2 move no faster than its end points.
        """
        l1, l2 = self.arm.lengths
        length = self.path.length
        ranges = self.path.distance_ranges(self.arm.base, 64)
        r_lo, r_hi = ranges[:, 0], ranges[:, 1]
        cos2 = np.clip(np.abs(np.stack(((r_lo**2 - l1**2 - l2**2), (r_hi**2 - l1**2 - l2**2)))
                              / (2 * l1 * l2)).max(axis=0), 0.0, 1.0)
        sin_min = np.maximum(np.sqrt((1 - cos2) * (1 + cos2)), self.singularity_margin[0])
        # |r² − l1² + l2²| is largest at an end of [r_lo, r_hi] (it is monotone in r²)
        num = np.maximum(np.abs(r_lo**2 - l1**2 + l2**2), np.abs(r_hi**2 - l1**2 + l2**2))
        beta_rate = num / (2 * l1 * l2 * r_lo * sin_min)
        theta1_rate = length * np.sqrt(1.0 / r_lo**2 + beta_rate**2)
        return max(length, float(l1 * theta1_rate.max()))

    def evaluate(self, s: np.ndarray) -> JointPathSample:
        """θ(s), θ'(s), θ''(s) [rad], exact; shapes (N, 2) or (2,) for scalar ``s``."""
        s_arr = np.asarray(s, dtype=float)
        scalar = s_arr.ndim == 0
        s1 = np.atleast_1d(s_arr)
        g = self.path.evaluate(s1)
        q = self.arm.inverse_kinematics(g.position)
        grid, ref = self._reference
        approx = np.interp(s1, grid, ref)
        q[:, 0] += 2 * np.pi * np.round((approx - q[:, 0]) / (2 * np.pi))
        jac = self.arm.jacobian(q)
        dq = _solve2(jac, g.first)
        rhs = g.second - self.arm.jacobian_dot_qdot(q, dq)
        ddq = _solve2(jac, rhs)
        if scalar:
            return JointPathSample(q[0], dq[0], ddq[0])
        return JointPathSample(q, dq, ddq)


def _solve2(jac: np.ndarray, rhs: np.ndarray) -> np.ndarray:
    """Solve J x = b for 2×2 Jacobians (N, 2, 2) and right-hand sides (N, 2), by Cramer.

    The Jacobian of a 2-link arm is well conditioned along a path (|sin θ2| is bounded away
    from 0 by the singularity tolerance), so Cramer's rule is as accurate as LU here.
    """
    a, b, c, d = jac[:, 0, 0], jac[:, 0, 1], jac[:, 1, 0], jac[:, 1, 1]
    det = a * d - b * c
    return np.stack(((d * rhs[:, 0] - b * rhs[:, 1]) / det,
                     (a * rhs[:, 1] - c * rhs[:, 0]) / det), axis=1)


class JointSpacePath(ArmPath):
    """A path piecewise linear in joint space, for arms of any number of joints.

    s is the normalised Euclidean length in joint space: θ'(s) is constant on each piece and
    θ''(s) = 0; every interior waypoint where the direction changes is a corner.

    Args:
        arm: The arm.
        waypoints: Joint configurations [rad], shape (K, n), K ≥ 2, consecutive ones distinct.
        check_limits: Raise :class:`JointLimitError` if a waypoint leaves the joint limits.
    """

    def __init__(self, arm: PlanarArm, waypoints: np.ndarray, check_limits: bool = True):
        pts = np.asarray(waypoints, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != arm.n_joints or pts.shape[0] < 2:
            raise PathError(
                f"{arm.name}: joint waypoints must have shape (K ≥ 2, {arm.n_joints}), "
                f"got {pts.shape}"
            )
        if not np.all(np.isfinite(pts)):
            raise PathError(f"{arm.name}: joint waypoints must be finite")
        steps = np.linalg.norm(np.diff(pts, axis=0), axis=1)
        if np.any(steps == 0):
            k = int(np.flatnonzero(steps == 0)[0]) + 1
            raise PathError(f"{arm.name}: joint waypoints {k - 1} and {k} are equal")
        self.arm = arm
        self.waypoints = pts
        self._cum = np.concatenate(([0.0], np.cumsum(steps)))
        self._breaks = self._cum / self._cum[-1]
        self._slopes = np.diff(pts, axis=0) / np.diff(self._breaks)[:, None]
        if check_limits:
            self.check_joint_limits()

    def point_speed_bound(self) -> float:
        """The largest speed of any point of the arm per unit s [m], exact.

        θ' is constant on each piece, so link i's absolute angle φ_i turns at |Σ_{k≤i} θ'_k|
        and a joint point moves at most at Σ_i l_i |φ_i'|.
        """
        rates = np.abs(np.cumsum(self._slopes, axis=1))  # (pieces, n): |φ_i'| per piece
        return float(np.max(np.cumsum(rates * self.arm.lengths, axis=1)))

    @property
    def breakpoints(self) -> np.ndarray:
        """s at the waypoints."""
        return self._breaks.copy()

    @property
    def corners(self) -> np.ndarray:
        """s at interior waypoints where the joint-space direction changes."""
        d = self._slopes / np.linalg.norm(self._slopes, axis=1, keepdims=True)
        turn = np.linalg.norm(d[1:] - d[:-1], axis=1) > 1e-12
        return self._breaks[1:-1][turn]

    def evaluate(self, s: np.ndarray) -> JointPathSample:
        """θ(s), θ'(s), θ''(s) [rad]; shapes (N, n) or (n,) for scalar ``s``."""
        s_arr = np.asarray(s, dtype=float)
        scalar = s_arr.ndim == 0
        s1 = np.atleast_1d(s_arr)
        if np.any(~((s1 >= 0) & (s1 <= 1))):
            raise PathError(f"s must lie in [0, 1], got {s1[~((s1 >= 0) & (s1 <= 1))][0]!r}")
        k = np.clip(np.searchsorted(self._breaks, s1, side="right") - 1, 0, len(self._slopes) - 1)
        dq = self._slopes[k]
        q = self.waypoints[k] + (s1 - self._breaks[k])[:, None] * dq
        ddq = np.zeros_like(q)
        if scalar:
            return JointPathSample(q[0], dq[0], ddq[0])
        return JointPathSample(q, dq, ddq)
