"""Path validation scales linearly in the number of waypoints and keeps its exact results.

The joint-limit check finds every interior extremum and every limit crossing with one
vectorised bisection; the distance ranges and corners of a path are computed for all its
pieces at once. Each is compared here with the straightforward piece-by-piece (scalar root
finding) computation it replaces, and the number of evaluations is counted on large paths.
"""

from __future__ import annotations

import dataclasses
import itertools
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from coordspace.exceptions import JointLimitError
from coordspace.paths import CartesianPath, JointPath, JointSpacePath
from coordspace.paths.joint import ArmPath
from coordspace.robots import Link, PlanarArm


def arm(joint_limits=None, lengths=(0.5, 0.4)):
    return PlanarArm(links=tuple(Link(length=x, mass=1.0) for x in lengths),
                     torque_limits=tuple(10.0 for _ in lengths), joint_limits=joint_limits,
                     name="arm")


# --------------------------------------------------------------- the scalar reference
def reference_extremum_grid(path: ArmPath) -> np.ndarray:
    """The sample grid plus a scalar brentq root of θ'_j at each sign change between samples.

    The derivatives at a breakpoint are those of the following piece: where θ' jumps there
    the root search converges onto the breakpoint itself (no extremum is lost).
    """
    grid = path._sample_grid()
    d = path.evaluate(grid).dq
    scale = np.max(np.abs(d), axis=0)
    extra = []
    for j in range(path.arm.n_joints):
        dj = np.where(np.abs(d[:, j]) <= 1e-9 * scale[j], 0.0, d[:, j])
        for i in np.flatnonzero(np.sign(dj[:-1]) * np.sign(dj[1:]) < 0):
            extra.append(brentq(lambda x, j=j: float(path.evaluate(x).dq[j]),
                                grid[i], grid[i + 1], xtol=1e-15))
    return np.unique(np.concatenate((grid, extra)))


def reference_violations(path: ArmPath) -> list[tuple]:
    """(joint, s_start, s_end, worst) of each violation, interval by interval, by brentq."""
    grid = reference_extremum_grid(path)
    q = path.evaluate(grid).q
    out = []
    for j, (lower, upper) in enumerate(path.arm.joint_limits):
        outside = (q[:, j] < lower) | (q[:, j] > upper)
        i = 0
        while i < len(grid):
            if not outside[i]:
                i += 1
                continue
            k = i
            while k + 1 < len(grid) and outside[k + 1]:
                k += 1
            seg = q[i:k + 1, j]
            worst = float(seg.max() if seg.max() > upper else seg.min())
            bound = upper if worst > upper else lower

            def cross(a, b, j=j, bound=bound):
                return brentq(lambda x: float(path.evaluate(x).q[j]) - bound, a, b, xtol=1e-14)

            s0 = grid[i] if i == 0 else cross(grid[i - 1], grid[i])
            s1 = grid[k] if k == len(grid) - 1 else cross(grid[k], grid[k + 1])
            out.append((j, s0, s1, worst))
            i = k + 1
    return out


def random_path(rng, blended: bool) -> CartesianPath:
    n = int(rng.integers(2, 14))
    t = np.sort(rng.random(n))
    t[0], t[-1] = 0.0, 1.0
    a, b = np.array([0.7, 0.3]), np.array([0.51, -0.24])
    pts = a + t[:, None] * (b - a) + rng.normal(0.0, 0.03, (n, 2))
    path = CartesianPath.from_waypoints(pts)
    return path.with_blends(0.02).path if blended else path


@pytest.mark.parametrize("seed", range(6))
def test_joint_limit_check_matches_the_scalar_reference(seed):
    rng = np.random.default_rng(seed)
    path = random_path(rng, blended=bool(seed % 2))
    free = JointPath(arm(), path)
    (a0, b0), (a1, b1) = free.joint_ranges()
    limits = ((a0 + rng.uniform(-0.05, 0.4) * (b0 - a0), b0 - rng.uniform(-0.05, 0.4) * (b0 - a0)),
              (a1 + rng.uniform(0.0, 0.4) * (b1 - a1), b1 - rng.uniform(0.0, 0.4) * (b1 - a1)))
    jp = JointPath(dataclasses.replace(free.arm, joint_limits=limits), path, check_limits=False)
    np.testing.assert_allclose(jp.joint_ranges(),
                               np.sort(reference_extremum_grid_ranges(jp), axis=1), atol=1e-14)
    got = [(v.joint, v.s_start, v.s_end, v.value) for v in jp.joint_limit_violations()]
    expected = reference_violations(jp)
    assert len(got) == len(expected)
    for g, e in zip(got, expected, strict=True):
        assert g[0] == e[0]
        np.testing.assert_allclose(g[1:], e[1:], rtol=0, atol=1e-13)
    if got:
        with pytest.raises(JointLimitError) as info:
            jp.check_joint_limits()
        first = jp.joint_limit_violations()[0]
        assert (info.value.joint, info.value.s_start, info.value.s_end, info.value.value) == (
            first.joint, first.s_start, first.s_end, first.value)


