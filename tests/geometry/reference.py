"""Plain-numpy capsule distance grid: the test oracle of the kernels and the benchmark's peer.

Same contract as :func:`coordspace.geometry.grid.capsule_distance_grid`, written as one
would with numpy broadcasting and no compiler: Ericson's closest-point scheme (*Real-Time
Collision Detection*, §5.1.9) with its branches as :func:`numpy.where`, over (R1, R2)
arrays, one link pair at a time. The denominator and numerator use Lagrange's identity
(cross products), as the kernels do, so that near-parallel links keep their accuracy.
Works for planar (dim 2) and spatial (dim 3) points.
"""

from __future__ import annotations

import numpy as np

from coordspace.geometry.grid import GridDistance
from coordspace.geometry.segments import PARALLEL_TOLERANCE, TINY_LENGTH_SQUARED

__all__ = ["capsule_distance_grid_numpy"]


def _dot(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return np.einsum("...k,...k->...", u, v)


def _cross(u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cross product: a scalar field in 2-D, a vector field in 3-D."""
    if u.shape[-1] == 2:
        return u[..., 0] * v[..., 1] - u[..., 1] * v[..., 0]
    return np.cross(u, v)


def _segment_distance(p1, d1, p2, d2) -> np.ndarray:
    """Segment distances [m] of broadcast segments p1 + s d1 and p2 + t d2."""
    r = p1 - p2
    a, e, b = _dot(d1, d1), _dot(d2, d2), _dot(d1, d2)
    c, f = _dot(d1, r), _dot(d2, r)
    n, m = _cross(d1, d2), _cross(d2, r)
    denom = n * n if n.ndim == a.ndim else _dot(n, n)
    numer = n * m if n.ndim == a.ndim else _dot(n, m)
    point1, point2 = a <= TINY_LENGTH_SQUARED, e <= TINY_LENGTH_SQUARED
    with np.errstate(divide="ignore", invalid="ignore"):
        a_inv = np.where(point1, 0.0, 1.0 / a)
        e_inv = np.where(point2, 0.0, 1.0 / e)
        s = np.where(denom > PARALLEL_TOLERANCE * a * e, np.clip(numer / denom, 0.0, 1.0), 0.0)
    # general case: t from s, then s again where t had to be clamped
    t = (b * s + f) * e_inv
    s = np.where(t < 0.0, np.clip(-c * a_inv, 0.0, 1.0), s)
    s = np.where(t > 1.0, np.clip((b - c) * a_inv, 0.0, 1.0), s)
    t = np.clip(t, 0.0, 1.0)
    # segment 2 is a point: t = 0 and s its projection; segment 1 is a point: s = 0
    s = np.where(point2, np.clip(-c * a_inv, 0.0, 1.0), s)
    t = np.where(point2, 0.0, t)
    t = np.where(point1, np.clip(f * e_inv, 0.0, 1.0), t)
    s = np.where(point1, 0.0, s)
    v = r + s[..., None] * d1 - t[..., None] * d2
    return np.sqrt(_dot(v, v))


def capsule_distance_grid_numpy(
    points1: np.ndarray, radii1: np.ndarray, points2: np.ndarray, radii2: np.ndarray
) -> GridDistance:
    """Signed capsule distance between two arms over all pairs of samples, in numpy.

    Args:
        points1: Joint points of robot 1 [m], shape (R1, n1 + 1, dim), dim 2 or 3.
        radii1: Link radii of robot 1 [m], shape (n1,).
        points2: Joint points of robot 2 [m], shape (R2, n2 + 1, dim).
        radii2: Link radii of robot 2 [m], shape (n2,).

    Returns:
        The distances [m], shape (R1, R2), and the closest link pairs ``i * n2 + j``.

    Raises:
        ValueError: On wrong shapes.
    """
    points1 = np.asarray(points1, dtype=float)
    points2 = np.asarray(points2, dtype=float)
    radii1 = np.asarray(radii1, dtype=float)
    radii2 = np.asarray(radii2, dtype=float)
    if (
        points1.ndim != 3
        or points2.ndim != 3
        or points1.shape[2] not in (2, 3)
        or points2.shape[2] != points1.shape[2]
        or radii1.shape != (points1.shape[1] - 1,)
        or radii2.shape != (points2.shape[1] - 1,)
    ):
        raise ValueError(
            "expected points of shapes (R1, n1 + 1, dim), (R2, n2 + 1, dim) with dim 2 or 3 and "
            f"radii (n1,), (n2,); got {points1.shape}, {radii1.shape}, {points2.shape}, "
            f"{radii2.shape}"
        )
    n1, n2 = radii1.size, radii2.size
    p1 = points1[:, None, :-1, :]
    d1 = np.diff(points1, axis=1)[:, None, :, :]
    p2 = points2[None, :, :-1, :]
    d2 = np.diff(points2, axis=1)[None, :, :, :]
    values = np.stack(
        [
            _segment_distance(p1[:, :, i], d1[:, :, i], p2[:, :, j], d2[:, :, j])
            - radii1[i]
            - radii2[j]
            for i in range(n1)
            for j in range(n2)
        ]
    )
    pair = np.argmin(values, axis=0).astype(np.int32)
    distance = np.take_along_axis(values, pair[None].astype(np.intp), axis=0)[0]
    return GridDistance(distance, pair)
