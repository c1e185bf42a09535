"""Capsule-set distance kernels against independent references: numpy and coal."""

from __future__ import annotations

import numpy as np
import pytest

from coordspace.exceptions import ModelError
from coordspace.geometry.capsule_sets import (
    PARALLEL_THRESHOLD,
    capsule_set_distance_grid,
    capsule_set_distance_pairs,
)

# ------------------------------------------------------------------ independent references


def _point_segment(x, a, b):
    """Distance [m] from points x to segments a→b, broadcast over leading axes."""
    d = b - a
    dd = np.einsum("...k,...k->...", d, d)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(dd > 0.0, np.einsum("...k,...k->...", x - a, d) / dd, 0.0)
    t = np.clip(t, 0.0, 1.0)
    v = x - a - t[..., None] * d
    return np.sqrt(np.einsum("...k,...k->...", v, v))


def _segment_reference(a1, b1, a2, b2):
    """Segment distance by a different method: the four end-point distances and the
    interior critical point of the 2 x 2 normal equations where it lies inside both."""
    candidates = [
        _point_segment(a1, a2, b2),
        _point_segment(b1, a2, b2),
        _point_segment(a2, a1, b1),
        _point_segment(b2, a1, b1),
    ]
    d1, d2, r = b1 - a1, b2 - a2, a1 - a2
    dot = lambda u, v: np.einsum("...k,...k->...", u, v)  # noqa: E731
    a, b, e, c, f = dot(d1, d1), dot(d1, d2), dot(d2, d2), dot(d1, r), dot(d2, r)
    det = np.cross(d1, d2)
    det = dot(det, det)
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (b * f - c * e) / det
        t = (a * f - b * c) / det
    inside = (det > 1e-24 * np.maximum(a * e, 1e-300)) & (s > 0) & (s < 1) & (t > 0) & (t < 1)
    s, t = np.where(inside, s, 0.0), np.where(inside, t, 0.0)
    v = r + s[..., None] * d1 - t[..., None] * d2
    interior = np.where(inside, np.sqrt(dot(v, v)), np.inf)
    return np.minimum(np.min(candidates, axis=0), interior)


def _pair_values(ends1, radii1, ends2, radii2):
    """Every capsule pair's signed distance, shape (N1, N2, C1, C2)."""
    e1 = ends1[:, None, :, None]
    e2 = ends2[None, :, None, :]
    seg = _segment_reference(e1[..., 0, :], e1[..., 1, :], e2[..., 0, :], e2[..., 1, :])
    return seg - radii1[:, None] - radii2[None, :]


def numpy_grid(ends1, radii1, ends2, radii2, pairs=None):
    """Brute-force reference: the minimum over the tested pairs and the first such pair."""
    values = _pair_values(ends1, radii1, ends2, radii2)
    c1, c2 = values.shape[2:]
    flat = values.reshape(values.shape[0], values.shape[1], c1 * c2)
    if pairs is not None:
        mask = np.full(c1 * c2, np.inf)
        mask[np.asarray(pairs)[:, 0] * c2 + np.asarray(pairs)[:, 1]] = 0.0
        flat = flat + mask
    return flat.min(axis=2), flat, np.argmin(flat, axis=2)


def _frame(u):
    """Rotation whose z axis is the unit vector u."""
    z = u / np.linalg.norm(u)
    helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x = np.cross(helper, z)
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


def coal_capsule_distance(a1, b1, r1, a2, b2, r2):
    """Signed capsule distance [m] from coal (capsule axis along its local z)."""
    coal = pytest.importorskip("coal")

    def placed(a, b, r):
        d = b - a
        length = float(np.linalg.norm(d))
        tf = coal.Transform3s()
        tf.setTranslation(0.5 * (a + b))
        if length > 0.0:
            tf.setRotation(_frame(d))
        # coal.Capsule(radius, lz): lz is the full length of the axis (halfLength = lz / 2)
        return coal.Capsule(float(r), length), tf

    g1, t1 = placed(a1, b1, r1)
    g2, t2 = placed(a2, b2, r2)
    result = coal.DistanceResult()
    return coal.distance(g1, t1, g2, t2, coal.DistanceRequest(), result)


