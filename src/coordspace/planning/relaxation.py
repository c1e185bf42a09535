"""The relaxation bound of every order assignment (see :mod:`coordspace.planning.mixed`).

A robot may pause anywhere at full speed (a relaxation of its dynamics, by pointwise
maximality); the precedences hold at the grid points the map proves colliding, grouped in
clusters that are connected for certain.
"""

from __future__ import annotations

import itertools

import numpy as np
from scipy import ndimage
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from coordspace.cspace import FREE
from coordspace.planning.precedence import ChainGraph, precedence_edges

__all__ = ["JOIN_SAMPLES", "MAX_CLUSTERS", "MIN_CLUSTER", "relaxation_bounds"]

#: More clusters than this: only the largest are kept (2^C assignments are enumerated).
MAX_CLUSTERS = 8
#: Clusters of fewer proven points do not constrain the bound.
MIN_CLUSTER = 3
#: Samples of a grid segment that decide whether its two ends are connected in collision.
JOIN_SAMPLES = 65


def relaxation_bounds(cmap, profiles) -> tuple[dict, int, tuple[int, ...]]:
    """The bound of every feasible assignment of the proven clusters, and the clusters.

    Returns:
        {leaders per cluster: bound [s]} (assignments shown infeasible are left out), the
        number of clusters (:func:`_certified_clusters`), and the map component (index in
        ``cmap.components``) of each.
    """
    dmap = cmap.distance_map
    labels, count = _certified_clusters(cmap.space, dmap)
    grids = (dmap.s1, dmap.s2)
    graph = ChainGraph((len(dmap.s1), len(dmap.s2)))

    def index_of(robot, s, leaving):
        k = np.searchsorted(grids[robot], s)  # grid index of s (a grid value)
        return graph.node(robot, k if leaving else k - 1)

    clusters = []
    for label in range(1, count + 1):
        i, j = np.nonzero(labels == label)
        clusters.append(np.column_stack((dmap.s1[i], dmap.s2[j])))
    owners = _owners(cmap, labels, count)
    bounds = {}
    for leaders in itertools.product((0, 1), repeat=count):
        systems = [precedence_edges(pts, lead, profiles, index_of)
                   for pts, lead in zip(clusters, leaders, strict=True)]
        if any(s is None for s in systems):
            continue
        x = graph.solve(systems)
        if x is None:
            continue
        lag = (x[graph.start[0] + len(dmap.s1) - 2], x[graph.start[1] + len(dmap.s2) - 2])
        bounds[leaders] = float(max(profiles.optimum[0] + lag[0],
                                    profiles.optimum[1] + lag[1]))
    return bounds, count, owners


def _certified_clusters(space, dmap) -> tuple[np.ndarray, int]:
    """Clusters of proven collision points that are connected for certain, largest first.

    Two neighbouring grid points (8-neighbours) both at or below the margin belong to one
    cluster only where the whole segment between them is: max(d_p, d_q) plus the Lipschitz
    slack (L1 |Δs1| + L2 |Δs2|) / 2 at most the margin, or else the same on the
    :data:`JOIN_SAMPLES` samples of the segment with their finer slack. So a cluster lies
    in one connected part of the collision region, and every motion passes all of it on one
    side. Clusters of fewer than :data:`MIN_CLUSTER` points and all but the
    :data:`MAX_CLUSTERS` largest are dropped: fewer constraints only lower the bound.

    Returns:
        Labels (0: no cluster; k: the k-th largest), shape of the grid, and their count.
    """
    d, d0 = dmap.distance, dmap.safety_margin
    l1, l2 = dmap.lipschitz
    n1, n2 = d.shape
    index = np.arange(n1 * n2).reshape(n1, n2)
    rows, cols = [], []
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1)):
        a = (slice(0, n1 - di), slice(max(0, -dj), n2 - max(0, dj)))
        b = (slice(di, n1), slice(max(0, dj), n2 - max(0, -dj)))
        h1 = np.abs(dmap.s1[a[0]] - dmap.s1[b[0]])[:, None]
        h2 = np.abs(dmap.s2[a[1]] - dmap.s2[b[1]])[None, :]
        both = (d[a] <= d0) & (d[b] <= d0)
        slack = (l1 * h1 + l2 * h2) / 2
        joined = both & (np.maximum(d[a], d[b]) + slack <= d0)
        unsure = np.argwhere(both & ~joined)
        if len(unsure):
            ia = unsure[:, 0] + a[0].start
            ja = unsure[:, 1] + a[1].start
            joined[unsure[:, 0], unsure[:, 1]] = _segments_collide(
                space, dmap, (ia, ja), (ia + di, ja + dj))
        rows.append(index[a][joined])
        cols.append(index[b][joined])
    rows, cols = np.concatenate(rows), np.concatenate(cols)
    graph = coo_matrix((np.ones(len(rows)), (rows, cols)), shape=(n1 * n2, n1 * n2))
    _, component = connected_components(graph, directed=False)
    component = np.where((d <= d0).ravel(), component, -1)
    sizes = np.bincount(component[component >= 0])
    keep = [c for c in np.argsort(-sizes, kind="stable") if sizes[c] >= MIN_CLUSTER]
    keep = keep[:MAX_CLUSTERS]
    labels = np.zeros(n1 * n2, dtype=int)
    for k, c in enumerate(keep, start=1):
        labels[component == c] = k
    return labels.reshape(n1, n2), len(keep)


def _segments_collide(space, dmap, start, end) -> np.ndarray:
    """Whether each grid segment start → end lies in the collision region for certain.

    Samples along it, each at most the margin minus the Lipschitz slack of its stretch: 9
    samples first, :data:`JOIN_SAMPLES` for the segments those leave undecided.
    """
    joined = _sampled_collide(space, dmap, start, end, 9)
    rest = np.flatnonzero(~joined)
    if len(rest):
        (i0, j0), (i1, j1) = start, end
        joined[rest] = _sampled_collide(space, dmap, (i0[rest], j0[rest]),
                                        (i1[rest], j1[rest]), JOIN_SAMPLES)
    return joined


def _sampled_collide(space, dmap, start, end, samples: int) -> np.ndarray:
    (i0, j0), (i1, j1) = start, end
    frac = np.linspace(0.0, 1.0, samples)
    s1 = dmap.s1[i0][:, None] + (dmap.s1[i1] - dmap.s1[i0])[:, None] * frac
    s2 = dmap.s2[j0][:, None] + (dmap.s2[j1] - dmap.s2[j0])[:, None] * frac
    d = space.distance(s1.ravel(), s2.ravel()).distance.reshape(s1.shape)
    l1, l2 = dmap.lipschitz
    slack = (l1 * np.abs(dmap.s1[i1] - dmap.s1[i0])
             + l2 * np.abs(dmap.s2[j1] - dmap.s2[j0])) / (2 * (samples - 1))
    return np.max(d, axis=1) + slack <= dmap.safety_margin


def _owners(cmap, labels: np.ndarray, count: int) -> tuple[int, ...]:
    """The map component of each cluster of proven points.

    A proven grid point is a corner of cells none of which is certified free, so its
    cluster lies in one component of those cells.
    """
    cells, _ = ndimage.label(cmap.certificate.status != FREE,
                             structure=np.ones((3, 3), dtype=int))
    index = {comp.label: k for k, comp in enumerate(cmap.components)}
    out = []
    for label in range(1, count + 1):
        i, j = np.argwhere(labels == label)[0]
        cell = cells[min(i, cells.shape[0] - 1), min(j, cells.shape[1] - 1)]
        out.append(index.get(int(cell), -1))
    return tuple(out)
