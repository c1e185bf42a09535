r"""The coordination space: minimum distance d = H(s1, s2) between the two robots (eq. 6).

The coordination space (CS) is the unit square of (s1, s2); its collision region is where
d ≤ d0, the safety margin. d is the minimum over every link pair of the capsule distance
(segment distance minus both radii; negative: penetration depth). The (s1, s2, d) data of a
:class:`DistanceMap` is the paper's Distance Run-length space.

d is Lipschitz: every point of robot r moves at most :math:`L_r` per unit :math:`s_r`
(:meth:`~coordspace.paths.ArmPath.point_speed_bound`), so

.. math:: |d(s_1, s_2) - d(s_1', s_2')| \le L_1 |s_1 - s_1'| + L_2 |s_2 - s_2'|,

which is what certifies cells and curves between samples (:mod:`coordspace.cspace.certify`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.exceptions import EndpointCollisionError, ModelError
from coordspace.geometry.capsule_sets import capsule_set_distance_grid, capsule_set_distance_pairs
from coordspace.geometry.grid import capsule_distance_grid
from coordspace.geometry.pairs import capsule_distance_pairs
from coordspace.scenario import Scenario

__all__ = [
    "DISTANCE_MAP_BYTES_PER_POINT",
    "ClosestPoint",
    "CoordinationSpace",
    "DistanceMap",
    "PointDistance",
    "check_resolution",
    "link_pair_text",
]

#: Bytes per grid point held by a :class:`DistanceMap` (float64 distance, int32 pair).
DISTANCE_MAP_BYTES_PER_POINT = 12


def link_pair_text(names: tuple[str, str], link1: int, link2: int, joiner: str = "and",
                   labels: tuple[tuple[str, ...], tuple[str, ...]] | None = None) -> str:
    """``link 1 of robot 1 (left) and link 2 of robot 2 (right)`` for 0-based links.

    ``labels``: each robot's capsule names (``Robot.capsule_labels``, e.g. ``capsule 6
    (forearm_link)`` for arms from URDF); ``link k`` without.
    """
    one = labels[0][link1] if labels else f"link {link1 + 1}"
    two = labels[1][link2] if labels else f"link {link2 + 1}"
    return f"{one} of robot 1 ({names[0]}) {joiner} {two} of robot 2 ({names[1]})"


@dataclass(frozen=True)
class ClosestPoint:
    """The grid point of smallest sampled distance among some grid points, and its pair.

    The one source of "which links are closest where" for every line about a map: the
    distance, the place and the link pair all come from the same grid point.

    Attributes:
        distance: The smallest sampled distance [m] (negative: penetration depth).
        s1: s1 there.
        s2: s2 there.
        index: Grid indices (i, j) there.
        link1: Link of robot 1 of the closest pair there (0-based).
        link2: Link of robot 2 of the closest pair there (0-based).
    """

    distance: float
    s1: float
    s2: float
    index: tuple[int, int]
    link1: int
    link2: int

    def links(self, names: tuple[str, str],
              labels: tuple[tuple[str, ...], tuple[str, ...]] | None = None) -> str:
        """The closest pair in words, e.g. ``link 1 of robot 1 (left) and link 2 of …``."""
        return link_pair_text(names, self.link1, self.link2, labels=labels)


@dataclass(frozen=True)
class PointDistance:
    """Distances at given (s1, s2) pairs.

    Attributes:
        distance: Minimum capsule distance [m], shape (N,).
        link1: Link of robot 1 of the closest pair (0-based), shape (N,).
        link2: Link of robot 2 of the closest pair (0-based), shape (N,).
    """

    distance: np.ndarray
    link1: np.ndarray
    link2: np.ndarray


@dataclass(frozen=True)
class DistanceMap:
    """d(s1, s2) on a grid: the Distance Run-length space.

    Attributes:
        s1: Grid of robot 1's path parameter, shape (R1,), from 0 to 1.
        s2: Grid of robot 2's path parameter, shape (R2,), from 0 to 1.
        distance: d[i, j] at (s1[i], s2[j]) [m], shape (R1, R2).
        closest_pair: Index i·n2 + j of the closest link pair, shape (R1, R2).
        n_links: Number of links (n1, n2).
        safety_margin: d0 [m].
        lipschitz: (L1, L2), bounds of the point speeds per unit s [m].
    """

    s1: np.ndarray
    s2: np.ndarray
    distance: np.ndarray
    closest_pair: np.ndarray
    n_links: tuple[int, int]
    safety_margin: float
    lipschitz: tuple[float, float]

    @property
    def collision(self) -> np.ndarray:
        """Grid points in the collision region, d ≤ d0, shape (R1, R2)."""
        return self.distance <= self.safety_margin

    @property
    def collision_fraction(self) -> float:
        """Area of the collision region as a fraction of CS, by the sampled grid points."""
        return float(self.collision.mean())

    @property
    def min_distance(self) -> float:
        """Smallest sampled distance [m]."""
        return float(self.distance.min())

    @property
    def argmin(self) -> tuple[float, float]:
        """(s1, s2) of the smallest sampled distance."""
        i, j = np.unravel_index(int(np.argmin(self.distance)), self.distance.shape)
        return float(self.s1[i]), float(self.s2[j])

    def link_pair(self, i: int, j: int) -> tuple[int, int]:
        """(link of robot 1, link of robot 2) closest at grid point (i, j)."""
        p = int(self.closest_pair[i, j])
        return p // self.n_links[1], p % self.n_links[1]

    def closest(
        self, block: tuple[slice, slice] | None = None, mask: np.ndarray | None = None
    ) -> ClosestPoint:
        """The grid point of smallest distance, over the whole grid or some of its points.

        Ties go to the point first in row-major order (smallest i, then smallest j),
        whichever points are asked, so the same point (and the same link pair) is named for
        the whole map and for any part of it that contains the map's minimum.

        Args:
            block: Rows and columns (unit-step slices) of the grid points to consider; all
                when None.
            mask: Which points of the block to consider, boolean of the block's shape (at
                least one True); all when None.
        """
        block = block or (slice(0, len(self.s1)), slice(0, len(self.s2)))
        sub = self.distance[block]
        if mask is not None:
            sub = np.where(mask, sub, np.inf)
        a, b = np.unravel_index(int(np.argmin(sub)), sub.shape)  # first minimum
        a += block[0].indices(len(self.s1))[0]
        b += block[1].indices(len(self.s2))[0]
        l1, l2 = self.link_pair(int(a), int(b))
        return ClosestPoint(float(self.distance[a, b]), float(self.s1[a]), float(self.s2[b]),
                            (int(a), int(b)), l1, l2)


def check_resolution(resolution: int, name: str = "resolution") -> int:
    """``resolution`` as an int, or :class:`ModelError` unless it is an integer ≥ 2."""
    if isinstance(resolution, bool) or not isinstance(resolution, (int, np.integer)):
        raise ModelError(name, resolution, "must be an integer ≥ 2")
    if resolution < 2:
        raise ModelError(name, resolution, "must be ≥ 2")
    return int(resolution)


def _grid(resolution: int, name: str) -> np.ndarray:
    return np.linspace(0.0, 1.0, check_resolution(resolution, name))


class CoordinationSpace:
    """Distance queries between the two robots of a scenario over (s1, s2).

    Args:
        scenario: The scenario (its joint paths are built and validated here).
    """

    def __init__(self, scenario: Scenario):
        self.scenario = scenario
        self.planar = scenario.dimension == 2
        arms = scenario.arms
        if self.planar:  # links: chains of joint points
            self.radii = tuple(np.ascontiguousarray(a.radii, dtype=float) for a in arms)
            self.n_links = tuple(a.n_joints for a in arms)
        else:  # arms from URDF: sets of capsules
            for r, arm in enumerate(arms):
                if not arm.capsules:
                    raise ModelError(f"robots[{r}].capsules", [],
                                     "must list at least one capsule: the distance between "
                                     "the robots is that of their capsules")
            self.radii = tuple(np.ascontiguousarray(a.capsule_radii, dtype=float) for a in arms)
            self.n_links = tuple(len(a.capsules) for a in arms)
        self.paths = scenario.joint_paths
        self.safety_margin = float(scenario.safety_margin)
        self.lipschitz = tuple(p.point_speed_bound() for p in self.paths)

    @property
    def names(self) -> tuple[str, str]:
        """Names of robot 1 and robot 2."""
        return self.scenario.robots[0].name, self.scenario.robots[1].name

    @property
    def labels(self) -> tuple[tuple[str, ...], tuple[str, ...]]:
        """How messages name each robot's capsules (``Robot.capsule_labels``)."""
        return tuple(task.arm.capsule_labels for task in self.scenario.robots)  # type: ignore

    def points(self, robot: int, s: np.ndarray) -> np.ndarray:
        """The collision geometry of ``robot`` (0 or 1) along its path [m].

        Planar arms: joint points, shape (N, n+1, 2) (link j from point j to j + 1); arms
        from URDF: capsule end points, shape (N, C, 2, 3).
        """
        return np.ascontiguousarray(self.paths[robot].points(np.asarray(s, dtype=float)))

    def pair_distance(self, points1: np.ndarray, points2: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Distance and closest pair (link1 · n2 + link2) at matched samples of :meth:`points`."""
        if self.planar:
            return capsule_distance_pairs(points1, self.radii[0], points2, self.radii[1])
        return capsule_set_distance_pairs(points1, self.radii[0], points2, self.radii[1])

    def distance(self, s1: np.ndarray, s2: np.ndarray) -> PointDistance:
        """Minimum capsule distance at the pairs (s1[k], s2[k]).

        Args:
            s1: Robot 1's path parameters, shape (N,).
            s2: Robot 2's path parameters, shape (N,).
        """
        s1 = np.atleast_1d(np.asarray(s1, dtype=float))
        s2 = np.atleast_1d(np.asarray(s2, dtype=float))
        if s1.shape != s2.shape or s1.ndim != 1:
            raise ModelError("s1, s2", (s1.shape, s2.shape), "must have the same shape (N,)")
        d, pair = self.pair_distance(self.points(0, s1), self.points(1, s2))
        n2 = self.n_links[1]
        return PointDistance(d, pair // n2, pair % n2)

    def distance_map(
        self,
        resolution: int | tuple[int, int] = 300,
        s1: np.ndarray | None = None,
        s2: np.ndarray | None = None,
        budget: Budget = DEFAULT_BUDGET,
    ) -> DistanceMap:
        """d(s1, s2) on a grid.

        Args:
            resolution: R or (R1, R2) grid points per axis, from 0 to 1 inclusive.
            s1: Explicit grid for robot 1 (overrides ``resolution``), shape (R1,).
            s2: Explicit grid for robot 2, shape (R2,).
            budget: Memory budget, checked before the map is allocated.

        Raises:
            ResourceLimitError: The map would not fit in the budget's memory.
        """
        r1, r2 = (resolution, resolution) if np.isscalar(resolution) else resolution
        n1 = check_resolution(r1) if s1 is None else len(np.atleast_1d(s1))
        n2 = check_resolution(r2) if s2 is None else len(np.atleast_1d(s2))
        per_point = DISTANCE_MAP_BYTES_PER_POINT
        largest = int(np.sqrt(budget.memory_bytes / per_point))
        budget.check_memory(f"the distance map of {n1} × {n2} grid points",
                            float(n1) * float(n2) * per_point,
                            hint=f"use a resolution of {largest} or less")
        g1 = _grid(r1, "resolution") if s1 is None else np.asarray(s1, dtype=float)
        g2 = _grid(r2, "resolution") if s2 is None else np.asarray(s2, dtype=float)
        grid = capsule_distance_grid if self.planar else capsule_set_distance_grid
        d, pair = grid(self.points(0, g1), self.radii[0], self.points(1, g2), self.radii[1])
        return DistanceMap(g1, g2, d, pair, self.n_links, self.safety_margin,
                           self.lipschitz)  # type: ignore[arg-type]

    def check_endpoints(self) -> None:
        """Raise :class:`EndpointCollisionError` if start or goal violates the margin."""
        res = self.distance(np.array([0.0, 1.0]), np.array([0.0, 1.0]))
        for k, where in enumerate(("start", "goal")):
            if res.distance[k] <= self.safety_margin:
                pair = (int(res.link1[k]), int(res.link2[k]))
                raise EndpointCollisionError(
                    where, self.names, pair, float(res.distance[k]), self.safety_margin,
                    (self.labels[0][pair[0]], self.labels[1][pair[1]]))
