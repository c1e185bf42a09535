"""Certification: soundness against 16× finer sampling, curve clearance, the demo's story."""

from __future__ import annotations

import numpy as np
import pytest
from scenarios import random_scenarios

from coordspace.cspace import (
    COLLIDING,
    FREE,
    CoordinationSpace,
    certify_cells,
    clearance_along,
)
from coordspace.exceptions import ModelError
from coordspace.io import demo_scenario_path, load_scenario


def test_demo_diagonal_collides_and_square_is_certified_clear():
    space = CoordinationSpace(load_scenario(demo_scenario_path()))
    diag = clearance_along(space, lambda x: (x, x))
    assert diag.sampled_minimum <= -0.010  # ≥ 10 mm penetration
    square = clearance_along(space, lambda x: (x, x**2))
    assert square.lower_bound >= 0.010  # certified ≥ 10 mm along the whole curve
    assert square.lower_bound <= square.sampled_minimum


@pytest.mark.parametrize("seed", [11, 12, 13])
def test_free_cells_contain_no_collision_at_16x_finer_sampling(seed):
    for sc in random_scenarios(seed, 2, margin=0.01):
        space = CoordinationSpace(sc)
        dmap = space.distance_map(25)
        cert = certify_cells(space, dmap, tolerance=1 / 400)
        fine = space.distance_map(24 * 16 + 1)
        fine_coll = fine.collision
        # fine point (a, b) lies in coarse cell (a // 16, b // 16) (and its neighbours on edges)
        n = 24
        for i in range(n):
            for j in range(n):
                block = fine_coll[16 * i:16 * i + 17, 16 * j:16 * j + 17]
                if cert.status[i, j] == FREE:
                    assert not block.any(), (seed, i, j)
                    lb = fine.distance[16 * i:16 * i + 17, 16 * j:16 * j + 17].min()
                    assert cert.lower_bound[i, j] <= lb + 1e-12
                if cert.status[i, j] == COLLIDING:
                    assert block.any() or dmap.distance[i:i + 2, j:j + 2].min() <= sc.safety_margin


@pytest.mark.parametrize("seed", [21, 22])
def test_clearance_along_never_exceeds_the_dense_minimum(seed):
    rng = np.random.default_rng(seed)
    for sc in random_scenarios(seed, 3):
        space = CoordinationSpace(sc)
        p = rng.uniform(0.3, 3.0)

        def curve(x, p=p):
            return x, x**p

        cl = clearance_along(space, curve, tolerance=1e-4)
        sigma = np.linspace(0, 1, 200001)
        dense = space.distance(*curve(sigma)).distance.min()
        assert cl.lower_bound <= dense + 1e-12
        assert cl.sampled_minimum >= dense - 1e-12
        assert cl.sampled_minimum - cl.lower_bound <= 1e-4 + 1e-12


def test_decreasing_curve_is_rejected():
    space = CoordinationSpace(load_scenario(demo_scenario_path()))
    with pytest.raises(ModelError, match="non-decreasing"):
        clearance_along(space, lambda x: (x, 1 - x))
    with pytest.raises(ModelError, match="unit square"):
        clearance_along(space, lambda x: (x, 2 * x))
