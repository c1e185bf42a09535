"""The coupled search: both robots' lattices, best responses in bands, and its motions.

Scenes: ``scenes/yield_arc.yaml`` and ``scenes/yield_zigzag.yaml``, two-SCARA scenes of
:mod:`coordspace.scenes` (seeds 3039 and 3029 of the "multi" kind) where the motion must pass
one component with robot 1 first and a later one with robot 2 first and no rest point of the
yielding robot lies between them: no start delay and no waits at rest points exist, the
planner's other candidates are the coordination diagram (0.836 s and 0.904 s).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from coordspace.io import demo_scenario_path, load_scenario
from coordspace.planning import coupled as C
from coordspace.planning import plan, solo_motions
from coordspace.planning.coupled_search import band_search
from coordspace.planning.planner import _Candidates, _coupled, _fast_method
from coordspace.planning.profiles import ArrivalProfiles
from coordspace.planning.result import PlanCandidate
from coordspace.robots.dynamics import rnea

SCENES = Path(__file__).parent / "scenes"


@pytest.fixture(scope="module")
def arc():
    scenario = load_scenario(SCENES / "yield_arc.yaml")
    return scenario, plan(scenario)


@pytest.fixture(scope="module")
def demo_lattices():
    scenario = load_scenario(demo_scenario_path())
    solos = solo_motions(scenario)
    dt = max(s.optimum for s in solos) / C.STEPS
    return scenario, solos, dt, [C._lattice(scenario, so, dt) for so in solos]


def _steps(lat):
    """Every step as (m, k, m2, k2)."""
    K1 = lat.levels + 1
    counts = np.diff(lat.ptr)
    start = np.repeat(np.arange(len(counts)), counts)
    return start // K1, start % K1, lat.succ // K1, lat.succ % K1


def test_every_lattice_step_meets_the_limits_at_both_ends(demo_lattices):
    """Torques from our own inverse dynamics (RNEA) at each end of every step, not the rows
    the lattice was built from; joint speeds and the path speed too."""
    scenario, _, dt, lattices = demo_lattices
    rng = np.random.default_rng(7)
    for r, lat in enumerate(lattices):
        m, k, m2, k2 = _steps(lat)
        pick = rng.choice(len(m), size=min(len(m), 30000), replace=False)
        m, k, m2, k2 = m[pick], k[pick], m2[pick], k2[pick]
        v, v2 = k * lat.dv[m], k2 * lat.dv[m]
        a = (v2 - v) / dt
        np.testing.assert_allclose(lat.s[m2] - lat.s[m], (v + v2) * dt / 2, atol=1e-12)
        arm, task = scenario.arms[r], scenario.robots[r]
        lo, hi = np.asarray(arm.torque_lower), np.asarray(arm.torque_upper)
        for pos, speed in ((lat.s[m], v), (lat.s[m2], v2)):
            jp = scenario.joint_paths[r].evaluate(pos)
            dq = jp.dq * speed[:, None]
            ddq = jp.ddq * speed[:, None] ** 2 + jp.dq * a[:, None]
            tau = rnea(arm, jp.q, dq, ddq, arm.gravity)
            assert np.all(tau <= hi * (1 + 1e-7)) and np.all(tau >= lo * (1 + 1e-7))
            vmax = np.abs(np.asarray(arm.joint_velocity_limits, dtype=float).reshape(2, -1))
            assert np.all(np.abs(dq) <= vmax.max(axis=-1) * (1 + 1e-7))
            assert np.all(speed * task.path.length <= task.path_speed_limit * (1 + 1e-7))


def test_steps_stay_in_their_segment_and_stop_at_its_end(demo_lattices):
    """The demo's paths have no corners; a path with corners: the zig-zag scene."""
    scenario = load_scenario(SCENES / "yield_zigzag.yaml")
    solos = solo_motions(scenario)
    dt = max(s.optimum for s in solos) / C.STEPS
    assert len(solos[0].trajectory.system.stops) >= 1, "robot 1's zig-zag has corners"
    for solo in solos:
        lat = C._lattice(scenario, solo, dt)
        stops = np.asarray(solo.trajectory.system.stops)
        corners = np.searchsorted(lat.s, stops)
        np.testing.assert_array_equal(lat.s[corners], stops)  # each corner a lattice point
        ends = np.concatenate((corners, [len(lat.s) - 1]))
        m, k, m2, k2 = _steps(lat)
        for end in ends:
            assert np.all(k2[m2 == end] == 0), "a step arrives at a corner at rest"
            assert np.all(k[m == end] == 0), "no step leaves a corner moving"
            crossing = (m < end) & (m2 > end)
            assert not np.any(crossing), "no step passes a corner"


