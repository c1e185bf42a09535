"""Cartesian paths of lines and arcs, parameterised by normalised arc length."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from coordspace.exceptions import PathError
from coordspace.paths import Arc, CartesianPath, Line

H = 1e-6


def circumcentre(p0, p1, p2):
    """Centre equidistant from three points: solve 2 (p_k - p0)·c = |p_k|² - |p0|²."""
    p0, p1, p2 = (np.asarray(p, dtype=float) for p in (p0, p1, p2))
    a = 2 * np.array([p1 - p0, p2 - p0])
    b = np.array([p1 @ p1 - p0 @ p0, p2 @ p2 - p0 @ p0])
    return np.linalg.solve(a, b)


def interior_samples(path, rng, count=200, gap=1e-4):
    """Random s in (0, 1), at least ``gap`` away from every breakpoint."""
    s = rng.uniform(0.0, 1.0, 20 * count)
    bp = path.breakpoints
    keep = np.min(np.abs(s[:, None] - bp[None, :]), axis=1) > gap
    return s[keep][:count]


def random_polyline(rng, k):
    pts = rng.uniform(-2.0, 2.0, (k, 2))
    return pts


def moves_path():
    # line, then an arc tangent to it, then a line leaving the arc at an angle,
    # then an arc that is not tangent
    c, r = np.array([1.0, 1.0]), 1.0
    via = c + r * np.array([math.sin(math.pi / 4), -math.cos(math.pi / 4)])
    moves = [
        ("line", (1.0, 0.0)),
        ("arc", tuple(via), (2.0, 1.0)),
        ("line", (2.5, 2.0)),
        ("arc", (2.0, 2.7), (1.0, 2.2)),
    ]
    return CartesianPath.from_moves((0.0, 0.0), moves)


def check_derivatives(path, rng):
    s = interior_samples(path, rng)
    smp = path.evaluate(s)
    assert smp.position.shape == smp.first.shape == smp.second.shape == (len(s), 2)
    big = path.length
    fd1 = (path.position(s + H) - path.position(s - H)) / (2 * H)
    np.testing.assert_allclose(smp.first, fd1, rtol=0, atol=1e-6 * big)
    fd2 = (path.evaluate(s + H).first - path.evaluate(s - H).first) / (2 * H)
    np.testing.assert_allclose(smp.second, fd2, rtol=0, atol=1e-6 * big**2)
    h = 1e-4
    fd2p = (path.position(s + h) - 2 * path.position(s) + path.position(s - h)) / h**2
    np.testing.assert_allclose(smp.second, fd2p, rtol=0, atol=1e-4 * big**2)


# ------------------------------------------------------------------- polylines
@pytest.mark.parametrize("seed", range(5))
def test_polyline_derivatives_length_and_breakpoints(seed):
    rng = np.random.default_rng(seed)
    pts = random_polyline(rng, 2 + seed)
    path = CartesianPath.from_waypoints(pts)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    total = seg.sum()
    assert path.length == pytest.approx(total, rel=1e-14)
    np.testing.assert_allclose(path.breakpoints,
                               np.concatenate(([0.0], np.cumsum(seg))) / total,
                               rtol=0, atol=1e-15)
    assert path.breakpoints[0] == 0.0
    assert path.breakpoints[-1] == 1.0
    np.testing.assert_allclose(path.position(path.breakpoints), pts, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(path.position(0.0), pts[0])
    np.testing.assert_allclose(path.position(1.0), pts[-1], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(path.start, pts[0])
    np.testing.assert_array_equal(path.end, pts[-1])
    check_derivatives(path, rng)
    s = np.concatenate((np.linspace(0, 1, 501), path.breakpoints))
    smp = path.evaluate(s)
    np.testing.assert_allclose(np.linalg.norm(smp.first, axis=1), total, rtol=1e-12)
    np.testing.assert_array_equal(smp.second, 0.0)
    # the first derivative between two breakpoints points along that segment
    mid = (path.breakpoints[:-1] + path.breakpoints[1:]) / 2
    np.testing.assert_allclose(path.evaluate(mid).first,
                               np.diff(pts, axis=0) / seg[:, None] * total, rtol=0,
                               atol=1e-12 * total)


def test_polyline_corners():
    pts = np.array([[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 3.0], [2.0, 2.0],
                    [0.5, 0.5]])
    path = CartesianPath.from_waypoints(pts)
    bp = path.breakpoints
    # straight on at 1 and 3; a 90° turn at 2, a reversal at 4, a 135° turn at 5
    np.testing.assert_array_equal(path.corners, bp[[2, 4, 5]])
    straight = CartesianPath.from_waypoints([[0, 0], [1, 1], [3, 3]])
    assert straight.corners.shape == (0,)


def test_scalar_and_vector_evaluation_agree():
    path = moves_path()
    s = np.linspace(0, 1, 37)
    smp = path.evaluate(s)
    for i in (0, 5, 17, 36):
        one = path.evaluate(float(s[i]))
        assert one.position.shape == (2,)
        np.testing.assert_array_equal(one.position, smp.position[i])
        np.testing.assert_array_equal(one.first, smp.first[i])
        np.testing.assert_array_equal(one.second, smp.second[i])


# ------------------------------------------------------------------- moves and arcs
def test_moves_path_derivatives_endpoints_corners():
    rng = np.random.default_rng(42)
    path = moves_path()
    assert [type(p) for p in path.pieces] == [Line, Arc, Line, Arc]
    check_derivatives(path, rng)
    np.testing.assert_array_equal(path.position(0.0), [0.0, 0.0])
    np.testing.assert_allclose(path.position(1.0), [1.0, 2.2], rtol=0, atol=1e-12)
    # breakpoints land on the move targets
    np.testing.assert_allclose(path.position(path.breakpoints),
                               [[0, 0], [1, 0], [2, 1], [2.5, 2.0], [1.0, 2.2]],
                               rtol=0, atol=1e-12)
    # the arc continues the first line tangentially: not a corner; the others are
    np.testing.assert_allclose(path.corners, path.breakpoints[[2, 3]], rtol=0, atol=0)
    # length: 1 + quarter circle + line + second arc
    arc2 = path.pieces[3]
    expected = 1.0 + math.pi / 2 + math.hypot(0.5, 1.0) + arc2.length
    assert path.length == pytest.approx(expected, rel=1e-13)
    s = np.concatenate((np.linspace(0, 1, 1001), path.breakpoints))
    smp = path.evaluate(s)
    np.testing.assert_allclose(np.linalg.norm(smp.first, axis=1), path.length, rtol=1e-12)
    # on the quarter arc, |G''| = L² / R and G'' points at the centre
    b = path.breakpoints
    s_arc = np.linspace(b[1], b[2], 50)[1:-1]
    arc = path.evaluate(s_arc)
    np.testing.assert_allclose(np.linalg.norm(arc.second, axis=1), path.length**2 / 1.0,
                               rtol=1e-12)
    to_centre = np.array([1.0, 1.0]) - arc.position
    np.testing.assert_allclose(arc.second, to_centre * path.length**2, rtol=0, atol=1e-10)


def test_tangent_arc_after_line_not_a_corner_and_reverse_is():
    # clockwise arc continuing a line heading +x, with centre below the line
    c = np.array([1.0, -1.0])
    via = c + np.array([math.sin(0.5), math.cos(0.5)])
    end = c + np.array([math.sin(1.2), math.cos(1.2)])
    tangent = CartesianPath.from_moves((0.0, 0.0), [("line", (1.0, 0.0)),
                                                     ("arc", tuple(via), tuple(end))])
    assert tangent.pieces[1].sweep < 0
    assert tangent.corners.shape == (0,)
    np.testing.assert_allclose(tangent.pieces[1].center, c, rtol=0, atol=1e-12)
    # the same arc traversed after a line coming from the other side is a corner
    kinked = CartesianPath.from_moves((2.0, 0.0), [("line", (1.0, 0.0)),
                                                    ("arc", tuple(via), tuple(end))])
    np.testing.assert_allclose(kinked.corners, [kinked.breakpoints[1]], rtol=0, atol=0)


@st.composite
def three_points(draw):
    coords = st.floats(-3.0, 3.0)
    pts = [np.array([draw(coords), draw(coords)]) for _ in range(3)]
    d1, d2 = pts[1] - pts[0], pts[2] - pts[0]
    scale = max(np.linalg.norm(pts[1] - pts[0]), np.linalg.norm(pts[2] - pts[1]),
                np.linalg.norm(d2))
    cross = d1[0] * d2[1] - d1[1] * d2[0]
    assume(scale > 0.05 and abs(cross) > 0.05 * scale * scale)
    return pts


@settings(max_examples=100, deadline=None)
@given(pts=three_points())
def test_arc_through_three_points(pts):
    p0, p1, p2 = pts
    arc = Arc.through(p0, p1, p2)
    centre = circumcentre(p0, p1, p2)
    radius = np.linalg.norm(p0 - centre)
    scale = max(1.0, radius)
    np.testing.assert_allclose(arc.center, centre, rtol=0, atol=1e-9 * scale)
    assert arc.radius == pytest.approx(radius, rel=1e-9)
    np.testing.assert_allclose(arc.start, p0, rtol=0, atol=1e-9 * scale)
    np.testing.assert_allclose(arc.end, p2, rtol=0, atol=1e-9 * scale)
    # orientation: counter-clockwise iff p0, p1, p2 turn left
    d1, d2 = p1 - p0, p2 - p0
    assert np.sign(arc.sweep) == np.sign(d1[0] * d2[1] - d1[1] * d2[0])
    assert 0 < abs(arc.sweep) < 2 * math.pi
    # the via point lies on the swept part of the circle
    via_angle = math.atan2(p1[1] - centre[1], p1[0] - centre[0])
    offset = ((via_angle - arc.start_angle) * np.sign(arc.sweep)) % (2 * math.pi)
    assert offset < abs(arc.sweep)
    path = CartesianPath((arc,))
    s_via = offset / abs(arc.sweep)
    np.testing.assert_allclose(path.position(s_via), p1, rtol=0, atol=1e-9 * scale)
    assert path.length == pytest.approx(radius * abs(arc.sweep), rel=1e-9)
    # derivatives
    s = np.linspace(0.01, 0.99, 25)
    smp = path.evaluate(s)
    fd = (path.position(s + H) - path.position(s - H)) / (2 * H)
    np.testing.assert_allclose(smp.first, fd, rtol=0, atol=1e-6 * path.length)
    np.testing.assert_allclose(np.linalg.norm(smp.first, axis=1), path.length, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(smp.position - centre, axis=1), radius,
                               rtol=1e-9)


def test_arc_via_point_on_the_long_way_round():
    # via on the far side: the arc sweeps more than π
    arc = Arc.through((1.0, 0.0), (-1.0, 0.0), (0.0, -1.0))
    assert arc.sweep == pytest.approx(3 * math.pi / 2, rel=1e-12)
    arc = Arc.through((1.0, 0.0), (0.0, -1.0), (-1.0, 0.0))
    assert arc.sweep == pytest.approx(-math.pi, rel=1e-12)


# ------------------------------------------------------------------- distance range
def _dense_distance(path, point, n=400_001):
    s = np.concatenate((np.linspace(0, 1, n), path.breakpoints))
    return np.linalg.norm(path.position(s) - point, axis=1)


@pytest.mark.parametrize("seed", range(6))
def test_distance_range_against_dense_sampling(seed):
    rng = np.random.default_rng(100 + seed)
    if seed % 2:
        path = moves_path()
    else:
        path = CartesianPath.from_waypoints(random_polyline(rng, 4))
    for point in rng.uniform(-3.0, 3.0, (4, 2)):
        dmin, dmax, smin, smax = path.distance_range(point)
        d = _dense_distance(path, point)
        assert dmin <= d.min() + 1e-12
        assert dmax >= d.max() - 1e-12
        assert d.min() - dmin < 1e-6
        assert dmax - d.max() < 1e-6
        assert 0.0 <= smin <= 1.0
        assert 0.0 <= smax <= 1.0
        assert np.linalg.norm(path.position(smin) - point) == pytest.approx(dmin, abs=1e-12)
        assert np.linalg.norm(path.position(smax) - point) == pytest.approx(dmax, abs=1e-12)


def test_distance_range_of_arc_interior_extremes():
    # the nearest and farthest points of a half circle from a point on its axis are inside it
    arc = Arc(center=(0.0, 0.0), radius=1.0, start_angle=-math.pi / 2, sweep=math.pi)
    path = CartesianPath((arc,))
    dmin, dmax, smin, smax = path.distance_range((3.0, 0.0))
    assert dmin == pytest.approx(2.0, abs=1e-15)
    assert smin == pytest.approx(0.5, abs=1e-15)
    assert dmax == pytest.approx(math.sqrt(10.0), abs=1e-15)
    assert smax in (0.0, 1.0)
    dmin, dmax, smin, smax = path.distance_range((-3.0, 0.0))
    assert dmax == pytest.approx(4.0, abs=1e-15)
    assert smax == pytest.approx(0.5, abs=1e-15)
    # clockwise version
    arc = Arc(center=(0.0, 0.0), radius=1.0, start_angle=math.pi / 2, sweep=-math.pi)
    dmin, _, smin, _ = CartesianPath((arc,)).distance_range((3.0, 0.0))
    assert dmin == pytest.approx(2.0, abs=1e-15)
    assert smin == pytest.approx(0.5, abs=1e-15)


# ------------------------------------------------------------------- errors
def test_identical_consecutive_waypoints_name_indices():
    with pytest.raises(PathError, match="waypoints 1 and 2"):
        CartesianPath.from_waypoints([[0, 0], [1, 0], [1, 0], [2, 2]])
    with pytest.raises(PathError, match="at least two"):
        CartesianPath.from_waypoints([[0, 0]])
    with pytest.raises(PathError, match="finite"):
        CartesianPath.from_waypoints([[0, 0], [np.nan, 1]])


def test_move_errors():
    with pytest.raises(PathError, match="move 1"):
        CartesianPath.from_moves((0, 0), [("line", (1, 0)), ("line", (1, 0))])
    with pytest.raises(PathError, match="collinear"):
        CartesianPath.from_moves((0, 0), [("arc", (1, 1), (2, 2))])
    with pytest.raises(PathError, match="collinear"):
        Arc.through((0, 0), (0, 0), (1, 1))
    with pytest.raises(PathError, match="unknown kind"):
        CartesianPath.from_moves((0, 0), [("spline", (1, 1))])
    with pytest.raises(PathError, match="at least one piece"):
        CartesianPath.from_moves((0, 0), [])


def test_pieces_must_join():
    with pytest.raises(PathError, match="must join"):
        CartesianPath((Line((0, 0), (1, 0)), Line((1, 0.1), (2, 0))))


@pytest.mark.parametrize("bad", [-1e-9, 1.0 + 1e-9, -3.0, np.nan, np.inf])
def test_s_outside_unit_interval(bad):
    path = moves_path()
    with pytest.raises(PathError, match=r"\[0, 1\]"):
        path.evaluate(bad)
    with pytest.raises(PathError, match=r"\[0, 1\]"):
        path.position(np.array([0.2, bad, 0.5]))
