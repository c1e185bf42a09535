r"""Capsule distance over a grid of configuration pairs: the hot path of the distance map.

Robot 1 is sampled at R1 configurations and robot 2 at R2. Each configuration is given by
its joint points (base, elbows, end effector), so link i of a robot is the segment
``points[:, i] → points[:, i + 1]`` with radius ``radii[i]``. For every pair of samples
(k1, k2) the kernels return the signed capsule distance

.. math::

    d(k_1, k_2) = \min_{i, j} \big(\operatorname{dist}(L^1_i(k_1), L^2_j(k_2))
    - r^1_i - r^2_j\big)

and the index ``i * n2 + j`` of the closest link pair (the first one on a tie).

The kernels run in parallel over the rows k1; the inner loop over k2 reads robot 2's
links in structure-of-arrays form and is free of branches, so that LLVM vectorises it.
The closest-point scheme is the one of :mod:`coordspace.geometry.segments`, written out
inline. The only fast-math flags are ``contract`` (fused multiply–add) and ``arcp``
(division through a reciprocal); they change results by a few ulp and keep every
comparison with NaN and infinity exact, which the parallel and zero-length guards need.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from numba import njit, prange

from coordspace.exceptions import ModelError
from coordspace.geometry.segments import PARALLEL_TOLERANCE, TINY_LENGTH_SQUARED

__all__ = ["GridDistance", "capsule_distance_grid", "capsule_distance_grid_3d"]

_FASTMATH = {"contract", "arcp"}


class GridDistance(NamedTuple):
    """Capsule distances over a grid of configuration pairs.

    Attributes:
        distance: Smallest signed capsule distance over all link pairs [m], shape (R1, R2);
            negative values are penetration depths.
        pair: Index ``i * n2 + j`` of the closest pair (link i of robot 1, link j of
            robot 2), int32 of shape (R1, R2).
    """

    distance: np.ndarray
    pair: np.ndarray


def _validated(points: np.ndarray, radii: np.ndarray, dim: int, robot: int):
    points = np.ascontiguousarray(points, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if points.ndim != 3 or points.shape[1] < 2 or points.shape[2] != dim:
        raise ModelError(f"points{robot}", points.shape,
                         f"must have shape (R, n + 1, {dim}) with n ≥ 1 links")
    n_links = points.shape[1] - 1
    if radii.shape != (n_links,):
        raise ModelError(f"radii{robot}", radii.shape,
                         f"must have shape ({n_links},) for {n_links} links")
    if not np.all(np.isfinite(points)):
        raise ModelError(f"points{robot}", points, "must be finite")
    if not np.all(np.isfinite(radii) & (radii >= 0.0)):
        raise ModelError(f"radii{robot}", radii, "must be finite and ≥ 0 [m]")
    return points, radii


def _grid(points1, radii1, points2, radii2, kernel) -> GridDistance:
    n_links = (points1.shape[1] - 1) * (points2.shape[1] - 1)
    if n_links > np.iinfo(np.int32).max:
        raise ModelError("link pairs", n_links, "must fit an int32 index")
    distance = np.empty((points1.shape[0], points2.shape[0]))
    pair = np.empty((points1.shape[0], points2.shape[0]), dtype=np.int32)
    if distance.size:
        # the tolerances travel as arguments: numba freezes globals at compile time, and its
        # cache would not notice a change made to them in segments.py
        kernel(
            points1,
            radii1,
            points2,
            radii2,
            distance,
            pair,
            PARALLEL_TOLERANCE,
            TINY_LENGTH_SQUARED,
        )
    return GridDistance(distance, pair)


def capsule_distance_grid(
    points1: np.ndarray, radii1: np.ndarray, points2: np.ndarray, radii2: np.ndarray
) -> GridDistance:
    """Signed capsule distance between two planar arms over all pairs of samples.

    Args:
        points1: Joint points of robot 1 [m], shape (R1, n1 + 1, 2).
        radii1: Link radii of robot 1 [m], shape (n1,).
        points2: Joint points of robot 2 [m], shape (R2, n2 + 1, 2).
        radii2: Link radii of robot 2 [m], shape (n2,).

    Returns:
        The distances [m], shape (R1, R2), and the closest link pairs.

    Raises:
        ModelError: On wrong shapes, non-finite points or negative radii (a ValueError).
    """
    points1, radii1 = _validated(points1, radii1, 2, 1)
    points2, radii2 = _validated(points2, radii2, 2, 2)
    return _grid(points1, radii1, points2, radii2, _grid_2d)


def capsule_distance_grid_3d(
    points1: np.ndarray, radii1: np.ndarray, points2: np.ndarray, radii2: np.ndarray
) -> GridDistance:
    """Signed capsule distance between two arms in space over all pairs of samples.

    Args:
        points1: Joint points of robot 1 [m], shape (R1, n1 + 1, 3).
        radii1: Link radii of robot 1 [m], shape (n1,).
        points2: Joint points of robot 2 [m], shape (R2, n2 + 1, 3).
        radii2: Link radii of robot 2 [m], shape (n2,).

    Returns:
        The distances [m], shape (R1, R2), and the closest link pairs.

    Raises:
        ModelError: On wrong shapes, non-finite points or negative radii (a ValueError).
    """
    points1, radii1 = _validated(points1, radii1, 3, 1)
    points2, radii2 = _validated(points2, radii2, 3, 2)
    return _grid(points1, radii1, points2, radii2, _grid_3d)


@njit(cache=True)
def _columns(points, dim, tiny):
    """Robot 2's links as structure of arrays: starts, directions, safe 1/|d|², |d|²."""
    n_samples, n_links = points.shape[0], points.shape[1] - 1
    start = np.empty((dim, n_links, n_samples))
    direction = np.empty((dim, n_links, n_samples))
    length2 = np.empty((n_links, n_samples))
    inverse = np.empty((n_links, n_samples))
    for j in range(n_links):
        for k in range(n_samples):
            total = 0.0
            for x in range(dim):
                d = points[k, j + 1, x] - points[k, j, x]
                start[x, j, k] = points[k, j, x]
                direction[x, j, k] = d
                total += d * d
            length2[j, k] = total
            inverse[j, k] = 1.0 / total if total > tiny else 0.0
    return start, direction, length2, inverse


