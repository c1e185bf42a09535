r"""The backward and forward passes of the reachability method (TOPP-RA), as numba kernels.

See :mod:`~coordspace.timing.reachability` for the method. :func:`solve_passes` runs the
backward pass (the controllable sets K_i from the end, each stage's half-planes collected by
:func:`own_planes`, :func:`add_rows` and :func:`add_plane`, its LP solved by
:func:`~coordspace.timing.reachability_planes.project_fast`) and the forward pass (from the start,
the largest admissible u = σ̈ that stays controllable) and returns a :class:`Passes`, one of
the status codes below and the stage where it arose.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from coordspace.timing.reachability_planes import (
    FEASIBILITY_TOLERANCE,
    NEXT_LOWER,
    NEXT_UPPER,
    X_MAX,
    X_NONNEGATIVE,
    project,
    project_fast,
)

__all__ = [
    "EMPTY",
    "END_HIGH",
    "NONE",
    "OK",
    "START_HIGH",
    "START_LOW",
    "UNBOUNDED",
    "HalfPlanes",
    "KnotRows",
    "Passes",
    "RowCoefficients",
    "StageRows",
    "add_plane",
    "add_rows",
    "half_planes",
    "own_planes",
    "record_binding",
    "solve_passes",
]

# largest relative mismatch of x_{i+1} and x_i + 2 Δ_i u_i kept to respect the rows
_CONSISTENCY = 1e-12
#: :attr:`Passes.tags` entry: no half-plane.
NONE = -100
#: Status codes of :func:`solve_passes`: solved; a controllable set is empty; x_start above
#: or below the first one; σ̈ unbounded above on a stage; x_end above x_max at σ = 1.
OK, EMPTY, START_HIGH, START_LOW, UNBOUNDED, END_HIGH = range(6)


class RowCoefficients(NamedTuple):
    """The rows' A u + B x + C at every knot, shape (N, K) each (u = σ̈, x = σ̇², [1/s²])."""

    #: A: coefficient of u.
    accel: np.ndarray
    #: B: coefficient of x.
    speed: np.ndarray
    #: C: the constant term (the rows' units: N·m, rad/s², ...).
    offset: np.ndarray


class KnotRows(NamedTuple):
    """What the kernels read of :class:`LinearConstraints`, N knots and K rows."""

    #: A, B, C at the knots (from the right: the start of a stage sees these).
    right: RowCoefficients
    #: A, B, C at the knots from the left (the end of a stage, interpolation scheme).
    left: RowCoefficients
    #: ℓ, shape (N, K) (−inf where none).
    lower: np.ndarray
    #: h, shape (N, K) (+inf where none).
    upper: np.ndarray
    #: Upper bound of x [1/s²], shape (N,) (inf where none).
    x_max: np.ndarray
    #: Per row, shape (K,): |coefficient of u| below this bounds x alone (from |A|).
    accel_zero: np.ndarray
    #: Per row, shape (K,): the same from |B|; for the end knot's rows, where u's coefficient
    #: is A + 2Δ B, the threshold is accel_zero + 2Δ speed_zero.
    speed_zero: np.ndarray


class HalfPlanes(NamedTuple):
    """The half-planes α u + β x ≤ γ of one stage (M slots each), and the projection's scratch."""

    #: α: coefficient of u, shape (M,).
    alpha: np.ndarray
    #: β: coefficient of x, shape (M,).
    beta: np.ndarray
    #: γ: right-hand side, shape (M,).
    gamma: np.ndarray
    #: Magnitude of the terms of γ (|bound| + |C|), for the feasibility tolerance, shape (M,).
    magnitude: np.ndarray
    #: |α| at or below this: the half-plane bounds x alone, shape (M,).
    zero: np.ndarray
    #: What each half-plane is (4 k + 2 next + upper for row k, or a ``X_…`` / ``NEXT_…``
    #: tag), int64, shape (M,).
    tag: np.ndarray
    #: Scratch: indices of the half-planes that bound u from below, int64, shape (M,).
    lows: np.ndarray
    #: Scratch: indices of those that bound u from above, int64, shape (M,).
    highs: np.ndarray
    #: The half-planes that make the lower end of x ([0:2]) and the upper end ([2:4]), or that
    #: conflict when the set is empty; −1: none. int64, shape (4,).
    binding: np.ndarray
    #: Scratch of :func:`project_fast`: γ / α (u on the half-plane's line at x = 0), −β / α
    #: (its slope du/dx) and line values or certificate margins, shape (M,) each; subsets of
    #: ``lows`` and ``highs``, int64, shape (M,) each.
    intercept: np.ndarray
    slope: np.ndarray
    value: np.ndarray
    sub_lows: np.ndarray
    sub_highs: np.ndarray
    #: :func:`project_fast`'s pairs (low, high) of the last stage's vertices of the pairs'
    #: upper end, lower end and upper end of the own half-planes (the next stage's first
    #: guesses); −1: none. int64, shape (6,).
    hint: np.ndarray


