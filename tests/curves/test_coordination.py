"""Coordination curves: endpoints, monotonicity, exact derivatives, corners, blends, errors."""

from __future__ import annotations

import ast
import math
import pickle

import numpy as np
import pytest

from coordspace.curves import CoordinationCurve, CurveSample
from coordspace.exceptions import CurveError

H = 1e-6
DENSE = np.linspace(0.0, 1.0, 20001)


def interior_samples(curve, rng, count=300, gap=1e-4):
    """Random σ in (0, 1), at least ``gap`` from every breakpoint."""
    sigma = rng.uniform(gap, 1 - gap, 20 * count)
    keep = np.min(np.abs(sigma[:, None] - curve.breakpoints[None, :]), axis=1) > gap
    return sigma[keep][:count]


def stack(smp, which):
    return np.stack([getattr(smp, which + "1"), getattr(smp, which + "2")], axis=-1)


def check_derivatives(curve, rng, tol1=1e-7, tol2=1e-5):
    sigma = interior_samples(curve, rng)
    smp = curve.evaluate(sigma)
    plus, minus = curve.evaluate(sigma + H), curve.evaluate(sigma - H)
    fd1 = (stack(plus, "s") - stack(minus, "s")) / (2 * H)
    fd2 = (stack(plus, "ds") - stack(minus, "ds")) / (2 * H)
    scale1 = 1 + np.abs(stack(smp, "ds")).max()
    scale2 = 1 + np.abs(stack(smp, "dds")).max()
    np.testing.assert_allclose(stack(smp, "ds"), fd1, rtol=0, atol=tol1 * scale1)
    np.testing.assert_allclose(stack(smp, "dds"), fd2, rtol=0, atol=tol2 * scale2)


def check_monotone_curve(curve):
    smp = curve.evaluate(DENSE)
    for name in ("s1", "s2"):
        s = getattr(smp, name)
        assert s[0] == 0.0 and s[-1] == 1.0
        assert np.all((s >= 0) & (s <= 1))
        assert np.all(np.diff(s) >= -1e-15), name
    assert np.all(smp.ds1 >= -1e-12) and np.all(smp.ds2 >= -1e-12)
    for name in ("s1", "s2", "ds1", "ds2", "dds1", "dds2"):
        assert np.all(np.isfinite(getattr(smp, name))), name


def random_monotone_points(rng, k):
    steps = rng.uniform(0.05, 1.0, (k - 1, 2))
    pts = np.concatenate((np.zeros((1, 2)), np.cumsum(steps, axis=0)))
    return pts / pts[-1]


def turn_angle(a, b):
    a, b = np.asarray(a, float), np.asarray(b, float)
    return math.atan2(abs(a[0] * b[1] - a[1] * b[0]), float(a @ b))


def all_curves():
    rng = np.random.default_rng(7)
    pts = random_monotone_points(rng, 6)
    return [
        CoordinationCurve.diagonal(),
        CoordinationCurve.from_expression("s1**2"),
        CoordinationCurve.from_expression("3*s1**2 - 2*s1**3"),
        CoordinationCurve.from_expression("(exp(3*s1) - 1)/(exp(3) - 1)"),
        CoordinationCurve.from_expression("s1 - sin(2*pi*s1)/(2*pi)"),
        CoordinationCurve.from_waypoints(pts),
        CoordinationCurve.from_waypoints(pts, blend_radius=0.02),
        CoordinationCurve.from_spline(pts),
        CoordinationCurve.from_spline([(0, 0), (0.5, 0), (0.5, 0.5), (1, 1)]),
    ]


# ------------------------------------------------------------------ every constructor
@pytest.mark.parametrize("curve", all_curves(), ids=repr)
def test_endpoints_monotone_and_finite(curve):
    check_monotone_curve(curve)
    start, end = curve.evaluate(0.0), curve.evaluate(1.0)
    assert (start.s1, start.s2, end.s1, end.s2) == (0.0, 0.0, 1.0, 1.0)
    assert curve.breakpoints[0] == 0.0 and curve.breakpoints[-1] == 1.0
    assert np.all(np.diff(curve.breakpoints) > 0)
    assert np.all(np.isin(curve.corners, curve.breakpoints))


