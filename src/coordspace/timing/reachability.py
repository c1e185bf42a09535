r"""Time-optimal scaling by reachability analysis (TOPP-RA, Pham & Pham, IEEE T-RO 2018).

On the knots :math:`0 = \sigma_0 < \dots < \sigma_{N-1} = 1` with stages
:math:`\Delta_i = \sigma_{i+1} - \sigma_i`, u = σ̈ is constant on each stage and x = σ̇²
satisfies :math:`x_{i+1} = x_i + 2 \Delta_i u_i`. Stage i admits the (u_i, x_i) with

.. math::

    \ell_k \le A_{ik} u + B_{ik} x + C_{ik} \le h_k, \qquad 0 \le x \le x_{max,i},

(``scheme="collocation"``), and, for ``scheme="interpolation"`` (the default, toppra's
``DiscretizationType.Interpolation``), also the rows of knot i+1 at
:math:`x_{i+1} = x + 2\Delta_i u`:

.. math:: \ell_k \le (A_{i+1,k} + 2\Delta_i B_{i+1,k})\, u + B_{i+1,k}\, x + C_{i+1,k} \le h_k .

The backward pass computes the controllable sets :math:`K_i = [lo_i, hi_i]` from
:math:`K_{N-1} = \{x_{end}\}`: the x of stage i from which some admissible u reaches
:math:`K_{i+1}`. The forward pass starts at x_start and takes the largest admissible u that
stays controllable. Each stage's two-variable LP is solved in closed form: the half-planes
α u + β x ≤ γ are split by the sign of α into lower and upper bounds of u; every pair
(lower, upper) eliminates u (Fourier–Motzkin) and bounds x, rows with α ≈ 0 bound x alone.
No LP library, numba kernels.

Only the knots' constraints are enforced; between knots (constant σ̈) they hold to the
discretisation error (see :func:`coordspace.timing.timescale.time_scale`, ``continuous``).
On short stages u = Δx / 2Δ would amplify the round-off of x by 1/Δ, so the forward pass
keeps the LP's u and x stays in the controllable sets: :math:`x_{i+1} = x_i + 2\Delta_i u_i`
holds to 1e-12 relative, the rows to round-off.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
from numba import njit

from coordspace.exceptions import ModelError
from coordspace.timing.constraints import LinearConstraints
from coordspace.timing.solution import InfeasibleError, PhaseSolution, SolutionInfo

__all__ = ["SCHEMES", "solve_reachability"]

#: Discretisation schemes: where the constraints of each stage are enforced.
SCHEMES = ("interpolation", "collocation")

#: Relative slack on every right-hand side when deciding that a set is empty; within it, a
#: set whose ends cross is taken as the single point between them.
FEASIBILITY_TOLERANCE = 1e-10
#: A row whose |A| is below this fraction of the largest |A| of its column bounds x alone
#: (zero-inertia points, e.g. σ = 0 on s2 = s1**2 where ds2/dσ = 0).
ZERO_INERTIA = 1e-12
_PARALLEL = 1e-13
# largest relative mismatch of x_{i+1} and x_i + 2 Δ_i u_i kept to respect the rows
_CONSISTENCY = 1e-12
_NONE = -100
# tags of the half-planes that are not constraint rows (rows are 4 k + 2 next + upper)
_X_NONNEGATIVE, _X_MAX, _NEXT_LOWER, _NEXT_UPPER = -1, -2, -3, -4
# status codes of the kernel
_OK, _EMPTY, _START_HIGH, _START_LOW, _UNBOUNDED, _END_HIGH = range(6)


class RowCoefficients(NamedTuple):
    """The rows' A u + B x + C at every knot, shape (N, K) each (u = σ̈, x = σ̇², [1/s²])."""

    #: A: coefficient of u.
    accel: np.ndarray
    #: B: coefficient of x.
    speed: np.ndarray
    #: C: the constant term (the rows' units: N·m, rad/s², ...).
    offset: np.ndarray