class StageRows(NamedTuple):
    """The rows' half-planes α u + β x ≤ γ that bound u on each of the N − 1 stages.

    The backward pass keeps them for the forward pass; at most M per stage.
    """

    #: α: coefficient of u (never ≈ 0), shape (N − 1, M) (the first ``count[i]`` are used).
    alpha: np.ndarray
    #: β: coefficient of x, shape (N − 1, M).
    beta: np.ndarray
    #: γ: right-hand side, shape (N − 1, M).
    gamma: np.ndarray
    #: Half-planes kept at each stage, int64, shape (N − 1,).
    count: np.ndarray


class Passes(NamedTuple):
    """What :func:`solve_passes` computes on N knots (NaN where it did not get to)."""

    #: The controllable sets K_i = [lo_i, hi_i] [1/s²], shape (N, 2).
    controllable: np.ndarray
    #: x = σ̇² [1/s²] at the knots, shape (N,).
    x: np.ndarray
    #: u = σ̈ [1/s²] on each stage, shape (N − 1,).
    u: np.ndarray
    #: The largest x for which some u meets knot i's own rows and x ≤ x_max [1/s²], shape
    #: (N,) (inf where unbounded).
    max_velocity: np.ndarray
    #: Tags (:attr:`HalfPlanes.tag`) of the half-planes that bound or empty the failing set,
    #: as in :attr:`HalfPlanes.binding`; ``NONE``: none. int64, shape (4,).
    tags: np.ndarray


@njit(cache=True, inline="always", error_model="numpy")
def half_planes(size):
    """Empty :class:`HalfPlanes` of ``size`` slots."""
    return HalfPlanes(np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                      np.empty(size), np.empty(size, dtype=np.int64),
                      np.empty(size, dtype=np.int64), np.empty(size, dtype=np.int64),
                      np.empty(4, dtype=np.int64), np.empty(size), np.empty(size),
                      np.empty(size), np.empty(size, dtype=np.int64),
                      np.empty(size, dtype=np.int64), np.full(6, -1, dtype=np.int64))


@njit(cache=True, inline="always", error_model="numpy")
def add_rows(planes, n, i, coefficients, rows, du, at_next):
    """Append the half-planes of knot i's rows, u entering with coefficient A + du B.

    A, B, C come from ``coefficients`` (``rows.right`` or ``rows.left``); ``at_next`` (0 or
    1: the stage's end knot) is recorded in the tags.
    """
    accel, speed, offset = coefficients.accel, coefficients.speed, coefficients.offset
    for k in range(accel.shape[1]):
        accel_k = accel[i, k] + du * speed[i, k]
        zero_k = rows.accel_zero[k] + du * rows.speed_zero[k]
        speed_k = speed[i, k]
        offset_k = offset[i, k]
        for side in range(2):
            bound = rows.upper[i, k] if side == 1 else rows.lower[i, k]
            if np.isfinite(bound):
                sign = 1.0 if side == 1 else -1.0
                planes.alpha[n] = sign * accel_k
                planes.beta[n] = sign * speed_k
                planes.gamma[n] = sign * (bound - offset_k)
                planes.magnitude[n] = abs(bound) + abs(offset_k)
                planes.zero[n] = zero_k
                planes.tag[n] = 4 * k + 2 * at_next + side
                n += 1
    return n