@pytest.mark.parametrize("curve", all_curves(), ids=repr)
def test_derivatives_match_finite_differences(curve):
    check_derivatives(curve, np.random.default_rng(0))


@pytest.mark.parametrize("curve", all_curves(), ids=repr)
def test_call_shapes_and_sample_type(curve):
    sigma = np.linspace(0, 1, 7)
    s1, s2 = curve(sigma)
    smp = curve.evaluate(sigma)
    assert isinstance(smp, CurveSample)
    np.testing.assert_array_equal(s1, smp.s1)
    np.testing.assert_array_equal(s2, smp.s2)
    for name in ("s1", "s2", "ds1", "ds2", "dds1", "dds2"):
        assert getattr(smp, name).shape == (7,)
        assert getattr(curve.evaluate(sigma.reshape(7, 1)), name).shape == (7, 1)
        assert isinstance(getattr(curve.evaluate(0.25), name), float)
    scalar, array = curve.evaluate(0.3), curve.evaluate(np.array([0.3]))
    for name in ("s1", "s2", "ds1", "ds2", "dds1", "dds2"):
        assert getattr(scalar, name) == getattr(array, name)[0]


@pytest.mark.parametrize("bad", [-0.1, 1.0 + 1e-12, math.nan, math.inf])
def test_sigma_outside_unit_interval(bad):
    curve = CoordinationCurve.diagonal()
    with pytest.raises(CurveError, match=r"^sigma: must lie in \[0, 1\]") as info:
        curve.evaluate(np.array([0.5, bad]))
    assert info.value.field == "sigma"
    with pytest.raises(CurveError):
        curve(bad)


# ------------------------------------------------------------------ expressions
def test_expression_graph_and_exact_derivatives():
    curve = CoordinationCurve.from_expression("3*s1**2 - 2*s1**3")
    s = np.linspace(0, 1, 101)
    smp = curve.evaluate(s)
    np.testing.assert_array_equal(smp.s1, s)
    np.testing.assert_array_equal(smp.ds1, 1.0)
    np.testing.assert_array_equal(smp.dds1, 0.0)
    np.testing.assert_allclose(smp.s2, 3 * s**2 - 2 * s**3, rtol=0, atol=1e-15)
    np.testing.assert_allclose(smp.ds2, 6 * s - 6 * s**2, rtol=0, atol=1e-14)
    np.testing.assert_allclose(smp.dds2, 6 - 12 * s, rtol=0, atol=1e-14)
    assert curve.label == "s2 = 3*s1**2 - 2*s1**3"
    assert repr(curve) == "CoordinationCurve.from_expression('3*s1**2 - 2*s1**3')"
    assert curve.corners.shape == (0,)
    np.testing.assert_array_equal(curve.breakpoints, [0.0, 1.0])


def test_zero_slope_at_the_start_is_accepted():
    smp = CoordinationCurve.from_expression("s1**2").evaluate(0.0)
    assert (smp.ds1, smp.ds2, smp.dds2) == (1.0, 0.0, 2.0)


def test_diagonal():
    curve = CoordinationCurve.diagonal()
    smp = curve.evaluate(DENSE)
    np.testing.assert_array_equal(smp.s1, DENSE)
    np.testing.assert_array_equal(smp.s2, DENSE)
    np.testing.assert_array_equal(smp.ds2, 1.0)
    np.testing.assert_array_equal(smp.dds2, 0.0)
    assert curve.label == "s2 = s1"
    assert repr(curve) == "CoordinationCurve.diagonal()"


def test_endpoint_rounding_is_tolerated_and_clipped():
    curve = CoordinationCurve.from_expression("s1*(1 + 1e-10) - 1e-10")
    smp = curve.evaluate(np.array([0.0, 1e-12, 1.0]))
    np.testing.assert_array_equal(smp.s2, [0.0, 0.0, 1.0])


def decreasing_interval(a):
    """Where s1 + a sin(2π s1) decreases: 1 + 2πa cos(2π s1) < 0."""
    lo = math.acos(-1 / (2 * math.pi * a)) / (2 * math.pi)
    return lo, 1 - lo