def test_the_lattice_cannot_beat_the_exact_optimum(demo_lattices):
    """Pointwise maximality: no motion is faster than the solo optimum; the lattice, whose
    steps meet the limits at their ends, lies above it (by its quantised accelerations)."""
    _, solos, dt, lattices = demo_lattices
    for lat, solo in zip(lattices, solos, strict=True):
        lattice_time = lat.togo[0] * dt
        assert lattice_time >= solo.optimum * (1 - 1e-3)
        assert lattice_time <= solo.optimum * 1.3


def test_the_band_search_finds_the_earliest_arrival_and_keeps_to_its_band(demo_lattices):
    _, _, _, lattices = demo_lattices
    lat = lattices[0]
    cell = np.floor(lat.s * 40).astype(np.int64)
    steps = int(lat.togo[0]) + 12  # (a state recurs in every layer: keep the search small)
    free_lo, free_hi = np.full(steps + 1, -1), np.full(steps + 1, 10**6)
    found, codes, parent = band_search(lat.ptr, lat.succ, lat.togo, lat.levels + 1, cell,
                                       free_lo, free_hi, lat.goal, steps, 10**7)
    ids = []
    while found >= 0:
        ids.append(codes[found])
        found = parent[found]
    # the forward search in time and the backward search agree on the least steps
    assert len(ids) - 1 == lat.togo[0]
    # a band that holds the robot below cell 10 (s < 1/4) until layer 40, then lets it go
    hi = np.where(np.arange(steps + 1) <= 40, 10, 10**6)
    found, codes, parent = band_search(lat.ptr, lat.succ, lat.togo, lat.levels + 1, cell,
                                       free_lo, hi, lat.goal, steps + 30, 10**7)
    ids = []
    while found >= 0:
        ids.append(codes[found])
        found = parent[found]
    ids = np.array(ids[::-1])
    cells = cell[ids // (lat.levels + 1)]
    assert np.all(cells[1:41] < 10)
    assert len(ids) - 1 > lat.togo[0]


def test_the_planner_yields_mid_segment_where_nothing_else_can(arc):
    scenario, result = arc
    best = result.best
    assert "coupled search" in best.note
    others = [b.makespan for b in result.baselines if b.method != "coupled search"]
    assert best.makespan < min(others) * 0.8  # the diagram's smoothed path: 0.836 s
    assert best.makespan >= result.optimum_bound * (1 - 1e-9)
    assert best.trajectory.audit().passed
    assert len(set(result.passing_orders)) == 2, "a mixed order"
    # clear at 20 000 instants, by the distance queries (not the certificate)
    t = np.linspace(0.0, best.trajectory.duration, 20001)
    at = best.trajectory.at_time(t)
    smp = best.curve.evaluate(at.sigma)
    d = result.coordination_map.space.distance(smp.s1, smp.s2).distance
    assert d.min() > scenario.safety_margin


def test_the_search_runs_only_where_the_best_motion_is_far_from_the_bound(arc):
    scenario, result = arc
    cmap = result.coordination_map
    cands = _Candidates(scenario, cmap.space, _fast_method(scenario), 400)
    bound = result.optimum_bound
    close = PlanCandidate("waits", bound * (1 + C.TRIGGER_GAP / 2), 0.01, 0.0, object(),
                          object())
    assert _coupled(cands, cmap, solo_motions(scenario), bound, [close]) == []


def test_arrival_of_no_points_is_no_times():
    """A component without proven grid points asked for none (it crashed the mixed orders)."""
    profiles = ArrivalProfiles(solo_motions(load_scenario(demo_scenario_path())))
    assert profiles.arrival(0, np.empty(0)).shape == (0,)
    assert math.isfinite(float(profiles.arrival(1, np.array([0.5]))[0]))


def test_a_corridor_one_grid_straddles_is_found_on_another():
    """Seed 3082 ("multi", an S): robot 1 waits at its corner while robot 2 passes, in a
    corridor narrower than a cell. The 150-point map cannot decide, nor the 600 and 1200
    ones (their cells straddle it); the 200-point one certifies it."""
    from coordspace.cspace import map_coordination_space, require_monotone_path
    from coordspace.exceptions import NoCoordinationError

    scenario = load_scenario(SCENES / "corridor_s.yaml")
    cmap = map_coordination_space(scenario, resolution=150)
    with pytest.raises(NoCoordinationError) as info:
        require_monotone_path(cmap.space, cmap.distance_map, cmap.certificate)
    assert not info.value.decided
    result = plan(scenario)
    assert result.best.trajectory.audit().passed
    assert result.best.makespan >= result.optimum_bound * (1 - 1e-9)


def test_a_coupled_search_plan_written_the_users_way_passes_verify(tmp_path, capsys):
    from coordspace.cli import main
    from coordspace.verify import verify_plan

    out = tmp_path / "plan"
    assert main(["plan", str(SCENES / "yield_zigzag.yaml"), "-o", str(out)]) == 0
    assert "coupled search" in capsys.readouterr().out
    report = verify_plan(out, require_manifest=True)
    assert report.passed, report.reasons
