r"""Cubic splines in σ of a coupled system's coefficients, for the phase-plane kernels.

The coefficients come from one vectorised :meth:`CoupledSystem.evaluate` on a grid and are
interpolated by not-a-knot cubic splines, one spline per smooth piece of the curve (between
the σ breakpoints, where they may jump), so that the kernels never call numpy per step.
Coulomb friction, whose sign jumps where a joint turns, is left out of c; the constraint rows
of :mod:`~coordspace.timing.phase_plane` add it back.

The splines are the tuple ``(table, lo, step, first, count)`` of :func:`build_splines`, the
first five entries of a phase-plane model. For M joints the F = 6M + 2 fields are a, b, c
(without Coulomb friction), v, q', q'' of every joint and s' of both robots, in that order.
"""

from __future__ import annotations

import dataclasses

import numba as nb
import numpy as np

__all__ = ["build_splines", "coulomb_friction", "field_slope", "fields", "sigma_breakpoints"]


def sigma_breakpoints(system) -> np.ndarray:
    """σ where the coefficients may jump (:attr:`CoupledSystem.breakpoints`), merged.

    Breakpoints closer than 1e-9 are merged (the first is kept), so that every smooth piece
    has a width the splines can resolve.

    Returns:
        Sorted breakpoints from 0 to 1, shape (B,).
    """
    pts = np.asarray(system.breakpoints, dtype=float)
    keep = np.concatenate(([True], np.diff(pts) > 1e-9))
    out = pts[keep]
    out[-1] = 1.0
    return out


def coulomb_friction(system) -> np.ndarray:
    """Coulomb friction of every joint [N m], shape (M,)."""
    return np.concatenate([np.asarray(arm.coulomb_friction, dtype=float) for arm in system.arms])


def build_splines(system, grid_points: int = 400):
    """Spline tables of the coefficients, one spline per smooth piece of the curve.

    Args:
        system: The :class:`~coordspace.timing.system.CoupledSystem`.
        grid_points: Number of σ samples over [0, 1] (shared among the smooth pieces).

    Returns:
        ``(splines, sample, breaks)``: the tuple ``(table, lo, step, first, count)`` (the
        coefficients of all the pieces' intervals, shape (R, F, 4), and per piece its first
        σ, grid step, first interval and number of intervals), the :class:`SystemSample` at
        the grid (one vectorised evaluation) and the σ breakpoints.
    """
    breaks = sigma_breakpoints(system)
    widths = np.diff(breaks)
    counts = np.maximum(8, np.ceil(widths * grid_points).astype(int))
    grids = [np.linspace(a, b, n + 1) for a, b, n in zip(breaks[:-1], breaks[1:], counts,
                                                             strict=True)]
    evaluate_at = np.concatenate([g.copy() for g in grids])
    ends = np.cumsum([len(g) for g in grids]) - 1
    sample = system.evaluate(evaluate_at)
    if len(ends) > 1:  # the last point of each piece but the last: its left-hand side
        left = system.evaluate(evaluate_at[ends[:-1]], side="left")
        sample = _replace_rows(sample, ends[:-1], left)
    smooth_c = sample.c - coulomb_friction(system) * np.sign(sample.dq)
    values = np.concatenate((sample.a, sample.b, smooth_c, sample.v, sample.dq, sample.ddq,
                             sample.ds), axis=1)
    coef, first = [], [0]
    start = 0
    for g in grids:
        coef.append(_not_a_knot(values[start:start + len(g)], g[1] - g[0]))
        first.append(first[-1] + len(g) - 1)
        start += len(g)
    table = np.ascontiguousarray(np.concatenate(coef, axis=0))
    splines = (table, np.array([g[0] for g in grids]), np.array([g[1] - g[0] for g in grids]),
               np.array(first[:-1], dtype=np.int64),
               np.array([len(g) - 1 for g in grids], dtype=np.int64))
    return splines, sample, breaks


