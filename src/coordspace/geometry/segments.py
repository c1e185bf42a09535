r"""Scalar distance kernels: point–segment, segment–segment and capsule–capsule, 2-D and 3-D.

Segments are :math:`S_1(s) = p_1 + s\,d_1` and :math:`S_2(t) = p_2 + t\,d_2` with
:math:`s, t \in [0, 1]`, :math:`d_i = q_i - p_i`. With :math:`r = p_1 - p_2`,
:math:`a = d_1 \cdot d_1`, :math:`e = d_2 \cdot d_2`, :math:`b = d_1 \cdot d_2`,
:math:`c = d_1 \cdot r`, :math:`f = d_2 \cdot r`, the closest points follow the scheme of
Lumelsky (1985) and Ericson (*Real-Time Collision Detection*, §5.1.9), written without
branches:

.. math::

    s_0 = \operatorname{clamp}\Big(\frac{b f - c e}{a e - b^2}\Big), \quad
    t = \operatorname{clamp}\Big(\frac{b s_0 + f}{e}\Big), \quad
    s = \operatorname{clamp}\Big(\frac{b t - c}{a}\Big).

The last step is always taken: it is the exact minimiser over s for the clamped t, so it
can only lower the distance of Ericson's point, which is already the global minimum.

Robustness:

- The denominator and numerator are evaluated through Lagrange's identity,
  :math:`a e - b^2 = |d_1 \times d_2|^2` and :math:`b f - c e = (d_1 \times d_2) \cdot
  (d_2 \times r)`, so :math:`s_0 = (r \times d_2) / (d_2 \times d_1)` in 2-D. This loses no
  accuracy to cancellation as the segments approach parallel; the dot-product form
  :math:`a e - b^2` has an absolute error of order ε·a·e and is meaningless once
  :math:`\sin^2\theta < ε`.
- Parallel is relative to the lengths: :math:`|d_1 \times d_2|^2 \le 5 \cdot 10^{-32}\, a e`,
  i.e. :math:`\sin\theta` at the rounding level ε, then :math:`s_0 = 0`. The threshold can
  be that small because the cross-product form keeps :math:`s_0` meaningful down to it;
  a larger one would cost accuracy, since the parallel start is off by up to
  :math:`(L + d)\,\theta` for segments that are only nearly parallel.
- Zero-length segments need no branch: the reciprocals are safe, :math:`1/a` is taken as 0
  for :math:`a \le 10^{-300}` m², so the clamped parameter is 0 and the segment is a point.
- Near-parallel segments need no special branch either. Where :math:`s_0` is inaccurate
  (in 3-D the offset :math:`r_n` normal to the plane of the directions adds an error of
  order :math:`ε |r_n| / \sin^2\theta`), the distance barely depends on it: along the
  near-parallel valley it changes by :math:`|δs|\, L \sin\theta` to first order in 2-D and
  by the square of that over :math:`2 |r_n|` in 3-D, and clamping bounds :math:`|δs| \le 1`.
  The distance error stays of order ε times the segment scale; the tests check this
  against exact rational arithmetic for angles down to :math:`10^{-16}` rad.

All functions are numba kernels (``cache=True``) and can be called from other kernels.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from numba import njit

__all__ = [
    "SegmentClosest",
    "capsule_distance_2d",
    "capsule_distance_3d",
    "point_segment_distance",
    "segment_closest_2d",
    "segment_closest_3d",
    "segment_distance_2d",
    "segment_distance_3d",
]

PARALLEL_TOLERANCE = 5e-32
"""Relative parallel test: segments are parallel when sin²θ ≤ this value (about ε²)."""

TINY_LENGTH_SQUARED = 1e-300
"""Squared length [m²] at or below which a segment counts as a point."""


class SegmentClosest(NamedTuple):
    """Closest points of two segments.

    Attributes:
        distance: Distance between the segments [m].
        s: Parameter of the closest point on segment 1, in [0, 1].
        t: Parameter of the closest point on segment 2, in [0, 1].
    """

    distance: float
    s: float
    t: float


@njit(cache=True, inline="always")
def _clamp01(x):
    return 0.0 if x < 0.0 else (1.0 if x > 1.0 else x)


@njit(cache=True, inline="always")
def _safe_inverse(x):
    return 1.0 / x if x > TINY_LENGTH_SQUARED else 0.0


@njit(cache=True, inline="always")
def _closest_2d(rx, ry, d1x, d1y, d2x, d2y):
    """Closest parameters (s, t) and squared distance [m²]; r = p1 − p2."""
    a = d1x * d1x + d1y * d1y
    e = d2x * d2x + d2y * d2y
    b = d1x * d2x + d1y * d2y
    c = d1x * rx + d1y * ry
    f = d2x * rx + d2y * ry
    cross = d1x * d2y - d1y * d2x
    s = 0.0
    if cross * cross > PARALLEL_TOLERANCE * a * e:
        s = _clamp01((ry * d2x - rx * d2y) / cross)
    t = _clamp01((b * s + f) * _safe_inverse(e))
    s = _clamp01((b * t - c) * _safe_inverse(a))
    vx = rx + s * d1x - t * d2x
    vy = ry + s * d1y - t * d2y
    return s, t, vx * vx + vy * vy


@njit(cache=True, inline="always")
def _closest_3d(rx, ry, rz, d1x, d1y, d1z, d2x, d2y, d2z):
    """Closest parameters (s, t) and squared distance [m²]; r = p1 − p2."""
    a = d1x * d1x + d1y * d1y + d1z * d1z
    e = d2x * d2x + d2y * d2y + d2z * d2z
    b = d1x * d2x + d1y * d2y + d1z * d2z
    c = d1x * rx + d1y * ry + d1z * rz
    f = d2x * rx + d2y * ry + d2z * rz
    a_inv = _safe_inverse(a)
    e_inv = _safe_inverse(e)
    # n = d1 × d2, m = d2 × r: a e − b² = n·n, b f − c e = n·m
    nx = d1y * d2z - d1z * d2y
    ny = d1z * d2x - d1x * d2z
    nz = d1x * d2y - d1y * d2x
    mx = d2y * rz - d2z * ry
    my = d2z * rx - d2x * rz
    mz = d2x * ry - d2y * rx
    denom = nx * nx + ny * ny + nz * nz
    s = 0.0
    if denom > PARALLEL_TOLERANCE * a * e:
        s = _clamp01((nx * mx + ny * my + nz * mz) / denom)
    t = _clamp01((b * s + f) * e_inv)
    s = _clamp01((b * t - c) * a_inv)
    vx = rx + s * d1x - t * d2x
    vy = ry + s * d1y - t * d2y
    vz = rz + s * d1z - t * d2z
    return s, t, vx * vx + vy * vy + vz * vz


@njit(cache=True)
def segment_closest_2d(p1, q1, p2, q2):
    """Closest points of two planar segments p1→q1 and p2→q2.

    Args:
        p1: Start of segment 1 [m], shape (2,).
        q1: End of segment 1 [m], shape (2,).
        p2: Start of segment 2 [m], shape (2,).
        q2: End of segment 2 [m], shape (2,).

    Returns:
        The distance [m] and the parameters s, t ∈ [0, 1] of the closest points
        ``p1 + s (q1 − p1)`` and ``p2 + t (q2 − p2)``.
    """
    s, t, q = _closest_2d(
        p1[0] - p2[0], p1[1] - p2[1], q1[0] - p1[0], q1[1] - p1[1], q2[0] - p2[0], q2[1] - p2[1]
    )
    return SegmentClosest(math.sqrt(q), s, t)


@njit(cache=True)
def segment_closest_3d(p1, q1, p2, q2):
    """Closest points of two segments in space p1→q1 and p2→q2.

    Args:
        p1: Start of segment 1 [m], shape (3,).
        q1: End of segment 1 [m], shape (3,).
        p2: Start of segment 2 [m], shape (3,).
        q2: End of segment 2 [m], shape (3,).

    Returns:
        The distance [m] and the parameters s, t ∈ [0, 1] of the closest points
        ``p1 + s (q1 − p1)`` and ``p2 + t (q2 − p2)``.
    """
    s, t, q = _closest_3d(
        p1[0] - p2[0],
        p1[1] - p2[1],
        p1[2] - p2[2],
        q1[0] - p1[0],
        q1[1] - p1[1],
        q1[2] - p1[2],
        q2[0] - p2[0],
        q2[1] - p2[1],
        q2[2] - p2[2],
    )
    return SegmentClosest(math.sqrt(q), s, t)


@njit(cache=True)
def segment_distance_2d(p1, q1, p2, q2):
    """Distance between two planar segments [m]; points of shape (2,) [m]."""
    return segment_closest_2d(p1, q1, p2, q2).distance


@njit(cache=True)
def segment_distance_3d(p1, q1, p2, q2):
    """Distance between two segments in space [m]; points of shape (3,) [m]."""
    return segment_closest_3d(p1, q1, p2, q2).distance


@njit(cache=True)
def capsule_distance_2d(p1, q1, radius1, p2, q2, radius2):
    """Signed distance between two planar capsules [m].

    A capsule is the set of points within ``radius`` of the segment p→q.

    Args:
        p1: Start of the axis of capsule 1 [m], shape (2,).
        q1: End of the axis of capsule 1 [m], shape (2,).
        radius1: Radius of capsule 1 [m].
        p2: Start of the axis of capsule 2 [m], shape (2,).
        q2: End of the axis of capsule 2 [m], shape (2,).
        radius2: Radius of capsule 2 [m].

    Returns:
        Segment distance minus both radii [m]; negative values are the penetration depth.
    """
    return segment_distance_2d(p1, q1, p2, q2) - radius1 - radius2


@njit(cache=True)
def capsule_distance_3d(p1, q1, radius1, p2, q2, radius2):
    """Signed distance between two capsules in space [m]; as :func:`capsule_distance_2d`.

    Args:
        p1: Start of the axis of capsule 1 [m], shape (3,).
        q1: End of the axis of capsule 1 [m], shape (3,).
        radius1: Radius of capsule 1 [m].
        p2: Start of the axis of capsule 2 [m], shape (3,).
        q2: End of the axis of capsule 2 [m], shape (3,).
        radius2: Radius of capsule 2 [m].

    Returns:
        Segment distance minus both radii [m]; negative values are the penetration depth.
    """
    return segment_distance_3d(p1, q1, p2, q2) - radius1 - radius2


@njit(cache=True)
def point_segment_distance(point, p, q):
    """Distance from a point to the segment p→q [m], in any dimension.

    Args:
        point: The point [m], shape (dim,).
        p: Start of the segment [m], shape (dim,).
        q: End of the segment [m], shape (dim,).

    Returns:
        The Euclidean distance [m]; a zero-length segment is the point p.
    """
    dd = 0.0
    wd = 0.0
    for k in range(point.shape[0]):
        d = q[k] - p[k]
        dd += d * d
        wd += (point[k] - p[k]) * d
    t = _clamp01(wd * _safe_inverse(dd))
    total = 0.0
    for k in range(point.shape[0]):
        v = point[k] - p[k] - t * (q[k] - p[k])
        total += v * v
    return math.sqrt(total)
