"""Monotone reachability says only what the map knows: exists, none (certified) or undecided."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scenarios import random_scenarios, two_arm_scenario

from coordspace.cspace import (
    CellCertificate,
    CoordinationSpace,
    certify_cells,
    map_coordination_space,
    monotone_path,
    require_monotone_path,
)
from coordspace.cspace.regions import EXISTS, NONE, UNDECIDED
from coordspace.exceptions import NoCoordinationError
from coordspace.io import demo_scenario_path, load_scenario


def head_on():
    """Both end effectors run the same segment in opposite directions: a true deadlock."""
    return two_arm_scenario((0.0, 1.0), -np.pi / 2, (-0.3, 0.5), (0.3, 0.5), (0.3, 0.5),
                            (-0.3, 0.5), elbows=("positive", "negative"))


@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


def test_a_coarse_demo_map_is_undecided_and_a_finer_one_finds_the_curve(demo):
    coarse = map_coordination_space(demo, resolution=2)
    assert coarse.monotone.status == UNDECIDED
    assert not coarse.monotone.exists and not coarse.monotone.decided
    line = coarse.summary()[-1]
    assert line.startswith("a monotone collision-free curve from (0, 0) to (1, 1): ")
    assert "undecided at this resolution" in line and "--resolution" in line
    assert ": none" not in line
    fine = map_coordination_space(demo, resolution=10)
    assert fine.monotone.status == EXISTS and fine.monotone.decided
    assert fine.summary()[-1].endswith("exists (certified)")


def test_the_coarse_demo_map_is_an_undecided_error_for_the_planner(demo):
    cmap = map_coordination_space(demo, resolution=2)
    with pytest.raises(NoCoordinationError) as info:
        require_monotone_path(cmap.space, cmap.distance_map, cmap.certificate)
    err = info.value
    assert err.decided is False and err.status == UNDECIDED
    assert str(err).startswith("undecided at this resolution")
    assert "a finer resolution may decide" in str(err)
    assert "one robot must leave its path" not in str(err)


def test_a_true_deadlock_is_certified_none():
    cmap = map_coordination_space(head_on(), resolution=50)
    assert cmap.monotone.status == NONE and cmap.monotone.decided
    assert "none (certified" in cmap.summary()[-1]
    with pytest.raises(NoCoordinationError) as info:
        require_monotone_path(cmap.space, cmap.distance_map, cmap.certificate)
    assert info.value.decided is True and info.value.status == NONE
    assert "one robot must leave its path" in str(info.value)


def test_the_deadlock_on_a_very_coarse_map_is_undecided_not_none():
    cmap = map_coordination_space(head_on(), resolution=5)
    assert cmap.monotone.status == UNDECIDED
    with pytest.raises(NoCoordinationError) as info:
        require_monotone_path(cmap.space, cmap.distance_map, cmap.certificate)
    assert info.value.decided is False


def test_start_in_collision_is_none(demo):
    big = dataclasses.replace(demo, safety_margin=0.2)
    space = CoordinationSpace(big)
    dmap = space.distance_map(20)
    assert min(dmap.distance[0, 0], dmap.distance[-1, -1]) <= 0.2
    assert monotone_path(dmap, certify_cells(space, dmap)).status == NONE


@pytest.mark.parametrize("scenario", ["demo", "head_on"])
def test_solid_cells_are_in_collision_everywhere(demo, scenario):
    sc = demo if scenario == "demo" else head_on()
    space = CoordinationSpace(sc)
    dmap = space.distance_map(40)
    cert = certify_cells(space, dmap)
    solid = cert.solid(dmap.safety_margin)
    assert solid.any()
    rng = np.random.default_rng(4)
    ii, jj = np.nonzero(solid)
    k = rng.integers(0, len(ii), 4000)
    u, v = rng.uniform(size=(2, len(k)))
    s1 = dmap.s1[ii[k]] + u * (dmap.s1[ii[k] + 1] - dmap.s1[ii[k]])
    s2 = dmap.s2[jj[k]] + v * (dmap.s2[jj[k] + 1] - dmap.s2[jj[k]])
    assert np.all(space.distance(s1, s2).distance <= dmap.safety_margin)
    # and the bound is an upper bound at every cell's corners
    assert np.all(cert.upper_bound >= dmap.distance[:-1, :-1])
    assert np.all(cert.upper_bound >= dmap.distance[1:, 1:])


def test_answers_never_contradict_across_resolutions():
    scenarios = [*random_scenarios(11, 8), head_on()]
    for sc in scenarios:
        statuses = {map_coordination_space(sc, resolution=r).monotone.status
                    for r in (3, 9, 30, 90)}
        assert not {EXISTS, NONE} <= statuses, statuses


def test_a_certificate_without_upper_bounds_never_claims_none():
    space = CoordinationSpace(head_on())
    dmap = space.distance_map(50)
    cert = certify_cells(space, dmap)
    old = CellCertificate(cert.status, cert.lower_bound, cert.evaluations, cert.tolerance)
    assert old.solid(0.0) is None
    assert monotone_path(dmap, old).status == UNDECIDED
    assert monotone_path(dmap, cert).status == NONE