def random_sets(rng, n1, c1, n2, c2, spread=1.0):
    ends1 = rng.normal(scale=spread, size=(n1, c1, 2, 3))
    ends2 = rng.normal(scale=spread, size=(n2, c2, 2, 3))
    return ends1, rng.uniform(0.0, 0.3, c1), ends2, rng.uniform(0.0, 0.3, c2)


# ------------------------------------------------------------------------------ tests


@pytest.mark.parametrize("seed", range(4))
def test_random_sets_match_numpy_brute_force(seed):
    rng = np.random.default_rng(seed)
    ends1, radii1, ends2, radii2 = random_sets(rng, 23, 4, 31, 5)
    out = capsule_set_distance_grid(ends1, radii1, ends2, radii2)
    ref, flat, _ = numpy_grid(ends1, radii1, ends2, radii2)
    assert out.distance.shape == (23, 31) and out.distance.dtype == np.float64
    assert out.pair.dtype == np.int32
    np.testing.assert_allclose(out.distance, ref, rtol=0, atol=1e-12)
    # the pair index names a pair that reaches the minimum
    chosen = np.take_along_axis(flat, out.pair[..., None].astype(np.intp), axis=2)[..., 0]
    np.testing.assert_allclose(chosen, ref, rtol=0, atol=1e-12)


def test_random_sets_match_coal():
    rng = np.random.default_rng(7)
    ends1, radii1, ends2, radii2 = random_sets(rng, 6, 3, 5, 4, spread=0.5)
    ends2 = ends2 + np.array([0.9, 0.0, 0.0])
    out = capsule_set_distance_grid(ends1, radii1, ends2, radii2)
    worst = 0.0
    for i in range(6):
        for j in range(5):
            values = [coal_capsule_distance(*ends1[i, c1], radii1[c1], *ends2[j, c2], radii2[c2])
                      for c1 in range(3) for c2 in range(4)]
            worst = max(worst, abs(min(values) - out.distance[i, j]))
    assert worst <= 1e-9
    # the sample includes penetrating capsules (negative distances)
    assert (out.distance < 0).any() and (out.distance > 0).any()


def test_coal_agrees_on_every_single_pair_including_penetration():
    rng = np.random.default_rng(11)
    ends1, radii1, ends2, radii2 = random_sets(rng, 40, 1, 40, 1, spread=0.3)
    out = capsule_set_distance_pairs(ends1, radii1, ends2, radii2)
    ref = [coal_capsule_distance(*ends1[k, 0], radii1[0], *ends2[k, 0], radii2[0])
           for k in range(40)]
    np.testing.assert_allclose(out.distance, ref, rtol=0, atol=1e-9)
    assert (out.distance < 0).sum() >= 5


def test_spheres_degenerate_segments():
    rng = np.random.default_rng(3)
    c1, c2 = rng.normal(size=(8, 2, 3)), rng.normal(size=(9, 3, 3))
    ends1 = np.repeat(c1[:, :, None, :], 2, axis=2)
    ends2 = np.repeat(c2[:, :, None, :], 2, axis=2)
    r1, r2 = np.array([0.1, 0.2]), np.array([0.05, 0.0, 0.3])
    out = capsule_set_distance_grid(ends1, r1, ends2, r2)
    centers = np.linalg.norm(c1[:, None, :, None] - c2[None, :, None, :], axis=-1)
    values = (centers - r1[:, None] - r2[None, :]).reshape(8, 9, 6)
    np.testing.assert_allclose(out.distance, values.min(axis=2), rtol=0, atol=1e-14)
    np.testing.assert_array_equal(out.pair, values.argmin(axis=2))


def test_sphere_against_segment_and_coal():
    ends1 = np.array([[[[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]]]])
    ends2 = np.array([[[[-1.0, 2.0, 0.0], [1.0, 2.0, 0.0]]], [[[3.0, 4.0, 0.0], [5.0, 4.0, 0.0]]]])
    out = capsule_set_distance_grid(ends1, [0.25], ends2, [0.5])
    np.testing.assert_allclose(out.distance, [[2.0 - 0.75, 5.0 - 0.75]], rtol=0, atol=1e-15)
    ref = coal_capsule_distance(ends1[0, 0, 0], ends1[0, 0, 1], 0.25, *ends2[1, 0], 0.5)
    assert abs(ref - out.distance[0, 1]) <= 1e-9


