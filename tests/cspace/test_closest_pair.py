"""One source for closest-pair link names; checked against shapely by brute force."""

from __future__ import annotations

import re

import numpy as np
import pytest
from scenarios import random_scenarios
from shapely.geometry import LineString

from coordspace.cspace import CoordinationSpace, map_coordination_space
from coordspace.io import demo_scenario_path, load_scenario

TIE = 1e-9  # [m]: pairs this close to the minimum are equally right


def brute_force(space: CoordinationSpace, s1: float, s2: float) -> np.ndarray:
    """Capsule distance of every link pair at (s1, s2) by shapely, shape (n1, n2) [m]."""
    p1 = space.points(0, np.array([s1]))[0]
    p2 = space.points(1, np.array([s2]))[0]
    r1, r2 = space.radii
    out = np.empty((len(r1), len(r2)))
    for i in range(len(r1)):
        a = LineString(p1[i:i + 2])
        for j in range(len(r2)):
            b = LineString(p2[j:j + 2])
            d = a.distance(b) - r1[i] - r2[j]
            # the capsules (shapely buffers) overlap exactly when d < 0
            if abs(d) > 1e-6:
                assert a.buffer(r1[i]).intersects(b.buffer(r2[j])) == (d < 0)
            out[i, j] = d
    return out


def assert_names_the_closest_pair(space, distance, s1, s2, link1, link2):
    d = brute_force(space, s1, s2)
    assert distance == pytest.approx(d.min(), abs=TIE)
    assert d[link1, link2] <= d.min() + TIE
    if np.count_nonzero(d <= d.min() + TIE) == 1:
        assert (link1, link2) == np.unravel_index(np.argmin(d), d.shape)
    # a capsule penetration never exceeds the radii of the pair named
    assert -distance <= space.radii[0][link1] + space.radii[1][link2] + TIE


@pytest.fixture(scope="module")
def demo_map():
    return map_coordination_space(load_scenario(demo_scenario_path()), resolution=400)


def test_demo_minimum_and_its_component_name_the_same_pair(demo_map):
    low = demo_map.distance_map.closest()
    comp = next(c for c in demo_map.components if c.min_distance == low.distance)
    assert comp.deepest == low
    names = demo_map.space.names
    lines = demo_map.summary()
    minimum = next(line for line in lines if line.startswith("minimum distance"))
    component = next(line for line in lines if line.startswith(f"component {comp.label} "))
    pair = (f"link {low.link1 + 1} of robot 1 ({names[0]}) and link {low.link2 + 1} of robot 2 "
            f"({names[1]})")
    assert pair in minimum
    assert pair.replace(" and ", " against ", 1) in component
    assert f"s1 = {low.s1:.4f}, s2 = {low.s2:.4f}" in minimum
    assert f"s1 = {low.s1:.4f}, s2 = {low.s2:.4f}" in component
    assert_names_the_closest_pair(demo_map.space, low.distance, low.s1, low.s2, low.link1,
                                  low.link2)


def test_each_components_depth_fits_the_radii_of_the_pair_it_names(demo_map):
    space = demo_map.space
    for line in demo_map.summary():
        m = re.search(r"deepest penetration ([\d.]+) mm .*?link (\d) of robot 1 \(\w+\) against "
                      r"link (\d) of robot 2", line)
        if m:
            depth, i, j = float(m.group(1)) / 1000, int(m.group(2)) - 1, int(m.group(3)) - 1
            assert depth <= space.radii[0][i] + space.radii[1][j] + 5e-4  # 3 digits printed
    for comp in demo_map.components:
        c = comp.deepest
        assert comp.min_distance == c.distance
        assert_names_the_closest_pair(space, c.distance, c.s1, c.s2, c.link1, c.link2)


def test_penetration_is_bounded_by_the_closest_pairs_radii_everywhere(demo_map):
    scenarios = [demo_map.space.scenario, *random_scenarios(5, 4)]
    for sc in scenarios:
        space = CoordinationSpace(sc)
        dmap = space.distance_map(120)
        l1, l2 = np.divmod(dmap.closest_pair, dmap.n_links[1])
        radii = space.radii[0][l1] + space.radii[1][l2]
        assert np.all(-dmap.distance <= radii + 1e-12)


def test_grid_pairs_agree_with_shapely_on_random_scenarios():
    rng = np.random.default_rng(8)
    for sc in random_scenarios(21, 4):
        space = CoordinationSpace(sc)
        dmap = space.distance_map(60)
        for _ in range(40):
            i, j = rng.integers(0, 60, 2)
            l1, l2 = dmap.link_pair(i, j)
            assert_names_the_closest_pair(space, dmap.distance[i, j], dmap.s1[i], dmap.s2[j],
                                          l1, l2)
        low = dmap.closest()
        assert low.distance == dmap.min_distance
        assert (low.s1, low.s2) == dmap.argmin
        assert_names_the_closest_pair(space, low.distance, low.s1, low.s2, low.link1, low.link2)


def test_closest_over_a_part_breaks_ties_like_the_whole_map():
    sc = load_scenario(demo_scenario_path())
    dmap = CoordinationSpace(sc).distance_map(50)
    low = dmap.closest()
    i, j = low.index
    block = (slice(max(i - 3, 0), i + 4), slice(max(j - 3, 0), j + 4))
    assert dmap.closest(block) == low
    mask = np.ones(dmap.distance[block].shape, bool)
    mask[i - block[0].start, j - block[1].start] = False
    other = dmap.closest(block, mask)
    assert other.index != low.index and other.distance >= low.distance