class KnotRows(NamedTuple):
    """What the kernel reads of :class:`LinearConstraints`, N knots and K rows."""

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
    #: What each half-plane is (4 k + 2 next + upper for row k, or a ``_X_…`` / ``_NEXT_…``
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
def _project(planes, n, n_own):
    """Projection onto x of {(u, x) : α u + β x ≤ γ} over the first n half-planes.

    Returns (lo, hi, slack_lo, slack_hi, hi_own, empty), hi_own the upper end for the first
    ``n_own`` half-planes alone. ``planes.binding`` receives the half-planes that make lo
    ([0:2]) and hi ([2:4]), or, when empty, that conflict.
    """
    alpha, beta, gamma, magnitude = planes.alpha, planes.beta, planes.gamma, planes.magnitude
    zero, lows, highs, bind = planes.zero, planes.lows, planes.highs, planes.binding
    lo, hi, hi_own = -np.inf, np.inf, np.inf
    bind[:] = -1
    n_lo = n_hi = 0
    for h in range(n):
        alpha_h = alpha[h]
        if alpha_h < -zero[h]:
            lows[n_lo] = h
            n_lo += 1
        elif alpha_h > zero[h]:
            highs[n_hi] = h
            n_hi += 1
        else:  # x alone
            beta_h = beta[h]
            if beta_h != 0.0:
                bound = gamma[h] / beta_h
                if beta_h > 0.0:
                    if bound < hi:
                        hi = bound
                        bind[2], bind[3] = h, -1
                    if h < n_own:
                        hi_own = min(hi_own, bound)
                elif bound > lo:
                    lo = bound
                    bind[0], bind[1] = h, -1
            elif gamma[h] < -FEASIBILITY_TOLERANCE * magnitude[h]:
                bind[0], bind[1] = h, -1
                return lo, hi, 0.0, 0.0, hi_own, True
    for jp in range(n_lo):
        p = lows[jp]
        alpha_p, beta_p, gamma_p = alpha[p], beta[p], gamma[p]
        own = p < n_own
        for jq in range(n_hi):
            q = highs[jq]
            alpha_q = alpha[q]
            # eliminating u: x_coef x ≤ rhs
            x_coef = alpha_q * beta_p - alpha_p * beta[q]
            rhs = alpha_q * gamma_p - alpha_p * gamma[q]
            if abs(x_coef) <= _PARALLEL * (alpha_q * abs(beta_p) - alpha_p * abs(beta[q])):
                if rhs < -FEASIBILITY_TOLERANCE * (alpha_q * magnitude[p]
                                                   - alpha_p * magnitude[q]):
                    bind[0], bind[1], bind[2], bind[3] = p, q, -1, -1
                    return lo, hi, 0.0, 0.0, hi_own, True
                continue
            # rhs / x_coef bounds x from above for x_coef > 0, from below for x_coef < 0
            if x_coef > 0.0:
                if rhs < hi * x_coef:
                    hi = rhs / x_coef
                    bind[2], bind[3] = p, q
                if own and q < n_own and rhs < hi_own * x_coef:
                    hi_own = rhs / x_coef
            elif rhs < lo * x_coef:
                lo = rhs / x_coef
                bind[0], bind[1] = p, q
    slack_lo = _slack(planes, bind[0], bind[1], lo)
    slack_hi = _slack(planes, bind[2], bind[3], hi)
    if not lo > 0.0:
        lo = 0.0
    if lo > hi:
        if lo - hi > slack_lo + slack_hi:
            return lo, hi, slack_lo, slack_hi, hi_own, True
        lo = hi = max(0.5 * (lo + hi), 0.0)
    return lo, hi, slack_lo, slack_hi, hi_own, False