@pytest.mark.parametrize("offset", [0.0, 0.3, 2.5])
def test_parallel_and_collinear_segments(offset):
    # segment 1 on the x axis from 0 to 1; segment 2 parallel at height h, shifted by offset
    h = 0.4
    ends1 = np.array([[[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0]]]])
    parallel = np.array([[[[offset, h, 0.0], [offset + 1.0, h, 0.0]]]])
    collinear = np.array([[[[offset + 1.5, 0.0, 0.0], [offset + 3.0, 0.0, 0.0]]]])
    reversed_ = parallel[:, :, ::-1]
    ends2 = np.concatenate([parallel, collinear, reversed_])
    out = capsule_set_distance_grid(ends1, [0.1], ends2, [0.05])
    gap = max(offset - 1.0, 0.0)
    expected = [np.hypot(gap, h), offset + 0.5, np.hypot(gap, h)]
    np.testing.assert_allclose(out.distance[0], np.array(expected) - 0.15, rtol=0, atol=1e-15)
    for j in range(3):
        ref = coal_capsule_distance(*ends1[0, 0], 0.1, *ends2[j, 0], 0.05)
        assert abs(ref - out.distance[0, j]) <= 1e-9


def test_overlapping_collinear_segments_penetrate_by_both_radii():
    ends1 = np.array([[[[0.0, 0.0, 1.0], [0.0, 0.0, 3.0]]]])
    ends2 = np.array([[[[0.0, 0.0, 2.0], [0.0, 0.0, 5.0]]]])
    out = capsule_set_distance_grid(ends1, [0.1], ends2, [0.2])
    assert out.distance[0, 0] == pytest.approx(-0.3, abs=1e-15)


def test_intersecting_capsules_give_segment_distance_minus_radii():
    rng = np.random.default_rng(5)
    n = 50
    centre = rng.normal(size=(n, 3))
    u, v = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    su, sv = rng.uniform(0.1, 0.9, (n, 1)), rng.uniform(0.1, 0.9, (n, 1))
    # both segments pass through centre: segment distance 0
    ends1 = np.stack([centre - su * u, centre + (1 - su) * u], axis=1)[:, None]
    ends2 = np.stack([centre - sv * v, centre + (1 - sv) * v], axis=1)[:, None]
    out = capsule_set_distance_pairs(ends1, [0.1], ends2, [0.07])
    np.testing.assert_allclose(out.distance, -0.17, rtol=0, atol=1e-14)
    # lifting segment 2 along the common normal by g gives distance g − r1 − r2
    normal = np.cross(u, v)
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    lifted = ends2 + (0.12 * normal)[:, None, None, :]
    out = capsule_set_distance_pairs(ends1, [0.1], lifted, [0.07])
    np.testing.assert_allclose(out.distance, 0.12 - 0.17, rtol=0, atol=1e-13)
    ref = [coal_capsule_distance(*ends1[k, 0], 0.1, *lifted[k, 0], 0.07) for k in range(10)]
    np.testing.assert_allclose(out.distance[:10], ref, rtol=0, atol=1e-9)


def test_pair_index_names_the_closest_pair_and_the_first_on_a_tie():
    far1 = [[10.0, 0.0, 0.0], [11.0, 0.0, 0.0]]
    far2 = [[-10.0, 0.0, 0.0], [-11.0, 0.0, 0.0]]
    ends1 = np.array([[far1, [[0.0, 0.0, 0.0], [0.0, 0.0, 1.0]], far1]])
    ends2 = np.array([[far2, far2, [[1.0, 0.0, 0.0], [1.0, 0.0, 1.0]], far2]])
    out = capsule_set_distance_grid(ends1, [0.0, 0.1, 0.0], ends2, [0.0, 0.0, 0.2, 0.0])
    assert out.pair[0, 0] == 1 * 4 + 2
    assert out.distance[0, 0] == pytest.approx(0.7, abs=1e-15)
    # identical capsules everywhere: every pair ties, the first index wins
    same = np.zeros((1, 3, 2, 3))
    same[..., 1, 2] = 1.0
    other = same + np.array([1.0, 0.0, 0.0])
    out = capsule_set_distance_grid(same, np.zeros(3), other, np.zeros(3))
    assert out.pair[0, 0] == 0 and out.distance[0, 0] == 1.0