@pytest.mark.parametrize(
    ("text", "start", "end", "fragment"),
    [
        ("1 - s1", 0.0, 1.0, "decreases for s1 in [0, 1] (slope -1 at s1 = 0)"),
        ("s1 - 0.5*sin(6*s1)", 0.0, math.acos(1 / 3) / 6, "(slope -2 at s1 = 0)"),
        ("s1 + 0.3*sin(2*pi*s1)", *decreasing_interval(0.3), "decreases for s1 in [0.3"),
    ],
)
def test_decreasing_expression_rejected_where_it_decreases(text, start, end, fragment):
    with pytest.raises(CurveError) as info:
        CoordinationCurve.from_expression(text)
    err = info.value
    assert str(err).startswith(f"coordination.curve: s2 = {text} decreases for s1 in [")
    assert fragment in str(err)
    assert "must be non-decreasing" in str(err)
    spacing = 1 / 4096
    assert start <= err.value < start + spacing  # first grid point inside the interval
    reported_end = float(str(err).split("decreases for s1 in [")[1].split("]")[0].split(", ")[1])
    assert end - spacing - 1e-6 < reported_end <= end + 1e-6


@pytest.mark.parametrize(
    ("text", "values", "fragment"),
    [
        ("s1**2 + 0.1", (0.1, 1.1), "gives s2 = 0.1 at s1 = 0 and s2 = 1.1 at s1 = 1"),
        ("2*s1", (0.0, 2.0), "s2 = 2 at s1 = 1"),
        ("s1**2 - 1e-6", (-1e-6, 1 - 1e-6), "s2 = -1e-06 at s1 = 0"),
    ],
)
def test_wrong_endpoints_rejected_with_values(text, values, fragment):
    with pytest.raises(CurveError, match=r"the curve must run from \(0, 0\) to \(1, 1\)") \
            as info:
        CoordinationCurve.from_expression(text)
    assert info.value.value == pytest.approx(values, abs=1e-15)
    assert fragment in str(info.value)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("sqrt(s1)", "its slope ds2/ds1 is not finite at s1 = 0 (got inf)"),
        ("s1**1.5", "its second derivative d²s2/ds1² is not finite at s1 = 0"),
        ("log(s1 + 1e-300)*0 + s1/(s1 - 0.5)", "s2 is not finite at s1 = 0.5"),
        ("log(s1)", "s2 is not finite at s1 = 0 (got -inf)"),
    ],
)
def test_non_finite_rejected(text, fragment):
    with pytest.raises(CurveError, match=r"must be finite on all of \[0, 1\]") as info:
        CoordinationCurve.from_expression(text)
    assert fragment in str(info.value)


def test_syntax_error_passes_through_with_field():
    with pytest.raises(CurveError, match=r"^coordination.curve: unexpected '\)' at column 6"):
        CoordinationCurve.from_expression("s1**2)")
    with pytest.raises(CurveError, match=r"^scenario.curve: unknown name 'x'"):
        CoordinationCurve.from_expression("x", field="scenario.curve")


