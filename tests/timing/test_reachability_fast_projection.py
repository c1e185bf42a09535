"""The O(M) stage projection (``project_fast``) against the O(M²) pairing and an LP solver.

``project_fast`` must return :func:`project`'s numbers bit for bit (ends, tolerances, hi_own,
emptiness and the binding half-planes) on any stage, including degenerate ones: parallel and
duplicated half-planes, several lines through one vertex, rows with α = 0 or β = 0, empty
stages. Sequences of slowly changing stages exercise its start from the last stage's pair;
scipy's LP solver checks what both compute.
"""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from coordspace.timing.reachability_kernels import (
    KnotRows,
    RowCoefficients,
    add_plane,
    add_rows,
    half_planes,
    own_planes,
)
from coordspace.timing.reachability_planes import (
    NEXT_LOWER,
    NEXT_UPPER,
    project,
    project_fast,
)

SIZE = 128


def _fill(planes, alpha, beta, gamma, magnitude=None):
    n = len(alpha)
    planes.alpha[:n], planes.beta[:n], planes.gamma[:n] = alpha, beta, gamma
    planes.magnitude[:n] = np.abs(gamma) + 1.0 if magnitude is None else magnitude
    planes.zero[:n] = 1e-12 * np.max(np.abs(alpha), initial=0.0)
    planes.tag[:n] = np.arange(n)
    return n


def _same(planes_a, result_a, planes_b, result_b):
    """Both results equal bit for bit (NaN = NaN), and their binding half-planes."""
    values = np.array(result_a[:5], dtype=float), np.array(result_b[:5], dtype=float)
    return (np.array_equal(values[0], values[1], equal_nan=True)
            and np.array_equal(values[0].view(np.int64), values[1].view(np.int64))
            and result_a[5] == result_b[5]
            and np.array_equal(planes_a.binding, planes_b.binding))


def _stage(rng, n_rows, kind):
    """A random stage: half-planes through or near a feasible point, made degenerate by kind."""
    u0, x0 = rng.normal(), rng.uniform(0.1, 10.0)
    alpha, beta = rng.normal(size=n_rows), rng.normal(size=n_rows)
    slack = rng.exponential(size=n_rows)
    if kind in ("ties", "parallel", "empty"):
        slack[rng.random(n_rows) < 0.3] = 0.0  # several lines through the point
    if kind == "parallel":  # duplicated, scaled and opposite rows
        k = n_rows // 3
        alpha[:k], beta[:k], slack[:k] = alpha[k:2 * k], beta[k:2 * k], slack[k:2 * k]
        alpha[2 * k:3 * k], beta[2 * k:3 * k] = -3.0 * alpha[:k], -3.0 * beta[:k]
    if kind == "zeros":
        alpha[rng.random(n_rows) < 0.2] = 0.0
        beta[rng.random(n_rows) < 0.2] = 0.0
    gamma = alpha * u0 + beta * x0 + slack
    if kind == "empty":
        gamma[rng.integers(n_rows)] -= rng.choice([1e-13, 1e-6, 1.0])
    alpha = np.append(alpha, [0.0, 0.0])  # x ≥ 0, x ≤ x_max
    beta = np.append(beta, [-1.0, 1.0])
    gamma = np.append(gamma, [0.0, x0 * rng.choice([0.5, 2.0, 1e6])])
    return alpha, beta, gamma


KINDS = ("generic", "ties", "parallel", "zeros", "empty")


@pytest.mark.parametrize("kind", KINDS)
def test_random_stages_bit_for_bit(kind):
    rng = np.random.default_rng(KINDS.index(kind))
    fast, brute = half_planes(SIZE), half_planes(SIZE)
    certified = 0
    for trial in range(400):
        alpha, beta, gamma = _stage(rng, int(rng.integers(2, 100)), kind)
        n = _fill(fast, alpha, beta, gamma)
        _fill(brute, alpha, beta, gamma)
        n_own = int(rng.integers(1, n + 1))
        if trial % 2:  # a stale or foreign start
            fast.hint[:] = rng.integers(-1, n, size=6)
        expected = project(brute, n, n_own)
        got = project_fast(fast, n, n_own)
        assert _same(fast, got, brute, expected), (trial, got, expected)
        certified += bool(fast.hint[0] >= 0)
    if kind == "generic":
        assert certified > 200  # the linear path, not the fallback, made most of them


