"""The coordination space and the planner on arms from URDF (the library; no plan folder yet).

- The SCARA URDF along the demo's paths (``tests/timing/scenes/scara_urdf.yaml``) must give
  the planar demo's map and its planned makespan (the planar model is the reference).
- Two UR5e arms (``examples/two_ur5e.yaml``): the map's certificate is sound at 16× finer
  sampling, and the planned motion passes its audit and keeps the margin at 20 000 instants.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from coordspace.cspace import FREE, CoordinationSpace, certify_cells
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.planning import plan

ROOT = Path(__file__).parents[2]


@pytest.fixture(scope="module")
def ur5e():
    return load_scenario(ROOT / "examples" / "two_ur5e.yaml")


def test_the_scara_urdf_gives_the_planar_map_and_plan():
    planar = load_scenario(demo_scenario_path())
    urdf = load_scenario(ROOT / "tests" / "timing" / "scenes" / "scara_urdf.yaml")
    maps = [CoordinationSpace(sc).distance_map(120) for sc in (planar, urdf)]
    np.testing.assert_allclose(maps[1].distance, maps[0].distance, atol=1e-12)
    np.testing.assert_array_equal(maps[1].closest_pair, maps[0].closest_pair)
    makespans = [plan(sc).best.makespan for sc in (planar, urdf)]
    assert makespans[1] == pytest.approx(makespans[0], rel=1e-9)


def test_the_3d_certificate_is_sound_at_16_times_finer_sampling(ur5e):
    space = CoordinationSpace(ur5e)
    coarse = space.distance_map(33)
    cert = certify_cells(space, coarse)
    fine = space.distance_map(32 * 16 + 1)
    cell = np.minimum(np.arange(fine.distance.shape[0]) // 16, cert.status.shape[0] - 1)
    free = cert.status[cell[:, None], cell[None, :]] == FREE
    assert free.mean() > 0.3  # the test would pass vacuously without free cells
    assert np.all(fine.distance[free] > ur5e.safety_margin)
    # and the bounds hold: no sample below its cell's certified lower bound
    bound = cert.lower_bound[cell[:, None], cell[None, :]]
    assert np.all(fine.distance[free] >= bound[free] - 1e-12)


def test_two_ur5e_arms_are_planned_clear_and_within_their_limits(ur5e):
    result = plan(ur5e, resolution=60)
    best = result.best
    assert best.trajectory.audit().passed
    assert best.makespan >= result.optimum_bound * (1 - 1e-9)
    assert best.makespan <= result.optimum_bound * (1 + 1e-4)  # one component: least delay
    assert result.passing_orders == (1,)  # the right arm passes first
    t = np.linspace(0.0, best.trajectory.duration, 20001)
    smp = best.curve.evaluate(best.trajectory.at_time(t).sigma)
    d = result.coordination_map.space.distance(smp.s1, smp.s2).distance
    assert d.min() > ur5e.safety_margin
