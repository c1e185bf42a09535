r"""Minimum-time scaling by dynamic programming over a (σ, σ̇) grid: the paper's method.

Lee & Bien (Section 4) find the minimum-time trajectory pair along the coordination curve
by dynamic programming ("dynamic time scaling", Shin & McKay). Here the knots
:math:`\sigma_0 < \dots < \sigma_N` carry σ̇ levels from 0 up to the maximum-velocity curve
at each knot, :math:`\dot\sigma_{ij} = \dot\sigma_{max,i}\, j / (M - 1)`. A transition from
level a at knot i to level b at knot i + 1 has constant σ̈ (x = σ̇² linear in σ),

.. math::

    \ddot\sigma = \frac{\dot\sigma_b^2 - \dot\sigma_a^2}{2 \Delta\sigma}, \qquad
    \Delta t = \frac{2 \Delta\sigma}{\dot\sigma_a + \dot\sigma_b},

and is admissible when every limit holds at both ends with that σ̈: torques with viscous and
Coulomb friction and the torque–speed lines at the ends' own speeds, joint accelerations,
joint velocities and path speeds. The minimum total time is found backward over the knots in
O(N M²) (a numba kernel; only levels reachable with the admissible σ̈ are tried).

The method is a reference, not the fast path. Its error is first order in both spacings:
the limits hold at the knots only, with one σ̈ per stage (as in TOPP-RA, ≈ 1.1% at 100
stages on the demo, ∝ Δσ), and σ̇ is quantised, so that the smallest change of σ̈ over a
stage is ≈ σ̇ Δσ̇ / Δσ (∝ Δσ̇ / Δσ: it grows with the number of knots). n_velocity should
therefore be several times n_sigma. On the demo (s2 = s1²), against the exact integration:
+7.6% at 100 × 100, +7.1% at 200 × 200 (the defaults), +6.2% at 400 × 400, +1.9% at
100 × 800, +1.3% at 200 × 1600, +1.1% at 400 × 3200. At the knots the admissible σ̈ are
computed here with numpy, independently of the integration method's kernels; each stage
uses the coefficients of its own piece of the curve at both ends, so σ̈ may jump at
breakpoints.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numba as nb
import numpy as np

from coordspace.exceptions import ModelError
from coordspace.timing.constraints import velocity_bound
from coordspace.timing.solution import InfeasibleError, PhaseSolution, SolutionInfo

__all__ = ["solve_dynamic_programming"]

_TOLERANCE = 1e-9  # relative slack on every bound


def _knots(system, n_sigma: int) -> np.ndarray:
    return np.unique(np.clip(np.concatenate([np.linspace(0.0, 1.0, n_sigma + 1),
                                             system.breakpoints, system.stops]), 0.0, 1.0))


def _accel_bounds(sample, limits, y: np.ndarray):
    """α, β [1/s²] at σ̇ = y for every knot of ``sample``; y of shape (N, M).

    Returns:
        alpha, beta of shape (N, M) (α = +inf, β = −inf where no σ̈ is admissible), the rows
        binding them, the first failing row with A = 0 (−1 where none) and where no σ̈ is
        admissible, each of shape (N, M).
    """
    x = y * y
    a, b, c, v, dq = (arr[:, None, :] for arr in (sample.a, sample.b, sample.c, sample.v,
                                                  sample.dq))
    scale = np.clip(1.0 - np.abs(dq) * y[..., None] / limits.no_load_speed, 0.0, None)
    rows_a = [np.broadcast_to(a, scale.shape)]
    rows_b = [b * x[..., None] + c + v * y[..., None]]
    lower = [limits.torque_lower * scale]
    upper = [limits.torque_upper * scale]
    if limits.has_acceleration:
        rows_a.append(np.broadcast_to(dq, scale.shape))
        rows_b.append(sample.ddq[:, None, :] * x[..., None])
        lower.append(np.broadcast_to(limits.acceleration_lower, scale.shape))
        upper.append(np.broadcast_to(limits.acceleration_upper, scale.shape))
    A, B = np.concatenate(rows_a, axis=2), np.concatenate(rows_b, axis=2)
    L, H = np.concatenate(lower, axis=2), np.concatenate(upper, axis=2)
    eps = 1e-12 * np.maximum(np.abs(A).max(axis=(0, 1)), 1e-300)
    active = np.abs(A) > eps
    with np.errstate(divide="ignore", invalid="ignore"):
        lo = np.where(A > 0, (L - B) / A, (H - B) / A)
        hi = np.where(A > 0, (H - B) / A, (L - B) / A)
    lo = np.where(active, lo, -np.inf)
    hi = np.where(active, hi, np.inf)
    slack = _TOLERANCE * (1.0 + np.maximum(np.abs(L), np.abs(H)))
    fails = ~active & ((B < L - slack) | (B > H + slack))
    alpha, beta = lo.max(axis=2), hi.min(axis=2)
    with np.errstate(invalid="ignore"):
        fail = fails.any(axis=2) | ~(alpha <= beta + _TOLERANCE * (
            1.0 + np.abs(np.where(np.isfinite(alpha), alpha, 0.0))
            + np.abs(np.where(np.isfinite(beta), beta, 0.0))))
    alpha = np.where(fail, np.inf, alpha)
    beta = np.where(fail, -np.inf, beta)
    bad = np.where(fails.any(axis=2), fails.argmax(axis=2), -1)
    return alpha, beta, lo.argmax(axis=2), hi.argmin(axis=2), bad, fail


def _speed_cap(sample, limits) -> np.ndarray:
    """Largest σ̇ from velocity, path-speed and torque–speed limits at each knot, (N,)."""
    x_vel, _ = velocity_bound(sample, limits)
    with np.errstate(divide="ignore"):
        clip = np.min(limits.no_load_speed / np.abs(sample.dq), axis=1)
    return np.minimum(np.sqrt(x_vel), clip)


def _feasible(sample, limits, y):
    return ~_accel_bounds(sample, limits, y)[5]


def _max_speed(samples, limits) -> np.ndarray:
    """Largest σ̇ with an admissible σ̈ at every knot (both coefficient sets), by bisection.

    Assumes the admissible σ̇ form an interval [0, σ̇_max] (rest is checked before).
    """
    def admissible(speed):
        return np.all([_feasible(s, limits, speed[:, None])[:, 0] for s in samples], axis=0)

    caps = np.minimum(*(_speed_cap(s, limits) for s in samples))
    hi = np.where(np.isfinite(caps), caps, 1.0)
    for _ in range(64):  # without a velocity limit: double until inadmissible
        grow = ~np.isfinite(caps) & admissible(hi)
        if not grow.any():
            break
        hi = np.where(grow, 2.0 * hi, hi)
    else:
        raise ModelError("limits", "none", "must bound σ̇ (no limit does on this curve)")
    at_cap = np.isfinite(caps) & admissible(hi)
    lo = np.zeros_like(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        good = admissible(mid)
        lo, hi = np.where(good, mid, lo), np.where(good, hi, mid)
    return np.where(at_cap, caps, lo)


class VelocityGrid(NamedTuple):
    """The (σ, σ̇) grid and the admissible σ̈ at its nodes: N knots, at most M levels each."""

    #: Knots σ_i, shape (N,).
    sigma: np.ndarray
    #: σ̇ of level j at knot i [1/s], shape (N, M) (only the first ``count[i]`` are used).
    speed: np.ndarray
    #: Levels at each knot, int64, shape (N,) (1 at the ends and where σ̇_max = 0).
    count: np.ndarray
    #: Spacing of the levels at each knot [1/s], shape (N,) (1 where there is one level).
    spacing: np.ndarray
    #: Least admissible σ̈ [1/s²] at each node with the coefficients from the right (the
    #: start of a stage), shape (N, M); +inf where none is admissible.
    accel_min_start: np.ndarray
    #: Largest admissible σ̈ there [1/s²], shape (N, M); −inf where none is.
    accel_max_start: np.ndarray
    #: Least admissible σ̈ [1/s²] with the coefficients from the left (the end of a stage).
    accel_min_end: np.ndarray
    #: Largest admissible σ̈ [1/s²] with the coefficients from the left.
    accel_max_end: np.ndarray


@nb.njit(cache=True)
def _range(grid, i, a):
    """Levels b at knot i + 1 whose σ̈ from level a at knot i can be admissible at the start."""
    step = grid.sigma[i + 1] - grid.sigma[i]
    count, spacing = grid.count, grid.spacing
    speed_a = grid.speed[i, a]
    accel_min, accel_max = grid.accel_min_start[i, a], grid.accel_max_start[i, a]
    x_hi = speed_a * speed_a + 2.0 * step * accel_max
    if accel_min > accel_max or x_hi < 0:
        return 0, -1
    if count[i + 1] == 1:
        return 0, 0
    x_lo = max(speed_a * speed_a + 2.0 * step * accel_min, 0.0)
    first = min(int(np.floor(np.sqrt(x_lo) / spacing[i + 1])), count[i + 1] - 1)
    last = min(int(np.ceil(np.sqrt(max(x_hi, 0.0)) / spacing[i + 1])), count[i + 1] - 1)
    return max(first, 0), last


@nb.njit(cache=True)
def _admissible(grid, i, a, b):
    """Whether the transition (knot i, level a) → (knot i + 1, level b) meets the limits."""
    speed_a, speed_b = grid.speed[i, a], grid.speed[i + 1, b]
    if speed_a + speed_b <= 0.0:
        return False
    accel = (speed_b * speed_b - speed_a * speed_a) / (2.0 * (grid.sigma[i + 1] - grid.sigma[i]))
    tol = 1e-9 * (1.0 + abs(accel))
    return (grid.accel_min_start[i, a] - tol <= accel <= grid.accel_max_start[i, a] + tol
            and grid.accel_min_end[i + 1, b] - tol <= accel <= grid.accel_max_end[i + 1, b] + tol)


@nb.njit(cache=True)
def _last_reachable(grid):
    """Index of the last knot that some grid path from the start reaches."""
    n = grid.speed.shape[0]
    reach = np.zeros(grid.speed.shape, dtype=np.bool_)
    reach[0, 0] = True
    for i in range(n - 1):
        any_next = False
        for a in range(grid.count[i]):
            if not reach[i, a]:
                continue
            first, last = _range(grid, i, a)
            for b in range(first, last + 1):
                if _admissible(grid, i, a, b):
                    reach[i + 1, b] = True
                    any_next = True
        if not any_next:
            return i
    return n - 1


@nb.njit(cache=True)
def _solve(grid):
    """Backward DP: cost-to-go [s] and best successor level of every (knot, level)."""
    sigma, speed, count = grid.sigma, grid.speed, grid.count
    n, m = speed.shape
    cost = np.full((n, m), np.inf)
    best = np.full((n, m), -1, dtype=np.int64)
    for j in range(count[n - 1]):
        cost[n - 1, j] = 0.0
    for i in range(n - 2, -1, -1):
        step = sigma[i + 1] - sigma[i]
        for a in range(count[i]):
            first, last = _range(grid, i, a)
            for b in range(first, last + 1):
                if cost[i + 1, b] == np.inf or not _admissible(grid, i, a, b):
                    continue
                total = 2.0 * step / (speed[i, a] + speed[i + 1, b]) + cost[i + 1, b]
                if total < cost[i, a]:
                    cost[i, a] = total
                    best[i, a] = b
    return cost, best


def _check_arguments(n_sigma, n_velocity, x_start, x_end) -> None:
    """Check the grid sizes and the end speeds.

    Raises:
        ModelError: n_sigma not an integer ≥ 1, n_velocity not an integer ≥ 2, or x_start,
            x_end not finite and ≥ 0 [1/s²].
    """
    for name, value, least in (("n_sigma", n_sigma, 1), ("n_velocity", n_velocity, 2)):
        if int(value) != value or value < least:
            raise ModelError(name, value, f"must be an integer ≥ {least}")
    for name, value in (("x_start", x_start), ("x_end", x_end)):
        if not (np.isfinite(value) and value >= 0):
            raise ModelError(name, value, "must be ≥ 0 [1/s²]")


def _check_rest(system, sigma: np.ndarray, samples, limits) -> None:
    """Check that the limits can be met at rest (σ̇ = 0) at every knot.

    Raises:
        InfeasibleError: At the first knot where they cannot, naming the binding rows.
    """
    names = _row_names(limits)
    rest = np.zeros((len(sigma), 1))
    for smp in samples:
        _, _, ilo, ihi, bad, fail = _accel_bounds(smp, limits, rest)
        if fail.any():
            i = int(np.argmax(fail[:, 0]))
            rows = ({int(bad[i, 0])} if bad[i, 0] >= 0
                    else dict.fromkeys((int(ilo[i, 0]), int(ihi[i, 0]))))
            raise _fail(system, sigma[i], " against ".join(names[r] for r in rows),
                        "the limits cannot be met even at rest: a holding torque exceeds "
                        "what the other limits allow")


def _max_velocity_curve(system, sigma: np.ndarray, samples, limits, x_start: float,
                        x_end: float) -> np.ndarray:
    """σ̇_max [1/s] at each knot, shape (N,) (0 at the stops).

    Raises:
        InfeasibleError: x_start or x_end exceeds x_max = σ̇_max² at its end.
    """
    y_max = _max_speed(samples, limits)
    y_max[np.isin(sigma, system.stops)] = 0.0
    for name, value, i in (("x_start", x_start, 0), ("x_end", x_end, -1)):
        if value > y_max[i] ** 2 * (1 + 1e-9):
            raise _fail(system, sigma[i], "the maximum-velocity curve",
                        f"{name} = {value:.6g} 1/s² exceeds x_max = {y_max[i] ** 2:.6g}")
    return y_max


def _velocity_grid(sigma: np.ndarray, samples, limits, y_max: np.ndarray, m: int,
                   x_start: float, x_end: float) -> VelocityGrid:
    """The (σ, σ̇) grid: m levels from 0 to σ̇_max at each knot, and the admissible σ̈.

    The ends and the stops have one level (the ends x_start, x_end [1/s²]); the admissible
    σ̈ at each node come from both coefficient sets of ``samples`` (right, left).
    """
    right_sample, left_sample = samples
    count = np.where(y_max > 0, m, 1)
    count[0] = count[-1] = 1
    y = y_max[:, None] * np.linspace(0.0, 1.0, m)[None, :]
    y[0, 0], y[-1, 0] = np.sqrt(x_start), np.sqrt(x_end)
    dy = np.where(y_max > 0, y_max / (m - 1), 1.0)
    return VelocityGrid(sigma, y, count, dy, *_accel_bounds(right_sample, limits, y)[:2],
                        *_accel_bounds(left_sample, limits, y)[:2])


def _optimal_path(grid: VelocityGrid, best: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The best grid path from the start, following the best successor levels.

    Returns:
        x = σ̇² at each knot [1/s²], shape (N,), and σ̈ on each stage [1/s²], shape (N − 1,).
    """
    sigma = grid.sigma
    level = np.zeros(len(sigma), dtype=np.int64)
    for i in range(len(sigma) - 1):
        level[i + 1] = best[i, level[i]]
    ys = grid.speed[np.arange(len(sigma)), level]
    x = ys * ys
    u = np.diff(x) / (2 * np.diff(sigma))
    return x, u