# ------------------------------------------------------------------ waypoints
def test_polyline_breakpoints_corners_and_derivatives():
    pts = np.array([(0, 0), (0.5, 0.1), (0.5, 0.4), (0.75, 0.65), (1, 1)])
    curve = CoordinationCurve.from_waypoints(pts)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    total = seg.sum()
    knots = np.concatenate(([0.0], np.cumsum(seg))) / total
    np.testing.assert_allclose(curve.breakpoints, knots, rtol=0, atol=1e-15)
    # (0.5, 0.4) → (0.75, 0.65) → (1, 1) turns; (0.5, 0.1) turns; the rest too
    np.testing.assert_allclose(curve.corners, knots[1:-1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.stack(curve(knots), axis=1), pts, rtol=0, atol=1e-15)
    # on each segment the derivative is total length × unit direction, no curvature
    for k in range(len(seg)):
        sigma = np.linspace(knots[k], knots[k + 1], 9)[:-1]  # at a corner: following piece
        smp = curve.evaluate(sigma)
        direction = (pts[k + 1] - pts[k]) / seg[k]
        np.testing.assert_allclose(stack(smp, "ds"), np.tile(total * direction, (8, 1)),
                                   rtol=0, atol=1e-13)
        np.testing.assert_array_equal(stack(smp, "dds"), 0.0)
    assert curve.label == ("polyline through (0, 0), (0.5, 0.1), (0.5, 0.4), (0.75, 0.65), "
                           "(1, 1)")


def test_collinear_waypoint_is_not_a_corner():
    curve = CoordinationCurve.from_waypoints([(0, 0), (0.3, 0.3), (1, 1)])
    assert curve.corners.shape == (0,)
    np.testing.assert_allclose(curve.breakpoints, [0, 0.3, 1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(curve(DENSE)[1], DENSE, rtol=0, atol=1e-15)


def test_repr_rebuilds_the_curve():
    rng = np.random.default_rng(3)
    pts = random_monotone_points(rng, 5)
    blended = CoordinationCurve.from_waypoints(pts, blend_radius=0.01)
    head, tail = "CoordinationCurve.from_waypoints(", ", blend_radius=0.01)"
    text = repr(blended)
    assert text.startswith(head) and text.endswith(tail)
    again = CoordinationCurve.from_waypoints(ast.literal_eval(text[len(head):-len(tail)]),
                                             blend_radius=0.01)
    np.testing.assert_array_equal(np.stack(again(DENSE)), np.stack(blended(DENSE)))
    spline = CoordinationCurve.from_spline(pts)
    head = "CoordinationCurve.from_spline("
    assert repr(spline).startswith(head)
    again = CoordinationCurve.from_spline(ast.literal_eval(repr(spline)[len(head):-1]))
    np.testing.assert_array_equal(np.stack(again(DENSE)), np.stack(spline(DENSE)))


@pytest.mark.parametrize(
    ("points", "field", "fragment"),
    [
        ([(0.1, 0), (1, 1)], "points[0]", "the first point must be (0, 0)"),
        ([(0, 0), (0.5, 0.5), (1, 0.9)], "points[2]", "the last point must be (1, 1)"),
        ([(0, 0), (0.6, 0.2), (0.4, 0.7), (1, 1)], "points[2]",
         "s1 decreases from 0.6 at points[1] to 0.4 at points[2] = (0.4, 0.7)"),
        ([(0, 0), (0.2, 0.6), (0.4, 0.3), (1, 1)], "points[2]",
         "s2 decreases from 0.6 at points[1] to 0.3"),
        ([(0, 0), (0.5, 0.5), (0.5, 0.5), (1, 1)], "points[2]", "must differ from points[1]"),
        ([(0, 0), (0.5, 1.2), (1, 1)], "points[1]", "must lie in the unit square"),
        ([(0, 0), (-0.1, 0.5), (1, 1)], "points[1]", "must lie in the unit square"),
        ([(0, 0), (0.5, math.nan), (1, 1)], "points[1]", "must be finite"),
        ([(0, 0)], "points", "got shape (1, 2)"),
        ([0, 0, 1, 1], "points", "of shape (K, 2)"),
        ([(0, 0), (0.5,), (1, 1)], "points", "must be a list of (s1, s2) pairs"),
        ("diagonal", "points", "must be a list of (s1, s2) pairs"),
    ],
)
@pytest.mark.parametrize("build", [CoordinationCurve.from_waypoints,
                                   CoordinationCurve.from_spline])
def test_invalid_points_rejected(build, points, field, fragment):
    with pytest.raises(CurveError) as info:
        build(points)
    assert info.value.field == field
    assert str(info.value).startswith(field + ": ")
    assert fragment in str(info.value)


def test_end_points_are_snapped():
    curve = CoordinationCurve.from_waypoints([(1e-12, 0), (0.5, 0.5), (1, 1 - 1e-12)])
    assert repr(curve).startswith("CoordinationCurve.from_waypoints([(0.0, 0.0), (0.5, 0.5), "
                                  "(1.0, 1.0)]")


# ------------------------------------------------------------------ blends
def blended_geometry(curve, pts, radius):
    """Check a blended polyline against the tangent-circle construction, corner by corner."""
    smp = curve.evaluate(DENSE)
    xy = stack(smp, "s")
    speed = np.hypot(smp.ds1, smp.ds2)
    seg = np.hypot(*np.diff(pts, axis=0).T)
    length = np.hypot(*np.diff(xy, axis=0).T).sum()
    # σ is normalised arc length: the speed is the (shortened) total length everywhere
    np.testing.assert_allclose(speed, length, rtol=1e-6)
    assert length < seg.sum()
    curvature = np.hypot(smp.dds1, smp.dds2) / speed**2
    on_arc = curvature > 0
    np.testing.assert_allclose(curvature[on_arc], 1 / radius, rtol=1e-9)
    for i in range(1, len(pts) - 1):
        phi = turn_angle(pts[i] - pts[i - 1], pts[i + 1] - pts[i])
        # the arc's closest point to the corner is r / cos(φ/2) − r away
        gap = np.hypot(*(xy - pts[i]).T).min()
        assert gap == pytest.approx(radius / math.cos(phi / 2) - radius, abs=1e-4)


@pytest.mark.parametrize("seed", range(6))
def test_blends_are_tangent_monotone_and_inside(seed):
    rng = np.random.default_rng(seed)
    pts = random_monotone_points(rng, 3 + seed)
    sharp = CoordinationCurve.from_waypoints(pts)
    too_big = CoordinationCurve.from_waypoints
    with pytest.raises(CurveError, match="must be at most") as info:
        too_big(pts, blend_radius=10.0)
    largest = float(str(info.value).split("must be at most ")[1].split(",")[0])
    assert info.value.expected == f"must be at most {largest:.6g}"
    # the largest radius reported fits: its blends (nearly) meet, and no corner is left
    widest = CoordinationCurve.from_waypoints(pts, blend_radius=largest)
    assert widest.corners.shape == (0,)
    check_monotone_curve(widest)
    radius = 0.5 * largest
    curve = CoordinationCurve.from_waypoints(pts, blend_radius=radius)
    assert curve.corners.shape == (0,)
    assert len(sharp.corners) == len(pts) - 2
    assert len(curve.breakpoints) > len(sharp.breakpoints)
    check_monotone_curve(curve)
    check_derivatives(curve, rng)
    blended_geometry(curve, pts, radius)
    # the tangent direction is continuous across every breakpoint; the curvature jumps
    inner = curve.breakpoints[1:-1]
    before, after = curve.evaluate(inner - 1e-10), curve.evaluate(inner)
    tb, ta = stack(before, "ds"), stack(after, "ds")
    tb /= np.linalg.norm(tb, axis=1)[:, None]
    ta /= np.linalg.norm(ta, axis=1)[:, None]
    np.testing.assert_allclose(ta, tb, rtol=0, atol=1e-7)
    # far from the corners the blended curve runs on the original segments
    s1, s2 = curve(DENSE)
    near = np.min(np.hypot(s1[:, None] - pts[None, 1:-1, 0], s2[:, None] - pts[None, 1:-1, 1]),
                  axis=1) > 2 * largest
    if near.any():
        sharp_s2 = np.interp(s1[near], pts[:, 0], pts[:, 1])
        np.testing.assert_allclose(s2[near], sharp_s2, rtol=0, atol=1e-12)


def test_quarter_circle_blend():
    # (0,0) → (1,0) → (1,1): the blend of radius r is a quarter circle about (1 − r, r)
    for radius in (0.25, 1.0):
        curve = CoordinationCurve.from_waypoints([(0, 0), (1, 0), (1, 1)], blend_radius=radius)
        s1, s2 = curve(DENSE)
        on_arc = (s1 >= 1 - radius) & (s2 <= radius)
        np.testing.assert_allclose(np.hypot(s1[on_arc] - (1 - radius), s2[on_arc] - radius),
                                   radius, rtol=0, atol=1e-12)
        check_monotone_curve(curve)
        assert curve.corners.shape == (0,)
    # radius 1 uses the whole of both segments: no lines remain
    full = CoordinationCurve.from_waypoints([(0, 0), (1, 0), (1, 1)], blend_radius=1.0)
    np.testing.assert_array_equal(full.breakpoints, [0.0, 1.0])
    assert full.label.endswith("corners blended with radius 1")
    with pytest.raises(CurveError, match=r"^blend_radius: the blend at points\[1\] needs "
                                         r"1\.01 of the segment from points\[0\] to points\[1\], "
                                         r"which is only 1 long; .* at most 1, got 1\.01$"):
        CoordinationCurve.from_waypoints([(0, 0), (1, 0), (1, 1)], blend_radius=1.01)


def test_overlapping_blends_name_both_corners():
    pts = [(0, 0), (0.5, 0.0), (0.5, 0.1), (1, 1)]
    with pytest.raises(CurveError, match=r"the blends at points\[1\] and points\[2\] need") \
            as info:
        CoordinationCurve.from_waypoints(pts, blend_radius=0.1)
    assert info.value.field == "blend_radius" and info.value.value == 0.1


@pytest.mark.parametrize("radius", [-0.1, math.nan, math.inf, True, "0.1", None])
def test_invalid_blend_radius(radius):
    with pytest.raises(CurveError, match=r"^blend_radius: must be a"):
        CoordinationCurve.from_waypoints([(0, 0), (0.5, 0.2), (1, 1)], blend_radius=radius)


# ------------------------------------------------------------------ splines
def test_spline_through_points_at_chord_length():
    rng = np.random.default_rng(11)
    pts = random_monotone_points(rng, 7)
    curve = CoordinationCurve.from_spline(pts)
    chord = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))
    np.testing.assert_allclose(curve.breakpoints, chord / chord[-1], rtol=0, atol=1e-15)
    np.testing.assert_allclose(np.stack(curve(curve.breakpoints), axis=1), pts,
                               rtol=0, atol=1e-15)
    assert curve.corners.shape == (0,)
    assert curve.label.startswith("monotone spline through (0, 0), ")
    # C¹: first derivatives are continuous at the knots
    inner = curve.breakpoints[1:-1]
    before, after = curve.evaluate(inner - 1e-10), curve.evaluate(inner)
    np.testing.assert_allclose(stack(before, "ds"), stack(after, "ds"), rtol=0, atol=1e-7)


def test_spline_of_collinear_points_is_the_diagonal():
    curve = CoordinationCurve.from_spline([(0, 0), (0.2, 0.2), (0.7, 0.7), (1, 1)])
    smp = curve.evaluate(DENSE)
    np.testing.assert_allclose(smp.s1, DENSE, rtol=0, atol=1e-15)
    np.testing.assert_allclose(smp.s2, DENSE, rtol=0, atol=1e-15)
    np.testing.assert_allclose(stack(smp, "ds"), 1.0, rtol=0, atol=1e-13)
    np.testing.assert_allclose(stack(smp, "dds"), 0.0, rtol=0, atol=1e-11)


def test_spline_staircase_stops_at_its_corner():
    # robot 1 moves alone, then robot 2 alone: the curve stops and turns at (0.5, 0)
    curve = CoordinationCurve.from_spline([(0, 0), (0.5, 0), (0.5, 0.5), (1, 1)])
    corner = curve.breakpoints[1]
    np.testing.assert_allclose(curve.corners, [corner])
    smp = curve.evaluate(corner)
    assert (smp.s1, smp.s2, smp.ds1, smp.ds2) == (0.5, 0.0, 0.0, 0.0)
    s1, s2 = curve(DENSE)
    np.testing.assert_array_equal(s2[DENSE <= corner], 0.0)  # flat data stays flat
    np.testing.assert_array_equal(s1[(DENSE >= corner) & (DENSE <= curve.breakpoints[2])], 0.5)


@pytest.mark.parametrize("curve", all_curves(), ids=repr)
def test_curves_pickle(curve):
    again = pickle.loads(pickle.dumps(curve))
    assert repr(again) == repr(curve) and again.label == curve.label
    np.testing.assert_array_equal(np.stack(again(DENSE)), np.stack(curve(DENSE)))
    np.testing.assert_array_equal(again.corners, curve.corners)