@njit(cache=True, inline="always", error_model="numpy")
def _add_rows(planes, n, i, coefficients, rows, du, at_next):
    """Append the half-planes of knot i's rows, u entering with coefficient A + du B.

    A, B, C come from ``coefficients`` (``rows.right`` or ``rows.left``); ``at_next`` (0 or
    1: the stage's end knot) is recorded in the tags.
    """
    accel, speed, offset = coefficients.accel, coefficients.speed, coefficients.offset
    for k in range(accel.shape[1]):
        a = accel[i, k] + du * speed[i, k]
        zero = rows.accel_zero[k] + du * rows.speed_zero[k]
        b = speed[i, k]
        c = offset[i, k]
        for side in range(2):
            bound = rows.upper[i, k] if side == 1 else rows.lower[i, k]
            if np.isfinite(bound):
                sign = 1.0 if side == 1 else -1.0
                planes.alpha[n] = sign * a
                planes.beta[n] = sign * b
                planes.gamma[n] = sign * (bound - c)
                planes.magnitude[n] = abs(bound) + abs(c)
                planes.zero[n] = zero
                planes.tag[n] = 4 * k + 2 * at_next + side
                n += 1
    return n


@njit(cache=True, inline="always", error_model="numpy")
def _add(planes, n, alpha, beta, gamma, tag):
    """Append the half-plane α u + β x ≤ γ (bounding x alone when α = 0)."""
    planes.alpha[n], planes.beta[n], planes.gamma[n] = alpha, beta, gamma
    planes.magnitude[n], planes.zero[n], planes.tag[n] = abs(gamma), 0.0, tag
    return n + 1


@njit(cache=True, inline="always", error_model="numpy")
def _own(planes, i, rows):
    """Fill the half-planes of knot i alone (its rows, 0 ≤ x ≤ x_max); their count."""
    n = _add_rows(planes, 0, i, rows.right, rows, 0.0, 0)
    n = _add(planes, n, 0.0, -1.0, 0.0, _X_NONNEGATIVE)
    if np.isfinite(rows.x_max[i]):
        n = _add(planes, n, 0.0, 1.0, rows.x_max[i], _X_MAX)
    return n


