"""Baselines users compare a planner with: given curves, delays, the coordination diagram.

- a given curve (the straight s2 = s1, or the scenario's), time-scaled (the paper's approach);
- delay (Shin & Zheng 1992): both robots on their solo-optimal motions, one of them started
  later by the least delay that keeps them clear; both orders (:mod:`.delay`);
- coordination diagram (O'Donnell & Lozano-Pérez 1989): the shortest monotone path through
  the certified-free cells of the map, smoothed, then time-scaled.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from coordspace.cspace import FREE, CoordinationMap, decided_clearance
from coordspace.cspace.space import CoordinationSpace
from coordspace.exceptions import CoordspaceError, PlanningError
from coordspace.timing import CoordinationCurve

__all__ = ["diagram_path", "smooth_monotone"]


@njit(cache=True)
def _shortest(free, h1, h2):  # pragma: no cover - compiled
    n1, n2 = free.shape
    cost = np.full((n1, n2), np.inf)
    step = np.zeros((n1, n2), dtype=np.int8)  # 1: from i-1, 2: from j-1, 3: diagonal
    if free[0, 0]:
        cost[0, 0] = 0.0
    diag = np.sqrt(h1 * h1 + h2 * h2)
    for i in range(n1):
        for j in range(n2):
            if not free[i, j] or (i == 0 and j == 0):
                continue
            best, how = np.inf, 0
            if i > 0 and cost[i - 1, j] + h1 < best:
                best, how = cost[i - 1, j] + h1, 1
            if j > 0 and cost[i, j - 1] + h2 < best:
                best, how = cost[i, j - 1] + h2, 2
            if i > 0 and j > 0 and cost[i - 1, j - 1] + diag < best:
                best, how = cost[i - 1, j - 1] + diag, 3
            cost[i, j], step[i, j] = best, how
    return cost, step


def diagram_path(cmap: CoordinationMap) -> np.ndarray:
    """The shortest monotone path through certified-free cells, (K, 2) points (0,0)→(1,1).

    Steps go to a neighbouring free cell right, up or diagonally (through a shared corner,
    which both closed cells certify).

    Raises:
        PlanningError: The certified-free cells hold no such path.
    """
    free = cmap.certificate.status == FREE
    dmap = cmap.distance_map
    h1, h2 = float(np.mean(np.diff(dmap.s1))), float(np.mean(np.diff(dmap.s2)))
    cost, step = _shortest(free, h1, h2)
    n1, n2 = free.shape
    if not np.isfinite(cost[n1 - 1, n2 - 1]):
        raise PlanningError("coordination diagram", "no monotone path through certified-free "
                            f"cells of the {n1} × {n2} map")
    i, j, cells = n1 - 1, n2 - 1, []
    while True:
        cells.append((i, j))
        how = step[i, j]
        if how == 0:
            break
        i, j = i - (how in (1, 3)), j - (how in (2, 3))
    c = np.array(cells[::-1])
    centres = np.column_stack(((dmap.s1[c[:, 0]] + dmap.s1[c[:, 0] + 1]) / 2,
                               (dmap.s2[c[:, 1]] + dmap.s2[c[:, 1] + 1]) / 2))
    return np.vstack(([0.0, 0.0], centres, [1.0, 1.0]))


def smooth_monotone(space: CoordinationSpace, points: np.ndarray) -> CoordinationCurve:
    """A certified-clear monotone spline close to a certified polyline, as smooth as allowed.

    Tries splines through 8, 16, 32, 64 and then all of the polyline's points and returns the
    first that is certified clear; the polyline itself (with stops at its corners) as a
    last resort.
    """
    d0 = space.safety_margin
    n = len(points)
    for keep in (8, 16, 32, 64, n):
        idx = np.unique(np.linspace(0, n - 1, min(keep, n)).round().astype(int))
        pts = points[idx]
        try:
            curve = CoordinationCurve.from_spline(pts)
        except CoordspaceError:
            continue
        if decided_clearance(space, curve).is_clear(d0):
            return curve
    pts = points[np.concatenate(([True], np.any(np.diff(points, axis=0) > 0, axis=1)))]
    return CoordinationCurve.from_waypoints(pts)
