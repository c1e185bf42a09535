"""Intersection indices (Lee & Bien eq. 8–10) against shapely, linear solves and exact values."""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from coordspace.geometry.intersection import (
    IntersectionIndices,
    intersection_indices,
    segments_intersect,
)


def geometry(p, q):
    return shapely.Point(p) if np.array_equal(p, q) else shapely.LineString([p, q])


lattice = st.tuples(st.integers(-3, 3), st.integers(-3, 3)).map(lambda p: np.array(p, float))


@settings(max_examples=500, deadline=None)
@given(lattice, lattice, lattice, lattice)
def test_lattice_segments_against_shapely(p1, q1, p2, q2):
    """Small integers make every degenerate case common; all the arithmetic is exact."""
    expected = geometry(p1, q1).intersects(geometry(p2, q2))
    assert bool(segments_intersect(p1, q1, p2, q2)) == expected
    assert bool(segments_intersect(q2, p2, p1, q1)) == expected


@settings(max_examples=300, deadline=None)
@given(lattice, lattice, lattice, lattice)
def test_indices_against_exact_cramer(p1, q1, p2, q2):
    u, v, det = intersection_indices(p1, q1, p2, q2)
    f = [[Fraction(float(x)) for x in p] for p in (p1, q1, p2, q2)]
    d1 = [f[1][0] - f[0][0], f[1][1] - f[0][1]]
    d2 = [f[3][0] - f[2][0], f[3][1] - f[2][1]]
    w = [f[2][0] - f[0][0], f[2][1] - f[0][1]]
    # solve u d1 − v d2 = w by elimination, independently of the closed form
    exact_det = d1[0] * d2[1] - d1[1] * d2[0]
    assert det == exact_det
    if exact_det == 0:
        assert np.isnan(u) and np.isnan(v)
        return
    matrix = [[d1[0], -d2[0], w[0]], [d1[1], -d2[1], w[1]]]
    if matrix[0][0] == 0:
        matrix.reverse()
    factor = matrix[1][0] / matrix[0][0]
    row = [b - factor * a for a, b in zip(matrix[0], matrix[1], strict=True)]
    exact_v = row[2] / row[1]
    exact_u = (matrix[0][2] - matrix[0][1] * exact_v) / matrix[0][0]
    assert u == pytest.approx(float(exact_u), rel=1e-15, abs=1e-15)
    assert v == pytest.approx(float(exact_v), rel=1e-15, abs=1e-15)
    inside = 0 <= exact_u <= 1 and 0 <= exact_v <= 1
    assert bool(segments_intersect(p1, q1, p2, q2)) == inside


