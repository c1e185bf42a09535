"""docs/optimality.md numerically: the solo optimum is pointwise maximal, and within a pure
passing order nothing beats the least delay."""

from __future__ import annotations

import numpy as np
import pytest

from coordspace.cspace import CoordinationSpace, clearance_along, decided_clearance
from coordspace.exceptions import DelayError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.planning import SoloCurve, least_delay, plan, solo_motions
from coordspace.planning.delay import CERTIFIED_BUFFER
from coordspace.planning.motion import MotionCurve
from coordspace.timing import time_scale


@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


@pytest.fixture(scope="module")
def solos(demo):
    return solo_motions(demo)


def _delayed(solos, leader, delay):
    """The solo optima, the follower started ``delay`` [s] later."""
    return MotionCurve(solos, (0.0, delay) if leader == 0 else (delay, 0.0), "delayed")


def _profile(trajectory, n=20001):
    """σ and σ̇ of a trajectory at n instants evenly spread over its duration."""
    smp = trajectory.at_time(np.linspace(0.0, trajectory.duration, n))
    return smp.sigma, smp.dsigma


@pytest.mark.parametrize("robot", [0, 1])
def test_every_feasible_motion_lies_below_the_solo_optimum(demo, solos, robot):
    # feasible motions by other methods along the same path (each passes its own audit)
    best = solos[robot].trajectory
    s_star, v_star = _profile(best, 200001)
    others = [time_scale(demo, SoloCurve(robot), method=m, gridpoints=n)
              for m, n in (("reachability", 150), ("reachability", 1000),
                           ("dynamic_programming", 200))]
    others.append(best.slowed(1.05))
    for other in others:
        assert other.audit().passed
        s, v = _profile(other)
        # ṡ(s) ≤ ṡ*(s) (linear interpolation of ṡ* on a 10x finer sampling)
        assert np.all(v <= np.interp(s, s_star, v_star) * (1 + 1e-6) + 1e-6), other.solution.method
        # hence t(s) ≥ t*(s) and s(t) ≤ s*(t)
        t = np.linspace(0.0, other.duration, 20001)
        t_star = np.linspace(0.0, best.duration, 200001)
        assert np.all(np.interp(s, s_star, t_star) <= t + 1e-9)
        assert np.all(s <= np.interp(np.minimum(t, best.duration), t_star, s_star) + 1e-9)
        assert other.duration >= best.duration * (1 - 1e-9)


@pytest.fixture(scope="module")
def delays(demo, solos):
    space = CoordinationSpace(demo)
    found = {}
    for leader in (0, 1):
        try:
            found[leader] = least_delay(space, solos, leader)
        except DelayError:  # an impossible order is a valid outcome here
            found[leader] = None
    return space, found


def test_least_delay_is_bracketed_and_certified(demo, solos, delays):
    space, found = delays
    feasible = [d for d in found.values() if d is not None]
    assert feasible, "the demo has a delay in at least one order"
    for d in feasible:
        lo, hi = d.bracket
        assert 0.0 <= lo <= hi <= d.delay and hi - lo <= 1e-6
        # the motion keeps the certification buffer: any later check certifies it
        assert d.delay - hi <= 1e-4
        cl = clearance_along(space, d.curve, tolerance=1e-10)
        buffer = space.safety_margin + CERTIFIED_BUFFER
        assert cl.lower_bound > buffer and d.clearance.lower_bound > buffer
        assert decided_clearance(space, d.curve).is_clear(space.safety_margin)
        # hi: certified clear along the whole motion, independently of the search
        hi_cl = clearance_along(space, _delayed(solos, d.leader, hi), tolerance=1e-12,
                                margin=space.safety_margin)
        assert hi_cl.lower_bound > space.safety_margin
        # lo: the pair delayed by lo holds a configuration at or below the margin
        lo_cl = clearance_along(space, _delayed(solos, d.leader, lo), tolerance=1e-12,
                                margin=space.safety_margin)
        assert lo_cl.sampled_minimum <= space.safety_margin
        # every larger delay is clear too (the order's delays are an interval)
        for extra in (1e-5, 1e-3, 1e-2):
            assert clearance_along(space, _delayed(solos, d.leader, d.delay + extra)
                                   ).is_clear(space.safety_margin)
        # the bound: exact solo optima and lo; the makespan: audited solo durations, delay
        follower = 1 - d.leader
        assert d.lower_bound == pytest.approx(max(solos[d.leader].optimum,
                                                  lo + solos[follower].optimum), abs=1e-15)
        assert d.lower_bound <= d.makespan <= d.lower_bound + (d.delay - lo) + 1e-7
        assert d.gap < 1e-4
        assert 0.0 <= d.binding_time <= d.makespan
        assert d.clearance.s1 == pytest.approx(d.curve(d.clearance.sigma)[0])


def test_nothing_in_the_order_beats_the_least_delay(demo, delays):
    _, found = delays
    bounds = [d.lower_bound for d in found.values() if d is not None]
    for d in found.values():
        if d is None:
            continue
        # re-timing the delayed pair's own curve optimally cannot win (same order)
        retimed = time_scale(demo, d.curve)
        assert retimed.duration >= d.lower_bound * (1 - 1e-9)
    # one collision component: every collision-free coordination is in one of the two
    # pure orders, so no method (the planner's every candidate) beats the better bound
    result = plan(demo)
    assert len(result.coordination_map.components) == 1
    for cand in (result.best, *result.baselines):
        if cand.feasible:
            assert cand.makespan >= min(bounds) * (1 - 1e-9), cand.name


def test_the_plan_names_its_order_bound_and_gap(demo, delays):
    _, found = delays
    result = plan(demo)
    rows = {row.method: row for row in result.rows}
    assert rows["planner"].lower_bound_s == result.optimum_bound
    assert rows["delay (robot 1 first)"].lower_bound_s == found[0].lower_bound
    assert rows["delay (robot 2 first)"].lower_bound_s == float("inf")  # shown impossible
    assert np.isnan(rows["coordination diagram"].lower_bound_s)
    order, bound, gap = result.order_lines()
    assert result.passing_orders == (0,)
    assert order.startswith("winning pure order: robot 1 first at C1")
    assert f"{result.optimum_bound:.6f} s" in bound and "exact least delay" in bound
    assert f"{(result.best.makespan / result.optimum_bound - 1) * 100:.4f}%" in gap
