"""Capsule distance grids (numba, 2-D and 3-D) against scalar kernels, numpy and exact values."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest
from reference import capsule_distance_grid_numpy

from coordspace.geometry.grid import GridDistance, capsule_distance_grid, capsule_distance_grid_3d
from coordspace.geometry.segments import capsule_distance_2d, capsule_distance_3d

TOL = 1e-12  # [m]


def exact_distance(p1, q1, p2, q2):
    """Exact segment distance from Fractions: interior critical point or one of four edges."""
    p1, q1, p2, q2 = ([Fraction(float(x)) for x in p] for p in (p1, q1, p2, q2))

    def sub(u, v):
        return [x - y for x, y in zip(u, v, strict=True)]

    def dot(u, v):
        return sum(x * y for x, y in zip(u, v, strict=True))

    def point_segment(p, a, b):
        d, w = sub(b, a), sub(p, a)
        t = min(max(dot(w, d) / dot(d, d), Fraction(0)), Fraction(1)) if dot(d, d) else 0
        v = [x - t * y for x, y in zip(w, d, strict=True)]
        return dot(v, v)

    d1, d2, r = sub(q1, p1), sub(q2, p2), sub(p1, p2)
    a, b, e, c, f = dot(d1, d1), dot(d1, d2), dot(d2, d2), dot(d1, r), dot(d2, r)
    best = min(
        point_segment(p1, p2, q2),
        point_segment(q1, p2, q2),
        point_segment(p2, p1, q1),
        point_segment(q2, p1, q1),
    )
    det = a * e - b * b
    if det:
        s, t = (b * f - c * e) / det, (a * f - b * c) / det
        if 0 <= s <= 1 and 0 <= t <= 1:
            v = [x + s * y - t * z for x, y, z in zip(r, d1, d2, strict=True)]
            best = min(best, dot(v, v))
    return math.sqrt(best)


def random_arm(rng, samples, links, dim=2, zero_links=()):
    """Joint points of shape (samples, links + 1, dim) of a random chain near the origin."""
    points = np.empty((samples, links + 1, dim))
    points[:, 0] = rng.uniform(-0.5, 0.5, dim)
    for i in range(links):
        step = rng.normal(size=(samples, dim)) * rng.uniform(0.2, 0.8)
        points[:, i + 1] = points[:, i] + (0.0 if i in zero_links else step)
    return points


def scalar_grid(points1, radii1, points2, radii2):
    """All link-pair capsule distances by the scalar kernel, shape (R1, R2, n1 * n2)."""
    kernel = capsule_distance_2d if points1.shape[2] == 2 else capsule_distance_3d
    n1, n2 = radii1.size, radii2.size
    out = np.empty((points1.shape[0], points2.shape[0], n1 * n2))
    for k1, a in enumerate(points1):
        for k2, b in enumerate(points2):
            for i in range(n1):
                for j in range(n2):
                    out[k1, k2, i * n2 + j] = kernel(
                        a[i], a[i + 1], radii1[i], b[j], b[j + 1], radii2[j]
                    )
    return out


GRIDS = {2: capsule_distance_grid, 3: capsule_distance_grid_3d}


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize(("n1", "n2"), [(1, 1), (2, 2), (1, 3), (3, 2), (2, 1)])
def test_grid_against_scalar_kernel_and_numpy(dim, n1, n2):
    rng = np.random.default_rng(10 * n1 + n2 + 100 * dim)
    points1, points2 = random_arm(rng, 23, n1, dim), random_arm(rng, 31, n2, dim)
    radii1, radii2 = rng.uniform(0.0, 0.1, n1), rng.uniform(0.0, 0.1, n2)
    result = GRIDS[dim](points1, radii1, points2, radii2)
    assert isinstance(result, GridDistance)
    assert result.distance.shape == (23, 31) and result.distance.dtype == np.float64
    assert result.pair.shape == (23, 31) and result.pair.dtype == np.int32
    every = scalar_grid(points1, radii1, points2, radii2)
    np.testing.assert_allclose(result.distance, every.min(axis=2), rtol=0, atol=TOL)
    # the reported pair attains the minimum (ties at shared joints allowed)
    at_pair = np.take_along_axis(every, result.pair[..., None].astype(np.intp), axis=2)[..., 0]
    np.testing.assert_allclose(at_pair, result.distance, rtol=0, atol=TOL)
    assert result.pair.min() >= 0 and result.pair.max() < n1 * n2
    # and it is the scalar argmin wherever the runner-up is clearly farther
    ordered = np.sort(every, axis=2)
    clear = ordered[..., 0] + 1e-9 < (ordered[..., 1] if n1 * n2 > 1 else np.inf)
    np.testing.assert_array_equal(result.pair[clear], every.argmin(axis=2)[clear])
    reference = capsule_distance_grid_numpy(points1, radii1, points2, radii2)
    np.testing.assert_allclose(reference.distance, result.distance, rtol=0, atol=TOL)
    np.testing.assert_array_equal(reference.pair[clear], result.pair[clear])


@pytest.mark.parametrize("dim", [2, 3])
def test_large_grid_against_numpy_reference(dim):
    rng = np.random.default_rng(20 + dim)
    points1, points2 = random_arm(rng, 300, 2, dim), random_arm(rng, 257, 2, dim)
    radii = np.array([0.05, 0.03])
    result = GRIDS[dim](points1, radii, points2, radii[::-1])
    reference = capsule_distance_grid_numpy(points1, radii, points2, radii[::-1])
    np.testing.assert_allclose(result.distance, reference.distance, rtol=0, atol=TOL)
    # the pairs differ only on ties, e.g. where a shared elbow is the closest point
    kernel = capsule_distance_2d if dim == 2 else capsule_distance_3d
    differ = np.argwhere(result.pair != reference.pair)
    assert len(differ) < 0.01 * result.pair.size
    for k1, k2 in differ:
        for code in (result.pair[k1, k2], reference.pair[k1, k2]):
            i, j = divmod(int(code), 2)
            value = kernel(
                points1[k1, i],
                points1[k1, i + 1],
                radii[i],
                points2[k2, j],
                points2[k2, j + 1],
                radii[::-1][j],
            )
            assert value == pytest.approx(result.distance[k1, k2], abs=TOL)
    assert (result.distance < 0).any() and (result.distance > 0).any()


@pytest.mark.parametrize("dim", [2, 3])
def test_zero_length_links(dim):
    rng = np.random.default_rng(30 + dim)
    points1 = random_arm(rng, 17, 3, dim, zero_links=(1,))
    points2 = random_arm(rng, 19, 2, dim, zero_links=(0, 1))  # the whole arm is one point
    radii1, radii2 = np.array([0.02, 0.05, 0.01]), np.array([0.03, 0.0])
    result = GRIDS[dim](points1, radii1, points2, radii2)
    every = scalar_grid(points1, radii1, points2, radii2)
    np.testing.assert_allclose(result.distance, every.min(axis=2), rtol=0, atol=TOL)
    # robot 2 is a point: the distance is the point's distance to robot 1's links
    point = points2[:, 0]
    expected = np.empty((17, 19))
    for k1 in range(17):
        for k2 in range(19):
            expected[k1, k2] = min(
                exact_distance(points1[k1, i], points1[k1, i + 1], point[k2], point[k2])
                - radii1[i]
                - 0.03
                for i in range(3)
            )
    np.testing.assert_allclose(result.distance, expected, rtol=0, atol=TOL)
    reference = capsule_distance_grid_numpy(points1, radii1, points2, radii2)
    np.testing.assert_allclose(reference.distance, expected, rtol=0, atol=TOL)


def _near_parallel_arms(rng, samples, dim):
    """Arms whose links are nearly parallel, collinear, touching or crossing at tiny angles."""
    base = rng.normal(size=dim)
    base /= np.linalg.norm(base)
    normal = rng.normal(size=dim)
    normal -= normal @ base * base
    normal /= np.linalg.norm(normal)
    lift = np.zeros(dim)  # out of the links' plane, where the 3-D kernel is most fragile
    if dim == 3:
        lift = np.cross(base, normal)
    points1 = np.empty((samples, 3, dim))
    points2 = np.empty((samples, 3, dim))
    for k in range(samples):
        angles = 10.0 ** rng.uniform(-16, -2, 4) * rng.choice([-1.0, 1.0], 4)
        offsets = rng.choice([0.0, 1e-12, 1e-6, 0.05], 2)
        along = rng.uniform(-0.5, 1.5, 2)
        for robot, points in enumerate((points1, points2)):
            points[k, 0] = along[robot] * base + offsets[robot] * normal
            points[k, 0] += robot * rng.choice([0.0, 1e-9, 1e-3, 0.5]) * lift
            for i in range(2):
                theta = angles[2 * robot + i]
                direction = math.cos(theta) * base + math.sin(theta) * normal
                step = rng.choice([0.0, 1e-3, 0.7]) * direction
                points[k, i + 1] = points[k, i] + step
    return points1, points2


@pytest.mark.parametrize("dim", [2, 3])
def test_near_parallel_grid_against_exact(dim):
    """fastmath must not cost accuracy where the scheme is most fragile."""
    rng = np.random.default_rng(40 + dim)
    points1, points2 = _near_parallel_arms(rng, 24, dim)
    radii = np.array([0.0, 0.0])
    result = GRIDS[dim](points1, radii, points2, radii)
    expected = np.empty((24, 24))
    for k1 in range(24):
        for k2 in range(24):
            a, b = points1[k1], points2[k2]
            expected[k1, k2] = min(
                exact_distance(a[i], a[i + 1], b[j], b[j + 1]) for i in range(2) for j in range(2)
            )
    np.testing.assert_allclose(result.distance, expected, rtol=0, atol=TOL)
    np.testing.assert_allclose(
        capsule_distance_grid_numpy(points1, radii, points2, radii).distance,
        expected,
        rtol=0,
        atol=1e-9,  # the plain formulation is not made for this; it stays close all the same
    )


def test_grid_of_one_sample_and_empty_grids():
    a = np.array([[[0.0, 0.0], [1.0, 0.0]]])
    b = np.array([[[0.5, 0.5], [0.5, 0.2], [0.5, -1.0]]])
    result = capsule_distance_grid(a, [0.1], b, [0.05, 0.05])
    assert result.distance.shape == (1, 1)
    assert result.distance[0, 0] == pytest.approx(-0.15, abs=1e-15)
    assert result.pair[0, 0] == 1
    empty = capsule_distance_grid(np.empty((0, 2, 2)), [0.1], b, [0.0, 0.0])
    assert empty.distance.shape == (0, 1) and empty.pair.shape == (0, 1)


def test_inputs_are_converted():
    rng = np.random.default_rng(50)
    points1 = rng.integers(-3, 3, (5, 3, 2))  # integers, then a strided view
    points2 = np.asfortranarray(random_arm(rng, 40, 2))[::2]
    result = capsule_distance_grid(points1, (0.1, 0.2), points2, [0.0, 0.1])
    reference = capsule_distance_grid_numpy(points1, (0.1, 0.2), points2, [0.0, 0.1])
    np.testing.assert_allclose(result.distance, reference.distance, rtol=0, atol=TOL)


@pytest.mark.parametrize(
    ("points1", "radii1", "message"),
    [
        (np.zeros((4, 1, 2)), np.zeros(0), "points{robot}: .* with n ≥ 1 links"),
        (np.zeros((4, 3, 3)), np.zeros(2), r"points{robot}: must have shape \(R, n \+ 1, 2\)"),
        (np.zeros((4, 3)), np.zeros(2), "points{robot}: must have shape"),
        (np.zeros((4, 3, 2)), np.zeros(3), r"radii{robot}: must have shape \(2,\)"),
        (np.full((4, 3, 2), np.nan), np.zeros(2), "points{robot}: must be finite"),
        (np.zeros((4, 3, 2)), np.array([0.1, -0.1]), "radii{robot}: must be finite and ≥ 0"),
    ],
)
def test_invalid_inputs_raise(points1, radii1, message):
    good = np.zeros((2, 3, 2))
    with pytest.raises(ValueError, match=message.format(robot=1)):
        capsule_distance_grid(points1, radii1, good, np.zeros(2))
    with pytest.raises(ValueError, match=message.format(robot=2)):
        capsule_distance_grid(good, np.zeros(2), points1, radii1)
    with pytest.raises(ValueError):
        capsule_distance_grid_numpy(np.zeros((2, 3, 2)), np.zeros(3), good, np.zeros(2))
