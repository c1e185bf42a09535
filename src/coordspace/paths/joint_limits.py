"""Joint-limit search along an arm path: joint extrema and limit violations, s ∈ [0, 1].

:func:`extremum_grid` adds every interior extremum of every joint to a path's sample grid,
so that each θ_j is monotone between grid points; :func:`limit_violations` reads the
intervals outside the joint limits off that grid and locates their ends. Roots are found by
one vectorised bisection (:func:`bisect`), so the cost is linear in the grid's size.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from coordspace.paths.joint import ArmPath

__all__ = ["JointLimitViolation", "bisect", "extremum_grid", "limit_violations"]

_EPS = float(np.finfo(float).eps)
_MAX_BISECTIONS = 200  # far more than the ~40 that [0, 1] needs down to 1e-15


@dataclass(frozen=True)
class JointLimitViolation:
    """An interval of s where a joint leaves its position limits."""

    joint: int
    s_start: float
    s_end: float
    value: float
    lower: float
    upper: float


def extremum_grid(path: ArmPath) -> np.ndarray:
    """The path's sample grid with every interior extremum of every joint added, shape (M,).

    Between two consecutive points of this grid each θ_j is monotone (as far as the
    sampling resolves sign changes of θ'_j), so extremes and crossings can be read off it.
    A sign change of θ'_j between two grid points is looked for within the smooth piece
    between them: θ'_j at the right end is its left-hand limit there (one floating-point
    step before a breakpoint, where θ' may jump; the jump itself is no extremum inside the
    interval, and the breakpoint is a grid point already). All the roots are found
    together, by one vectorised bisection, so the cost is linear in the grid's size.
    """
    grid = path._sample_grid()
    d = path.evaluate(grid).dq
    d_left = path.evaluate(np.maximum(np.nextafter(grid[1:], -np.inf), 0.0)).dq
    scale = np.max(np.abs(d), axis=0)
    noise = 1e-9 * scale  # rounding noise counts as 0
    sign = np.where(np.abs(d[:-1]) <= noise, 0.0, np.sign(d[:-1]))
    sign_left = np.where(np.abs(d_left) <= noise, 0.0, np.sign(d_left))
    interval, joint = np.nonzero(sign * sign_left < 0)  # (interval, joint) pairs
    if len(interval):

        def slope(x: np.ndarray, k: np.ndarray) -> np.ndarray:
            return path.evaluate(x).dq[np.arange(len(k)), joint[k]]

        extra = bisect(slope, grid[interval], grid[interval + 1],
                       d[interval, joint], d_left[interval, joint], xtol=1e-15)
        grid = np.unique(np.concatenate((grid, extra)))
    return grid


def limit_violations(path: ArmPath, first_only: bool) -> list[JointLimitViolation]:
    """Intervals of s where a joint of ``path`` leaves its limits, only the first if asked.

    As :meth:`ArmPath.joint_limit_violations` describes them (empty when the arm has none).

    Runs of grid points outside a limit are read off :func:`extremum_grid`; their ends are
    then located on the limit by bisection, all together.
    """
    limits = path.arm.joint_limits
    if limits is None:
        return []
    grid = path._extremum_grid()
    q = path.evaluate(grid).q
    last = len(grid) - 1
    runs = []  # (joint, i0, i1, worst, bound, lower, upper)
    for j, (lower, upper) in enumerate(limits):
        qj = q[:, j]
        outside = (qj < lower) | (qj > upper)
        if not outside.any():
            continue
        edges = np.diff(np.concatenate(([0], outside.astype(np.int8), [0])))
        starts = np.flatnonzero(edges == 1)
        ends = np.flatnonzero(edges == -1) - 1
        if first_only:
            starts, ends = starts[:1], ends[:1]
        # extremes over each run: from its start to the next run's, the inside masked
        stop = ends[-1] + 1
        high = np.maximum.reduceat(np.where(outside, qj, -np.inf)[:stop], starts)
        low = np.minimum.reduceat(np.where(outside, qj, np.inf)[:stop], starts)
        worst = np.where(high > upper, high, low)
        bound = np.where(worst > upper, upper, lower)
        runs.extend(zip(itertools.repeat(j), starts, ends, worst, bound,
                        itertools.repeat(lower), itertools.repeat(upper), strict=False))
        if first_only:
            break
    if not runs:
        return []
    # the crossings of the bound, where a run leaves the limits and where it comes back
    joint = np.array([r[0] for r in runs])
    i0 = np.array([r[1] for r in runs])
    i1 = np.array([r[2] for r in runs])
    bound = np.array([r[4] for r in runs])
    s0, s1 = grid[i0].copy(), grid[i1].copy()
    enter, leave = i0 > 0, i1 < last
    lo = np.concatenate((grid[i0[enter] - 1], grid[i1[leave]]))
    hi = np.concatenate((grid[i0[enter]], grid[i1[leave] + 1]))
    which = np.concatenate((np.flatnonzero(enter), np.flatnonzero(leave)))
    if len(which):
        jw, bw = joint[which], bound[which]
        f_lo = np.concatenate((q[i0[enter] - 1, joint[enter]], q[i1[leave], joint[leave]]))
        f_hi = np.concatenate((q[i0[enter], joint[enter]], q[i1[leave] + 1, joint[leave]]))

        def excess(x: np.ndarray, k: np.ndarray) -> np.ndarray:
            return path.evaluate(x).q[np.arange(len(k)), jw[k]] - bw[k]

        roots = bisect(excess, lo, hi, f_lo - bw, f_hi - bw, xtol=1e-14)
        n_enter = int(enter.sum())
        s0[enter], s1[leave] = roots[:n_enter], roots[n_enter:]
    return [JointLimitViolation(int(j), float(a), float(b), float(w), float(lower),
                                float(upper))
            for (j, _, _, w, _, lower, upper), a, b in zip(runs, s0, s1, strict=True)]


def bisect(f, a: np.ndarray, b: np.ndarray, fa: np.ndarray, fb: np.ndarray,
           xtol: float) -> np.ndarray:
    """Roots of f in the brackets [a, b], all together by bisection, shape (N,).

    Args:
        f: ``f(x, k)`` gives f of the brackets ``k`` (indices, shape (M,)) at ``x`` (M,).
        a: Lower ends of the brackets, shape (N,).
        b: Upper ends, b > a, shape (N,).
        fa: f at a, shape (N,).
        fb: f at b, shape (N,); where fa and fb have opposite signs, the bracket holds a
            root (a zero end is returned as it is).
        xtol: Absolute tolerance: each result lies within ``xtol + 4 eps |x|`` of a sign
            change of f (the tolerance of :func:`scipy.optimize.brentq`).

    Returns:
        The end of each final bracket where |f| is smaller.
    """
    a, b = np.array(a, dtype=float), np.array(b, dtype=float)
    fa, fb = np.array(fa, dtype=float), np.array(fb, dtype=float)
    sign_a = np.sign(fa)
    active = np.flatnonzero((b - a > xtol + 4 * _EPS * np.abs(b)) & (fa != 0) & (fb != 0))
    for _ in range(_MAX_BISECTIONS):
        if not len(active):
            break
        mid = 0.5 * (a[active] + b[active])
        fm = f(mid, active)
        sm = np.sign(fm)
        right = sm == sign_a[active]  # the sign change lies in [mid, b]
        ra, rb = active[right], active[~right]
        a[ra], fa[ra] = mid[right], fm[right]
        b[rb], fb[rb] = mid[~right], fm[~right]
        active = active[(b[active] - a[active] > xtol + 4 * _EPS * np.abs(mid)) & (sm != 0)]
    return np.where(np.abs(fb) < np.abs(fa), b, a)