@njit(cache=True, error_model="numpy")
def _solve(sigma, rows, interpolation, x_start, x_end):
    """Backward and forward passes: (K, x, u, mvc, status, stage, tags).

    ``rows`` is a :class:`KnotRows`; x_start, x_end < 0: free.
    """
    n_knots, n_rows = rows.right.accel.shape
    x_max = rows.x_max
    size = 4 * n_rows + 4
    planes = HalfPlanes(np.empty(size), np.empty(size), np.empty(size), np.empty(size),
                        np.empty(size), np.empty(size, dtype=np.int64),
                        np.empty(size, dtype=np.int64), np.empty(size, dtype=np.int64),
                        np.empty(4, dtype=np.int64))
    alpha, beta, gamma, zero, tg = planes.alpha, planes.beta, planes.gamma, planes.zero, planes.tag
    bind = planes.binding
    tags = np.full(4, _NONE, dtype=np.int64)
    # the rows' half-planes that involve u at each stage, for the forward pass
    row_a = np.empty((n_knots - 1, size))
    row_b = np.empty((n_knots - 1, size))
    row_g = np.empty((n_knots - 1, size))
    row_n = np.zeros(n_knots - 1, dtype=np.int64)
    K = np.full((n_knots, 2), np.nan)
    x = np.full(n_knots, np.nan)
    u = np.full(n_knots - 1, np.nan)
    mvc = np.full(n_knots, np.nan)
    last = n_knots - 1
    n = _own(planes, last, rows)
    lo, hi, slack_lo, slack_hi, hi_own, empty = _project(planes, n, n)
    if not empty:
        mvc[last] = hi
    if x_end > x_max[last] * (1.0 + FEASIBILITY_TOLERANCE):
        tags[2] = _X_MAX
        return K, x, u, mvc, _END_HIGH, last, tags
    if x_end < 0.0:  # free end: any σ̇² the last knot's own rows allow
        K[last, 0] = 0.0
        K[last, 1] = min(hi, x_max[last]) if not empty else 0.0
    else:
        K[last, 0] = K[last, 1] = x_end
    for i in range(last - 1, -1, -1):
        n_own = _own(planes, i, rows)
        d2 = 2.0 * (sigma[i + 1] - sigma[i])
        n = n_own
        if interpolation:
            n = _add_rows(planes, n, i + 1, rows.left, rows, d2, 1)
        n = _add(planes, n, -d2, -1.0, -K[i + 1, 0], _NEXT_LOWER)
        if np.isfinite(K[i + 1, 1]):
            n = _add(planes, n, d2, 1.0, K[i + 1, 1], _NEXT_UPPER)
        lo, hi, slack_lo, slack_hi, hi_own, empty = _project(planes, n, n_own)
        if empty:
            for j in range(4):
                if bind[j] >= 0:
                    tags[j] = tg[bind[j]]
            return K, x, u, mvc, _EMPTY, i, tags
        K[i, 0], K[i, 1], mvc[i] = lo, hi, hi_own
        m = 0
        for h in range(n):
            if tg[h] >= 0 and abs(alpha[h]) > zero[h]:
                row_a[i, m], row_b[i, m], row_g[i, m] = alpha[h], beta[h], gamma[h]
                m += 1
        row_n[i] = m
    for j in range(4):
        if bind[j] >= 0:
            tags[j] = tg[bind[j]]
    if x_start < 0.0:  # free start: the largest controllable σ̇²
        x_start = K[0, 1]
    if x_start > K[0, 1] + slack_hi:
        tags[0] = tags[1] = _NONE
        return K, x, u, mvc, _START_HIGH, 0, tags
    if x_start < K[0, 0] - slack_lo:
        tags[2] = tags[3] = _NONE
        return K, x, u, mvc, _START_LOW, 0, tags
    x[0] = x_start
    for i in range(last):
        xi = x[i]
        d2 = 2.0 * (sigma[i + 1] - sigma[i])
        u_lo, u_hi = -np.inf, (K[i + 1, 1] - xi) / d2
        for m in range(row_n[i]):
            bound = (row_g[i, m] - row_b[i, m] * xi) / row_a[i, m]
            if row_a[i, m] > 0.0:
                u_hi = min(u_hi, bound)
            else:
                u_lo = max(u_lo, bound)
        if not np.isfinite(u_hi):
            return K, x, u, mvc, _UNBOUNDED, i, tags
        # on a short stage the round-off of K, over Δ, may push u below the rows' bound
        ui = max(u_hi, u_lo)
        reach = xi + d2 * ui
        nxt = min(max(reach, K[i + 1, 0]), K[i + 1, 1])
        if abs(nxt - reach) > _CONSISTENCY * max(abs(xi), abs(nxt)):
            ui = (nxt - xi) / d2
        x[i + 1], u[i] = nxt, ui
    return K, x, u, mvc, _OK, 0, tags