def solve_dynamic_programming(
    system,
    n_sigma: int = 200,
    n_velocity: int = 200,
    x_start: float = 0.0,
    x_end: float = 0.0,
) -> PhaseSolution:
    """The minimum-time motion on a (σ, σ̇) grid by dynamic programming.

    Args:
        system: The :class:`~coordspace.timing.system.CoupledSystem` (every limit applies,
            velocity-dependent torque limits and viscous friction included).
        n_sigma: Stages of the uniform σ grid (the system's breakpoints and stops are
            added as knots; at the stops σ̇ = 0).
        n_velocity: σ̇ levels per knot, from 0 to the maximum-velocity curve there.
        x_start: σ̇² at σ = 0 [1/s²] (the first knot has this one level).
        x_end: σ̇² at σ = 1 [1/s²] (the last knot has this one level).

    Returns:
        The solution (method "dynamic_programming") with ``max_velocity`` at the knots;
        ``info`` (a :class:`SolutionInfo`) has ``n_sigma``, ``n_velocity`` and
        ``solve_time`` [s]. Its duration converges at first order in Δσ and in Δσ̇ / Δσ
        (see the module notes: take n_velocity several times n_sigma).

    Raises:
        InfeasibleError: No grid path meets the limits (with σ, s1, s2 and the binding
            constraint); on a coarse grid this can happen where a finer one succeeds.
        ModelError: Bad grid sizes or speeds.
    """
    _check_arguments(n_sigma, n_velocity, x_start, x_end)
    start_time = time.perf_counter()
    limits = system.limits
    sigma = _knots(system, int(n_sigma))
    # the end of each stage uses the coefficients of its own piece (left limits)
    samples = (system.evaluate(sigma), system.evaluate(sigma, side="left"))
    _check_rest(system, sigma, samples, limits)
    y_max = _max_velocity_curve(system, sigma, samples, limits, x_start, x_end)
    m = int(n_velocity)
    grid = _velocity_grid(sigma, samples, limits, y_max, m, x_start, x_end)
    cost, best = _solve(grid)
    if not np.isfinite(cost[0, 0]):
        i = _last_reachable(grid)
        raise _fail(system, sigma[i], "the σ̇ grid", "no admissible transition on the "
                    f"grid beyond this knot (n_sigma = {n_sigma}, n_velocity = {n_velocity}"
                    "; a finer grid may succeed)")
    x, u = _optimal_path(grid, best)
    return PhaseSolution(
        "dynamic_programming", sigma, x, u, max_velocity=y_max**2,
        info=SolutionInfo(n_sigma=int(n_sigma), n_velocity=int(m),
                          solve_time=time.perf_counter() - start_time))


def _row_names(limits) -> list[str]:
    m = len(limits.torque_lower)
    names = [f"torque of {limits.joint_name(k)}" for k in range(m)]
    return names + [f"acceleration of {limits.joint_name(k)}" for k in range(m)]


def _fail(system, sigma: float, constraint: str, message: str) -> InfeasibleError:
    cs = system.curve.evaluate(np.array([float(sigma)]))
    return InfeasibleError(message, sigma, float(cs.s1[0]), float(cs.s2[0]), constraint)
