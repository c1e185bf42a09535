"""Distance map and Lipschitz bounds against shapely and dense sampling."""

from __future__ import annotations

import numpy as np
import pytest
from scenarios import random_scenarios
from shapely.geometry import LineString

from coordspace.cspace import CoordinationSpace
from coordspace.io import demo_scenario_path, load_scenario


def shapely_distance(scenario, s1, s2):
    (jp1, jp2), (a1, a2) = scenario.joint_paths, scenario.arms
    p1, p2 = jp1.points(np.atleast_1d(s1)), jp2.points(np.atleast_1d(s2))
    out = []
    for k in range(len(p1)):
        out.append(min(LineString(p1[k, i:i + 2]).distance(LineString(p2[k, j:j + 2]))
                       - a1.radii[i] - a2.radii[j]
                       for i in range(a1.n_joints) for j in range(a2.n_joints)))
    return np.array(out)


@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


def test_map_matches_shapely(demo):
    space = CoordinationSpace(demo)
    dmap = space.distance_map((61, 53))
    assert dmap.distance.shape == (61, 53)
    rng = np.random.default_rng(3)
    ii, jj = rng.integers(0, 61, 300), rng.integers(0, 53, 300)
    ref = shapely_distance(demo, dmap.s1[ii], dmap.s2[jj])
    np.testing.assert_allclose(dmap.distance[ii, jj], ref, atol=1e-12, rtol=0)
    # pointwise queries agree with the map
    pts = space.distance(dmap.s1[ii], dmap.s2[jj])
    np.testing.assert_allclose(pts.distance, dmap.distance[ii, jj], atol=1e-15, rtol=0)


def test_closest_pair_is_the_minimising_pair(demo):
    space = CoordinationSpace(demo)
    dmap = space.distance_map(41)
    (jp1, jp2), (a1, a2) = demo.joint_paths, demo.arms
    for i, j in [(0, 0), (20, 20), (10, 30), (40, 5)]:
        p1, p2 = jp1.points(dmap.s1[[i]])[0], jp2.points(dmap.s2[[j]])[0]
        best = min((LineString(p1[a:a + 2]).distance(LineString(p2[b:b + 2]))
                     - a1.radii[a] - a2.radii[b], (a, b)) for a in range(2) for b in range(2))
        assert dmap.link_pair(i, j) == best[1]


@pytest.mark.parametrize("seed", [0, 1])
def test_point_speed_bound_is_safe(seed):
    for sc in random_scenarios(seed, 4):
        for jp in sc.joint_paths:
            s = np.linspace(0, 1, 20001)
            pts = jp.points(s)
            speed = np.linalg.norm(np.gradient(pts, s, axis=0), axis=-1).max()
            bound = jp.point_speed_bound()
            assert bound >= speed * (1 - 1e-6)
            assert bound <= 6 * speed  # and not uselessly loose


def test_lipschitz_bound_holds_for_the_distance(demo):
    space = CoordinationSpace(demo)
    l1, l2 = space.lipschitz
    rng = np.random.default_rng(5)
    a = rng.uniform(0, 1, (2000, 2))
    b = np.clip(a + rng.normal(0, 0.02, a.shape), 0, 1)
    da = space.distance(a[:, 0], a[:, 1]).distance
    db = space.distance(b[:, 0], b[:, 1]).distance
    assert np.all(np.abs(da - db) <= l1 * np.abs(a[:, 0] - b[:, 0])
                  + l2 * np.abs(a[:, 1] - b[:, 1]) + 1e-12)