def test_pairs_subset_is_the_minimum_over_those_pairs_only():
    rng = np.random.default_rng(9)
    ends1, radii1, ends2, radii2 = random_sets(rng, 17, 4, 19, 3)
    pairs = np.array([[3, 0], [0, 2], [2, 1], [0, 2]])
    out = capsule_set_distance_grid(ends1, radii1, ends2, radii2, pairs)
    ref, _, first = numpy_grid(ends1, radii1, ends2, radii2, pairs)
    np.testing.assert_allclose(out.distance, ref, rtol=0, atol=1e-12)
    assert set(np.unique(out.pair)) <= {3 * 3 + 0, 0 * 3 + 2, 2 * 3 + 1}
    np.testing.assert_array_equal(out.pair, first)
    pointwise = capsule_set_distance_pairs(ends1, radii1, ends2[:17], radii2, pairs)
    np.testing.assert_allclose(pointwise.distance, np.diagonal(ref), rtol=0, atol=1e-12)
    # the order and repetition of the given pairs do not matter
    again = capsule_set_distance_grid(ends1, radii1, ends2, radii2, pairs[::-1])
    np.testing.assert_array_equal(again.distance, out.distance)
    np.testing.assert_array_equal(again.pair, out.pair)


def _ur5e_paths(n1, n2, seed):
    from coordspace.robots import load_model

    rng = np.random.default_rng(seed)
    base = np.eye(4)
    base[:3, :3] = [[-1.0, 0, 0], [0, -1.0, 0], [0, 0, 1.0]]
    base[0, 3] = 0.9
    arms = [load_model("ur5e"), load_model("ur5e", base=base)]
    ends = []
    for arm, n in zip(arms, (n1, n2), strict=True):
        qa, qb = rng.uniform(-2.0, 2.0, (2, 6))
        ends.append(arm.capsule_points(qa + (qb - qa) * np.linspace(0, 1, n)[:, None]))
    return ends[0], arms[0].capsule_radii, ends[1], arms[1].capsule_radii


@pytest.mark.parametrize("seed", range(3))
def test_pruning_is_bit_for_bit_the_brute_force_on_ur5e_paths(seed):
    ends1, radii1, ends2, radii2 = _ur5e_paths(70, 101, seed)
    pruned = capsule_set_distance_grid(ends1, radii1, ends2, radii2)
    brute = capsule_set_distance_grid(ends1, radii1, ends2, radii2, prune=False)
    np.testing.assert_array_equal(pruned.distance, brute.distance)
    np.testing.assert_array_equal(pruned.pair, brute.pair)
    ref, flat, _ = numpy_grid(ends1, radii1, ends2, radii2)
    np.testing.assert_allclose(pruned.distance, ref, rtol=0, atol=1e-12)
    # consecutive capsules share end points, so pairs tie to rounding: the named pair is one
    # whose reference distance is the minimum
    chosen = np.take_along_axis(flat, pruned.pair[..., None].astype(np.intp), axis=2)[..., 0]
    np.testing.assert_allclose(chosen, ref, rtol=0, atol=1e-12)


@pytest.mark.parametrize("seed", range(3))
def test_pruning_is_bit_for_bit_the_brute_force_on_random_sets(seed):
    rng = np.random.default_rng(100 + seed)
    ends1, radii1, ends2, radii2 = random_sets(rng, 40, 5, 77, 6, spread=2.0)
    ends2 = np.cumsum(0.05 * ends2, axis=0)  # coherent columns, so blocks prune
    pruned = capsule_set_distance_grid(ends1, radii1, ends2, radii2)
    brute = capsule_set_distance_grid(ends1, radii1, ends2, radii2, prune=False)
    np.testing.assert_array_equal(pruned.distance, brute.distance)
    np.testing.assert_array_equal(pruned.pair, brute.pair)


