r"""One stage's LP of the reachability method in closed form, as numba kernels.

A stage's constraints are half-planes α u + β x ≤ γ in (u, x) = (σ̈, σ̇² [1/s²]), collected
in a :class:`HalfPlanes` from the rows of a :class:`KnotRows` (:func:`own_planes`,
:func:`add_rows`, :func:`add_plane`); :func:`project` projects them onto x by eliminating
u (Fourier–Motzkin). See :mod:`~coordspace.timing.reachability` for the method and
:mod:`~coordspace.timing.reachability_kernels` for the passes that use these.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

__all__ = [
    "FEASIBILITY_TOLERANCE",
    "NEXT_LOWER",
    "NEXT_UPPER",
    "X_MAX",
    "X_NONNEGATIVE",
    "ZERO_INERTIA",
    "HalfPlanes",
    "KnotRows",
    "RowCoefficients",
    "add_plane",
    "add_rows",
    "half_planes",
    "own_planes",
    "project",
    "record_binding",
]

#: Relative slack on every right-hand side when deciding that a set is empty; within it, a
#: set whose ends cross is taken as the single point between them.
FEASIBILITY_TOLERANCE = 1e-10
#: A row whose |A| is below this fraction of the largest |A| of its column bounds x alone
#: (zero-inertia points, e.g. σ = 0 on s2 = s1**2 where ds2/dσ = 0).
ZERO_INERTIA = 1e-12
# |x_coef| below this fraction of its terms' size: the two half-planes are parallel
_PARALLEL = 1e-13
#: Tags of the half-planes that are not constraint rows (rows are 4 k + 2 next + upper):
#: x ≥ 0, x ≤ x_max, x_{i+1} ≥ lo_{i+1}, x_{i+1} ≤ hi_{i+1}.
X_NONNEGATIVE, X_MAX, NEXT_LOWER, NEXT_UPPER = -1, -2, -3, -4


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


@njit(cache=True, inline="always", error_model="numpy")
def _slack(planes, p, q, value):
    """Tolerance of a bound of x made by half-planes p and q (q < 0: by p alone)."""
    alpha, beta, magnitude = planes.alpha, planes.beta, planes.magnitude
    if p < 0:
        return 0.0
    if q < 0:
        return FEASIBILITY_TOLERANCE * magnitude[p] / abs(beta[p])
    alpha_p, alpha_q = alpha[p], alpha[q]
    x_coef = abs(alpha_q * beta[p] - alpha_p * beta[q])
    x_coef_size = alpha_q * abs(beta[p]) - alpha_p * abs(beta[q])
    return FEASIBILITY_TOLERANCE * (alpha_q * magnitude[p] - alpha_p * magnitude[q]
                                    + abs(value) * x_coef_size) / x_coef


@njit(cache=True, inline="always", error_model="numpy")
def project(planes, n, n_own):
    """Projection onto x of {(u, x) : α u + β x ≤ γ} over the first n half-planes.

    Returns (lo, hi, slack_lo, slack_hi, hi_own, empty), hi_own the upper end for the first
    ``n_own`` half-planes alone. ``planes.binding`` receives the half-planes that make lo
    ([0:2]) and hi ([2:4]), or, when empty, that conflict. p bounds u from below, q from
    above.
    """
    alpha, beta, gamma, magnitude = planes.alpha, planes.beta, planes.gamma, planes.magnitude
    zero, lows, highs, binding = planes.zero, planes.lows, planes.highs, planes.binding
    lo, hi, hi_own = -np.inf, np.inf, np.inf
    binding[:] = -1
    n_lows = n_highs = 0
    for plane in range(n):
        alpha_plane = alpha[plane]
        if alpha_plane < -zero[plane]:
            lows[n_lows] = plane
            n_lows += 1
        elif alpha_plane > zero[plane]:
            highs[n_highs] = plane
            n_highs += 1
        else:  # x alone
            beta_plane = beta[plane]
            if beta_plane != 0.0:
                bound = gamma[plane] / beta_plane
                if beta_plane > 0.0:
                    if bound < hi:
                        hi = bound
                        binding[2], binding[3] = plane, -1
                    if plane < n_own:
                        hi_own = min(hi_own, bound)
                elif bound > lo:
                    lo = bound
                    binding[0], binding[1] = plane, -1
            elif gamma[plane] < -FEASIBILITY_TOLERANCE * magnitude[plane]:
                binding[0], binding[1] = plane, -1
                return lo, hi, 0.0, 0.0, hi_own, True
    for j_low in range(n_lows):
        p = lows[j_low]
        alpha_p, beta_p, gamma_p = alpha[p], beta[p], gamma[p]
        own = p < n_own
        for j_high in range(n_highs):
            q = highs[j_high]
            alpha_q = alpha[q]
            # eliminating u: x_coef x ≤ rhs
            x_coef = alpha_q * beta_p - alpha_p * beta[q]
            rhs = alpha_q * gamma_p - alpha_p * gamma[q]
            if abs(x_coef) <= _PARALLEL * (alpha_q * abs(beta_p) - alpha_p * abs(beta[q])):
                if rhs < -FEASIBILITY_TOLERANCE * (alpha_q * magnitude[p]
                                                   - alpha_p * magnitude[q]):
                    binding[0], binding[1], binding[2], binding[3] = p, q, -1, -1
                    return lo, hi, 0.0, 0.0, hi_own, True
                continue
            # rhs / x_coef bounds x from above for x_coef > 0, from below for x_coef < 0
            if x_coef > 0.0:
                if rhs < hi * x_coef:
                    hi = rhs / x_coef
                    binding[2], binding[3] = p, q
                if own and q < n_own and rhs < hi_own * x_coef:
                    hi_own = rhs / x_coef
            elif rhs < lo * x_coef:
                lo = rhs / x_coef
                binding[0], binding[1] = p, q
    slack_lo = _slack(planes, binding[0], binding[1], lo)
    slack_hi = _slack(planes, binding[2], binding[3], hi)
    if not lo > 0.0:
        lo = 0.0
    if lo > hi:
        if lo - hi > slack_lo + slack_hi:
            return lo, hi, slack_lo, slack_hi, hi_own, True
        lo = hi = max(0.5 * (lo + hi), 0.0)
    return lo, hi, slack_lo, slack_hi, hi_own, False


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
def half_planes(size):
    """Empty :class:`HalfPlanes` of ``size`` slots."""
    return HalfPlanes(np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                      np.empty(size), np.empty(size, dtype=np.int64),
                      np.empty(size, dtype=np.int64), np.empty(size, dtype=np.int64),
                      np.empty(4, dtype=np.int64))