@njit(cache=True, inline="always", error_model="numpy")
def add_plane(planes, n, alpha, beta, gamma, tag):
    """Append the half-plane α u + β x ≤ γ (bounding x alone when α = 0)."""
    planes.alpha[n], planes.beta[n], planes.gamma[n] = alpha, beta, gamma
    planes.magnitude[n], planes.zero[n], planes.tag[n] = abs(gamma), 0.0, tag
    return n + 1


@njit(cache=True, inline="always", error_model="numpy")
def own_planes(planes, i, rows):
    """Fill the half-planes of knot i alone (its rows, 0 ≤ x ≤ x_max); their count."""
    n = add_rows(planes, 0, i, rows.right, rows, 0.0, 0)
    n = add_plane(planes, n, 0.0, -1.0, 0.0, X_NONNEGATIVE)
    if np.isfinite(rows.x_max[i]):
        n = add_plane(planes, n, 0.0, 1.0, rows.x_max[i], X_MAX)
    return n


@njit(cache=True, inline="always", error_model="numpy")
def record_binding(planes, tags):
    """tags[j] = the tag of binding half-plane j, where there is one."""
    for j in range(4):
        if planes.binding[j] >= 0:
            tags[j] = planes.tag[planes.binding[j]]


@njit(cache=True, inline="always", error_model="numpy")
def _keep_stage_rows(planes, n, i, stage_rows):
    """Copy the rows among the first n half-planes that bound u into stage i of ``stage_rows``."""
    kept = 0
    for plane in range(n):
        if planes.tag[plane] >= 0 and abs(planes.alpha[plane]) > planes.zero[plane]:
            stage_rows.alpha[i, kept] = planes.alpha[plane]
            stage_rows.beta[i, kept] = planes.beta[plane]
            stage_rows.gamma[i, kept] = planes.gamma[plane]
            kept += 1
    stage_rows.count[i] = kept


@njit(cache=True, error_model="numpy")
def _end_set(planes, rows, x_end, out):
    """K_{N−1} and the last knot's max_velocity into ``out``: OK or END_HIGH."""
    last = len(rows.x_max) - 1
    x_max = rows.x_max[last]
    n = own_planes(planes, last, rows)
    _, hi, _, _, _, empty = project(planes, n, n)  # (lo, hi, slacks, hi_own, empty)
    if not empty:
        out.max_velocity[last] = hi
    if x_end > x_max * (1.0 + FEASIBILITY_TOLERANCE):
        out.tags[2] = X_MAX
        return END_HIGH
    if x_end < 0.0:  # free end: any σ̇² the last knot's own rows allow
        out.controllable[last, 0] = 0.0
        out.controllable[last, 1] = min(hi, x_max) if not empty else 0.0
    else:
        out.controllable[last, 0] = out.controllable[last, 1] = x_end
    return OK


@njit(cache=True, error_model="numpy")
def _backward_pass(sigma, rows, interpolation, x_end, stage_rows, out):
    """K_i and max_velocity_i for i = N − 1 … 0 into ``out``: (status, stage, slack_lo, slack_hi).

    Status OK, END_HIGH or EMPTY (at that stage, ``out.tags`` naming the conflict); slack_lo
    and slack_hi are the tolerances of K_0's ends, whose half-planes go to ``out.tags``.
    ``stage_rows`` receives each stage's rows that bound u.
    """
    # the scratch is allocated here and the stage's half-planes are added in the loop itself:
    # with the scratch passed in, or an inlined helper that adds them, the pass is 15-25 %
    # slower (LLVM no longer knows that the arrays do not alias)
    planes = half_planes(4 * rows.right.accel.shape[1] + 4)
    if _end_set(planes, rows, x_end, out) != OK:
        return END_HIGH, len(sigma) - 1, 0.0, 0.0
    controllable = out.controllable
    slack_lo = slack_hi = 0.0
    for i in range(len(sigma) - 2, -1, -1):
        # knot i's own half-planes, knot i + 1's rows at x + 2Δ_i u (interpolation scheme),
        # and x + 2Δ_i u in K_{i+1}
        n_own = own_planes(planes, i, rows)
        two_delta = 2.0 * (sigma[i + 1] - sigma[i])
        n = n_own
        if interpolation:
            n = add_rows(planes, n, i + 1, rows.left, rows, two_delta, 1)
        n = add_plane(planes, n, -two_delta, -1.0, -controllable[i + 1, 0], NEXT_LOWER)
        if np.isfinite(controllable[i + 1, 1]):
            n = add_plane(planes, n, two_delta, 1.0, controllable[i + 1, 1], NEXT_UPPER)
        lo, hi, slack_lo, slack_hi, hi_own, empty = project_fast(planes, n, n_own)
        if empty:
            record_binding(planes, out.tags)
            return EMPTY, i, slack_lo, slack_hi
        controllable[i, 0], controllable[i, 1], out.max_velocity[i] = lo, hi, hi_own
        _keep_stage_rows(planes, n, i, stage_rows)
    record_binding(planes, out.tags)
    return OK, 0, slack_lo, slack_hi


