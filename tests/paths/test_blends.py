"""Corner blends: tangent arcs replacing corners, checked against independent geometry."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point

from coordspace import demo_scenario_path, load_scenario
from coordspace.exceptions import PathError
from coordspace.paths import (
    Arc,
    Blend,
    BlendedPath,
    CartesianPath,
    JointPath,
    KeptCorner,
    Line,
    blend_corners,
)
from coordspace.paths import blends as blends_module


# ------------------------------------------------------------------- independent helpers
def turn_angle(u0, u1):
    """Unsigned angle between two directions (half-angle formula, exact for small angles)."""
    u0, u1 = (np.asarray(u, dtype=float) / np.linalg.norm(u) for u in (u0, u1))
    return 2 * math.atan2(float(np.linalg.norm(u1 - u0)), float(np.linalg.norm(u1 + u0)))


def dense(piece, n=4001):
    """Points along a piece from its own definition (not CartesianPath.evaluate)."""
    if isinstance(piece, Line):
        w = np.linspace(0.0, 1.0, n)[:, None]
        return (1 - w) * np.asarray(piece.start) + w * np.asarray(piece.end)
    a = piece.start_angle + np.linspace(0.0, piece.sweep, n)
    return np.asarray(piece.center) + piece.radius * np.stack((np.cos(a), np.sin(a)), axis=1)


def assert_tangent_continuous(path, kept=(), atol=1e-12):
    """Unit tangents equal at every junction but those at the s of ``kept`` corners."""
    kept_s = {k.s for k in kept}
    for k in range(1, len(path.pieces)):
        np.testing.assert_allclose(path.pieces[k - 1].end, path.pieces[k].start, rtol=0,
                                   atol=atol)
        if path.breakpoints[k] in kept_s:
            continue
        np.testing.assert_allclose(path.pieces[k - 1].end_tangent, path.pieces[k].start_tangent,
                                   rtol=0, atol=atol)


def on_piece(point, piece):
    """Distance [m] of a point from a piece of the original path (shapely, dense sampling)."""
    return Point(point).distance(LineString(dense(piece, 20001)))


def polyline_blend_length(pts, radius):
    """Length of a blended polyline by the textbook formula, with the half-segment clipping."""
    pts = np.asarray(pts, dtype=float)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    total = seg.sum()
    for k in range(1, len(pts) - 1):
        phi = turn_angle(pts[k] - pts[k - 1], pts[k + 1] - pts[k])
        if phi <= 1e-9 or phi >= math.pi - 1e-9:
            continue
        t = min(radius * math.tan(phi / 2), seg[k - 1] / 2, seg[k] / 2)
        r = t / math.tan(phi / 2)
        total -= 2 * t - r * phi
    return total


# ------------------------------------------------------------------- line–line
def test_right_angle_blend_by_hand():
    path = CartesianPath.from_waypoints([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    out = blend_corners(path, 0.2)
    (b,) = out.blends
    assert isinstance(b, Blend) and out.kept == ()
    assert (b.index, b.point, b.radius, b.effective_radius, b.clipped) == (1, (1.0, 0.0), 0.2,
                                                                           0.2, False)
    assert b.turn_angle == pytest.approx(math.pi / 2, abs=1e-15)
    np.testing.assert_allclose(b.arc.center, [0.8, 0.2], rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.arc.start, [0.8, 0.0], rtol=0, atol=1e-15)
    np.testing.assert_allclose(b.arc.end, [1.0, 0.2], rtol=0, atol=1e-15)
    length = 2.0 - 0.4 + 0.2 * math.pi / 2
    assert out.path.length == pytest.approx(length, rel=1e-15)
    np.testing.assert_allclose(out.path.breakpoints, [0.0, 0.8 / length,
                                                      (0.8 + 0.1 * math.pi) / length, 1.0],
                               rtol=0, atol=1e-15)
    assert (b.s_start, b.s_end) == pytest.approx((0.8 / length, (0.8 + 0.1 * math.pi) / length))
    assert b.deviation == pytest.approx(0.2 * (math.sqrt(2) - 1), rel=1e-14)
    assert b.trimmed == pytest.approx((0.2, 0.2), rel=1e-15)
    assert path.corners.shape == (1,) and out.path.corners.shape == (0,)
    assert out.original is path and out.radius == 0.2
    assert path.with_blends(0.2) == out


@pytest.mark.parametrize("seed", range(6))
def test_polyline_blends_are_tangent_arcs_on_the_segments(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1.0, 1.0, (3 + seed, 2))
    radius = rng.uniform(0.02, 0.4)
    out = blend_corners(CartesianPath.from_waypoints(pts), radius)
    new = out.path
    assert new.corners.shape == (0,)
    assert_tangent_continuous(new)
    assert len(out.blends) == len(pts) - 2
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    for b in out.blends:
        k = b.index
        u0 = (pts[k] - pts[k - 1]) / seg[k - 1]
        u1 = (pts[k + 1] - pts[k]) / seg[k]
        phi = turn_angle(u0, u1)
        t_max = min(seg[k - 1], seg[k]) / 2
        t = min(radius * math.tan(phi / 2), t_max)
        assert b.clipped == (radius * math.tan(phi / 2) > t_max)
        r = t / math.tan(phi / 2)
        assert b.effective_radius == pytest.approx(r, rel=1e-12)
        assert b.arc.radius == pytest.approx(r, rel=1e-12)
        assert abs(b.turn_angle) == pytest.approx(phi, abs=1e-9)
        assert b.trimmed == pytest.approx((t, t), rel=1e-12)
        # end points on the original segments, at t from the corner
        np.testing.assert_allclose(b.arc.start, pts[k] - t * u0, rtol=0, atol=1e-12)
        np.testing.assert_allclose(b.arc.end, pts[k] + t * u1, rtol=0, atol=1e-12)
        # the centre is r from both lines (perpendicular distance by the cross product)
        for a, u in ((pts[k - 1], u0), (pts[k], u1)):
            w = np.asarray(b.arc.center) - a
            assert abs(w[0] * u[1] - w[1] * u[0]) == pytest.approx(r, rel=1e-10)
        # the arc passes r (1 / cos(φ/2) − 1) from the corner: exactly, and by dense sampling
        expected = r * (1 / math.cos(phi / 2) - 1)
        assert b.deviation == pytest.approx(expected, rel=1e-9, abs=1e-15)
        s = np.linspace(b.s_start, b.s_end, 20001)
        sampled = np.min(np.linalg.norm(new.position(s) - pts[k], axis=1))
        assert sampled == pytest.approx(expected, abs=1e-8)
        # the arc's ends are breakpoints of the new path, and G(s) there is the arc's end
        assert np.min(np.abs(new.breakpoints - b.s_start)) == 0.0
        assert np.min(np.abs(new.breakpoints - b.s_end)) == 0.0
        np.testing.assert_allclose(new.position(b.s_start), b.arc.start, rtol=0, atol=1e-12)
        np.testing.assert_allclose(new.position(b.s_end), b.arc.end, rtol=0, atol=1e-12)
    # total length: textbook formula, and a dense sampling measured by shapely
    assert new.length == pytest.approx(polyline_blend_length(pts, radius), rel=1e-12)
    s = np.unique(np.concatenate((np.linspace(0, 1, 200001), new.breakpoints)))
    assert LineString(new.position(s)).length == pytest.approx(new.length, rel=1e-8)


def test_clipping_to_half_of_the_shorter_segment():
    # a U of a 0.1 m middle segment between two 1 m legs: both corners are clipped to
    # t = 0.05 m, and the middle segment is consumed entirely by the two arcs
    pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.1], [0.0, 0.1]]
    out = blend_corners(CartesianPath.from_waypoints(pts), 0.2)
    assert [b.clipped for b in out.blends] == [True, True]
    for b in out.blends:
        assert b.radius == 0.2
        assert b.effective_radius == pytest.approx(0.05 / math.tan(math.pi / 4), rel=1e-14)
        assert b.trimmed == pytest.approx((0.05, 0.05), rel=1e-14)
    assert [type(p) for p in out.path.pieces] == [Line, Arc, Arc, Line]
    np.testing.assert_allclose(out.path.pieces[1].end, [1.0, 0.05], rtol=0, atol=1e-15)
    assert out.path.corners.shape == (0,)
    assert_tangent_continuous(out.path)
    assert out.path.length == pytest.approx(2 * 0.95 + 0.05 * math.pi, rel=1e-14)
    # one short and one long neighbour: t is half of the shorter one
    out = blend_corners(CartesianPath.from_waypoints([[0, 0], [0.3, 0], [0.3, 2.0]]), 1.0)
    (b,) = out.blends
    assert b.clipped and b.trimmed == pytest.approx((0.15, 0.15), rel=1e-14)
    assert b.effective_radius == pytest.approx(0.15, rel=1e-14)


def test_reversal_is_kept_as_a_corner():
    pts = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [1.0, 0.5]]
    out = blend_corners(CartesianPath.from_waypoints(pts), 0.1)
    assert [b.index for b in out.blends] == [1]
    (kept,) = out.kept
    assert isinstance(kept, KeptCorner)
    assert (kept.index, kept.point) == (2, (1.0, 1.0))
    assert "reversal" in kept.reason and abs(kept.turn_angle) == pytest.approx(math.pi)
    np.testing.assert_allclose(out.path.corners, [kept.s], rtol=0, atol=0)
    np.testing.assert_allclose(out.path.position(kept.s), [1.0, 1.0], rtol=0, atol=1e-12)
    # a turn within 1e-9 rad of π is a reversal too; 1e-6 short of π is blended
    near = blend_corners(CartesianPath.from_waypoints([[0, 0], [1, 0], [0, 1e-11]]), 0.1)
    assert near.blends == () and len(near.kept) == 1 and near.path.corners.shape == (1,)
    sharp = blend_corners(CartesianPath.from_waypoints([[0, 0], [1, 0], [0, 1e-6]]), 0.1)
    assert len(sharp.blends) == 1 and sharp.kept == () and sharp.path.corners.shape == (0,)
    assert sharp.blends[0].clipped
    assert_tangent_continuous(sharp.path)


def test_zero_radius_and_straight_paths_are_unchanged():
    path = CartesianPath.from_waypoints([[0, 0], [1, 0], [1, 1]])
    out = blend_corners(path, 0)
    assert out.path is path and out.blends == () and out.kept == ()
    straight = CartesianPath.from_waypoints([[0, 0], [1, 1], [2, 2]])
    out = blend_corners(straight, 0.1)
    assert out.path.pieces == straight.pieces and out.blends == ()


@pytest.mark.parametrize(
    ("radius", "message"),
    [
        (-0.01, r"blend radius must be ≥ 0 \[m\] \(0 keeps the corners\), got -0\.01"),
        (math.inf, r"blend radius must be a finite number \[m\], got inf"),
        (math.nan, r"blend radius must be a finite number \[m\], got nan"),
        ("0.02", r"blend radius must be a number \[m\], got '0\.02'"),
        (True, r"blend radius must be a number \[m\], got True"),
        (None, r"blend radius must be a number \[m\], got None"),
    ],
)
def test_bad_radius(radius, message):
    path = CartesianPath.from_waypoints([[0, 0], [1, 0], [1, 1]])
    with pytest.raises(PathError, match=message):
        blend_corners(path, radius)


def test_not_a_path():
    with pytest.raises(PathError, match=r"blend_corners needs a CartesianPath, got \[\[0, 0\]\]"):
        blend_corners([[0, 0]], 0.1)


def test_no_fitting_arc_names_the_corner(monkeypatch):
    monkeypatch.setattr(blends_module, "_fits", lambda *args: None)
    path = CartesianPath.from_moves((0.0, 0.0), [("line", (1.0, 0.0)),
                                                 ("arc", (1.5, 1.0), (2.0, 0.0))])
    with pytest.raises(PathError, match=r"corner 1 at \(1, 0\) m \(turn 126\.87°\): no arc "
                                        r"tangent "
                                        r"to both adjacent pieces fits within half of each"):
        blend_corners(path, 0.1)


# ------------------------------------------------------------------- next to arcs
def arc_path():
    # line → CCW arc (corner), CCW arc → line (corner), line → CW arc (corner),
    # CW arc → CCW arc (corner)
    moves = [
        ("line", (1.0, 0.0)),
        ("arc", (1.6, 0.3), (1.9, 0.9)),
        ("line", (1.5, 1.8)),
        ("arc", (0.9, 2.0), (0.5, 2.6)),
        ("arc", (0.2, 3.3), (-0.4, 3.0)),
    ]
    return CartesianPath.from_moves((0.0, -0.4), moves)


def check_general_blend(original, out, b, atol=1e-12):
    """Every property of one blend, from the original pieces alone."""
    prev, nxt = original.pieces[b.index - 1], original.pieces[b.index]
    corner = np.asarray(prev.end)
    r = b.effective_radius
    assert b.arc.radius == r and 0 < r <= b.radius
    # tangent to both original pieces: the centre is r from each (dense sampling)
    for piece in (prev, nxt):
        assert on_piece(b.arc.center, piece) == pytest.approx(r, abs=1e-7)
    # the ends lie on the original pieces, and the tangents agree there
    for point, piece, tangent in ((b.arc.start, prev, b.arc.start_tangent),
                                  (b.arc.end, nxt, b.arc.end_tangent)):
        assert on_piece(point, piece) < 1e-7
        if isinstance(piece, Arc):
            assert np.linalg.norm(np.asarray(point) - piece.center) == pytest.approx(
                piece.radius, rel=0, abs=atol)
            radial = (np.asarray(point) - piece.center) / piece.radius
            expected = np.sign(piece.sweep) * np.array([-radial[1], radial[0]])
        else:
            expected = np.subtract(piece.end, piece.start) / piece.length
        np.testing.assert_allclose(tangent, expected, rtol=0, atol=atol)
    # the lengths consumed, measured along each piece from the corner, within half of each
    for point, piece, used in ((b.arc.start, prev, b.trimmed[0]), (b.arc.end, nxt, b.trimmed[1])):
        if isinstance(piece, Arc):
            along = piece.radius * 2 * math.asin(np.linalg.norm(np.asarray(point) - corner)
                                                 / (2 * piece.radius))
        else:
            along = float(np.linalg.norm(np.asarray(point) - corner))
        assert used == pytest.approx(along, rel=1e-9, abs=1e-15)
        assert used <= piece.length / 2 * (1 + 1e-12)
    # the blend turns the same way as the corner
    assert np.sign(b.arc.sweep) == np.sign(b.turn_angle)
    # the new path runs along the arc between s_start and s_end
    s = np.linspace(b.s_start, b.s_end, 7)
    pos = out.path.position(s)
    np.testing.assert_allclose(np.linalg.norm(pos - b.arc.center, axis=1), r, rtol=0,
                               atol=1e-12 * max(1.0, original.length))


@pytest.mark.parametrize("radius", [0.02, 0.1, 0.3, 3.0])
def test_blends_next_to_arcs(radius):
    original = arc_path()
    assert len(original.corners) == 4
    out = blend_corners(original, radius)
    assert out.path.corners.shape == (0,)
    assert_tangent_continuous(out.path)
    assert [b.index for b in out.blends] == [1, 2, 3, 4]
    for b in out.blends:
        check_general_blend(original, out, b)
    assert (radius == 3.0) == any(b.clipped for b in out.blends)
    # shapely's length of a dense sampling of the new path
    s = np.unique(np.concatenate((np.linspace(0, 1, 200001), out.path.breakpoints)))
    assert LineString(out.path.position(s)).length == pytest.approx(out.path.length, rel=1e-8)
    assert out.path.length < original.length


def test_line_into_arc_clipped_to_half_of_the_arc():
    # a line heading +x, then a CCW arc (R = 0.2 m, 270°) starting 30° to the left: a blend
    # of 0.5 m would use more than half of the arc, so it is clipped to use exactly half
    t = np.array([math.cos(math.pi / 6), math.sin(math.pi / 6)])
    centre = 0.2 * np.array([-t[1], t[0]])
    arc = Arc(tuple(centre), 0.2, math.atan2(-centre[1], -centre[0]), 1.5 * math.pi)
    original = CartesianPath((Line((-3.0, 0.0), (0.0, 0.0)), arc))
    out = blend_corners(original, 0.5)
    (b,) = out.blends
    assert b.clipped and b.effective_radius < 0.2
    assert b.trimmed[1] == pytest.approx(arc.length / 2, rel=1e-9)
    check_general_blend(original, out, b)
    # the fillet is inside the arc's circle: |c − C| = R − r
    assert np.linalg.norm(np.subtract(b.arc.center, centre)) == pytest.approx(
        0.2 - b.effective_radius, rel=1e-12)
    assert out.path.corners.shape == (0,)


@st.composite
def moves_paths(draw):
    coords = st.floats(-1.0, 1.0, allow_nan=False)
    here = np.array([draw(coords), draw(coords)])
    start, moves = tuple(here), []
    for _ in range(draw(st.integers(2, 4))):
        to = np.array([draw(coords), draw(coords)])
        assume(np.linalg.norm(to - here) > 0.05)
        if draw(st.booleans()):
            moves.append(("line", tuple(to)))
        else:
            mid, d = (here + to) / 2, to - here
            bulge = draw(st.floats(-0.8, 0.8).filter(lambda x: abs(x) > 0.1))
            via = mid + bulge * np.array([-d[1], d[0]])
            moves.append(("arc", tuple(via), tuple(to)))
        here = to
    return CartesianPath.from_moves(start, moves)


@settings(max_examples=60, deadline=None)
@given(path=moves_paths(), radius=st.floats(1e-3, 3.0))
def test_random_moves_paths_lose_their_corners(path, radius):
    # junctions are smooth or clear corners (not kinks below the corner threshold, 1e-9 rad)
    turns = [turn_angle(a.end_tangent, b.start_tangent)
             for a, b in zip(path.pieces[:-1], path.pieces[1:], strict=True)]
    assume(all(t < 1e-14 or t > 1e-6 for t in turns))
    out = blend_corners(path, radius)
    assert_tangent_continuous(out.path, out.kept)
    np.testing.assert_allclose(out.path.corners, [k.s for k in out.kept], rtol=0, atol=0)
    assert len(out.blends) + len(out.kept) == len(path.corners)
    for b in out.blends:
        check_general_blend(path, out, b)
    np.testing.assert_allclose(out.path.start, path.start, rtol=0, atol=1e-12)
    np.testing.assert_allclose(out.path.end, path.end, rtol=0, atol=1e-12)


# ------------------------------------------------------------------- joint paths
@pytest.fixture(scope="module")
def arm():
    return dataclasses.replace(load_scenario(demo_scenario_path()).robots[0].arm,
                               joint_limits=None)


@pytest.mark.parametrize("kind", ["waypoints", "moves"])
def test_joint_velocity_is_continuous_across_blends(arm, kind):
    if kind == "waypoints":
        original = CartesianPath.from_waypoints([[0.7, 0.3], [0.6, 0.0], [0.51, -0.24],
                                                 [0.3, -0.3]])
    else:
        original = CartesianPath.from_moves((0.7, 0.3), [("line", (0.6, 0.0)),
                                                         ("arc", (0.5, -0.05), (0.45, -0.2)),
                                                         ("line", (0.3, -0.3))])
    before = JointPath(arm, original)
    out = blend_corners(original, 0.05)
    jp = JointPath(arm, out.path)
    assert jp.corners.shape == (0,) and len(out.blends) == len(original.corners) >= 2
    eps = 1e-9
    scale = np.max(np.abs(jp.evaluate(np.linspace(0, 1, 101)).dq))
    # at the original corners θ′ jumps (so the comparison below can fail) ...
    for c in original.corners:
        jump = np.abs(before.evaluate(c - eps).dq - before.evaluate(c + eps).dq).max()
        assert jump > 1e-3 * scale
    # ... at every junction of a blend arc it does not
    for b in out.blends:
        for s in (b.s_start, b.s_end):
            jump = np.abs(jp.evaluate(s - eps).dq - jp.evaluate(s + eps).dq).max()
            assert jump < 1e-6 * scale
        # θ′ and θ″ on the arc against central finite differences of θ and θ′
        s = np.linspace(b.s_start, b.s_end, 9)[1:-1]
        h = 1e-6 * (b.s_end - b.s_start)
        smp = jp.evaluate(s)
        fd1 = (jp.evaluate(s + h).q - jp.evaluate(s - h).q) / (2 * h)
        fd2 = (jp.evaluate(s + h).dq - jp.evaluate(s - h).dq) / (2 * h)
        np.testing.assert_allclose(smp.dq, fd1, rtol=1e-6, atol=1e-8 * scale)
        np.testing.assert_allclose(smp.ddq, fd2, rtol=1e-5,
                                   atol=1e-6 * np.abs(smp.ddq).max())


def test_blended_path_lookup():
    out = blend_corners(CartesianPath.from_waypoints([[0, 0], [1, 0], [1, 1]]), 0.2)
    b = out.blends[0]
    assert isinstance(out, BlendedPath)
    assert out.blend_containing((b.s_start + b.s_end) / 2) is b
    assert out.blend_containing(b.s_start) is b and out.blend_containing(b.s_end) is b
    assert out.blend_containing(b.s_start / 2) is None
