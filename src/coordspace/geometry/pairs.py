"""Capsule distance between two planar arms at N given configuration pairs.

The pointwise companion of :func:`coordspace.geometry.grid.capsule_distance_grid`: sample k of
robot 1 is paired with sample k of robot 2 (used for curves, refinement and spot checks).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from coordspace.exceptions import ModelError
from coordspace.geometry.grid import GridDistance, _validated
from coordspace.geometry.segments import _closest_2d

__all__ = ["capsule_distance_pairs"]


#: Below this many samples the serial kernel is used: starting threads costs more.
PARALLEL_THRESHOLD = 20_000


@njit(cache=True, inline="always")
def _sample_distance(points1, radii1, points2, radii2, distance, pair, k):  # pragma: no cover
    """Closest capsule pair of sample k, written into distance[k] and pair[k]."""
    n1, n2 = points1.shape[1] - 1, points2.shape[1] - 1
    best = np.inf
    best_code = 0
    for i in range(n1):
        p1x, p1y = points1[k, i, 0], points1[k, i, 1]
        d1x, d1y = points1[k, i + 1, 0] - p1x, points1[k, i + 1, 1] - p1y
        for j in range(n2):
            p2x, p2y = points2[k, j, 0], points2[k, j, 1]
            d2x, d2y = points2[k, j + 1, 0] - p2x, points2[k, j + 1, 1] - p2y
            _, _, dist2 = _closest_2d(p1x - p2x, p1y - p2y, d1x, d1y, d2x, d2y)
            value = math.sqrt(dist2) - radii1[i] - radii2[j]
            if value < best:
                best = value
                best_code = i * n2 + j
    distance[k] = best
    pair[k] = best_code


@njit(parallel=True, cache=True)
def _pairs_2d(points1, radii1, points2, radii2, distance, pair):  # pragma: no cover - numba
    for k in prange(points1.shape[0]):
        _sample_distance(points1, radii1, points2, radii2, distance, pair, k)


@njit(cache=True)
def _pairs_2d_serial(points1, radii1, points2, radii2, distance, pair):  # pragma: no cover
    for k in range(points1.shape[0]):
        _sample_distance(points1, radii1, points2, radii2, distance, pair, k)


def capsule_distance_pairs(
    points1: np.ndarray, radii1: np.ndarray, points2: np.ndarray, radii2: np.ndarray
) -> GridDistance:
    """Signed capsule distance between two planar arms at paired samples.

    Args:
        points1: Joint points of robot 1 [m], shape (N, n1 + 1, 2).
        radii1: Link radii of robot 1 [m], shape (n1,).
        points2: Joint points of robot 2 [m], shape (N, n2 + 1, 2).
        radii2: Link radii of robot 2 [m], shape (n2,).

    Returns:
        Distances [m], shape (N,), and the closest pairs ``i * n2 + j``, shape (N,).
    """
    points1, radii1 = _validated(points1, radii1, 2, 1)
    points2, radii2 = _validated(points2, radii2, 2, 2)
    if points1.shape[0] != points2.shape[0]:
        raise ModelError("points1, points2", (points1.shape[0], points2.shape[0]),
                         "must hold the same number of samples")
    distance = np.empty(points1.shape[0])
    pair = np.empty(points1.shape[0], dtype=np.int32)
    if distance.size:
        kernel = _pairs_2d if len(distance) >= PARALLEL_THRESHOLD else _pairs_2d_serial
        kernel(points1, radii1, points2, radii2, distance, pair)
    return GridDistance(distance, pair)
