"""Scalar segment and capsule distance kernels against shapely and exact rational arithmetic."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from coordspace.geometry.segments import (
    SegmentClosest,
    capsule_distance_2d,
    capsule_distance_3d,
    point_segment_distance,
    segment_closest_2d,
    segment_closest_3d,
    segment_distance_2d,
    segment_distance_3d,
)

TOL = 1e-12  # [m], on segments of about 1 m


# ----------------------------------------------------------------- exact references
def _f(p):
    return [Fraction(float(x)) for x in p]


def _sub(a, b):
    return [x - y for x, y in zip(a, b, strict=True)]


def _dot(a, b):
    return sum(x * y for x, y in zip(a, b, strict=True))


def exact_point_segment_sq(p, a, b):
    """Exact squared distance from p to segment a→b (Fractions in, Fraction out)."""
    d, w = _sub(b, a), _sub(p, a)
    dd = _dot(d, d)
    t = min(max(_dot(w, d) / dd, Fraction(0)), Fraction(1)) if dd else Fraction(0)
    v = [wi - t * di for wi, di in zip(w, d, strict=True)]
    return _dot(v, v)


def _orient(a, b, c):
    return (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])


def _within_box(a, b, p):
    return all(min(x, y) <= z <= max(x, y) for x, y, z in zip(a, b, p, strict=True))


def exact_intersect_2d(p1, q1, p2, q2):
    """Exact intersection test of two planar segments by orientation signs."""
    o1, o2 = _orient(p1, q1, p2), _orient(p1, q1, q2)
    o3, o4 = _orient(p2, q2, p1), _orient(p2, q2, q1)
    if o1 * o2 < 0 and o3 * o4 < 0:
        return True
    return (
        (o1 == 0 and _within_box(p1, q1, p2))
        or (o2 == 0 and _within_box(p1, q1, q2))
        or (o3 == 0 and _within_box(p2, q2, p1))
        or (o4 == 0 and _within_box(p2, q2, q1))
    )


def exact_distance_sq_2d(p1, q1, p2, q2):
    """Exact squared distance of planar segments: 0 if they meet, else the endpoint minimum."""
    p1, q1, p2, q2 = _f(p1), _f(q1), _f(p2), _f(q2)
    if exact_intersect_2d(p1, q1, p2, q2):
        return Fraction(0)
    return min(
        exact_point_segment_sq(p1, p2, q2),
        exact_point_segment_sq(q1, p2, q2),
        exact_point_segment_sq(p2, p1, q1),
        exact_point_segment_sq(q2, p1, q1),
    )


def exact_distance_sq(p1, q1, p2, q2):
    """Exact squared distance in any dimension: interior critical point and the four edges."""
    p1, q1, p2, q2 = _f(p1), _f(q1), _f(p2), _f(q2)
    d1, d2, r = _sub(q1, p1), _sub(q2, p2), _sub(p1, p2)
    a, b, e = _dot(d1, d1), _dot(d1, d2), _dot(d2, d2)
    c, f = _dot(d1, r), _dot(d2, r)
    candidates = [
        exact_point_segment_sq(p1, p2, q2),
        exact_point_segment_sq(q1, p2, q2),
        exact_point_segment_sq(p2, p1, q1),
        exact_point_segment_sq(q2, p1, q1),
    ]
    det = a * e - b * b
    if det != 0:
        s, t = (b * f - c * e) / det, (a * f - b * c) / det
        if 0 <= s <= 1 and 0 <= t <= 1:
            v = [ri + s * x - t * y for ri, x, y in zip(r, d1, d2, strict=True)]
            candidates.append(_dot(v, v))
    return min(candidates)


def exact(p1, q1, p2, q2):
    return math.sqrt(exact_distance_sq(p1, q1, p2, q2))


def geometry(p, q):
    return shapely.Point(p) if np.array_equal(p, q) else shapely.LineString([p, q])


# ----------------------------------------------------------------- degenerate cases
def _rotation(angle):
    c, s = math.cos(angle), math.sin(angle)
    return np.array([[c, -s], [s, c]])


def degenerate_cases_2d():
    """Named planar configurations of segments of about 1 m (scale them for 1 mm)."""
    o = np.zeros(2)
    x = np.array([1.0, 0.0])
    cases = {
        "parallel": (o, x, np.array([0.2, 0.3]), np.array([1.4, 0.3])),
        "parallel-reversed": (o, x, np.array([1.4, -0.3]), np.array([0.2, -0.3])),
        "collinear-overlap": (o, x, np.array([0.5, 0.0]), np.array([1.5, 0.0])),
        "collinear-contained": (o, x, np.array([0.7, 0.0]), np.array([0.2, 0.0])),
        "collinear-disjoint": (o, x, np.array([1.25, 0.0]), np.array([2.0, 0.0])),
        "collinear-touching": (o, x, x.copy(), np.array([2.0, 0.0])),
        "zero-length-one": (o, x, np.array([0.3, 0.4]), np.array([0.3, 0.4])),
        "zero-length-one-on": (o, x, np.array([0.3, 0.0]), np.array([0.3, 0.0])),
        "zero-length-first": (np.array([0.3, 0.4]), np.array([0.3, 0.4]), o, x),
        "zero-length-both": (np.array([0.3, 0.4]), np.array([0.3, 0.4]), o, o.copy()),
        "zero-length-both-equal": (x.copy(), x.copy(), x.copy(), x.copy()),
        "t-junction": (o, x, np.array([0.5, 0.0]), np.array([0.5, 0.7])),
        "t-junction-end": (o, x, np.array([0.5, 0.7]), np.array([0.5, 0.0])),
        "t-junction-gap": (o, x, np.array([0.5, 1e-9]), np.array([0.5, 0.7])),
        "crossing": (o, x, np.array([0.4, -0.5]), np.array([0.6, 0.5])),
        "end-to-end": (o, x, x.copy(), np.array([1.0, 1.0])),
    }
    rng = np.random.default_rng(7)
    for exponent in range(2, 13):
        theta = 10.0**-exponent
        rot = _rotation(theta)
        for offset in (0.0, 1e-9, 1e-3, 0.3):
            for shift in (0.0, 0.5, 0.999999, 1.2):
                p2 = np.array([shift, offset]) - rot @ np.array([0.5, 0.0])
                q2 = p2 + rot @ np.array([rng.uniform(0.5, 1.5), 0.0])
                cases[f"near-parallel-{exponent}-{offset}-{shift}"] = (o, x, p2, q2)
        # crossing in the middle at a tiny angle, and touching at the end
        cases[f"near-parallel-crossing-{exponent}"] = (
            o,
            x,
            np.array([0.0, -0.5 * theta]),
            np.array([1.0, 0.5 * theta]),
        )
        cases[f"near-parallel-touching-{exponent}"] = (o, x, x.copy(), x + rot @ x)
    return cases


def placed(case, scale, rng):
    """A case rotated, scaled and moved to a random place in the plane."""
    rot = _rotation(rng.uniform(-math.pi, math.pi))
    base = rng.uniform(-1.0, 1.0, 2)
    return tuple(base + scale * (rot @ p) for p in case)


CASES = degenerate_cases_2d()


@pytest.mark.parametrize("scale", [1.0, 1e-3])
def test_2d_degenerate_cases_against_exact(scale):
    rng = np.random.default_rng(11)
    for name, case in CASES.items():
        for segments in (case, placed(case, scale, rng)):
            expected = math.sqrt(exact_distance_sq_2d(*segments))
            assert expected == pytest.approx(exact(*segments), abs=1e-15), name
            for order in (segments, segments[2:] + segments[:2], segments[::-1]):
                assert segment_distance_2d(*order) == pytest.approx(expected, abs=TOL), name


@pytest.mark.parametrize("scale", [1.0, 1e-3])
def test_3d_degenerate_cases_against_exact(scale):
    """The planar cases lifted into space, with offsets normal to their plane."""
    rng = np.random.default_rng(12)
    for name, case in CASES.items():
        for lift in (0.0, 1e-9, 1e-3, 1.0):
            q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
            base = rng.uniform(-1.0, 1.0, 3)
            p1, q1, p2, q2 = (base + scale * (q @ np.append(p, 0.0)) for p in case)
            normal = scale * lift * q[:, 2]
            p2, q2 = p2 + normal, q2 + normal
            expected = exact(p1, q1, p2, q2)
            got = segment_distance_3d(p1, q1, p2, q2)
            assert got == pytest.approx(expected, abs=TOL), (name, lift)
            assert segment_distance_3d(p2, q2, p1, q1) == pytest.approx(expected, abs=TOL)


def test_2d_near_parallel_random_angles_against_exact():
    rng = np.random.default_rng(13)
    for _ in range(2000):
        theta = 10.0 ** rng.uniform(-16, -1) * rng.choice([-1.0, 1.0])
        p1 = rng.uniform(-1, 1, 2)
        d1 = _rotation(rng.uniform(-math.pi, math.pi)) @ np.array([rng.uniform(0.001, 1.5), 0.0])
        d2 = _rotation(theta) @ d1 * rng.uniform(-1.5, 1.5)
        p2 = p1 + d1 * rng.uniform(-1.5, 1.5) + rng.choice([0.0, 1e-12, 1e-6, 0.1]) * d1[::-1]
        segments = (p1, p1 + d1, p2, p2 + d2)
        expected = math.sqrt(exact_distance_sq_2d(*segments))
        assert segment_distance_2d(*segments) == pytest.approx(expected, abs=TOL)


def test_3d_near_parallel_random_angles_against_exact():
    rng = np.random.default_rng(14)
    for _ in range(2000):
        theta = 10.0 ** rng.uniform(-16, -1)
        q, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        length = rng.uniform(0.001, 1.5)
        d1 = length * q[:, 0]
        d2 = (math.cos(theta) * q[:, 0] + math.sin(theta) * q[:, 1]) * rng.uniform(-1.5, 1.5)
        p1 = rng.uniform(-1, 1, 3)
        p2 = (
            p1
            + d1 * rng.uniform(-1.5, 1.5)
            + q[:, 1] * rng.choice([0.0, 1e-9, 1e-3])
            + q[:, 2] * rng.choice([0.0, 1e-9, 1e-3, 1.0])
        )
        segments = (p1, p1 + d1, p2, p2 + d2)
        assert segment_distance_3d(*segments) == pytest.approx(exact(*segments), abs=TOL)


# ----------------------------------------------------------------- property tests
# GEOS (shapely) returns inf for segments shorter than about 1e-154 m (their squared length
# underflows), so coordinates below 1e-100 are flushed to zero; the kernels' own handling of
# such segments is tested against the exact reference in test_tiny_segments.
coordinate = st.one_of(
    st.floats(-1.0, 1.0, allow_nan=False).map(lambda v: v if abs(v) > 1e-100 else 0.0),
    st.integers(-4, 4).map(lambda k: k / 4.0),  # a coarse lattice: touching, collinear, equal
)
point2 = st.tuples(coordinate, coordinate).map(np.array)
point3 = st.tuples(coordinate, coordinate, coordinate).map(np.array)
radius = st.floats(0.0, 0.5, allow_nan=False)


@settings(max_examples=300, deadline=None)
@given(point2, point2, point2, point2, radius, radius)
def test_2d_against_shapely_and_exact(p1, q1, p2, q2, r1, r2):
    reference = geometry(p1, q1).distance(geometry(p2, q2))
    expected = math.sqrt(exact_distance_sq_2d(p1, q1, p2, q2))
    assert reference == pytest.approx(expected, abs=TOL)
    closest = segment_closest_2d(p1, q1, p2, q2)
    assert isinstance(closest, SegmentClosest)
    assert closest.distance == pytest.approx(expected, abs=TOL)
    assert segment_distance_2d(p1, q1, p2, q2) == closest.distance
    capsule = capsule_distance_2d(p1, q1, r1, p2, q2, r2)
    assert capsule == pytest.approx(expected - r1 - r2, abs=TOL)
    if geometry(p1, q1).intersects(geometry(p2, q2)):
        assert capsule == pytest.approx(-r1 - r2, abs=TOL)
    # the parameters name points at that distance
    assert 0.0 <= closest.s <= 1.0 and 0.0 <= closest.t <= 1.0
    c1 = p1 + closest.s * (q1 - p1)
    c2 = p2 + closest.t * (q2 - p2)
    assert np.linalg.norm(c1 - c2) == pytest.approx(closest.distance, abs=TOL)
    # the same segments in the plane z = 0 of space
    lifted = [np.append(p, 0.0) for p in (p1, q1, p2, q2)]
    assert segment_distance_3d(*lifted) == pytest.approx(expected, abs=TOL)


@settings(max_examples=300, deadline=None)
@given(point3, point3, point3, point3, radius, radius)
def test_3d_against_exact(p1, q1, p2, q2, r1, r2):
    expected = exact(p1, q1, p2, q2)
    closest = segment_closest_3d(p1, q1, p2, q2)
    assert closest.distance == pytest.approx(expected, abs=TOL)
    assert segment_distance_3d(q1, p1, q2, p2) == pytest.approx(expected, abs=TOL)
    assert capsule_distance_3d(p1, q1, r1, p2, q2, r2) == pytest.approx(expected - r1 - r2, abs=TOL)
    c1 = p1 + closest.s * (q1 - p1)
    c2 = p2 + closest.t * (q2 - p2)
    assert np.linalg.norm(c1 - c2) == pytest.approx(closest.distance, abs=TOL)


@settings(max_examples=200, deadline=None)
@given(point2, point2, point2)
def test_point_segment_distance_2d(x, p, q):
    expected = math.sqrt(exact_point_segment_sq(_f(x), _f(p), _f(q)))
    assert point_segment_distance(x, p, q) == pytest.approx(expected, abs=TOL)
    assert point_segment_distance(x, p, q) == pytest.approx(
        shapely.Point(x).distance(geometry(p, q)), abs=TOL
    )
    assert segment_distance_2d(x, x, p, q) == pytest.approx(expected, abs=TOL)


@settings(max_examples=200, deadline=None)
@given(point3, point3, point3)
def test_point_segment_distance_3d(x, p, q):
    expected = math.sqrt(exact_point_segment_sq(_f(x), _f(p), _f(q)))
    assert point_segment_distance(x, p, q) == pytest.approx(expected, abs=TOL)
    assert segment_distance_3d(p, q, x, x) == pytest.approx(expected, abs=TOL)


def test_tiny_segments_against_exact():
    rng = np.random.default_rng(15)
    for exponent in (-100, -150, -155, -160, -200, -300, -320):
        for _ in range(50):
            p1, p2 = rng.uniform(-1, 1, 3), rng.uniform(-1, 1, 3)
            q1 = p1 + rng.normal(size=3) * 10.0**exponent
            q2 = p2 + rng.normal(size=3) * rng.choice([10.0**exponent, 1.0])
            assert segment_distance_3d(p1, q1, p2, q2) == pytest.approx(
                exact(p1, q1, p2, q2), abs=TOL
            )
            assert segment_distance_2d(p1[:2], q1[:2], p2[:2], q2[:2]) == pytest.approx(
                exact(p1[:2], q1[:2], p2[:2], q2[:2]), abs=TOL
            )
            assert segment_distance_2d(p1[:2], q1[:2], p1[:2], p1[:2]) <= 1e-100


def test_closest_parameters_of_known_cases():
    a = np.array
    crossing = segment_closest_2d(a([0.0, 0.0]), a([2.0, 0.0]), a([1.5, -1.0]), a([1.5, 3.0]))
    assert crossing == (0.0, 0.75, 0.25)
    skew = segment_closest_3d(
        a([0.0, 0.0, 0.0]), a([2.0, 0.0, 0.0]), a([0.5, -1.0, 1.0]), a([0.5, 1.0, 1.0])
    )
    assert skew == (1.0, 0.25, 0.5)
    # closest to an end point on both segments
    ends = segment_closest_2d(a([0.0, 0.0]), a([1.0, 0.0]), a([2.0, 1.0]), a([3.0, 1.0]))
    assert ends.s == 1.0 and ends.t == 0.0 and ends.distance == pytest.approx(math.sqrt(2.0))
    # capsules overlapping by 0.1 m
    assert capsule_distance_2d(
        a([0.0, 0.0]), a([1.0, 0.0]), 0.3, a([0.0, 0.5]), a([1.0, 0.5]), 0.3
    ) == pytest.approx(-0.1, abs=1e-15)
