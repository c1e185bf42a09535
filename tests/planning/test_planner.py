"""The planner: never slower than a baseline, never faster than physics, certified, audited."""

from __future__ import annotations

import dataclasses
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from coordspace.cspace import CoordinationSpace, clearance_along
from coordspace.exceptions import EndpointCollisionError, NoCoordinationError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.planning import SoloCurve, plan, solo_durations, solo_motions
from coordspace.timing import time_scale

sys.path.insert(0, str(Path(__file__).parents[1] / "cspace"))
from scenarios import two_arm_scenario


@pytest.fixture(scope="module")
def demo_plan():
    return plan(load_scenario(demo_scenario_path()))


def test_planner_beats_every_baseline_and_respects_the_bound(demo_plan):
    best = demo_plan.best
    assert best.feasible and best.trajectory is not None
    for b in demo_plan.baselines:
        if b.feasible:
            assert best.makespan <= b.makespan + 1e-9, b.method
    assert best.makespan >= demo_plan.lower_bound * (1 - 1e-6)
    assert best.trajectory.duration == pytest.approx(best.makespan)
    # the paper's s2 = s1**2 is slower than the planner
    given = next(b for b in demo_plan.baselines if b.method.startswith("given"))
    assert best.makespan < given.makespan


def test_planned_curve_is_certified_and_the_trajectory_audited(demo_plan):
    sc = load_scenario(demo_scenario_path())
    space = CoordinationSpace(sc)
    cl = clearance_along(space, demo_plan.best.curve, tolerance=1e-10)  # decides it
    assert cl.lower_bound > sc.safety_margin
    assert demo_plan.best.trajectory.audit().passed
    # the exported motion is the same in time: both robots end at rest at their goals
    end = demo_plan.best.trajectory.at_time([demo_plan.best.makespan])
    for robot in end.robots:
        assert robot.s[0] == pytest.approx(1.0)
        assert np.allclose(robot.dq, 0.0, atol=1e-6)


def test_lower_bound_is_the_slower_solo_optimum(demo_plan):
    sc = load_scenario(demo_scenario_path())
    exact = solo_durations(sc)
    motions = solo_motions(sc)
    assert all(m.duration >= t for m, t in zip(motions, exact, strict=True))
    assert demo_plan.lower_bound == pytest.approx(max(exact), rel=1e-12)
    assert demo_plan.solo_durations == pytest.approx(exact, rel=1e-12)
    # independent: TOPP-RA on a grid approaches T* from above at first order, so the exact
    # optimum lies below the grids' durations, at about a third of the last step beyond
    for r, t in enumerate(exact):
        coarse, fine = (time_scale(sc, SoloCurve(r), method="reachability", gridpoints=n,
                                   continuous=False).duration for n in (2000, 8000))
        assert t < fine < coarse
        assert 0.2 <= (fine - t) / (coarse - fine) <= 0.5


def test_compatible_solo_motions_are_the_answer():
    # robot 2 far away: the solo optima never come close
    sc = two_arm_scenario((2.0, 0.0), np.pi, (0.45, 0.3), (0.3, -0.3), (1.6, 0.2), (1.5, -0.3))
    result = plan(sc)
    assert result.best.makespan <= 1.01 * result.lower_bound
    assert result.best.makespan >= result.lower_bound * (1 - 1e-6)
    delay = next(b for b in result.baselines if b.method == "delay (robot 1 first)")
    assert "starts 0.000000 s later" in delay.note  # no delay needed: compatible
    assert result.best.trajectory.audit().passed


def test_deadlock_raises_with_a_useful_message():
    sc = two_arm_scenario((0.0, 1.0), -np.pi / 2, (-0.3, 0.5), (0.3, 0.5), (0.3, 0.5),
                          (-0.3, 0.5), elbows=("positive", "negative"))
    with pytest.raises(NoCoordinationError, match="one robot must leave its path"):
        plan(sc)


def test_start_in_collision_is_its_own_error():
    sc = dataclasses.replace(load_scenario(demo_scenario_path()), safety_margin=0.2)
    with pytest.raises(EndpointCollisionError):
        plan(sc)


def test_results_are_reproducible(demo_plan):
    again = plan(load_scenario(demo_scenario_path()))
    assert again.best.makespan == demo_plan.best.makespan
    assert [b.makespan for b in again.baselines] == [b.makespan for b in demo_plan.baselines]
    assert all(math.isfinite(r.planning_time_s) for r in again.rows)
