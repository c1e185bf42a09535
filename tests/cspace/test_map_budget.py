"""Limits before work: the map's memory and map.npz size are estimated and checked first."""

from __future__ import annotations

import io
import time
import tracemalloc

import numpy as np
import pytest
from test_monotone_status import head_on

from coordspace.budget import DEFAULT_BUDGET, Budget
from coordspace.cspace import CoordinationSpace, map_coordination_space
from coordspace.cspace.analysis import (
    check_map_budget,
    largest_map_resolution,
    map_memory_estimate,
    map_output_estimate,
)
from coordspace.exceptions import ModelError, ResourceLimitError
from coordspace.io import demo_scenario_path, load_scenario


@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


def test_a_huge_resolution_is_refused_at_once(demo):
    t0 = time.perf_counter()
    with pytest.raises(ResourceLimitError) as info:
        map_coordination_space(demo, resolution=100_000)
    assert time.perf_counter() - t0 < 0.5
    err = info.value
    assert err.kind == "memory" and err.estimate > 100 * DEFAULT_BUDGET.memory_bytes
    fits = largest_map_resolution(DEFAULT_BUDGET)
    assert f"use --resolution {fits} or less" in str(err) and "--force" in str(err)
    assert map_memory_estimate(fits) <= DEFAULT_BUDGET.memory_bytes
    assert map_memory_estimate(fits + 1) > DEFAULT_BUDGET.memory_bytes
    with pytest.raises(ResourceLimitError):
        map_coordination_space(demo, resolution=30_000)


def test_the_distance_map_checks_its_own_allocation(demo):
    with pytest.raises(ResourceLimitError, match="distance map of 100000 × 100000"):
        CoordinationSpace(demo).distance_map(100_000)
    with pytest.raises(ResourceLimitError):
        CoordinationSpace(demo).distance_map(50, budget=Budget(memory_bytes=1e3))
    CoordinationSpace(demo).distance_map(50, budget=Budget(memory_bytes=1e3, force=True))


def test_a_small_budget_refuses_and_force_lifts_it(demo):
    small = Budget(memory_bytes=1e3)
    with pytest.raises(ResourceLimitError, match="no resolution fits the budget"):
        map_coordination_space(demo, resolution=50, budget=small)
    cmap = map_coordination_space(demo, resolution=50,
                                  budget=Budget(memory_bytes=1e3, force=True))
    assert cmap.distance_map.distance.shape == (50, 50)


def test_the_npz_output_is_checked_when_asked(demo):
    tight = Budget(output_bytes=2e6)
    with pytest.raises(ResourceLimitError) as info:
        map_coordination_space(demo, resolution=400, budget=tight, check_npz=True)
    assert info.value.kind == "output" and "map.npz" in str(info.value)
    fits = largest_map_resolution(tight, check_npz=True)
    assert f"--resolution {fits} or less" in str(info.value)
    assert map_output_estimate(fits) <= 2e6 < map_output_estimate(fits + 1)
    map_coordination_space(demo, resolution=60, budget=tight, check_npz=True)
    map_coordination_space(demo, resolution=400, budget=tight)  # no export: no output check


def test_extra_memory_of_the_caller_counts(demo):
    r = largest_map_resolution(DEFAULT_BUDGET)
    check_map_budget(r)
    with pytest.raises(ResourceLimitError):
        check_map_budget(r, extra_bytes_per_cell=150)
    assert largest_map_resolution(DEFAULT_BUDGET, extra_bytes_per_cell=150) < r


@pytest.mark.parametrize("bad", [1, 0, -5, 2.5, True, "100"])
def test_a_bad_resolution_is_still_a_model_error(demo, bad):
    with pytest.raises(ModelError):
        map_coordination_space(demo, resolution=bad)


@pytest.mark.parametrize("which", ["demo", "head_on"])
def test_the_memory_estimate_bounds_the_measured_peak(demo, which):
    sc = demo if which == "demo" else head_on()
    map_coordination_space(sc, resolution=20)  # compile first
    for r in (300, 700):
        tracemalloc.start()
        try:
            map_coordination_space(sc, resolution=r)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        assert peak <= map_memory_estimate(r)
        # and the estimate is not wildly pessimistic at this size
        assert map_memory_estimate(r) < 4 * peak + 20e6


def test_the_output_estimate_bounds_the_compressed_npz(demo):
    cmap = map_coordination_space(demo, resolution=300)
    dmap, cert = cmap.distance_map, cmap.certificate
    buf = io.BytesIO()
    # the arrays of the CLI's map.npz (workflow.write_map_files, io.map_file.write_map_npz)
    np.savez_compressed(buf, s1=dmap.s1, s2=dmap.s2, distance=dmap.distance,
                        closest_pair=dmap.closest_pair, n_links=np.array(dmap.n_links),
                        safety_margin=dmap.safety_margin, lipschitz=np.array(dmap.lipschitz),
                        cell_status=cert.status, cell_lower_bound=cert.lower_bound)
    assert buf.getbuffer().nbytes <= map_output_estimate(300)
    # incompressible data of the same size fits the estimate too
    rng = np.random.default_rng(0)
    buf = io.BytesIO()
    np.savez_compressed(buf, distance=rng.random((300, 300)),
                        closest_pair=rng.integers(0, 2**31, (300, 300), dtype=np.int32),
                        cell_status=rng.integers(0, 3, (299, 299), dtype=np.int8),
                        cell_lower_bound=rng.random((299, 299)))
    assert buf.getbuffer().nbytes <= map_output_estimate(300)