def _replace_rows(sample, rows: np.ndarray, other):
    """``sample`` with the rows ``rows`` of every per-point field taken from ``other``."""
    out = {}
    for f in dataclasses.fields(sample):
        value = getattr(sample, f.name).copy()
        value[rows] = getattr(other, f.name)
        out[f.name] = value
    return type(sample)(**out)


@nb.njit(cache=True)
def _not_a_knot(y, h):
    """Not-a-knot cubic spline of samples y (n+1, F) on a uniform grid of step h, n ≥ 4.

    Returns:
        Coefficients (n, F, 4) of d³, d², d, 1 with d = σ − σ_i on each interval.
    """
    n = y.shape[0] - 1
    nf = y.shape[1]
    out = np.empty((n, nf, 4))
    mm = np.empty(n + 1)
    rhs = np.empty(n + 1)
    cp = np.empty(n + 1)
    for k in range(nf):
        for i in range(1, n):
            rhs[i] = 6.0 * (y[i + 1, k] - 2.0 * y[i, k] + y[i - 1, k]) / (h * h)
        # with uniform steps the not-a-knot ends reduce to 6 M_1 = r_1, 6 M_{n-1} = r_{n-1}
        mm[1] = rhs[1] / 6.0
        mm[n - 1] = rhs[n - 1] / 6.0
        # M_{i-1} + 4 M_i + M_{i+1} = r_i for i = 2 … n−2 (Thomas algorithm)
        if n - 2 >= 2:
            rhs[2] -= mm[1]
            rhs[n - 2] -= mm[n - 1]
            cp[2] = 0.25
            rhs[2] /= 4.0
            for i in range(3, n - 1):
                den = 4.0 - cp[i - 1]
                cp[i] = 1.0 / den
                rhs[i] = (rhs[i] - rhs[i - 1]) / den
            mm[n - 2] = rhs[n - 2]
            for i in range(n - 3, 1, -1):
                mm[i] = rhs[i] - cp[i] * mm[i + 1]
        mm[0] = 2.0 * mm[1] - mm[2]
        mm[n] = 2.0 * mm[n - 1] - mm[n - 2]
        for i in range(n):
            out[i, k, 0] = (mm[i + 1] - mm[i]) / (6.0 * h)
            out[i, k, 1] = 0.5 * mm[i]
            out[i, k, 2] = (y[i + 1, k] - y[i, k]) / h - h * (2.0 * mm[i] + mm[i + 1]) / 6.0
            out[i, k, 3] = y[i, k]
    return out


@nb.njit(cache=True)
def fields(model, sigma, out):
    """Interpolated a, b, c (no Coulomb), v, q', q'' of every joint and s' of both robots."""
    table, lo, step = model.table, model.piece_start, model.piece_step
    first, count = model.piece_first, model.piece_count
    p = 0
    while p < len(lo) - 1 and sigma >= lo[p + 1]:
        p += 1
    i = int((sigma - lo[p]) / step[p])
    i = min(max(i, 0), count[p] - 1)
    d = sigma - (lo[p] + i * step[p])
    row = first[p] + i
    for f in range(table.shape[1]):
        out[f] = ((table[row, f, 0] * d + table[row, f, 1]) * d + table[row, f, 2]) * d \
            + table[row, f, 3]


@nb.njit(cache=True)
def field_slope(model, sigma, k):
    """d/dσ of field k at σ (from its spline)."""
    table, lo, step = model.table, model.piece_start, model.piece_step
    first, count = model.piece_first, model.piece_count
    p = 0
    while p < len(lo) - 1 and sigma >= lo[p + 1]:
        p += 1
    i = min(max(int((sigma - lo[p]) / step[p]), 0), count[p] - 1)
    d = sigma - (lo[p] + i * step[p])
    row = first[p] + i
    return (3.0 * table[row, k, 0] * d + 2.0 * table[row, k, 1]) * d + table[row, k, 2]
