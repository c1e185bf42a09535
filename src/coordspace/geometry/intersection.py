r"""Segment-intersection indices of Lee & Bien (eq. 8–10), vectorised over arrays of segments.

Segments P1→Q1 and P2→Q2 meet where :math:`P_1 + u\,D_1 = P_2 + v\,D_2`, with
:math:`D_1 = Q_1 - P_1`, :math:`D_2 = Q_2 - P_2`, :math:`W = P_2 - P_1`. Taking the planar
cross product :math:`a \times b = a_x b_y - a_y b_x` of :math:`u D_1 - v D_2 = W` with
:math:`D_2` and with :math:`D_1` (Cramer's rule) gives

.. math::

    \mathrm{DET} = D_1 \times D_2, \qquad
    u = \frac{W \times D_2}{\mathrm{DET}}, \qquad
    v = \frac{W \times D_1}{\mathrm{DET}},

and the segments intersect when :math:`0 \le u \le 1` and :math:`0 \le v \le 1` (eq. 9–10).

The paper's transcription of eq. (8) is garbled: as printed, the numerators of u and v
equal −DET and +DET, so u ≡ −1 and v ≡ 1. Its DET (8-c) is :math:`D_2 \times D_1`, the
negative of the one here; u and v do not depend on that sign.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from coordspace.exceptions import ModelError

__all__ = [
    "IntersectionIndices",
    "intersection_indices",
    "intersection_numerators",
    "segments_intersect",
]


class IntersectionIndices(NamedTuple):
    r"""Intersection indices of pairs of segments; arrays of the broadcast shape (...).

    Attributes:
        u: Normalised distance from P1 along P1→Q1 to the crossing of the two lines; NaN
            where DET = 0.
        v: Normalised distance from P2 along P2→Q2 to the crossing; NaN where DET = 0.
        det: :math:`(Q_1 - P_1) \times (Q_2 - P_2)` [m²]; 0 for parallel segments.
    """

    u: np.ndarray
    v: np.ndarray
    det: np.ndarray


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def _as_segments(*points: np.ndarray) -> list[np.ndarray]:
    arrays = np.broadcast_arrays(*(np.asarray(p, dtype=float) for p in points))
    if arrays[0].ndim < 1 or arrays[0].shape[-1] != 2:
        raise ModelError("points", arrays[0].shape, "must have shape (..., 2)")
    return arrays


def intersection_numerators(
    p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Cramer's numerators W × D2, W × D1 and the determinant DET = D1 × D2 [m²].

    u = (W × D2) / DET and v = (W × D1) / DET; arrays of shape (..., 2) broadcast, no
    checks (the callers' hot loops), no division.
    """
    d1, d2, w = q1 - p1, q2 - p2, p2 - p1
    return _cross(w, d2), _cross(w, d1), _cross(d1, d2)


def intersection_indices(
    p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray
) -> IntersectionIndices:
    """Intersection indices u, v and DET of segments P1→Q1 and P2→Q2.

    Args:
        p1: Start points of the first segments [m], shape (..., 2).
        q1: End points of the first segments [m], shape (..., 2).
        p2: Start points of the second segments [m], shape (..., 2).
        q2: End points of the second segments [m], shape (..., 2).

    Returns:
        u, v (NaN for parallel segments) and DET, of the broadcast shape without the last
        axis.

    Raises:
        ModelError: When the points are not of shape (..., 2) (a ValueError).
    """
    num_u, num_v, det = intersection_numerators(*_as_segments(p1, q1, p2, q2))
    parallel = det == 0.0
    safe = np.where(parallel, 1.0, det)
    u = np.where(parallel, np.nan, num_u / safe)
    v = np.where(parallel, np.nan, num_v / safe)
    return IntersectionIndices(u, v, det)


def segments_intersect(
    p1: np.ndarray, q1: np.ndarray, p2: np.ndarray, q2: np.ndarray
) -> np.ndarray:
    """Whether segments P1→Q1 and P2→Q2 share a point, by the indices of eq. (9)–(10).

    The tests 0 ≤ u ≤ 1, 0 ≤ v ≤ 1 are made on the numerators against DET, without
    division, so they are exact whenever the coordinate differences and cross products are
    (e.g. for small integer or dyadic coordinates). Where DET = 0 the segments are
    parallel: they intersect when they are collinear and their extents along the common
    line overlap (touching end to end counts); a zero-length segment is a point, which
    intersects when it lies on the other.

    Args:
        p1: Start points of the first segments [m], shape (..., 2).
        q1: End points of the first segments [m], shape (..., 2).
        p2: Start points of the second segments [m], shape (..., 2).
        q2: End points of the second segments [m], shape (..., 2).

    Returns:
        Boolean array of the broadcast shape without the last axis.

    Raises:
        ModelError: When the points are not of shape (..., 2) (a ValueError).
    """
    p1, q1, p2, q2 = _as_segments(p1, q1, p2, q2)
    d1, d2, w = q1 - p1, q2 - p2, p2 - p1
    det = _cross(d1, d2)
    nu, nv = _cross(w, d2), _cross(w, d1)
    sign = np.sign(det)
    # 0 ≤ n/det ≤ 1  ⇔  0 ≤ n·sign(det) ≤ |det|
    crossing = (
        (det != 0.0)
        & (nu * sign >= 0.0)
        & (nu * sign <= np.abs(det))
        & (nv * sign >= 0.0)
        & (nv * sign <= np.abs(det))
    )
    # parallel: project both on the longer direction (a point where both have length 0)
    longer = np.where((_dot(d1, d1) >= _dot(d2, d2))[..., None], d1, d2)
    collinear = (det == 0.0) & (_cross(w, longer) == 0.0)
    lo1 = np.minimum(0.0, _dot(d1, longer))
    hi1 = np.maximum(0.0, _dot(d1, longer))
    a2, b2 = _dot(w, longer), _dot(q2 - p1, longer)
    overlap = (np.maximum(lo1, np.minimum(a2, b2)) <= np.minimum(hi1, np.maximum(a2, b2))) & (
        np.any(longer != 0.0, axis=-1) | np.all(w == 0.0, axis=-1)
    )
    return crossing | (collinear & overlap)
