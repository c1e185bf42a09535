"""Structure of the collision region: components, monotone reachability, deadlock.

A coordination curve must be monotone (both s non-decreasing: neither robot backs up along
its path). On the certified cells of a map, a monotone curve exists exactly when the goal
cell can be reached from the start cell by steps of +1 in s1 or in s2 through cells
certified free; the staircase through their centres then lies in free space everywhere.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from scipy import ndimage

from coordspace.cspace.certify import FREE, CellCertificate
from coordspace.cspace.space import CoordinationSpace, DistanceMap
from coordspace.exceptions import NoCoordinationError

__all__ = [
    "CollisionComponent",
    "MonotonePath",
    "collision_components",
    "largest_feasible_margin",
    "monotone_path",
    "require_monotone_path",
]


@numba.njit(cache=True)
def _reach(free: np.ndarray) -> np.ndarray:  # pragma: no cover - compiled
    """Cells reachable from (0, 0) by +1 steps in either index through free cells."""
    n1, n2 = free.shape
    reach = np.zeros((n1, n2), dtype=np.bool_)
    for i in range(n1):
        for j in range(n2):
            if not free[i, j]:
                continue
            if i == 0 and j == 0:
                reach[i, j] = True
            elif (i > 0 and reach[i - 1, j]) or (j > 0 and reach[i, j - 1]):
                reach[i, j] = True
    return reach


@numba.njit(cache=True)
def _maximin(d: np.ndarray) -> float:  # pragma: no cover - compiled
    """Largest t such that a monotone grid path (steps +1, +1 or diagonal) keeps d > t."""
    n1, n2 = d.shape
    best = np.empty((n1, n2))
    for i in range(n1):
        for j in range(n2):
            if i == 0 and j == 0:
                prev = np.inf
            else:
                prev = -np.inf
                if i > 0:
                    prev = max(prev, best[i - 1, j])
                if j > 0:
                    prev = max(prev, best[i, j - 1])
                if i > 0 and j > 0:
                    prev = max(prev, best[i - 1, j - 1])
            best[i, j] = min(d[i, j], prev)
    return best[n1 - 1, n2 - 1]


@numba.njit(cache=True)
def _widest_staircase(lower: np.ndarray):  # pragma: no cover - compiled
    """Cells of a +1-step path from (0, 0) to the last cell maximising the smallest bound.

    Ties go to the predecessor nearer the diagonal, so the witness stays central.
    """
    n1, n2 = lower.shape
    best = np.empty((n1, n2))
    for i in range(n1):
        for j in range(n2):
            prev = np.inf if i == 0 and j == 0 else -np.inf
            if i > 0:
                prev = max(prev, best[i - 1, j])
            if j > 0:
                prev = max(prev, best[i, j - 1])
            best[i, j] = min(lower[i, j], prev)
    cells = [(n1 - 1, n2 - 1)]
    i, j = n1 - 1, n2 - 1
    ratio = n2 / n1
    while i > 0 or j > 0:
        if i == 0:
            j -= 1
        elif j == 0:
            i -= 1
        elif best[i - 1, j] > best[i, j - 1]:
            i -= 1
        elif best[i - 1, j] < best[i, j - 1]:
            j -= 1
        elif abs((i - 1) * ratio - j) <= abs(i * ratio - (j - 1)):
            i -= 1
        else:
            j -= 1
        cells.append((i, j))
    cells.reverse()
    return cells


@dataclass(frozen=True)
class CollisionComponent:
    """One connected component of the cells that are not certified free.

    Attributes:
        label: 1-based label.
        area: Area as a fraction of CS.
        s1_range: (min, max) of s1 over the component's cells.
        s2_range: (min, max) of s2.
        min_distance: Smallest sampled distance in the component [m].
        link_pairs: (link of robot 1, link of robot 2) pairs closest in the component,
            most frequent first (0-based).
        edges: Which sides of CS it touches: ``"s1=0"``, ``"s1=1"``, ``"s2=0"``, ``"s2=1"``.
    """

    label: int
    area: float
    s1_range: tuple[float, float]
    s2_range: tuple[float, float]
    min_distance: float
    link_pairs: tuple[tuple[int, int], ...]
    edges: tuple[str, ...]

    def describe(self, names: tuple[str, str]) -> str:
        """One-line description, e.g. for error messages."""
        (i, j) = self.link_pairs[0] if self.link_pairs else (0, 0)
        depth = (f"deepest penetration {-self.min_distance * 1000:.3g} mm"
                 if self.min_distance < 0 else f"closest {self.min_distance * 1000:.3g} mm")
        edges = f", touching {' and '.join(self.edges)}" if self.edges else ""
        return (f"component {self.label} (s1 {self.s1_range[0]:.3f}–{self.s1_range[1]:.3f}, "
                f"s2 {self.s2_range[0]:.3f}–{self.s2_range[1]:.3f}{edges}; link {i + 1} of "
                f"robot 1 ({names[0]}) against link {j + 1} of robot 2 ({names[1]}), {depth})")


def _labels(cert: CellCertificate) -> tuple[np.ndarray, int]:
    return ndimage.label(cert.status != FREE, structure=np.ones((3, 3), dtype=int))


def collision_components(dmap: DistanceMap, cert: CellCertificate) -> list[CollisionComponent]:
    """Connected components (8-connected) of the cells not certified free, largest first."""
    labels, _ = _labels(cert)
    h = np.outer(np.diff(dmap.s1), np.diff(dmap.s2))
    out = []
    n2 = dmap.n_links[1]
    for label, sl in enumerate(ndimage.find_objects(labels), start=1):
        mask = labels[sl] == label
        ii, jj = np.nonzero(mask)
        ii, jj = ii + sl[0].start, jj + sl[1].start
        # distances at the cells' corners
        corners = np.concatenate([dmap.distance[ii + a, jj + b] for a in (0, 1) for b in (0, 1)])
        pairs = np.concatenate([dmap.closest_pair[ii + a, jj + b] for a in (0, 1) for b in (0, 1)])
        close = pairs[corners <= max(dmap.safety_margin, corners.min())]
        uniq, counts = np.unique(close, return_counts=True)
        order = np.argsort(-counts, kind="stable")
        link_pairs = tuple((int(p // n2), int(p % n2)) for p in uniq[order])
        edges = []
        if ii.min() == 0:
            edges.append("s1=0")
        if ii.max() == labels.shape[0] - 1:
            edges.append("s1=1")
        if jj.min() == 0:
            edges.append("s2=0")
        if jj.max() == labels.shape[1] - 1:
            edges.append("s2=1")
        out.append(CollisionComponent(
            label, float(h[ii, jj].sum()),
            (float(dmap.s1[ii.min()]), float(dmap.s1[ii.max() + 1])),
            (float(dmap.s2[jj.min()]), float(dmap.s2[jj.max() + 1])),
            float(corners.min()), link_pairs, tuple(edges)))
    out.sort(key=lambda c: -c.area)
    return out


@dataclass(frozen=True)
class MonotonePath:
    """Result of the monotone reachability test.

    Attributes:
        exists: Whether a monotone curve through certified-free cells joins (0,0) to (1,1).
        points: The staircase curve through the cells' centres, shape (K, 2) of (s1, s2),
            from (0, 0) to (1, 1); empty when none exists.
        reachable: Cells reachable from the start cell, shape (R1 − 1, R2 − 1).
    """

    exists: bool
    points: np.ndarray
    reachable: np.ndarray


def monotone_path(dmap: DistanceMap, cert: CellCertificate) -> MonotonePath:
    """Whether (1, 1) is reachable from (0, 0) by a monotone curve through certified-free cells."""
    free = cert.status == FREE
    reach = _reach(free)
    n1, n2 = free.shape
    if not reach[n1 - 1, n2 - 1]:
        return MonotonePath(False, np.empty((0, 2)), reach)
    cells = _widest_staircase(np.where(reach, cert.lower_bound, -np.inf))
    c = np.array(cells)
    centres = np.stack(((dmap.s1[c[:, 0]] + dmap.s1[c[:, 0] + 1]) / 2,
                        (dmap.s2[c[:, 1]] + dmap.s2[c[:, 1] + 1]) / 2), axis=1)
    points = np.vstack(([0.0, 0.0], centres, [1.0, 1.0]))
    return MonotonePath(True, points, reach)


def largest_feasible_margin(dmap: DistanceMap) -> float:
    """Largest margin [m] that a monotone path through the sampled grid points keeps.

    Sampled, not certified: steps of one grid point in s1, s2 or both.
    """
    return float(_maximin(np.ascontiguousarray(dmap.distance)))


def require_monotone_path(
    space: CoordinationSpace, dmap: DistanceMap, cert: CellCertificate
) -> MonotonePath:
    """The monotone path, or :class:`NoCoordinationError` naming what blocks it.

    Raises:
        EndpointCollisionError: Start or goal violates the margin.
        NoCoordinationError: No monotone free curve exists (deadlock) at this resolution.
    """
    space.check_endpoints()
    result = monotone_path(dmap, cert)
    if result.exists:
        return result
    labels, _ = _labels(cert)
    reach = result.reachable
    frontier = np.zeros_like(reach)
    frontier[1:, :] |= reach[:-1, :]
    frontier[:, 1:] |= reach[:, :-1]
    frontier &= cert.status != FREE
    if not reach[0, 0]:
        frontier[0, 0] = True
    blocking = set(np.unique(labels[frontier]).tolist()) - {0}
    comps = [c for c in collision_components(dmap, cert) if c.label in blocking]
    names = space.names
    margin = largest_feasible_margin(dmap)
    d0 = dmap.safety_margin
    if margin > d0:
        advice = (f"the sampled map has a monotone curve keeping {margin * 1000:.3g} mm, so a "
                  "finer resolution may certify one")
    elif margin > 0:
        advice = f"a safety margin below {margin * 1000:.3g} mm would open a monotone curve"
    else:
        advice = ("no monotone curve exists even with zero margin: one robot must leave its "
                  "path (or wait off it) to let the other pass")
    described = "; ".join(c.describe(names) for c in comps) or "the start cell"
    message = (f"no monotone collision-free coordination curve from (0, 0) to (1, 1) with safety "
               f"margin {d0 * 1000:.3g} mm: blocked by {described}; {advice}")
    raise NoCoordinationError(message, tuple(comps), margin)
