"""The paper's dynamic programming over a (σ, σ̇) grid: convergence to the exact integration,
limits met at every knot (checked with CoupledSystem.evaluate), the MVC against TOPP-RA."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from coordspace.curves import CoordinationCurve
from coordspace.exceptions import ModelError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.timing.constraints import linear_constraints, velocity_bound
from coordspace.timing.dynamic_programming import solve_dynamic_programming
from coordspace.timing.integration import solve_integration
from coordspace.timing.solution import InfeasibleError
from coordspace.timing.system import CoupledSystem

try:
    from coordspace.timing.reachability import solve_reachability
except ImportError:  # the reference method is written separately
    solve_reachability = None

#: Grids (n_sigma, n_velocity) of increasing resolution; σ̇ levels must outnumber the knots
#: (one level step must be a small σ̈ over one stage).
GRIDS = ((100, 800), (200, 1600))


@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


def replace_arms(scenario, gravity=None, **arm_fields):
    robots = tuple(dataclasses.replace(t, arm=dataclasses.replace(
        t.arm, **arm_fields, **({} if gravity is None else {"gravity": gravity})))
        for t in scenario.robots)
    return dataclasses.replace(scenario, robots=robots,
                               **({} if gravity is None else {"gravity": gravity}))


def system_of(scenario, expression="s1**2"):
    return CoupledSystem(scenario, CoordinationCurve.from_expression(expression))


@pytest.fixture(scope="module")
def motors(demo):
    """DC motors (|τ| ≤ τ_max (1 − |q̇|/ω0)) and viscous friction: velocity-dependent limits."""
    return system_of(replace_arms(demo, no_load_speeds=(8.0, 10.0),
                                  viscous_friction=(0.05, 0.02)))


@pytest.mark.parametrize("case", ["demo", "motors"])
def test_converges_to_the_integration(demo, motors, case):
    system = system_of(demo) if case == "demo" else motors
    exact = solve_integration(system, knot_tolerance=1e-8).duration
    errors = [solve_dynamic_programming(system, n, m).duration / exact - 1 for n, m in GRIDS]
    # limits checked at the knots only: the grid optimum is never much faster
    assert min(errors) > -1e-3
    assert errors[1] < errors[0] < 0.03
    assert errors[1] < 0.02


def test_limits_hold_at_both_ends_of_every_stage(motors):
    solution = solve_dynamic_programming(motors, 100, 400)
    smp = motors.evaluate(solution.sigma)
    limits = motors.limits
    speed = np.sqrt(solution.x)
    fields = ("sigma", "s", "ds", "dds", "q", "dq", "ddq", "a", "b", "c", "v")
    for end in (slice(None, -1), slice(1, None)):  # each stage's start, then its end
        at = dataclasses.replace(smp, **{k: getattr(smp, k)[end] for k in fields})
        tau = at.torque(solution.u, speed[end])
        lower, upper = limits.torque_bounds(at.dq * speed[end][:, None])
        assert np.all(tau <= upper * (1 + 1e-9) + 1e-12)
        assert np.all(tau >= lower * (1 + 1e-9) - 1e-12)
    x_vel, _ = velocity_bound(smp, limits)
    assert np.all(solution.x <= x_vel * (1 + 1e-9))
    # the torque–speed lines matter: some joint runs at under 70% of its no-load torque
    shrink = 1 - np.abs(smp.dq * speed[:, None]) / limits.no_load_speed
    assert shrink.min() < 0.7
    np.testing.assert_allclose(solution.u, np.diff(solution.x) / (2 * np.diff(solution.sigma)))


@pytest.mark.skipif(solve_reachability is None, reason="coordspace.timing.reachability missing")
def test_max_velocity_matches_reachability(demo):
    system = system_of(demo)
    solution = solve_dynamic_programming(system, 50, 50)
    cons = linear_constraints(system.evaluate(solution.sigma), system.limits)
    reference = solve_reachability(cons)
    np.testing.assert_allclose(solution.max_velocity, reference.max_velocity, rtol=1e-8)


def test_speeds_at_the_ends(demo):
    solution = solve_dynamic_programming(system_of(demo), 100, 400, x_start=4.0, x_end=1.0)
    assert solution.x[0] == pytest.approx(4.0) and solution.x[-1] == pytest.approx(1.0)
    assert solution.method == "dynamic_programming"
    assert solution.info.n_sigma == 100 and solution.info.n_velocity == 400


def test_vertical_arm_whose_holding_torque_exceeds_its_limit(demo):
    weak = replace_arms(demo, gravity=9.81, torque_limits=((-25, 25), (-2, 2)))
    with pytest.raises(InfeasibleError) as info:
        solve_dynamic_programming(system_of(weak), 50, 50)
    exc = info.value
    assert exc.sigma == 0.0 and (exc.s1, exc.s2) == (0.0, 0.0)
    assert exc.constraint == "torque of joint 2 of robot 2 (right)"
    assert "σ = 0 (s1 = 0, s2 = 0)" in str(exc)


@pytest.mark.parametrize("arguments", [{"n_sigma": 0}, {"n_velocity": 1},
                                       {"n_sigma": 2.5}, {"x_start": -1.0}])
def test_bad_arguments(demo, arguments):
    with pytest.raises(ModelError):
        solve_dynamic_programming(system_of(demo), **arguments)