def _sequence_rows(rng, n_knots, n_rows):
    """Rows varying smoothly along the knots (torque-like: ℓ ≤ A u + B x + C ≤ h)."""
    t = np.linspace(0.0, 1.0, n_knots)[:, None]
    phase = rng.uniform(0, 2 * np.pi, size=(3, n_rows))
    accel = np.sin(3 * t + phase[0]) + 0.2 * rng.normal(size=n_rows)
    speed = np.cos(2 * t + phase[1])
    offset = 0.3 * np.sin(t + phase[2])
    accel[:, 0] = 0.0  # a row of x alone
    speed[:, 1] = 0.0  # a pure acceleration limit
    accel[:, 3], speed[:, 3], offset[:, 3] = accel[:, 2], speed[:, 2], offset[:, 2]  # a twin
    upper = np.full((n_knots, n_rows), 2.0)
    lower = -upper
    lower[:, 4] = -np.inf  # one-sided
    none = ~(np.isfinite(lower) | np.isfinite(upper))
    zero = 1e-12 * np.max(np.where(none, 0.0, np.abs(accel)), axis=0, initial=0.0)
    right = RowCoefficients(accel, speed, offset)
    return KnotRows(right, right, lower, upper, np.full(n_knots, 50.0), zero,
                    1e-12 * np.max(np.abs(speed), axis=0))


@pytest.mark.parametrize("interpolation", [True, False])
def test_backward_pass_stages_bit_for_bit(interpolation):
    """Stage by stage as the backward pass builds them, the next set from the pairing."""
    rng = np.random.default_rng(7)
    n_knots, n_rows = 400, 12 if interpolation else 24  # 600-700 pairs a stage
    rows = _sequence_rows(rng, n_knots, n_rows)
    sigma = np.linspace(0.0, 1.0, n_knots)
    fast, brute = half_planes(4 * n_rows + 4), half_planes(4 * n_rows + 4)
    lo, hi = 0.0, 0.0
    certified = 0
    for i in range(n_knots - 2, -1, -1):
        two_delta = 2.0 * (sigma[i + 1] - sigma[i])
        for planes in (fast, brute):
            n_own = n = own_planes(planes, i, rows)
            if interpolation:
                n = add_rows(planes, n, i + 1, rows.left, rows, two_delta, 1)
            n = add_plane(planes, n, -two_delta, -1.0, -lo, NEXT_LOWER)
            n = add_plane(planes, n, two_delta, 1.0, hi, NEXT_UPPER)
        expected = project(brute, n, n_own)
        got = project_fast(fast, n, n_own)
        assert _same(fast, got, brute, expected), (i, got, expected)
        certified += bool(fast.hint[0] >= 0)
        assert not expected[5]
        lo, hi = expected[0], expected[1]
    assert certified > 0.9 * (n_knots - 1)


def _extreme_x(alpha, beta, gamma, count, sign):
    """max (sign 1) or min (−1) of x over the first count half-planes, by linprog."""
    res = linprog([0.0, -sign], A_ub=np.stack((alpha[:count], beta[:count]), axis=1),
                  b_ub=gamma[:count], bounds=[(None, None), (None, None)], method="highs")
    return sign * -res.fun if res.status == 0 else (np.inf if res.status == 3 else np.nan)


@pytest.mark.parametrize("kind", ("generic", "ties", "parallel"))
def test_against_linprog(kind):
    rng = np.random.default_rng(11 + KINDS.index(kind))
    planes = half_planes(SIZE)
    solved = 0
    for _ in range(60):
        alpha, beta, gamma = _stage(rng, int(rng.integers(40, 100)), kind)
        n = _fill(planes, alpha, beta, gamma)
        n_own = n - int(rng.integers(0, 6))
        lo, hi, _, _, hi_own, empty = project_fast(planes, n, n_own)
        if empty:  # x_max below the rows' point
            assert np.isnan(_extreme_x(alpha, beta, gamma, n, 1.0))
            continue
        solved += 1
        scale = 1.0 + abs(hi)
        assert hi == pytest.approx(_extreme_x(alpha, beta, gamma, n, 1.0), rel=1e-7, abs=1e-9)
        assert lo == pytest.approx(max(0.0, _extreme_x(alpha, beta, gamma, n, -1.0)),
                                   abs=1e-7 * scale)
        own = _extreme_x(alpha, beta, gamma, n_own, 1.0)
        if np.isfinite(own):
            assert hi_own == pytest.approx(own, rel=1e-7, abs=1e-9)
        else:
            assert hi_own == np.inf
    assert solved > 20
