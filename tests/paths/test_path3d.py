"""3-D tool paths: checked against the 2-D CartesianPath, finite differences and plain geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from coordspace.exceptions import PathError
from coordspace.paths import CartesianPath
from coordspace.paths.orientation import Orientation
from coordspace.paths.path3d import Arc3D, Line3D, Path3D, PoseSample

RNG = np.random.default_rng(20261223)


# ------------------------------------------------------------------- independent helpers
def lift(points_2d, z):
    pts = np.asarray(points_2d, dtype=float)
    return np.column_stack((pts, np.full(len(pts), z)))


def random_polyline(rng, k, dim=2):
    """Waypoints with reasonably long segments and turns (no reversals)."""
    return np.cumsum(rng.uniform(-1.0, 1.0, size=(k, dim)) + 0.3, axis=0)


def interior_s(path, n, rng, margin=1e-3):
    """Random s at least ``margin`` away from every breakpoint."""
    out = []
    breaks = path.breakpoints
    while len(out) < n:
        s = rng.uniform(0.0, 1.0)
        if np.min(np.abs(breaks - s)) > margin:
            out.append(s)
    return np.array(out)


def point_line_distance(point, a, b):
    u = (b - a) / np.linalg.norm(b - a)
    rel = point - a
    return float(np.linalg.norm(rel - np.dot(rel, u) * u))


PLANAR_WAYPOINTS = [
    [[0.0, 0.0], [1.0, 0.0]],
    [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.2, 1.5]],
    [[0.3, -0.2], [0.5, 0.4], [0.1, 0.6], [-0.4, 0.1], [-0.3, -0.5]],
    [[0.0, 0.0], [1.0, 0.0], [0.0, 0.0], [0.0, 1.0]],  # a reversal
    [[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.0, 0.05], [2.0, 0.05]],  # collinear, short
]


# ------------------------------------------------------------------- against the 2-D code
@pytest.mark.parametrize("waypoints", PLANAR_WAYPOINTS)
@pytest.mark.parametrize("z", [0.0, 0.37])
def test_planar_polyline_matches_cartesian_path(waypoints, z):
    flat = CartesianPath.from_waypoints(waypoints)
    path = Path3D.from_waypoints(lift(waypoints, z))
    s = np.concatenate((np.linspace(0, 1, 257), flat.breakpoints))
    a, b = flat.evaluate(s), path.evaluate(s)
    np.testing.assert_allclose(b.position[:, :2], a.position, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.position[:, 2], z)
    np.testing.assert_allclose(b.first[:, :2], a.first, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(b.first[:, 2], 0.0)
    np.testing.assert_array_equal(b.second, 0.0)
    assert path.length == pytest.approx(flat.length, rel=1e-14)
    np.testing.assert_allclose(path.breakpoints, flat.breakpoints, rtol=0, atol=1e-14)
    np.testing.assert_allclose(path.corners, flat.corners, rtol=0, atol=1e-14)


@pytest.mark.parametrize("via", [(1.5, 0.5), (1.5, -0.5), (0.9, 0.99)])
def test_planar_moves_match_cartesian_path(via):
    moves = [("line", (1.0, 0.0)), ("arc", via, (1.0, 1.0)), ("line", (0.0, 1.2)),
             ("arc", (-0.5, 0.5), (0.0, -0.3))]
    flat = CartesianPath.from_moves((0.0, 0.0), moves)
    moves3 = [(m[0], *[(*p, -0.25) for p in m[1:]]) for m in moves]
    path = Path3D.from_moves((0.0, 0.0, -0.25), moves3)
    s = np.concatenate((np.linspace(0, 1, 513), flat.breakpoints))
    a, b = flat.evaluate(s), path.evaluate(s)
    np.testing.assert_allclose(b.position[:, :2], a.position, rtol=0, atol=1e-12)
    np.testing.assert_allclose(b.position[:, 2], -0.25, rtol=0, atol=1e-15)
    scale = flat.length
    np.testing.assert_allclose(b.first[:, :2], a.first, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(b.second[:, :2], a.second, rtol=0, atol=1e-11 * scale**2)
    np.testing.assert_allclose(path.breakpoints, flat.breakpoints, rtol=0, atol=1e-14)
    np.testing.assert_allclose(path.corners, flat.corners, rtol=0, atol=1e-14)


@pytest.mark.parametrize("waypoints", PLANAR_WAYPOINTS[1:])
@pytest.mark.parametrize("radius", [0.05, 0.3, 5.0])
def test_planar_blends_match_cartesian_blends(waypoints, radius):
    flat = CartesianPath.from_waypoints(waypoints).with_blends(radius).path
    path = Path3D.from_waypoints(lift(waypoints, 1.5), blend_radius=radius)
    s = np.concatenate((np.linspace(0, 1, 1025), flat.breakpoints))
    a, b = flat.evaluate(s), path.evaluate(s)
    np.testing.assert_allclose(b.position[:, :2], a.position, rtol=0, atol=1e-12)
    # derivatives away from the junctions (their s differ by rounding, p″ jumps there)
    inner = np.min(np.abs(s[:, None] - flat.breakpoints[None, :]), axis=1) > 1e-9
    np.testing.assert_allclose(b.first[inner, :2], a.first[inner], rtol=0, atol=1e-11)
    np.testing.assert_allclose(b.second[inner, :2], a.second[inner], rtol=0,
                               atol=1e-11 * np.abs(a.second).max(initial=1.0))
    assert path.length == pytest.approx(flat.length, rel=1e-13)
    assert len(path.pieces) == len(flat.pieces)
    np.testing.assert_allclose(path.corners, flat.corners, rtol=0, atol=1e-13)


def test_rigid_motion_of_a_planar_path():
    """A path through rotated and shifted waypoints is the rotated and shifted planar path."""
    q = Rotation.from_rotvec([0.4, -1.1, 0.7]).as_matrix()
    shift = np.array([0.2, -0.3, 0.9])
    waypoints = PLANAR_WAYPOINTS[2]
    flat = CartesianPath.from_waypoints(waypoints).with_blends(0.1).path
    path = Path3D.from_waypoints(lift(waypoints, 0.0) @ q.T + shift, blend_radius=0.1)
    s = np.linspace(0, 1, 801)
    a, b = flat.evaluate(s), path.evaluate(s)
    for planar, spatial, add in ((a.position, b.position, shift), (a.first, b.first, 0.0),
                                 (a.second, b.second, 0.0)):
        np.testing.assert_allclose(spatial, lift(planar, 0.0) @ q.T + add, rtol=0,
                                   atol=1e-11 * max(1.0, np.abs(planar).max()))
    np.testing.assert_allclose(path.corners, flat.corners, atol=1e-13)


# ------------------------------------------------------------------- exact derivatives
def spatial_paths():
    rng = np.random.default_rng(7)
    yield Path3D.from_waypoints(random_polyline(rng, 6, 3), blend_radius=0.2)
    yield Path3D.from_waypoints(random_polyline(rng, 5, 3), blend_radius=10.0)
    yield Path3D.from_moves((0.0, 0.0, 0.0), [
        ("line", (0.5, 0.0, 0.1)), ("arc", (0.8, 0.3, 0.4), (0.6, 0.7, 0.2)),
        ("arc", (0.0, 0.9, -0.3), (-0.3, 0.2, 0.0)), ("line", (0.0, -0.4, 0.3))])


@pytest.mark.parametrize("path", list(spatial_paths()))
def test_derivatives_match_central_differences(path):
    s = interior_s(path, 60, np.random.default_rng(1))
    radii = [p.radius for p in path.pieces if isinstance(p, Arc3D)]
    h1 = 1e-6
    h2 = 1e-3 * min([0.1 * path.length, *radii]) / path.length  # 1e-3 of the smallest radius
    exact = path.evaluate(s)
    fd1 = (path.position(s + h1) - path.position(s - h1)) / (2 * h1)
    fd2 = (path.position(s + h2) - 2 * path.position(s) + path.position(s - h2)) / h2**2
    err1 = np.linalg.norm(fd1 - exact.first, axis=1) / np.linalg.norm(exact.first, axis=1)
    assert err1.max() < 1e-7
    scale2 = np.maximum(np.linalg.norm(exact.second, axis=1), path.length**2)
    assert (np.linalg.norm(fd2 - exact.second, axis=1) / scale2).max() < 1e-5


@pytest.mark.parametrize("path", list(spatial_paths()))
def test_unit_speed_in_arc_length(path):
    sample = path.evaluate(np.linspace(0, 1, 1001))
    np.testing.assert_allclose(np.linalg.norm(sample.first, axis=1), path.length, rtol=1e-13)
    # p″ ⟂ p′ (the speed is constant)
    dots = np.einsum("ij,ij->i", sample.first, sample.second)
    scale = path.length * np.linalg.norm(sample.second, axis=1) + 1e-300
    assert np.all(np.abs(dots) <= 1e-12 * scale)


def test_length_is_the_sum_of_piece_lengths_from_their_definitions():
    pts = random_polyline(np.random.default_rng(3), 7, 3)
    path = Path3D.from_waypoints(pts)
    assert path.length == pytest.approx(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum(),
                                        rel=1e-14)
    np.testing.assert_allclose(path.position(path.breakpoints), pts, atol=1e-14)


def test_evaluate_at_a_breakpoint_gives_the_following_piece():
    path = Path3D.from_waypoints([[0, 0, 0], [1, 0, 0], [1, 0, 2]])
    sample = path.evaluate(path.breakpoints[1])
    np.testing.assert_allclose(sample.first, [0, 0, path.length], atol=1e-14)
    assert isinstance(sample, PoseSample)
    assert sample.position.shape == (3,) and sample.rotation.shape == (3, 3)
    assert path.evaluate([0.2, 0.5]).omega.shape == (2, 3)


# ------------------------------------------------------------------- arcs (MOVE C)
def test_arc_through_three_points():
    p0, via, p2 = np.array([0.1, 0.2, 0.3]), np.array([0.5, 0.9, -0.2]), np.array([1.0, 0.1, 0.4])
    arc = Arc3D.through(p0, via, p2)
    a, b, c = (np.linalg.norm(via - p0), np.linalg.norm(p2 - via), np.linalg.norm(p2 - p0))
    area = 0.5 * np.linalg.norm(np.cross(via - p0, p2 - p0))
    assert arc.radius == pytest.approx(a * b * c / (4 * area), rel=1e-13)  # circumradius
    np.testing.assert_allclose(arc.start, p0, atol=1e-14)
    np.testing.assert_allclose(arc.end, p2, atol=1e-14)
    path = Path3D.from_moves(p0, [("arc", via, p2)])
    s = np.linspace(0, 1, 20001)
    pos = path.position(s)
    assert np.min(np.linalg.norm(pos - via, axis=1)) < 1e-3 * path.length  # passes the via
    normal = np.cross(via - p0, p2 - p0)
    assert np.all(np.abs((pos - p0) @ normal) < 1e-13 * np.linalg.norm(normal))  # in its plane
    np.testing.assert_allclose(np.linalg.norm(pos - arc.center, axis=1), arc.radius, rtol=1e-13)
    assert path.corners.size == 0


def test_arc_piece_validation():
    with pytest.raises(PathError, match=r"Arc3D\.radius"):
        Arc3D((0, 0, 0), -1.0, (1, 0, 0), (0, 1, 0), 0.0, 1.0)
    with pytest.raises(PathError, match="orthonormal"):
        Arc3D((0, 0, 0), 1.0, (1, 0, 0), (0.5, 1, 0), 0.0, 1.0)
    with pytest.raises(PathError, match=r"Arc3D\.sweep"):
        Arc3D((0, 0, 0), 1.0, (1, 0, 0), (0, 1, 0), 0.0, 7.0)
    with pytest.raises(PathError, match="Line3D"):
        Line3D((1, 2, 3), (1, 2, 3))


# ------------------------------------------------------------------- fillets
def blended_arcs(path):
    return [(k, p) for k, p in enumerate(path.pieces) if isinstance(p, Arc3D)]


@pytest.mark.parametrize("radius", [0.05, 0.4, 3.0])
def test_fillets_are_tangent_and_in_the_plane_of_their_lines(radius):
    pts = random_polyline(np.random.default_rng(11), 7, 3)
    path = Path3D.from_waypoints(pts, blend_radius=radius)
    arcs = blended_arcs(path)
    assert len(arcs) == len(pts) - 2
    assert path.corners.size == 0
    for (k, arc), corner in zip(arcs, range(1, len(pts) - 1), strict=True):
        before, after = path.pieces[k - 1], path.pieces[k + 1]
        np.testing.assert_allclose(arc.start_tangent, before.end_tangent, rtol=0, atol=1e-12)
        np.testing.assert_allclose(after.start_tangent, arc.end_tangent, rtol=0, atol=1e-12)
        a, p, b = pts[corner - 1], pts[corner], pts[corner + 1]
        normal = np.cross(p - a, b - p)
        normal /= np.linalg.norm(normal)
        t = np.linspace(0, 1, 101)
        points = path.position(path.breakpoints[k] + t * (path.breakpoints[k + 1]
                                                          - path.breakpoints[k]))
        assert np.all(np.abs((points - p) @ normal) < 1e-12)
        # the centre lies at the radius from both lines: the circle touches both
        assert point_line_distance(arc.center, a, p) == pytest.approx(arc.radius, rel=1e-12)
        assert point_line_distance(arc.center, p, b) == pytest.approx(arc.radius, rel=1e-12)


coordinate = st.floats(-2.0, 2.0, allow_nan=False, allow_infinity=False)


@settings(max_examples=150, deadline=None)
@given(st.lists(st.tuples(coordinate, coordinate, coordinate), min_size=3, max_size=7),
       st.floats(1e-3, 5.0))
def test_fillets_take_at_most_half_of_each_line(points, radius):
    pts = np.array(points)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    assume(np.all(seg > 1e-3))
    u = np.diff(pts, axis=0) / seg[:, None]
    turns = np.arctan2(np.linalg.norm(np.cross(u[:-1], u[1:]), axis=1),
                       np.einsum("ij,ij->i", u[:-1], u[1:]))
    assume(np.all((turns > 1e-6) & (turns < math.pi - 1e-6)))
    path = Path3D.from_waypoints(pts, blend_radius=radius)
    arcs = blended_arcs(path)
    assert len(arcs) == len(pts) - 2 and path.corners.size == 0
    for (k, arc), corner in zip(arcs, range(1, len(pts) - 1), strict=True):
        before = np.linalg.norm(arc.start - pts[corner])
        after = np.linalg.norm(arc.end - pts[corner])
        assert before == pytest.approx(after, rel=1e-9, abs=1e-15)  # symmetric
        assert before <= seg[corner - 1] / 2 * (1 + 1e-12)
        assert after <= seg[corner] / 2 * (1 + 1e-12)
        assert arc.radius <= radius * (1 + 1e-12)
        t = arc.radius * math.tan(turns[corner - 1] / 2)
        assert before == pytest.approx(t, rel=1e-9, abs=1e-15)  # tangent at t from the corner
        unclipped = radius * math.tan(turns[corner - 1] / 2) <= min(seg[corner - 1:corner + 1]) / 2
        if unclipped and arc.radius != radius:  # only the sliver rule may clip it then
            assert arc.radius >= radius * (1 - 3e-3)
        if k > 0:
            np.testing.assert_allclose(arc.start_tangent, path.pieces[k - 1].end_tangent,
                                       atol=1e-12)
        np.testing.assert_allclose(path.pieces[k + 1].start_tangent, arc.end_tangent, atol=1e-12)
    sample = path.evaluate(np.linspace(0, 1, 301))
    np.testing.assert_allclose(np.linalg.norm(sample.first, axis=1), path.length, rtol=1e-12)


def test_fillet_radius_and_clipping_to_half_of_each_line():
    # corner of 90° between a line of 1 m and one of 0.2 m: t ≤ 0.1 m, r_eff = t / tan(45°)
    pts = [[0, 0, 0], [1, 0, 0], [1, 0.2, 0.0]]
    big = Path3D.from_waypoints(pts, blend_radius=0.5)
    (_, arc), = blended_arcs(big)
    assert arc.radius == pytest.approx(0.1, rel=1e-14)
    np.testing.assert_allclose(arc.end, [1.0, 0.1, 0.0], atol=1e-15)  # half the short line
    np.testing.assert_allclose(arc.start, [0.9, 0.0, 0.0], atol=1e-15)
    small = Path3D.from_waypoints(pts, blend_radius=0.05)
    (_, arc), = blended_arcs(small)
    assert arc.radius == 0.05
    np.testing.assert_allclose(arc.start, [0.95, 0.0, 0.0], atol=1e-15)
    # the length is that of the polyline less 2 t plus the quarter circle
    assert small.length == pytest.approx(1.2 - 0.1 + 0.05 * math.pi / 2, rel=1e-14)


def test_two_fillets_never_overlap_and_leave_no_sliver():
    # the middle line (0.3 m) between two right angles: both fillets clipped to 0.15 m each
    pts = [[0, 0, 0], [1, 0, 0], [1, 0, 0.3], [2, 0, 0.3]]
    path = Path3D.from_waypoints(pts, blend_radius=1.0)
    arcs = blended_arcs(path)
    assert [k for k, _ in arcs] == [1, 2]  # the middle line is consumed entirely
    np.testing.assert_allclose(arcs[0][1].end, arcs[1][1].start, atol=1e-15)
    # a turn of 120° clipped to t = 0.15 m, then one of 90° with r just under 0.15 m: the
    # fillets would leave a sliver of 1e-6 of the middle line; both are clipped to keep 0.1 %
    u0 = np.array([math.sin(2 * math.pi / 3), 0.0, math.cos(2 * math.pi / 3)])
    pts = [[1, 0, 0] - u0, [1, 0, 0], [1, 0, 0.3], [2, 0, 0.3]]
    path = Path3D.from_waypoints(pts, blend_radius=0.15 - 0.3e-6)
    middle = path.pieces[2]
    assert isinstance(middle, Line3D)
    assert middle.length == pytest.approx(0.3 * 2e-3, rel=1e-9)
    assert path.corners.size == 0


def test_reversals_and_collinear_waypoints():
    pts = [[0, 0, 0], [1, 0, 0], [0, 0, 0], [0, 0, 1], [0, 0, 2]]
    path = Path3D.from_waypoints(pts, blend_radius=0.1)
    assert [type(p).__name__ for p in path.pieces] == ["Line3D", "Line3D", "Arc3D", "Line3D",
                                                       "Line3D"]
    np.testing.assert_allclose(path.corners, [1 / (2 + 0.1 * (math.pi / 2 - 2) + 2)], rtol=0,
                               atol=1e-14)


# ------------------------------------------------------------------- bad inputs
@pytest.mark.parametrize("points, match", [
    ([[0, 0, 0]], r"waypoints: .*at least two"),
    ([[0, 0], [1, 1]], r"waypoints: .*\[x, y, z\]"),
    ("abc", r"waypoints"),
    ([[0, 0, 0], [1, 0, 0], [1, float("nan"), 0]], r"waypoints\[2\]: must be finite"),
    ([[0, 0, 0], [1, 0, 0], [1, 0, 0]], r"waypoints\[2\]: must differ from waypoints\[1\]"),
])
def test_bad_waypoints(points, match):
    with pytest.raises(PathError, match=match):
        Path3D.from_waypoints(points)


@pytest.mark.parametrize("radius", [-0.1, float("nan"), float("inf"), True, "0.1"])
def test_bad_blend_radius(radius):
    with pytest.raises(PathError, match=r"blend_radius: must be a finite number ≥ 0"):
        Path3D.from_waypoints([[0, 0, 0], [1, 0, 0], [1, 1, 0]], blend_radius=radius)


def test_collinear_arc_is_refused():
    with pytest.raises(PathError, match=r"moves\[1\]: .*collinear"):
        Path3D.from_moves((0, 0, 0), [("line", (1, 0, 0)), ("arc", (2, 0, 0), (3, 0, 0))])
    with pytest.raises(PathError, match=r"moves\[0\]: .*collinear"):
        Path3D.from_moves((0, 0, 0), [("arc", (1, 1, 1), (1, 1, 1 + 1e-300))])


@pytest.mark.parametrize("moves, match", [
    ([("spline", (1, 0, 0))], r"moves\[0\]: must be \('line', end\)"),
    ([("line", (1, 0, 0)), ("arc", (1, 1, 0))], r"moves\[1\]: must be"),
    ([("line", (0, 0, 0))], r"moves\[0\].end: must differ"),
    ([("line", (1, 0))], r"moves\[0\].end: must be a finite point"),
    ([("arc", (1, float("inf"), 0), (2, 0, 0))], r"moves\[0\].via: must be a finite point"),
    ([], r"moves: must be a non-empty list"),
])
def test_bad_moves(moves, match):
    with pytest.raises(PathError, match=match):
        Path3D.from_moves((0, 0, 0), moves)


def test_bad_start_and_s():
    with pytest.raises(PathError, match=r"start: must be a finite point"):
        Path3D.from_moves((0, 0), [("line", (1, 0, 0))])
    path = Path3D.from_waypoints([[0, 0, 0], [1, 0, 0]])
    for s in (-0.1, 1.5, float("nan")):
        with pytest.raises(PathError, match=r"s: must lie in \[0, 1\]"):
            path.evaluate(s)


def test_pieces_must_join():
    with pytest.raises(PathError, match=r"pieces\[1\]: must start where pieces\[0\] ends"):
        Path3D((Line3D((0, 0, 0), (1, 0, 0)), Line3D((1, 0, 0.1), (2, 0, 0))))


def test_knot_lengths_must_increase_over_the_path():
    pieces = (Line3D((0, 0, 0), (1, 0, 0)), Line3D((1, 0, 0), (1, 1, 0)))
    assert Path3D(pieces, knot_lengths=(0.0, 0.5, 2.0)).waypoint_s.tolist() == [0, 0.25, 1]
    for bad in ((0.0, 2.0, 1.0), (0.0, 0.5, 3.0), (0.0, float("nan"), 2.0), (1.0,)):
        with pytest.raises(PathError, match=r"knot_lengths: must increase from 0 to the length"):
            Path3D(pieces, knot_lengths=bad)


def test_orientation_must_have_one_rotation_per_waypoint():
    with pytest.raises(PathError, match=r"orientation.rpys: must have one row per waypoint"):
        Path3D.from_waypoints([[0, 0, 0], [1, 0, 0], [1, 1, 0]],
                              orientation=Orientation.per_waypoint([[0, 0, 0], [0, 0, 1]]))