def test_random_segments_against_linear_solve_and_shapely():
    rng = np.random.default_rng(3)
    p1, q1, p2, q2 = rng.uniform(-1.0, 1.0, (4, 5000, 2))
    u, v, det = intersection_indices(p1, q1, p2, q2)
    d1, d2, w = q1 - p1, q2 - p2, p2 - p1
    np.testing.assert_allclose(det, np.linalg.det(np.stack((d1, d2), axis=-2)), atol=1e-14)
    solved = np.linalg.solve(np.stack((d1, -d2), axis=-1), w[..., None])[..., 0]
    np.testing.assert_allclose(u, solved[:, 0], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(v, solved[:, 1], rtol=1e-9, atol=1e-9)
    # both parametrisations name the same point: the lines' crossing
    np.testing.assert_allclose(p1 + u[:, None] * d1, p2 + v[:, None] * d2, rtol=0, atol=1e-9)
    hit = segments_intersect(p1, q1, p2, q2)
    np.testing.assert_array_equal(hit, (u >= 0) & (u <= 1) & (v >= 0) & (v <= 1))
    expected = np.array(
        [
            geometry(*a).intersects(geometry(*b))
            for a, b in zip(zip(p1, q1, strict=True), zip(p2, q2, strict=True), strict=True)
        ]
    )
    np.testing.assert_array_equal(hit, expected)
    assert 0.1 < hit.mean() < 0.9
    # and that point is shapely's intersection point
    for k in np.flatnonzero(hit)[:200]:
        point = geometry(p1[k], q1[k]).intersection(geometry(p2[k], q2[k]))
        np.testing.assert_allclose([point.x, point.y], p1[k] + u[k] * d1[k], rtol=0, atol=1e-12)


@pytest.mark.parametrize(
    ("p2", "q2", "expected"),
    [
        ((0.5, 0.0), (1.5, 0.0), True),  # collinear, overlapping
        ((0.2, 0.0), (0.7, 0.0), True),  # collinear, contained
        ((1.5, 0.0), (1.0, 0.0), True),  # collinear, touching end to end
        ((1.5, 0.0), (2.0, 0.0), False),  # collinear, disjoint
        ((-2.0, 0.0), (-0.5, 0.0), False),  # collinear, disjoint on the other side
        ((0.0, 1.0), (1.0, 1.0), False),  # parallel
        ((0.5, 0.0), (0.5, 0.0), True),  # a point on the segment
        ((0.5, 1.0), (0.5, 1.0), False),  # a point off the segment
        ((2.0, 0.0), (2.0, 0.0), False),  # a point on the line, off the segment
        ((0.5, 0.0), (0.5, 1.0), True),  # T-junction
        ((1.0, 0.0), (2.0, 1.0), True),  # end to end at an angle
        ((0.5, 2.0**-40), (0.5, 1.0), False),  # a hair's breadth above
    ],
)
def test_named_cases(p2, q2, expected):
    p1, q1 = np.array([0.0, 0.0]), np.array([1.0, 0.0])
    assert bool(segments_intersect(p1, q1, p2, q2)) is expected
    assert bool(segments_intersect(q1, p1, q2, p2)) is expected
    assert bool(segments_intersect(p2, q2, p1, q1)) is expected
    assert geometry(p1, q1).intersects(geometry(np.array(p2), np.array(q2))) is expected


def test_two_points():
    a, b = np.array([0.3, 0.4]), np.array([0.3, 0.5])
    assert segments_intersect(a, a, a, a)
    assert not segments_intersect(a, a, b, b)


def test_known_indices_and_the_paper_sign_of_det():
    result = intersection_indices([0.0, 0.0], [2.0, 0.0], [1.5, -1.0], [1.5, 3.0])
    assert isinstance(result, IntersectionIndices)
    assert result == (0.75, 0.25, 8.0)
    # the paper's DET (8-c) is (P2 − Q2) × (P1 − Q1) = D2 × D1 = −DET
    p1, q1, p2, q2 = (0.0, 0.0), (2.0, 0.0), (1.5, -1.0), (1.5, 3.0)
    paper_det = (p2[0] - q2[0]) * (p1[1] - q1[1]) - (p2[1] - q2[1]) * (p1[0] - q1[0])
    assert paper_det == -result.det
    parallel = intersection_indices([0.0, 0.0], [1.0, 1.0], [0.0, 1.0], [2.0, 3.0])
    assert parallel.det == 0.0 and np.isnan(parallel.u) and np.isnan(parallel.v)


def test_broadcasting_and_shapes():
    rng = np.random.default_rng(4)
    p1 = rng.uniform(-1, 1, (7, 1, 2))
    q1 = rng.uniform(-1, 1, (7, 1, 2))
    p2 = rng.uniform(-1, 1, (1, 5, 2))
    q2 = rng.uniform(-1, 1, 2)
    u, v, det = intersection_indices(p1, q1, p2, q2)
    assert u.shape == v.shape == det.shape == (7, 5)
    assert segments_intersect(p1, q1, p2, q2).shape == (7, 5)
    assert intersection_indices(p1[3, 0], q1[3, 0], p2[0, 2], q2).u == u[3, 2]
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        intersection_indices(np.zeros(3), np.zeros(3), np.zeros(3), np.zeros(3))
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 2\)"):
        segments_intersect(0.0, 0.0, 0.0, 0.0)
