r"""The backward and forward passes of the reachability method (TOPP-RA), as numba kernels.

See :mod:`~coordspace.timing.reachability` for the method. :func:`solve_passes` runs the
backward pass (the controllable sets K_i from the end, each stage's LP solved by
:func:`~coordspace.timing.reachability_planes.project`) and the forward pass (from the start,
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
    add_plane,
    add_rows,
    half_planes,
    own_planes,
    project,
    record_binding,
)

__all__ = [
    "EMPTY",
    "END_HIGH",
    "NONE",
    "OK",
    "START_HIGH",
    "START_LOW",
    "UNBOUNDED",
    "Passes",
    "StageRows",
    "solve_passes",
]

# largest relative mismatch of x_{i+1} and x_i + 2 Δ_i u_i kept to respect the rows
_CONSISTENCY = 1e-12
#: :attr:`Passes.tags` entry: no half-plane.
NONE = -100
#: Status codes of :func:`solve_passes`: solved; a controllable set is empty; x_start above
#: or below the first one; σ̈ unbounded above on a stage; x_end above x_max at σ = 1.
OK, EMPTY, START_HIGH, START_LOW, UNBOUNDED, END_HIGH = range(6)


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
        lo, hi, slack_lo, slack_hi, hi_own, empty = project(planes, n, n_own)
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