def test_pointwise_kernel_matches_the_grid_diagonal_serial_and_parallel():
    rng = np.random.default_rng(2)
    n = PARALLEL_THRESHOLD + 5
    ends1, radii1, ends2, radii2 = random_sets(rng, n, 3, n, 2)
    out = capsule_set_distance_pairs(ends1, radii1, ends2, radii2)
    # sample k with sample k: (N, C1, 1) against (N, 1, C2)
    values = _segment_reference(ends1[:, :, None, 0], ends1[:, :, None, 1],
                                ends2[:, None, :, 0], ends2[:, None, :, 1])
    values = (values - radii1[:, None] - radii2[None, :]).reshape(n, -1)
    np.testing.assert_allclose(out.distance, values.min(axis=1), rtol=0, atol=1e-12)
    np.testing.assert_array_equal(out.pair, values.argmin(axis=1))
    small = capsule_set_distance_pairs(ends1[:50], radii1, ends2[:50], radii2)
    np.testing.assert_array_equal(small.distance, out.distance[:50])
    grid = capsule_set_distance_grid(ends1[:50], radii1, ends2[:50], radii2)
    np.testing.assert_allclose(np.diagonal(grid.distance), small.distance, rtol=0, atol=1e-14)


def test_empty_grids():
    rng = np.random.default_rng(0)
    ends1, radii1, ends2, radii2 = random_sets(rng, 0, 2, 5, 3)
    out = capsule_set_distance_grid(ends1, radii1, ends2, radii2)
    assert out.distance.shape == (0, 5) and out.pair.shape == (0, 5)
    out = capsule_set_distance_pairs(ends1, radii1, ends2[:0], radii2)
    assert out.distance.shape == (0,)


GOOD = (np.zeros((2, 3, 2, 3)), np.full(3, 0.1), np.ones((4, 2, 2, 3)), np.full(2, 0.1))


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({0: np.zeros((2, 3, 3))}, "ends1"),
        ({0: np.zeros((2, 3, 2, 2))}, "ends1"),
        ({0: np.zeros((2, 0, 2, 3))}, "ends1"),
        ({2: np.zeros((4, 2, 3, 3))}, "ends2"),
        ({1: np.full(2, 0.1)}, "radii1"),
        ({3: np.full((2, 1), 0.1)}, "radii2"),
        ({0: np.full((2, 3, 2, 3), np.nan)}, "ends1"),
        ({2: np.full((4, 2, 2, 3), np.inf)}, "ends2"),
        ({1: np.array([0.1, -0.1, 0.1])}, "radii1"),
        ({3: np.array([0.1, np.nan])}, "radii2"),
        ({"pairs": np.array([[0, 2]])}, "pairs"),
        ({"pairs": np.array([[3, 0]])}, "pairs"),
        ({"pairs": np.array([[-1, 0]])}, "pairs"),
        ({"pairs": np.array([0, 1])}, "pairs"),
        ({"pairs": np.zeros((0, 2), dtype=int)}, "pairs"),
        ({"pairs": np.array([[0.0, 1.0]])}, "pairs"),
    ],
)
def test_bad_inputs_are_refused_with_the_field_named(change, field):
    args = list(GOOD)
    pairs = change.pop("pairs", None)
    for k, v in change.items():
        args[k] = v
    with pytest.raises(ModelError) as err:
        capsule_set_distance_grid(*args, pairs=pairs)
    assert err.value.field == field
    assert str(err.value).startswith(field)


def test_pointwise_needs_matched_sample_counts():
    with pytest.raises(ModelError, match="same number of samples"):
        capsule_set_distance_pairs(*GOOD)


def test_exact_ties_and_static_blocks_prune_like_the_brute_force():
    rng = np.random.default_rng(21)
    ends1, radii1, ends2, radii2 = random_sets(rng, 30, 4, 150, 3)
    ends1[:, 2] = ends1[:, 0]  # capsule 2 duplicates capsule 0: exact ties, index 0 wins
    radii1[2] = radii1[0]
    ends2[:] = ends2[0]  # robot 2 does not move: each block's covering capsule is tight
    pruned = capsule_set_distance_grid(ends1, radii1, ends2, radii2)
    brute = capsule_set_distance_grid(ends1, radii1, ends2, radii2, prune=False)
    np.testing.assert_array_equal(pruned.distance, brute.distance)
    np.testing.assert_array_equal(pruned.pair, brute.pair)
    assert not np.any(pruned.pair // 3 == 2)
    ref, _, _ = numpy_grid(ends1, radii1, ends2, radii2)
    np.testing.assert_allclose(pruned.distance, ref, rtol=0, atol=1e-12)
