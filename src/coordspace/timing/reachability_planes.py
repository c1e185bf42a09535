r"""One stage's LP of the reachability method in closed form, as numba kernels.

A stage's constraints are half-planes α u + β x ≤ γ in (u, x) = (σ̈, σ̇² [1/s²]), collected in
a :class:`~coordspace.timing.reachability_kernels.HalfPlanes` by the passes of that module.
:func:`project` projects them onto x by eliminating u (Fourier–Motzkin: every lower bound of u
paired with every upper bound, O(M²)); :func:`project_fast` returns the same numbers bit for
bit in O(M) where it can certify them, else pairs them all. See
:mod:`~coordspace.timing.reachability` for the method.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = [
    "FEASIBILITY_TOLERANCE",
    "NEXT_LOWER",
    "NEXT_UPPER",
    "X_MAX",
    "X_NONNEGATIVE",
    "ZERO_INERTIA",
    "project",
    "project_fast",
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
def _classify(planes, n, n_own):
    """Sort the first n half-planes into lows and highs (of u), apply those of x alone.

    Returns (lo, hi, hi_own, n_lows, n_highs, empty), ``binding`` as in :func:`project`.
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
                return lo, hi, hi_own, n_lows, n_highs, True
    return lo, hi, hi_own, n_lows, n_highs, False


@njit(cache=True, inline="always", error_model="numpy")
def project(planes, n, n_own):
    """Projection onto x of {(u, x) : α u + β x ≤ γ} over the first n half-planes.

    Returns (lo, hi, slack_lo, slack_hi, hi_own, empty), hi_own the upper end for the first
    ``n_own`` half-planes alone. ``planes.binding`` receives the half-planes that make lo
    ([0:2]) and hi ([2:4]), or, when empty, that conflict. p bounds u from below, q from
    above.
    """
    lo, hi, hi_own, n_lows, n_highs, empty = _classify(planes, n, n_own)
    if empty:
        return lo, hi, 0.0, 0.0, hi_own, True
    return _pairs(planes, n_lows, n_highs, n_own, lo, hi, hi_own)


@njit(cache=True, inline="always", error_model="numpy")
def _pairs(planes, n_lows, n_highs, n_own, lo, hi, hi_own):
    """:func:`project` after :func:`_classify`: every pair (lows × highs) bounds x."""
    alpha, beta, gamma, magnitude = planes.alpha, planes.beta, planes.gamma, planes.magnitude
    lows, highs, binding = planes.lows, planes.highs, planes.binding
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
    return _finish(planes, lo, hi, hi_own)


@njit(cache=True, inline="always", error_model="numpy")
def _finish(planes, lo, hi, hi_own):
    """:func:`project`'s result from the ends lo, hi made by ``binding``.

    lo ≥ 0, and ends that cross within their tolerance are the point between them.
    """
    binding = planes.binding
    slack_lo = _slack(planes, binding[0], binding[1], lo)
    slack_hi = _slack(planes, binding[2], binding[3], hi)
    if not lo > 0.0:
        lo = 0.0
    if lo > hi:
        if lo - hi > slack_lo + slack_hi:
            return lo, hi, slack_lo, slack_hi, hi_own, True
        lo = hi = max(0.5 * (lo + hi), 0.0)
    return lo, hi, slack_lo, slack_hi, hi_own, False


# project_fast: with at most this many pairs (lows × highs) the pairing itself is faster (its
# three Newton passes cost about 1.5 µs a stage, a pair about 4.5 ns; two UR5e: 625 pairs)
_FEW_PAIRS = 320
# the certificate's window about a vertex, relative to its |x|; the allowance for round-off,
# relative to the terms; Newton steps to a vertex; a line within _TIE (relative to its terms)
# of the extreme value stays the extreme one
_WINDOW = 1e-10
_ROUNDING = 1e-14
_STEPS = 8
_TIE = 1e-12