def reference_extremum_grid_ranges(path):
    q = path.evaluate(reference_extremum_grid(path)).q
    return np.stack((q.min(axis=0), q.max(axis=0)), axis=1)


def test_joint_space_path_matches_the_scalar_reference():
    rng = np.random.default_rng(7)
    for _ in range(5):
        pts = rng.uniform(-3.0, 3.0, (int(rng.integers(2, 30)), 2))
        jp = JointSpacePath(arm(((-1.0, 1.2), (-0.5, 2.0))), pts, check_limits=False)
        got = [(v.joint, v.s_start, v.s_end, v.value) for v in jp.joint_limit_violations()]
        expected = reference_violations(jp)
        assert [g[0] for g in got] == [e[0] for e in expected]
        np.testing.assert_allclose([g[1:] for g in got], [e[1:] for e in expected], atol=1e-13)


def test_an_extremum_next_to_a_jump_of_the_slope_is_found():
    # θ2 grows as the tip nears the base. Segment 1, shorter than the sample spacing, passes
    # closest to the base in its middle (a maximum of θ2); at its end the path turns towards
    # the base again, so θ2' of the following piece is positive at both ends of segment 1 and
    # only the slope one step before its end (negative) shows the maximum inside.
    eps = 5e-5
    path = CartesianPath.from_waypoints([(0.8, -0.001), (0.3, -eps), (0.3, eps), (0.25, 0.0)])
    free = JointPath(arm(), path)
    start, end = path.breakpoints[1:3]
    peak, at_end = float(free.q(0.5 * (start + end))[1]), float(free.q(end)[1])
    assert peak - at_end == pytest.approx(1.04e-8, rel=1e-2)
    upper = 0.5 * (peak + at_end)
    jp = JointPath(dataclasses.replace(free.arm, joint_limits=((-10.0, 10.0), (-3.0, upper))),
                   path, check_limits=False)
    first, second = jp.joint_limit_violations()
    assert start < first.s_start < first.s_end < end
    assert first.value == pytest.approx(peak, abs=1e-15)
    assert second.s_end == 1.0
    # the scalar reference, sampling the following piece's slope at breakpoints, misses it
    assert len(reference_violations(jp)) == 1
    with pytest.raises(JointLimitError) as info:
        jp.check_joint_limits()
    assert info.value.s_start == first.s_start


# --------------------------------------------------------------- linear cost on large paths
def zigzag(n: int, amplitude: float = 0.005) -> CartesianPath:
    a, b = np.array([0.7, 0.3]), np.array([0.51, -0.24])
    t = np.linspace(0.0, 1.0, n)
    normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
    return CartesianPath.from_waypoints(
        a + t[:, None] * (b - a) + amplitude * ((np.arange(n) % 2) - 0.5)[:, None] * normal)


def wave(n: int) -> CartesianPath:
    a, b = np.array([0.7, 0.3]), np.array([0.51, -0.24])
    t = np.linspace(0.0, 1.0, n)
    normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
    return CartesianPath.from_waypoints(
        a + t[:, None] * (b - a) + 0.05 * np.sin(6 * np.pi * t)[:, None] * normal)


class Counting:
    """Counts JointPath.evaluate calls and the points evaluated."""

    def __init__(self, monkeypatch):
        self.calls = self.points = 0
        original = JointPath.evaluate

        def evaluate(path, s):
            self.calls += 1
            self.points += int(np.size(s))
            return original(path, s)

        monkeypatch.setattr(JointPath, "evaluate", evaluate)


@pytest.mark.parametrize("make", [zigzag, wave])
def test_limit_check_of_10000_waypoints_costs_a_few_passes_over_the_grid(make, monkeypatch):
    path = make(10_000)
    free = JointPath(arm(), path)
    (a0, b0), (a1, b1) = free.joint_ranges()
    limits = ((a0 + 0.3 * (b0 - a0), b0 + 1.0), (a1 - 1.0, b1 - 0.3 * (b1 - a1)))
    tight = dataclasses.replace(free.arm, joint_limits=limits)
    counter = Counting(monkeypatch)
    with pytest.raises(JointLimitError) as info:
        JointPath(tight, path)
    grid_size = len(np.unique(np.concatenate((np.linspace(0, 1, 2049), path.breakpoints))))
    # two passes for the slopes, one per bisection step (about 40 to 1e-15) and a few more
    assert counter.calls <= 100
    assert counter.points <= 6 * grid_size + 100 * 2 * 10_000
    err = info.value
    # all violations: each starts and ends on the limit, and is outside in between; the
    # error reports the first
    jp = JointPath(tight, path, check_limits=False)
    violations = jp.joint_limit_violations()
    assert {v.joint for v in violations} == {0, 1}
    first = violations[0]
    assert (err.joint, err.s_start, err.s_end, err.value) == (
        first.joint, first.s_start, first.s_end, first.value)
    for v in violations:
        bound = v.upper if v.value > v.upper else v.lower
        for s in (v.s_start, v.s_end):
            if 0.0 < s < 1.0:
                assert float(jp.q(s)[v.joint]) == pytest.approx(bound, abs=1e-12)
        inside = np.linspace(v.s_start, v.s_end, 7)[1:-1]
        qj = jp.q(inside)[:, v.joint]
        assert np.all((qj < v.lower) | (qj > v.upper))