@njit(cache=True, error_model="numpy")
def _forward_pass(sigma, stage_rows, x_start, out):
    """x and u into ``out`` from x_0 = x_start, the largest admissible u: (status, stage).

    Status OK or UNBOUNDED (no row bounds u above at that stage). x stays in the
    controllable sets: where x_i + 2Δ_i u_i leaves K_{i+1} by more than round-off, u_i is
    recomputed from the clipped x_{i+1}.
    """
    controllable, x, u = out.controllable, out.x, out.u
    x[0] = x_start
    for i in range(len(sigma) - 1):
        x_i = x[i]
        two_delta = 2.0 * (sigma[i + 1] - sigma[i])
        u_lo, u_hi = -np.inf, (controllable[i + 1, 1] - x_i) / two_delta
        for m in range(stage_rows.count[i]):
            alpha = stage_rows.alpha[i, m]
            bound = (stage_rows.gamma[i, m] - stage_rows.beta[i, m] * x_i) / alpha
            if alpha > 0.0:
                u_hi = min(u_hi, bound)
            else:
                u_lo = max(u_lo, bound)
        if not np.isfinite(u_hi):
            return UNBOUNDED, i
        # on a short stage the round-off of K, over Δ, may push u below the rows' bound
        u_i = max(u_hi, u_lo)
        reach = x_i + two_delta * u_i
        x_next = min(max(reach, controllable[i + 1, 0]), controllable[i + 1, 1])
        if abs(x_next - reach) > _CONSISTENCY * max(abs(x_i), abs(x_next)):
            u_i = (x_next - x_i) / two_delta
        x[i + 1], u[i] = x_next, u_i
    return OK, 0


@njit(cache=True, error_model="numpy")
def solve_passes(sigma, rows, interpolation, x_start, x_end):
    """Backward and forward passes on the knots ``sigma`` (N,): (Passes, status, stage).

    ``rows`` is a :class:`KnotRows`; ``interpolation``: also enforce each stage's end knot's
    rows. x_start, x_end [1/s²] < 0: free (the largest controllable x at the start, any x
    the last knot's rows allow at the end). Status is one of the codes above, stage where it
    arose (0 on success); ``Passes.tags`` names the half-planes involved in a failure.
    """
    n_knots, n_rows = rows.right.accel.shape
    size = 4 * n_rows + 4
    out = Passes(np.full((n_knots, 2), np.nan), np.full(n_knots, np.nan),
                 np.full(n_knots - 1, np.nan), np.full(n_knots, np.nan),
                 np.full(4, NONE, dtype=np.int64))
    stage_rows = StageRows(np.empty((n_knots - 1, size)), np.empty((n_knots - 1, size)),
                           np.empty((n_knots - 1, size)), np.zeros(n_knots - 1, dtype=np.int64))
    status, stage, slack_lo, slack_hi = _backward_pass(sigma, rows, interpolation, x_end,
                                                       stage_rows, out)
    if status != OK:
        return out, status, stage
    start_set, tags = out.controllable[0], out.tags
    if x_start < 0.0:  # free start: the largest controllable σ̇²
        x_start = start_set[1]
    if x_start > start_set[1] + slack_hi:
        tags[0] = tags[1] = NONE
        return out, START_HIGH, 0
    if x_start < start_set[0] - slack_lo:
        tags[2] = tags[3] = NONE
        return out, START_LOW, 0
    status, stage = _forward_pass(sigma, stage_rows, x_start, out)
    return out, status, stage