@njit(cache=True, inline="always", error_model="numpy")
def project_fast(planes, n, n_own):
    r""":func:`project`'s result, bit for bit, in O(M) for M half-planes where it is certified.

    Each end (lo, hi and hi_own) is a vertex of the lines u = (γ − β x) / α: a pair (p, q)
    whose lines cross there, the largest lower bound of u meeting the smallest upper bound.
    Newton's method on max_p u_p(x) − min_q u_q(x) (convex) finds it from the pair of the
    last stage (``planes.hint``) or from the lines that dominate far out. Every pair's
    bound of x exceeds the vertex's x₀ by (g_p + g_q) / (slope_p − slope_q), g the gaps
    between the lines and the vertex at x₀; the half-planes whose gap exceeds a margin
    (window + round-off) cannot make, nor change, the pairing's result, so only the pairs of
    the others are formed, in :func:`project`'s order and arithmetic. Where a step of this
    cannot be certified (no vertex, a pair's bound within the window's edge, a parallel
    pair that empties the set, ...), the full pairing runs instead.
    """
    alpha, beta, gamma, binding = planes.alpha, planes.beta, planes.gamma, planes.binding
    lows, highs, intercept, slope = planes.lows, planes.highs, planes.intercept, planes.slope
    lo, hi, hi_own, n_lows, n_highs, empty = _classify(planes, n, n_own)
    if empty:
        return lo, hi, 0.0, 0.0, hi_own, True
    if n_lows * n_highs > _FEW_PAIRS:
        for j in range(n_lows + n_highs):
            k = lows[j] if j < n_lows else highs[j - n_lows]
            inverse = 1.0 / alpha[k]
            intercept[k], slope[k] = gamma[k] * inverse, -beta[k] * inverse
        x_alone = binding[2], binding[3]
        ok, hi_fast = _bound(planes, n_lows, n_highs, n, 0, hi)
        if ok:
            ok, lo_fast = _bound(planes, n_lows, n_highs, n, 1, lo)
        if ok:
            ok, own_fast = _bound(planes, n_lows, n_highs, n_own, 2, hi_own)
        if ok:
            return _finish(planes, lo_fast, hi_fast, own_fast)
        planes.hint[:] = -1
        binding[2], binding[3] = x_alone
    return _pairs(planes, n_lows, n_highs, n_own, lo, hi, hi_own)


@njit(cache=True, inline="always", error_model="numpy")
def _bound(planes, n_lows, n_highs, limit, mode, state):
    """(certified, end): hi (mode 0), lo (1) or hi_own (2, ``limit`` = n_own).

    ``state`` is the end that the half-planes bounding x alone make.
    """
    top = mode != 1
    found, x0, window, scale, n_sub_lows, n_sub_highs = _vertex(planes, n_lows, n_highs,
                                                                limit, top, 2 * mode, state)
    if found != 1:  # no pair bounds hi_own (its parallel pairs are hi's)
        return found == 0 and mode == 2, state
    return _pair_subset(planes, n_sub_lows, n_sub_highs, mode, x0, window, scale, state)


@njit(cache=True, inline="always", error_model="numpy")
def _vertex(planes, n_lows, n_highs, limit, top, slot, state):
    """(found, x₀, window, scale, counts of ``sub_lows``, ``sub_highs``) of an end of x.

    The upper end (``top``) or the lower; found 1: its vertex x₀, 0: no pair bounds that end
    (no pair's lines close in beyond round-off), −1: not found. See :func:`_newton`.
    """
    alpha, zero, lows, highs = planes.alpha, planes.zero, planes.lows, planes.highs
    slope, hint = planes.slope, planes.hint
    sign = 1.0 if top else -1.0
    p, q = hint[slot], hint[slot + 1]
    if 0 <= p < limit and 0 <= q < limit and alpha[p] < -zero[p] and alpha[q] > zero[q]:
        found, x, window, scale, n_sub_lows, n_sub_highs = _newton(
            planes, n_lows, n_highs, limit, sign, slot, p, q, state)
        if found:
            return 1, x, window, scale, n_sub_lows, n_sub_highs
    p = q = -1  # from the lines that bound u as x → ±∞
    for j in range(n_lows):
        k = lows[j]
        if k < limit and (p < 0 or sign * slope[k] > sign * slope[p]):
            p = k
    for j in range(n_highs):
        k = highs[j]
        if k < limit and (q < 0 or sign * slope[k] < sign * slope[q]):
            q = k
    if p < 0 or q < 0 or sign * (slope[p] - slope[q]) < -_TIE * (abs(slope[p])
                                                                 + abs(slope[q])):
        return 0, 0.0, 0.0, 0.0, 0, 0
    found, x, window, scale, n_sub_lows, n_sub_highs = _newton(
        planes, n_lows, n_highs, limit, sign, slot, p, q, state)
    return 1 if found else -1, x, window, scale, n_sub_lows, n_sub_highs