def test_joint_ranges_of_10000_waypoints_against_every_vertex():
    path = wave(10_000)
    jp = JointPath(arm(), path)
    s = np.unique(np.concatenate((np.linspace(0.0, 1.0, 100_001), path.breakpoints)))
    q = jp.q(s)
    ranges = jp.joint_ranges()
    np.testing.assert_allclose(ranges[:, 0], q.min(axis=0), atol=1e-9)
    np.testing.assert_allclose(ranges[:, 1], q.max(axis=0), atol=1e-9)
    assert np.all(ranges[:, 0] <= q.min(axis=0) + 1e-15)
    assert np.all(ranges[:, 1] >= q.max(axis=0) - 1e-15)


# --------------------------------------------------------------- distance ranges, corners
def reference_distance_range(path, point):
    best = (math.inf, -math.inf, 0.0, 0.0)
    cum = np.concatenate(([0.0], np.cumsum([p.length for p in path.pieces])))
    dmin, dmax, smin, smax = best
    for k, piece in enumerate(path.pieces):
        lo, hi, ell_lo, ell_hi = piece.distance_range(point)
        if lo < dmin:
            dmin, smin = lo, (cum[k] + ell_lo) / cum[-1]
        if hi > dmax:
            dmax, smax = hi, (cum[k] + ell_hi) / cum[-1]
    return dmin, dmax, smin, smax


def reference_distance_ranges(path, point, chunks):
    out = []
    for piece in path.pieces:
        for lo, hi in itertools.pairwise(np.linspace(0.0, piece.length, chunks + 1)):
            out.append(piece.sub(lo, hi).distance_range(point)[:2])
    return np.array(out)


def reference_corners(path):
    out = []
    for k in range(1, len(path.pieces)):
        t0, t1 = path.pieces[k - 1].end_tangent, path.pieces[k].start_tangent
        angle = math.atan2(t0[0] * t1[1] - t0[1] * t1[0], float(np.dot(t0, t1)))
        if abs(angle) > 1e-9:
            out.append(path.breakpoints[k])
    return np.array(out)


@pytest.mark.parametrize("seed", range(4))
def test_vectorised_distance_ranges_and_corners_match_piece_by_piece(seed):
    rng = np.random.default_rng(seed)
    for trial in range(25):
        pts = rng.uniform(-1.0, 1.0, (int(rng.integers(2, 10)), 2))
        if trial % 5 == 0 and len(pts) > 3:  # collinear waypoints: no corner there
            pts[2] = pts[1] + 0.5 * (pts[1] - pts[0])
        path = CartesianPath.from_waypoints(pts)
        if trial % 2:
            path = path.with_blends(float(rng.uniform(0.01, 0.3))).path
        points = [rng.uniform(-1.5, 1.5, 2), np.asarray(path.pieces[0].start)]
        points += [np.asarray(p.center) for p in path.pieces if hasattr(p, "center")][:1]
        for point in points:
            np.testing.assert_allclose(path.distance_range(point),
                                       reference_distance_range(path, point), atol=1e-14)
            np.testing.assert_allclose(path.distance_ranges(point, 8),
                                       reference_distance_ranges(path, point, 8), atol=1e-14)
        np.testing.assert_array_equal(path.corners, reference_corners(path))


def test_piece_distance_ranges_of_large_paths_in_one_pass():
    path = zigzag(10_000, amplitude=0.01).with_blends(0.002).path
    assert sum(hasattr(p, "center") for p in path.pieces) > 5_000
    ranges = path.distance_ranges((0.0, 0.0), 64)
    assert ranges.shape == (len(path.pieces) * 64, 2)
    assert np.all(ranges[:, 0] <= ranges[:, 1])
    dmin, dmax, _, _ = path.distance_range((0.0, 0.0))
    assert ranges[:, 0].min() == pytest.approx(dmin, abs=1e-15)
    assert ranges[:, 1].max() == pytest.approx(dmax, abs=1e-15)