def _check(constraints: LinearConstraints, x_start: float, x_end: float, scheme: str):
    if scheme not in SCHEMES:
        raise ModelError("scheme", scheme, f"must be one of {', '.join(map(repr, SCHEMES))}")
    if constraints.nonlinear:
        raise ModelError("constraints", constraints.nonlinear,
                         "must be linear in σ̈ and σ̇² for reachability (no viscous friction, "
                         "no torque–speed limits)")
    for name, value in (("x_start", x_start), ("x_end", x_end)):
        if value is not None and not (np.isfinite(value) and value >= 0):
            raise ModelError(name, value, "must be a finite σ̇² ≥ 0 [1/s²], or None (free)")
    sigma = np.ascontiguousarray(constraints.sigma, dtype=float)
    if sigma.ndim != 1 or len(sigma) < 2:
        raise ModelError("constraints.sigma", sigma.shape, "must have shape (N,), N ≥ 2")
    if not (np.all(np.isfinite(sigma)) and np.all(np.diff(sigma) > 0)):
        raise ModelError("constraints.sigma", sigma, "must be finite and strictly increasing")
    arrays = []
    for name in ("A", "B", "C", "lower", "upper"):
        arr = np.ascontiguousarray(getattr(constraints, name), dtype=float)
        if arr.ndim != 2 or arr.shape[0] != len(sigma):
            raise ModelError(f"constraints.{name}", arr.shape, f"must have shape ({len(sigma)}, K)")
        bad = ~np.isfinite(arr) if name in ("A", "B", "C") else np.isnan(arr)
        if bad.any():
            raise ModelError(f"constraints.{name}", "NaN or inf",
                             "must be finite" if name in ("A", "B", "C") else "must not be NaN")
        arrays.append(arr)
    if len({a.shape for a in arrays}) != 1 or arrays[0].shape[1] != len(constraints.names):
        raise ModelError("constraints", [a.shape for a in arrays],
                         "A, B, C, lower, upper must share one shape (N, K), K = len(names)")
    x_max = np.ascontiguousarray(constraints.x_max, dtype=float)
    if x_max.shape != sigma.shape or np.isnan(x_max).any():
        raise ModelError("constraints.x_max", x_max.shape, f"must have shape ({len(sigma)},), "
                         "no NaN")
    return sigma, arrays, x_max


def solve_reachability(
    constraints: LinearConstraints,
    x_start: float | None = 0.0,
    x_end: float | None = 0.0,
    scheme: str = "interpolation",
    s: np.ndarray | None = None,
) -> PhaseSolution:
    """The time-optimal σ(t) on the knots of ``constraints`` by reachability analysis.

    Args:
        constraints: Rows ℓ ≤ A u + B x + C ≤ h and x ≤ x_max at N knots (rows with both
            bounds infinite are ignored, x_max may be infinite).
        x_start: σ̇² at σ = 0 [1/s²] (0: from rest); None: free (the largest controllable),
            for curves that stand still there (both ds/dσ = 0), where σ̇ moves nothing.
        x_end: σ̇² at σ = 1 [1/s²] (0: to rest); None: free (anything the last knot allows).
        scheme: ``"interpolation"`` (each stage enforces the rows of both its knots) or
            ``"collocation"`` (only those of its first knot; the last knot's rows are not
            enforced, as in toppra).
        s: Path parameters (s1, s2) at the knots, shape (N, 2), only to locate an
            :class:`InfeasibleError`; without it, its s1 and s2 are NaN.

    Returns:
        A :class:`PhaseSolution` (``method="reachability"``) with the controllable sets
        (N, 2) and ``max_velocity`` (N,): at each knot the largest x for which some u meets
        that knot's rows and x ≤ x_max (NaN where none does, inf where unbounded).
        ``info`` (a :class:`SolutionInfo`) has ``scheme`` and ``solve_time`` [s].

    Raises:
        InfeasibleError: A controllable set is empty, x_start is not in the first one,
            x_end exceeds x_max at σ = 1, or σ̇ = 0 at both ends of a stage (no finite-time
            motion with constant σ̈; e.g. two knots, rest to rest). ``constraint`` names the
            binding row (one of ``constraints.names``) when one is involved, else "velocity
            limit", "σ̇² ≥ 0", "controllable set" or "the end speed x_end"; the message
            names every half-plane involved. The error's σ is the start of the stage.
        ModelError: Bad arguments, non-linear constraints, or constraints that leave σ̈
            unbounded above on a stage.
    """
    sigma, (A, B, C, lower, upper), x_max = _check(constraints, x_start, x_end, scheme)
    left = constraints.left
    right = RowCoefficients(A, B, C)
    none = ~(np.isfinite(lower) | np.isfinite(upper))
    rows = KnotRows(
        right=right,
        left=right if left is None else RowCoefficients(
            *(np.ascontiguousarray(a, dtype=float) for a in left)),
        lower=lower, upper=upper, x_max=x_max,
        accel_zero=ZERO_INERTIA * np.max(np.where(none, 0.0, np.abs(A)), axis=0, initial=0.0),
        speed_zero=ZERO_INERTIA * np.max(np.where(none, 0.0, np.abs(B)), axis=0, initial=0.0))
    start = time.perf_counter()
    K, x, u, mvc, status, stage, tags = _solve(
        sigma, rows, scheme == "interpolation",
        -1.0 if x_start is None else float(x_start), -1.0 if x_end is None else float(x_end))
    elapsed = time.perf_counter() - start
    if status == _UNBOUNDED:
        raise ModelError("constraints", f"stage σ ∈ [{sigma[stage]:.6g}, {sigma[stage + 1]:.6g}]",
                         "must bound σ̈ above on every stage (no row does here)")
    stuck = np.flatnonzero((x[:-1] <= 0.0) & (x[1:] <= 0.0))
    if status != _OK or len(stuck):
        _raise(status, int(stuck[0]) if status == _OK else stage, tags, constraints.names,
               sigma, K, x_start, x_end, x_max, s)
    return PhaseSolution("reachability", sigma, x, u, controllable=K, max_velocity=mvc,
                         info=SolutionInfo(scheme=scheme, solve_time=elapsed))


