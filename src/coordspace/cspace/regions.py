"""Structure of the collision region: components, monotone reachability, deadlock.

A coordination curve must be monotone (both s non-decreasing: neither robot backs up along
its path). The answer a map gives is one of three:

- **exists**: the goal cell can be reached from the start cell by steps of +1 in s1 or in
  s2 through cells certified free; the staircase through their centres then lies in free
  space everywhere.
- **none**: the start or the goal is in collision, or no such staircase exists even through
  every cell that is not certified to lie in the collision region everywhere (the "solid"
  cells of :meth:`~coordspace.cspace.certify.CellCertificate.solid`). A collision-free
  monotone curve visits a +1-step sequence of closed cells each holding one of its free
  points, so none of them is solid: no staircase, no curve, at any resolution.
- **undecided**: neither; the map is too coarse to tell, a finer one may decide.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np
from scipy import ndimage

from coordspace.cspace.certify import FREE, CellCertificate
from coordspace.cspace.space import ClosestPoint, CoordinationSpace, DistanceMap, link_pair_text
from coordspace.exceptions import NoCoordinationError

__all__ = [
    "EXISTS",
    "NONE",
    "UNDECIDED",
    "CollisionComponent",
    "MonotonePath",
    "collision_components",
    "largest_feasible_margin",
    "monotone_path",
    "require_monotone_path",
]


#: The three answers of the monotone reachability test (:attr:`MonotonePath.status`).
EXISTS, NONE, UNDECIDED = "exists", "none", "undecided"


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
def _widest_staircase(lower: np.ndarray, allowed: np.ndarray):  # pragma: no cover - compiled
    """Cells of a +1-step path from (0, 0) to the last cell maximising the smallest bound.

    Only ``allowed`` cells count (the others as −∞). Ties go to the predecessor nearer the
    diagonal, so the witness stays central.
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
            best[i, j] = min(lower[i, j], prev) if allowed[i, j] else -np.inf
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
        link_pairs: (link of robot 1, link of robot 2) pairs closest in the component's
            collision samples, most frequent first (0-based).
        edges: Which sides of CS it touches: ``"s1=0"``, ``"s1=1"``, ``"s2=0"``, ``"s2=1"``.
        deepest: The sample of smallest distance among the component's cell corners and the
            link pair closest there (its distance is ``min_distance``); None only for
            components built without it.
    """

    label: int
    area: float
    s1_range: tuple[float, float]
    s2_range: tuple[float, float]
    min_distance: float
    link_pairs: tuple[tuple[int, int], ...]
    edges: tuple[str, ...]
    deepest: ClosestPoint | None = None

    def describe(self, names: tuple[str, str],
                 labels: tuple[tuple[str, ...], tuple[str, ...]] | None = None) -> str:
        """One-line description, e.g. for error messages.

        The depth, its place and the link pair named with it come from one sample
        (:attr:`deepest`); other pairs that collide in the component follow. ``labels``:
        each robot's capsule names (:attr:`CoordinationSpace.labels`); ``link k`` without.
        """
        if self.deepest is not None:
            pair = (self.deepest.link1, self.deepest.link2)
            where = f" at s1 = {self.deepest.s1:.4f}, s2 = {self.deepest.s2:.4f}"
        else:
            pair, where = (self.link_pairs[0] if self.link_pairs else (0, 0)), ""
        depth = (f"deepest penetration {-self.min_distance * 1000:.3g} mm"
                 if self.min_distance < 0 else f"closest {self.min_distance * 1000:.3g} mm")
        others = [p for p in self.link_pairs if p != pair]
        def part(r: int, k: int) -> str:
            return labels[r][k] if labels else f"link {k + 1}"

        also = ("; also " + ", ".join(f"{part(0, i)} of robot 1 against {part(1, j)} of robot 2"
                                      for i, j in others[:3])
                + (f" and {len(others) - 3} more pairs" if len(others) > 3 else "")
                if others else "")
        edges = f", touching {' and '.join(self.edges)}" if self.edges else ""
        return (f"component {self.label} (s1 {self.s1_range[0]:.3f}–{self.s1_range[1]:.3f}, "
                f"s2 {self.s2_range[0]:.3f}–{self.s2_range[1]:.3f}{edges}; {depth}{where}, "
                f"{link_pair_text(names, *pair, joiner='against', labels=labels)}{also})")


def _labels(cert: CellCertificate) -> tuple[np.ndarray, int]:
    return ndimage.label(cert.status != FREE, structure=np.ones((3, 3), dtype=int))


def _corner_points(mask: np.ndarray) -> np.ndarray:
    """Grid points that are corners of the cells of ``mask``, shape of mask + (1, 1)."""
    out = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), dtype=bool)
    for a in (0, 1):
        for b in (0, 1):
            out[a:a + mask.shape[0], b:b + mask.shape[1]] |= mask
    return out


def _area(mask: np.ndarray, h1: np.ndarray, h2: np.ndarray, rows: int = 512) -> float:
    """Sum of h1[i] h2[j] over the cells of ``mask``, a few rows at a time."""
    return float(sum(h1[k:k + rows] @ (mask[k:k + rows] @ h2)
                     for k in range(0, mask.shape[0], rows)))


def collision_components(dmap: DistanceMap, cert: CellCertificate) -> list[CollisionComponent]:
    """Connected components (8-connected) of the cells not certified free, largest first.

    Each component's minimum, its place and the link pair named with it come from one sample
    (:meth:`DistanceMap.closest` over the component's cell corners).
    """
    labels, _ = _labels(cert)
    h1, h2 = np.diff(dmap.s1), np.diff(dmap.s2)
    out = []
    n_pairs = dmap.n_links[0] * dmap.n_links[1]
    n2 = dmap.n_links[1]
    for label, sl in enumerate(ndimage.find_objects(labels), start=1):
        if sl is None:
            continue
        mask = labels[sl] == label
        i0, i1, j0, j1 = sl[0].start, sl[0].stop, sl[1].start, sl[1].stop
        corners = _corner_points(mask)
        del mask
        block = (slice(i0, i1 + 1), slice(j0, j1 + 1))
        deepest = dmap.closest(block, corners)
        # the link pairs of the corners in collision (or of the closest corners), by count
        close = corners & (dmap.distance[block] <= max(dmap.safety_margin, deepest.distance))
        counts = np.bincount(dmap.closest_pair[block][close], minlength=n_pairs)
        del close
        order = np.argsort(-counts, kind="stable")
        link_pairs = tuple((int(p // n2), int(p % n2)) for p in order if counts[p])
        area = _area(labels[sl] == label, h1[i0:i1], h2[j0:j1])
        del corners
        edges = []
        if i0 == 0:
            edges.append("s1=0")
        if i1 == labels.shape[0]:
            edges.append("s1=1")
        if j0 == 0:
            edges.append("s2=0")
        if j1 == labels.shape[1]:
            edges.append("s2=1")
        out.append(CollisionComponent(
            label, area, (float(dmap.s1[i0]), float(dmap.s1[i1])),
            (float(dmap.s2[j0]), float(dmap.s2[j1])),
            deepest.distance, link_pairs, tuple(edges), deepest))
    out.sort(key=lambda c: -c.area)
    return out


@dataclass(frozen=True)
class MonotonePath:
    """Result of the monotone reachability test: exists, none or undecided.

    Attributes:
        exists: Whether a monotone curve through certified-free cells joins (0,0) to (1,1)
            (certified; False also when the map cannot decide, see :attr:`decided`).
        points: The staircase curve through the cells' centres, shape (K, 2) of (s1, s2),
            from (0, 0) to (1, 1); empty when none is certified.
        reachable: Cells reachable from the start cell through certified-free cells, shape
            (R1 − 1, R2 − 1).
        decided: Whether the map decides the question: True when a curve is certified, and
            when it is certified that none exists (start or goal in collision, or no
            staircase even through the cells not certified solid); False when the map is
            too coarse to tell.
    """

    exists: bool
    points: np.ndarray
    reachable: np.ndarray
    decided: bool = True

    @property
    def status(self) -> str:
        """``"exists"``, ``"none"`` (certified) or ``"undecided"`` (at this resolution)."""
        return EXISTS if self.exists else (NONE if self.decided else UNDECIDED)

    def describe(self, resolution: int | None = None, largest: int | None = None) -> str:
        """The answer in words, e.g. for a map's summary.

        Args:
            resolution: Grid points per axis of the map, to suggest a finer one.
            largest: The largest resolution to suggest (the budget's).
        """
        if self.exists:
            return "exists (certified)"
        if self.decided:
            return "none (certified: every monotone curve meets the collision region)"
        finer = "a finer --resolution"
        if resolution:
            finer += f" than {resolution}"
            suggest = max(4 * resolution, 100)
            suggest = suggest if largest is None else min(suggest, largest)
            if suggest > resolution:
                finer += f", e.g. {suggest}"
        return ("undecided at this resolution (no monotone curve through cells certified "
                "free, yet none is ruled out: it may pass through cells that are uncertain "
                f"or only partly in collision; try {finer})")


def _none_certified(dmap: DistanceMap, cert: CellCertificate) -> bool:
    """Whether the map proves that no monotone collision-free curve exists."""
    d0 = dmap.safety_margin
    if dmap.distance[0, 0] <= d0 or dmap.distance[-1, -1] <= d0:
        return True  # the curve must start and end there
    solid = cert.solid(d0)
    if solid is None:
        return False
    return not bool(_reach(~solid)[-1, -1])


def monotone_path(dmap: DistanceMap, cert: CellCertificate) -> MonotonePath:
    """Whether (1, 1) is reachable from (0, 0) by a monotone collision-free curve.

    Three answers (:attr:`MonotonePath.status`): exists (through certified-free cells),
    none (certified), undecided (at this resolution).
    """
    free = cert.status == FREE
    reach = _reach(free)
    n1, n2 = free.shape
    del free
    if not reach[n1 - 1, n2 - 1]:
        return MonotonePath(False, np.empty((0, 2)), reach, _none_certified(dmap, cert))
    cells = _widest_staircase(cert.lower_bound, reach)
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

    The error says which of the two it is: its ``decided`` attribute is True when the map
    proves that no curve exists (deadlock), False when the map is too coarse to certify a
    curve or to rule one out (``status`` is then ``"undecided"``, else ``"none"``).

    Raises:
        EndpointCollisionError: Start or goal violates the margin.
        NoCoordinationError: No monotone free curve is certified at this resolution:
            deadlock (``decided``) or undecided.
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
    described = "; ".join(c.describe(names, space.labels) for c in comps) or "the start cell"
    if result.decided:
        message = (f"no monotone collision-free coordination curve from (0, 0) to (1, 1) with "
                   f"safety margin {d0 * 1000:.3g} mm: blocked by {described}; {advice}")
    else:
        grid = f"{len(dmap.s1)} × {len(dmap.s2)}"
        message = (f"undecided at this resolution: the {grid} map certifies no monotone "
                   f"collision-free coordination curve from (0, 0) to (1, 1) with safety margin "
                   f"{d0 * 1000:.3g} mm, and rules none out (it may pass through cells that are "
                   f"uncertain or only partly in collision); blocked at this resolution by "
                   f"{described}; a finer resolution may decide"
                   + (f" (the sampled map has a monotone curve keeping {margin * 1000:.3g} mm)"
                      if margin > d0 else ""))
    raise NoCoordinationError(message, tuple(comps), margin, decided=result.decided)