@njit(cache=True, inline="always")
def _clamp01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@njit(parallel=True, cache=True, fastmath=_FASTMATH)
def _grid_2d(points1, radii1, points2, radii2, distance, pair, parallel, tiny):
    n1, n2 = points1.shape[1] - 1, points2.shape[1] - 1
    n_columns = points2.shape[0]
    start, direction, length2, inverse = _columns(points2, 2, tiny)
    for row in prange(points1.shape[0]):
        best = distance[row]
        best_pair = pair[row]
        for i in range(n1):
            p1x, p1y = points1[row, i, 0], points1[row, i, 1]
            d1x = points1[row, i + 1, 0] - p1x
            d1y = points1[row, i + 1, 1] - p1y
            a = d1x * d1x + d1y * d1y
            a_inv = 1.0 / a if a > tiny else 0.0
            a_parallel = parallel * a
            for j in range(n2):
                radius = radii1[i] + radii2[j]
                code = np.int32(i * n2 + j)
                first = i == 0 and j == 0
                p2x, p2y = start[0, j], start[1, j]
                d2x, d2y = direction[0, j], direction[1, j]
                e, e_inv = length2[j], inverse[j]
                for k in range(n_columns):
                    rx = p1x - p2x[k]
                    ry = p1y - p2y[k]
                    ex, ey = d2x[k], d2y[k]
                    b = d1x * ex + d1y * ey
                    c = d1x * rx + d1y * ry
                    f = ex * rx + ey * ry
                    cross = d1x * ey - d1y * ex
                    s = _clamp01((ry * ex - rx * ey) / cross)
                    s = s if cross * cross > a_parallel * e[k] else 0.0
                    t = _clamp01((b * s + f) * e_inv[k])
                    s = _clamp01((b * t - c) * a_inv)
                    vx = rx + s * d1x - t * ex
                    vy = ry + s * d1y - t * ey
                    value = math.sqrt(vx * vx + vy * vy) - radius
                    old = best[k]
                    closer = first or value < old
                    best[k] = value if closer else old
                    best_pair[k] = code if closer else best_pair[k]


@njit(parallel=True, cache=True, fastmath=_FASTMATH)
def _grid_3d(points1, radii1, points2, radii2, distance, pair, parallel, tiny):
    n1, n2 = points1.shape[1] - 1, points2.shape[1] - 1
    n_columns = points2.shape[0]
    start, direction, length2, inverse = _columns(points2, 3, tiny)
    for row in prange(points1.shape[0]):
        best = distance[row]
        best_pair = pair[row]
        for i in range(n1):
            p1x, p1y, p1z = points1[row, i, 0], points1[row, i, 1], points1[row, i, 2]
            d1x = points1[row, i + 1, 0] - p1x
            d1y = points1[row, i + 1, 1] - p1y
            d1z = points1[row, i + 1, 2] - p1z
            a = d1x * d1x + d1y * d1y + d1z * d1z
            a_inv = 1.0 / a if a > tiny else 0.0
            a_parallel = parallel * a
            for j in range(n2):
                radius = radii1[i] + radii2[j]
                code = np.int32(i * n2 + j)
                first = i == 0 and j == 0
                p2x, p2y, p2z = start[0, j], start[1, j], start[2, j]
                d2x, d2y, d2z = direction[0, j], direction[1, j], direction[2, j]
                e, e_inv = length2[j], inverse[j]
                for k in range(n_columns):
                    rx = p1x - p2x[k]
                    ry = p1y - p2y[k]
                    rz = p1z - p2z[k]
                    ex, ey, ez = d2x[k], d2y[k], d2z[k]
                    b = d1x * ex + d1y * ey + d1z * ez
                    c = d1x * rx + d1y * ry + d1z * rz
                    f = ex * rx + ey * ry + ez * rz
                    nx = d1y * ez - d1z * ey
                    ny = d1z * ex - d1x * ez
                    nz = d1x * ey - d1y * ex
                    mx = ey * rz - ez * ry
                    my = ez * rx - ex * rz
                    mz = ex * ry - ey * rx
                    denom = nx * nx + ny * ny + nz * nz
                    s = _clamp01((nx * mx + ny * my + nz * mz) / denom)
                    s = s if denom > a_parallel * e[k] else 0.0
                    t = _clamp01((b * s + f) * e_inv[k])
                    s = _clamp01((b * t - c) * a_inv)
                    vx = rx + s * d1x - t * ex
                    vy = ry + s * d1y - t * ey
                    vz = rz + s * d1z - t * ez
                    q = vx * vx + vy * vy + vz * vz
                    value = math.sqrt(q) - radius
                    old = best[k]
                    closer = first or value < old
                    best[k] = value if closer else old
                    best_pair[k] = code if closer else best_pair[k]