@njit(cache=True, inline="always", error_model="numpy")
def _newton(planes, n_lows, n_highs, limit, sign, slot, p, q, state):
    """Newton's method from the vertex of lines p, q; at the vertex, its subsets.

    Returns (found, x₀, window, scale, n_sub_lows, n_sub_highs): the half-planes whose
    margin (gap at x₀ less window and round-off) is at most −(the least margin) go to
    ``sub_lows`` and ``sub_highs`` (a pair of the others bounds x beyond the window).
    """
    lows, highs, intercept, slope = planes.lows, planes.highs, planes.intercept, planes.slope
    for _ in range(_STEPS):
        slope_gap = slope[p] - slope[q]
        if not sign * slope_gap > 0.0:
            break
        x = (intercept[q] - intercept[p]) / slope_gap
        u = intercept[p] + slope[p] * x
        window = _WINDOW * abs(x)
        scale = abs(x) + 2.0 * window
        if sign * (state - x) <= window:
            scale = max(scale, abs(state))
        cut = max(0.0, -_margin(planes, p, x, u, 1.0, window, scale),
                  -_margin(planes, q, x, u, -1.0, window, scale))
        p_next, n_sub_lows, least_low = _scan(planes, lows, n_lows, limit, x, u, p, 1.0, window,
                                              scale, cut, planes.sub_lows)
        q_next, n_sub_highs, least_high = _scan(planes, highs, n_highs, limit, x, u, q, -1.0,
                                                window, scale, cut, planes.sub_highs)
        if p_next == p and q_next == q:
            planes.hint[slot], planes.hint[slot + 1] = p, q
            if -min(least_low, least_high) > cut:  # a deeper line: select again
                cut = -min(least_low, least_high)
                n_sub_lows = _scan(planes, lows, n_lows, limit, x, u, p, 1.0, window, scale,
                                   cut, planes.sub_lows)[1]
                n_sub_highs = _scan(planes, highs, n_highs, limit, x, u, q, -1.0, window,
                                    scale, cut, planes.sub_highs)[1]
            return True, x, window, scale, n_sub_lows, n_sub_highs
        p, q = p_next, q_next
    return False, 0.0, 0.0, 0.0, 0, 0


@njit(cache=True, inline="always", error_model="numpy")
def _margin(planes, k, x, u, sign, window, scale):
    """Line k's gap to (x, u) (sign 1: a lower bound of u, −1: upper) less its allowance."""
    intercept, slope = planes.intercept[k], planes.slope[k]
    return (sign * (u - intercept - slope * x) - 2.0 * window * abs(slope)
            - _ROUNDING * (abs(intercept) + scale * abs(slope) + abs(u)))


@njit(cache=True, inline="always", error_model="numpy")
def _scan(planes, indices, count, limit, x, u, current, sign, window, scale, cut, sub):
    """One pass over the lines ``indices[:count]`` below ``limit`` at (x, u).

    Returns (the line with the largest u at x (sign 1) or the smallest (−1), ``current`` on
    a near tie; how many lines have a margin at most ``cut``, in ``sub``; the least margin).
    The margins go to ``planes.value``.
    """
    intercept, slope, value = planes.intercept, planes.slope, planes.value
    best, best_u, n_sub, least = -1, -np.inf, 0, np.inf
    for j in range(count):
        k = indices[j]
        if k >= limit:  # ascending: the own half-planes come first
            break
        u_k = intercept[k] + slope[k] * x
        if sign * u_k > best_u:
            best, best_u = k, sign * u_k
        margin = (sign * (u - u_k) - 2.0 * window * abs(slope[k])
                  - _ROUNDING * (abs(intercept[k]) + scale * abs(slope[k]) + abs(u)))
        value[k] = margin
        least = min(least, margin)
        if margin <= cut:
            sub[n_sub] = k
            n_sub += 1
    u_current = intercept[current] + slope[current] * x
    if sign * u_current >= best_u - _TIE * (abs(intercept[current]) + abs(slope[current] * x)):
        best = current
    return best, n_sub, least


@njit(cache=True, inline="always", error_model="numpy")
def _pair_subset(planes, n_sub_lows, n_sub_highs, mode, x0, window, scale, state):
    """(certified, end): :func:`project`'s pairing over the subset, from ``state``."""
    alpha, beta, gamma, magnitude = planes.alpha, planes.beta, planes.gamma, planes.magnitude
    sub_lows, sub_highs, binding = planes.sub_lows, planes.sub_highs, planes.binding
    top = mode != 1
    sign = 1.0 if top else -1.0
    beyond = sign * (state - x0)
    if 0.5 * window < beyond <= window:
        return False, state
    near = beyond <= window
    for j_low in range(n_sub_lows):
        p = sub_lows[j_low]
        alpha_p, beta_p, gamma_p = alpha[p], beta[p], gamma[p]
        for j_high in range(n_sub_highs):
            q = sub_highs[j_high]
            alpha_q = alpha[q]
            x_coef = alpha_q * beta_p - alpha_p * beta[q]
            rhs = alpha_q * gamma_p - alpha_p * gamma[q]
            if abs(x_coef) <= _PARALLEL * (alpha_q * abs(beta_p) - alpha_p * abs(beta[q])):
                if rhs < -FEASIBILITY_TOLERANCE * (alpha_q * magnitude[p]
                                                   - alpha_p * magnitude[q]):
                    return False, state
                continue
            if (x_coef > 0.0) != top:
                continue
            bound = rhs / x_coef
            beyond = sign * (bound - x0)
            if beyond <= 0.5 * window:
                if abs(bound) > scale:
                    return False, state
                near = True
            elif beyond <= window:
                return False, state
            if rhs < state * x_coef:
                state = bound
                if mode == 0:
                    binding[2], binding[3] = p, q
                elif mode == 1:
                    binding[0], binding[1] = p, q
    return near, state