def _describe(tag: int, names, sigma: np.ndarray, stage: int) -> tuple[str | None, str]:
    if tag >= 0:
        k, rest = divmod(int(tag), 4)
        knot = stage + rest // 2
        side = "upper" if rest % 2 else "lower"
        return names[k], f"{names[k]} ({side} bound, at σ = {sigma[knot]:.6g})"
    if tag == _X_NONNEGATIVE:
        return None, "σ̇² ≥ 0"
    if tag == _X_MAX:
        return None, f"velocity limit (at σ = {sigma[stage]:.6g})"
    if stage + 2 == len(sigma):
        return None, "the end speed x_end"
    return None, f"controllable set (at σ = {sigma[stage + 1]:.6g})"


def _raise(status, stage, tags, names, sigma, K, x_start, x_end, x_max, s):
    involved = [_describe(t, names, sigma, stage) for t in tags if t != _NONE]
    rows = [row for row, _ in involved if row is not None]
    constraint = rows[0] if rows else (involved[0][1].split(" (")[0] if involved
                                       else "controllable set")
    what = ", ".join(dict.fromkeys(text for _, text in involved)) or "the constraints"
    if status == _EMPTY:
        message = (f"the controllable set of the stage [{sigma[stage]:.6g}, "
                   f"{sigma[stage + 1]:.6g}] is empty ({what} cannot all hold)")
    elif status == _START_HIGH:
        message = (f"x_start = {x_start:.6g} [1/s²] exceeds the largest controllable σ̇² there, "
                   f"{K[0, 1]:.6g}, set by {what}")
    elif status == _START_LOW:
        message = (f"x_start = {x_start:.6g} [1/s²] is below the smallest controllable σ̇² "
                   f"there, {K[0, 0]:.6g}, set by {what}")
    elif status == _END_HIGH:
        constraint = "velocity limit"
        message = f"x_end = {x_end:.6g} [1/s²] exceeds x_max = {x_max[stage]:.6g} there"
    else:
        constraint = "velocity limit"
        message = (f"σ̇ must be 0 at both ends of the stage [{sigma[stage]:.6g}, "
                   f"{sigma[stage + 1]:.6g}], which a constant σ̈ cannot cross; refine the grid")
    s1, s2 = (np.nan, np.nan) if s is None else np.asarray(s, dtype=float)[stage]
    raise InfeasibleError(message, sigma[stage], s1, s2, constraint)
