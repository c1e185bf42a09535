r"""Distance between two SETS of capsules over a grid of sample pairs (arms from URDF).

A URDF arm carries C free capsules per configuration, not a chain: capsule c of sample k is
the segment ``ends[k, c, 0] → ends[k, c, 1]`` with radius ``radii[c]``. For every pair of
samples (k1, k2) the kernels return

.. math::

    d(k_1, k_2) = \min_{(c_1, c_2) \in P} \big(\operatorname{dist}(S^1_{c_1}(k_1),
    S^2_{c_2}(k_2)) - r^1_{c_1} - r^2_{c_2}\big)

over the tested capsule pairs P (all C1 × C2 by default), and the index ``c1 * C2 + c2``
of the closest pair: the smallest index among the pairs that reach the minimum.

Every pair distance is the robust scalar scheme of
:func:`coordspace.geometry.segments._closest_3d`, inlined into the loops.

Exact pruning (grid only): robot 2's columns are cut into blocks of :data:`BLOCK`
consecutive samples, and each capsule of a block gets one capsule that holds it at all
those samples (see :func:`_block_capsules`). Its distance to a robot-1 capsule is a lower
bound of the pair's distance over the whole block. Per (row, block) the pairs are taken by
increasing bound; once a bound (less a rounding margin) exceeds the block's largest current minimum,
no remaining pair can lower any entry and the block is done. The margin (:data:`MARGIN`
times the coordinate scale) is far above the rounding of the bound and of the segment
kernel, every pair's value comes from the same inlined code whatever the order, and ties
go to the smaller index, so the result is bit for bit the brute force's (``prune=False``),
ties included.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, prange

from coordspace.exceptions import ModelError
from coordspace.geometry.grid import GridDistance
from coordspace.geometry.segments import _closest_3d

_FASTMATH = {"contract", "arcp"}
"""Fused multiply–add and division by reciprocal: a few ulp, NaN and ∞ comparisons exact."""

__all__ = ["BLOCK", "MARGIN", "capsule_set_distance_grid", "capsule_set_distance_pairs"]


BLOCK = 64
"""Robot-2 samples per pruning block (consecutive path samples, so spatially coherent)."""

MARGIN = 1e-12
"""Relative safety margin of the pruning bound, times the largest |coordinate| + radius."""

#: Below this many samples the serial pointwise kernel is used: starting threads costs more.
PARALLEL_THRESHOLD = 20_000


def _validated_set(ends: object, radii: object, robot: int) -> tuple[np.ndarray, np.ndarray]:
    """Capsule end points (N, C, 2, 3) and radii (C,) as contiguous float64, checked."""
    ends = np.ascontiguousarray(ends, dtype=np.float64)
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if ends.ndim != 4 or ends.shape[1] < 1 or ends.shape[2:] != (2, 3):
        raise ModelError(f"ends{robot}", ends.shape,
                         "must have shape (N, C, 2, 3): N samples of C ≥ 1 capsule end pairs")
    n_capsules = ends.shape[1]
    if radii.shape != (n_capsules,):
        raise ModelError(f"radii{robot}", radii.shape,
                         f"must have shape ({n_capsules},) for {n_capsules} capsules")
    if not np.all(np.isfinite(ends)):
        raise ModelError(f"ends{robot}", ends, "must be finite [m]")
    if not np.all(np.isfinite(radii) & (radii >= 0.0)):
        raise ModelError(f"radii{robot}", radii, "must be finite and ≥ 0 [m]")
    return ends, radii


def _validated_pairs(pairs: object, c1: int, c2: int) -> np.ndarray:
    """The tested pairs as (P, 2) int64, sorted by index c1 * C2 + c2, duplicates dropped."""
    if c1 * c2 > np.iinfo(np.int32).max:
        raise ModelError("capsule pairs", c1 * c2, "must fit an int32 index")
    if pairs is None:
        grid = np.indices((c1, c2)).reshape(2, -1).T
        return np.ascontiguousarray(grid, dtype=np.int64)
    raw = np.asarray(pairs)
    if raw.ndim != 2 or raw.shape[1] != 2 or raw.shape[0] < 1:
        raise ModelError("pairs", raw.shape, "must have shape (P, 2) with P ≥ 1")
    if not np.issubdtype(raw.dtype, np.integer):
        raise ModelError("pairs", raw.dtype, "must hold integer capsule indices")
    bad = (raw[:, 0] < 0) | (raw[:, 0] >= c1) | (raw[:, 1] < 0) | (raw[:, 1] >= c2)
    if np.any(bad):
        raise ModelError("pairs", raw[bad][0].tolist(),
                         f"must index capsules 0 ≤ c1 < {c1}, 0 ≤ c2 < {c2}")
    codes = np.unique(raw[:, 0].astype(np.int64) * c2 + raw[:, 1])
    return np.ascontiguousarray(np.stack([codes // c2, codes % c2], axis=1), dtype=np.int64)


def _margin(ends1: np.ndarray, radii1: np.ndarray, ends2: np.ndarray, radii2: np.ndarray):
    scale = max(float(np.abs(ends1).max(initial=0.0)), float(np.abs(ends2).max(initial=0.0)))
    scale += float(radii1.max(initial=0.0)) + float(radii2.max(initial=0.0))
    return MARGIN * scale


def capsule_set_distance_grid(
    ends1: np.ndarray,
    radii1: np.ndarray,
    ends2: np.ndarray,
    radii2: np.ndarray,
    pairs: np.ndarray | None = None,
    *,
    prune: bool = True,
) -> GridDistance:
    """Signed distance between two capsule sets over all pairs of samples.

    Args:
        ends1: Capsule end points of robot 1 [m], shape (N1, C1, 2, 3).
        radii1: Capsule radii of robot 1 [m], shape (C1,).
        ends2: Capsule end points of robot 2 [m], shape (N2, C2, 2, 3).
        radii2: Capsule radii of robot 2 [m], shape (C2,).
        pairs: Capsule pairs to test, int array of shape (P, 2) of (c1, c2); all C1 × C2
            pairs when None.
        prune: Skip pairs that a bounding-capsule bound proves cannot be closest (same
            result as without, bit for bit; False is the brute force).

    Returns:
        The distances [m], shape (N1, N2) (negative: penetration depth), and the index
        ``c1 * C2 + c2`` of the closest pair, int32 of shape (N1, N2).

    Raises:
        ModelError: On wrong shapes, non-finite points, negative radii or bad pairs.
    """
    return _grid(ends1, radii1, ends2, radii2, pairs, prune)[0]


def _grid(ends1, radii1, ends2, radii2, pairs, prune):
    """The grid and the number of pair evaluations per row, int64 of shape (N1,)."""
    ends1, radii1 = _validated_set(ends1, radii1, 1)
    ends2, radii2 = _validated_set(ends2, radii2, 2)
    pair_list = _validated_pairs(pairs, ends1.shape[1], ends2.shape[1])
    distance = np.empty((ends1.shape[0], ends2.shape[0]))
    code = np.empty((ends1.shape[0], ends2.shape[0]), dtype=np.int32)
    work = np.zeros(ends1.shape[0], dtype=np.int64)
    if distance.size:
        margin = _margin(ends1, radii1, ends2, radii2) if prune else np.inf
        block = BLOCK if prune else max(ends2.shape[0], 1)
        _set_grid(ends1, radii1, ends2, radii2, pair_list, block, margin, distance, code, work)
    return GridDistance(distance, code), work


def capsule_set_distance_pairs(
    ends1: np.ndarray,
    radii1: np.ndarray,
    ends2: np.ndarray,
    radii2: np.ndarray,
    pairs: np.ndarray | None = None,
) -> GridDistance:
    """Signed distance between two capsule sets at N matched samples (k with k).

    Args:
        ends1: Capsule end points of robot 1 [m], shape (N, C1, 2, 3).
        radii1: Capsule radii of robot 1 [m], shape (C1,).
        ends2: Capsule end points of robot 2 [m], shape (N, C2, 2, 3).
        radii2: Capsule radii of robot 2 [m], shape (C2,).
        pairs: Capsule pairs to test, (P, 2) ints; all C1 × C2 pairs when None.

    Returns:
        Distances [m], shape (N,), and the closest pairs ``c1 * C2 + c2``, int32 (N,).

    Raises:
        ModelError: On wrong shapes, unequal sample counts, non-finite points, negative
            radii or bad pairs.
    """
    ends1, radii1 = _validated_set(ends1, radii1, 1)
    ends2, radii2 = _validated_set(ends2, radii2, 2)
    if ends1.shape[0] != ends2.shape[0]:
        raise ModelError("ends1, ends2", (ends1.shape[0], ends2.shape[0]),
                         "must hold the same number of samples")
    pair_list = _validated_pairs(pairs, ends1.shape[1], ends2.shape[1])
    distance = np.empty(ends1.shape[0])
    code = np.empty(ends1.shape[0], dtype=np.int32)
    if distance.size:
        kernel = _set_pairs if len(distance) >= PARALLEL_THRESHOLD else _set_pairs_serial
        kernel(ends1, radii1, ends2, radii2, pair_list, distance, code)
    return GridDistance(distance, code)


# ------------------------------------------------------------------------------ kernels
@njit(cache=True)
def _columns(ends):  # pragma: no cover - numba
    """Robot 2 in structure-of-arrays form: starts and directions, shape (3, C, N)."""
    n, n_capsules = ends.shape[0], ends.shape[1]
    start = np.empty((3, n_capsules, n))
    direction = np.empty((3, n_capsules, n))
    for c in range(n_capsules):
        for k in range(n):
            for x in range(3):
                start[x, c, k] = ends[k, c, 0, x]
                direction[x, c, k] = ends[k, c, 1, x] - ends[k, c, 0, x]
    return start, direction


@njit(cache=True)
def _block_capsules(ends, radii, block):  # pragma: no cover - numba
    """Per capsule and block of samples: one capsule A→B holding the capsule at them all.

    A and B are the centres of the bounding boxes of the block's start and end points; a
    point a + t (b − a) of sample k is within (1 − t)|a − A| + t |b − B| of A + t (B − A),
    so the radius max_k max(|a_k − A|, |b_k − B|) + r covers every sample's capsule.
    """
    n, n_capsules = ends.shape[0], ends.shape[1]
    n_blocks = (n + block - 1) // block
    start = np.empty((n_capsules, n_blocks, 3))
    direction = np.empty((n_capsules, n_blocks, 3))
    reach = np.empty((n_capsules, n_blocks))
    centre = np.empty((2, 3))
    for c in range(n_capsules):
        for b in range(n_blocks):
            k0, k1 = b * block, min(b * block + block, n)
            for e in range(2):
                for x in range(3):
                    low, high = np.inf, -np.inf
                    for k in range(k0, k1):
                        low = min(low, ends[k, c, e, x])
                        high = max(high, ends[k, c, e, x])
                    centre[e, x] = 0.5 * (low + high)
            largest = 0.0
            for k in range(k0, k1):
                for e in range(2):
                    q = 0.0
                    for x in range(3):
                        v = ends[k, c, e, x] - centre[e, x]
                        q += v * v
                    largest = max(largest, q)
            for x in range(3):
                start[c, b, x] = centre[0, x]
                direction[c, b, x] = centre[1, x] - centre[0, x]
            reach[c, b] = math.sqrt(largest) + radii[c]
    return start, direction, reach


@njit(cache=True, inline="always", fastmath=_FASTMATH)
def _update(best, best_code, k0, k1, p, d, start, direction, c2, radius, code, first):
    """Fold capsule pair ``code`` into best[k0:k1]; count-free, branch-free inner loop."""
    p2x, p2y, p2z = start[0, c2], start[1, c2], start[2, c2]
    d2x, d2y, d2z = direction[0, c2], direction[1, c2], direction[2, c2]
    for k in range(k0, k1):
        _, _, q = _closest_3d(p[0] - p2x[k], p[1] - p2y[k], p[2] - p2z[k],
                              d[0], d[1], d[2], d2x[k], d2y[k], d2z[k])
        value = math.sqrt(q) - radius
        old = best[k]
        old_code = best_code[k]
        closer = first | (value < old) | ((value == old) & (code < old_code))
        best[k] = value if closer else old
        best_code[k] = code if closer else old_code


@njit(parallel=True, cache=True, fastmath=_FASTMATH)
def _set_grid(ends1, radii1, ends2, radii2, pairs, block, margin, distance, code_out,
              work):  # pragma: no cover - numba
    n2, n_capsules2 = ends2.shape[0], ends2.shape[1]
    n_pairs = pairs.shape[0]
    n_blocks = (n2 + block - 1) // block
    start, direction = _columns(ends2)
    start2, direction2, reach2 = _block_capsules(ends2, radii2, block)
    for row in prange(ends1.shape[0]):
        best = distance[row]
        best_code = code_out[row]
        n_caps1 = ends1.shape[1]
        p1 = np.empty((n_caps1, 3))
        d1 = np.empty((n_caps1, 3))
        for c in range(n_caps1):
            for x in range(3):
                p1[c, x] = ends1[row, c, 0, x]
                d1[c, x] = ends1[row, c, 1, x] - ends1[row, c, 0, x]
        bound = np.empty(n_pairs)
        count = 0
        for blk in range(n_blocks):
            k0, k1 = blk * block, min(blk * block + block, n2)
            for m in range(n_pairs):
                c1, c2 = pairs[m, 0], pairs[m, 1]
                a, e = p1[c1], start2[c2, blk]
                _, _, q = _closest_3d(a[0] - e[0], a[1] - e[1], a[2] - e[2],
                                      d1[c1, 0], d1[c1, 1], d1[c1, 2], direction2[c2, blk, 0],
                                      direction2[c2, blk, 1], direction2[c2, blk, 2])
                bound[m] = math.sqrt(q) - radii1[c1] - reach2[c2, blk] - margin
            # pairs by increasing bound, picked one at a time (usually one or two are needed):
            # the likeliest closest first, and once the smallest bound left is above the
            # block's largest minimum, so are all the rest. One call site, so that a pair's
            # value is the same code's, bit for bit, in any order.
            ceiling = np.inf
            for n in range(n_pairs):
                m = 0
                for other in range(1, n_pairs):
                    if bound[other] < bound[m]:
                        m = other
                if bound[m] > ceiling:
                    break
                bound[m] = np.inf
                c1, c2 = pairs[m, 0], pairs[m, 1]
                _update(best, best_code, k0, k1, p1[c1], d1[c1], start, direction, c2,
                        radii1[c1] + radii2[c2], np.int32(c1 * n_capsules2 + c2), n == 0)
                count += k1 - k0
                ceiling = best[k0]
                for k in range(k0, k1):
                    ceiling = max(ceiling, best[k])
        work[row] = count


@njit(cache=True, inline="always", fastmath=_FASTMATH)
def _sample(ends1, radii1, ends2, radii2, pairs, distance, code_out, k):  # pragma: no cover
    n_capsules2 = ends2.shape[1]
    best = np.inf
    best_code = 0
    for m in range(pairs.shape[0]):
        c1, c2 = pairs[m, 0], pairs[m, 1]
        a1, a2 = ends1[k, c1, 0], ends2[k, c2, 0]
        _, _, q = _closest_3d(
            a1[0] - a2[0], a1[1] - a2[1], a1[2] - a2[2],
            ends1[k, c1, 1, 0] - a1[0], ends1[k, c1, 1, 1] - a1[1], ends1[k, c1, 1, 2] - a1[2],
            ends2[k, c2, 1, 0] - a2[0], ends2[k, c2, 1, 1] - a2[1], ends2[k, c2, 1, 2] - a2[2],
        )
        value = math.sqrt(q) - radii1[c1] - radii2[c2]
        if value < best:
            best = value
            best_code = c1 * n_capsules2 + c2
    distance[k] = best
    code_out[k] = best_code


@njit(parallel=True, cache=True, fastmath=_FASTMATH)
def _set_pairs(ends1, radii1, ends2, radii2, pairs, distance, code_out):  # pragma: no cover
    for k in prange(ends1.shape[0]):
        _sample(ends1, radii1, ends2, radii2, pairs, distance, code_out, k)


@njit(cache=True, fastmath=_FASTMATH)
def _set_pairs_serial(ends1, radii1, ends2, radii2, pairs, distance, code_out):  # pragma: no cover
    for k in range(ends1.shape[0]):
        _sample(ends1, radii1, ends2, radii2, pairs, distance, code_out, k)
