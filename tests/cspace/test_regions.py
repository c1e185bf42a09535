"""Region structure: components, monotone reachability, deadlock and endpoint errors."""

from __future__ import annotations

import numpy as np
import pytest
from scenarios import two_arm_scenario

from coordspace.cspace import (
    FREE,
    CoordinationSpace,
    certify_cells,
    clearance_along,
    collision_components,
    map_coordination_space,
    monotone_path,
    require_monotone_path,
)
from coordspace.exceptions import EndpointCollisionError, NoCoordinationError
from coordspace.io import demo_scenario_path, load_scenario


@pytest.fixture(scope="module")
def demo_map():
    return map_coordination_space(load_scenario(demo_scenario_path()), resolution=200)


def test_demo_has_one_interior_component_and_a_certified_monotone_curve(demo_map):
    comps = demo_map.components
    assert len(comps) == 1
    assert "s1=1" not in comps[0].edges and "s2=0" not in comps[0].edges
    assert comps[0].min_distance < -0.01
    assert demo_map.monotone.exists
    # the staircase is monotone, starts and ends right, and is clear everywhere
    pts = demo_map.monotone.points
    assert np.all(np.diff(pts, axis=0) >= 0)
    assert pts[0].tolist() == [0.0, 0.0] and pts[-1].tolist() == [1.0, 1.0]

    def staircase(sig):
        t = sig * (len(pts) - 1)
        k = np.minimum(t.astype(int), len(pts) - 2)
        w = t - k
        return (pts[k, 0] * (1 - w) + pts[k + 1, 0] * w, pts[k, 1] * (1 - w) + pts[k + 1, 1] * w)

    cl = clearance_along(demo_map.space, staircase, samples=4 * len(pts) + 1)
    assert cl.lower_bound > 0


def test_component_area_matches_the_region(demo_map):
    dmap, cert = demo_map.distance_map, demo_map.certificate
    comps = collision_components(dmap, cert)
    cells = np.count_nonzero(cert.status != FREE) / cert.status.size
    assert sum(c.area for c in comps) == pytest.approx(cells, rel=1e-12)
    assert comps[0].area == pytest.approx(dmap.collision_fraction, abs=0.02)


def head_on():
    # robot 2 sits above robot 1; their end effectors swap places along y = 0.5
    return two_arm_scenario((0.0, 1.0), -np.pi / 2, (-0.3, 0.5), (0.3, 0.5), (0.3, 0.5),
                            (-0.3, 0.5), elbows=("positive", "negative"))


def test_head_on_paths_deadlock_with_a_useful_message():
    sc = head_on()
    space = CoordinationSpace(sc)
    dmap = space.distance_map(120)
    cert = certify_cells(space, dmap)
    assert not monotone_path(dmap, cert).exists
    with pytest.raises(NoCoordinationError) as info:
        require_monotone_path(space, dmap, cert)
    err = info.value
    assert err.components and err.largest_feasible_margin < 0
    msg = str(err)
    assert "blocked by component 1" in msg
    assert "touching s1=0 and s1=1" in msg or "touching s1=0 and s2=1" in msg or "s2=0" in msg
    assert "one robot must leave its path" in msg


def test_margin_too_large_suggests_a_smaller_margin():
    sc = load_scenario(demo_scenario_path())
    base = map_coordination_space(sc, resolution=150)
    from coordspace.cspace.regions import largest_feasible_margin

    best = largest_feasible_margin(base.distance_map)
    assert 0.01 < best < 0.5
    import dataclasses

    tight = dataclasses.replace(sc, safety_margin=best + 0.02)
    space = CoordinationSpace(tight)
    dmap = space.distance_map(150)
    try:
        require_monotone_path(space, dmap, certify_cells(space, dmap))
    except NoCoordinationError as err:
        assert "a safety margin below" in str(err)
    except EndpointCollisionError:
        pass  # the margin is larger than the start clearance: also a right answer
    else:
        pytest.fail("expected no monotone path")


def test_start_in_collision_names_the_links():
    import dataclasses

    sc = load_scenario(demo_scenario_path())
    big = dataclasses.replace(sc, safety_margin=0.2)
    space = CoordinationSpace(big)
    with pytest.raises(EndpointCollisionError) as info:
        space.check_endpoints()
    err = info.value
    assert err.where in ("start", "goal")
    assert "robot 1 (left)" in str(err) and "robot 2 (right)" in str(err)
    assert "less than the safety margin 200 mm" in str(err)
