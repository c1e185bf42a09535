"""The exact bang-bang time scaling, against extrapolated TOPP-RA, dynamic programming and
its own limits, evaluated independently with CoupledSystem.evaluate."""

from __future__ import annotations

import dataclasses
import time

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

needs_reachability = pytest.mark.skipif(solve_reachability is None,
                                        reason="coordspace.timing.reachability missing")
SQUARE = "s1**2"
#: Wavy curve whose motion touches the torque MVC at tangent points.
WAVY = "s1+0.15*sin(2*pi*s1)"


# ------------------------------------------------------------------ problems
@pytest.fixture(scope="module")
def demo():
    """The demo without viscous friction (TOPP-RA needs constraints linear in σ̈, σ̇²)."""
    return replace_arms(load_scenario(demo_scenario_path()), viscous_friction=None)


def replace_arms(scenario, gravity=None, path_speed=None, **arm_fields):
    robots = []
    for r, task in enumerate(scenario.robots):
        arm = dataclasses.replace(task.arm, **arm_fields,
                                  **({} if gravity is None else {"gravity": gravity}))
        speed = task.path_speed_limit if path_speed is None else path_speed[r]
        robots.append(dataclasses.replace(task, arm=arm, path_speed_limit=speed))
    extra = {} if gravity is None else {"gravity": gravity}
    return dataclasses.replace(scenario, robots=tuple(robots), **extra)


def velocity_limited(scenario):
    """Lower path-speed and joint-velocity limits: arcs of both kinds become active."""
    return replace_arms(scenario, path_speed=(2.0, 5.0), joint_velocity_limits=(6.0, 3.5))


def with_motors(scenario, no_load_speeds=(8.0, 10.0)):
    """DC motors: |τ| ≤ τ_max (1 − |q̇|/ω0)."""
    return replace_arms(scenario, no_load_speeds=no_load_speeds)


def system_of(scenario, curve=SQUARE):
    if isinstance(curve, str):
        curve = CoordinationCurve.from_expression(curve)
    return CoupledSystem(scenario, curve)


def reference_duration(system, levels=(2000, 4000, 8000, 16000), x_start=0.0, x_end=0.0,
                       corners=()):
    """T* from TOPP-RA on N, 2N, 4N, 8N uniform knots, Richardson-extrapolated.

    TOPP-RA converges at first order (error c1 h + c2 h^q + …): a first step with p = 1
    removes h, a second one with the order q estimated from the three first-step values
    removes h^q (q ≈ 1.5 here). Returns T* and q.
    """
    durations = []
    for n in levels:
        sigma = np.unique(np.concatenate((np.linspace(0.0, 1.0, n), corners)))
        cons = linear_constraints(system.evaluate(sigma), system.limits)
        if len(corners):
            x_max = cons.x_max.copy()
            x_max[np.isin(sigma, corners)] = 0.0
            cons = dataclasses.replace(cons, x_max=x_max)
        durations.append(solve_reachability(cons, x_start=x_start, x_end=x_end).duration)
    t = np.array(durations)
    first = 2 * t[1:] - t[:-1]
    q = np.log2((first[1] - first[0]) / (first[2] - first[1]))
    return first[2] + (first[2] - first[1]) / (2**q - 1), q


def torque_ratio(system, sigma, x, ddsigma):
    """Largest |τ| / bound over the joints, with the torque–speed lines, shape (N,)."""
    smp = system.evaluate(sigma)
    speed = np.sqrt(np.maximum(x, 0.0))
    tau = smp.torque(ddsigma, speed)
    lower, upper = system.limits.torque_bounds(smp.dq * speed[:, None])
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(tau > 0, tau / upper, np.where(tau < 0, tau / lower, 0.0))
    return np.nan_to_num(ratio, nan=np.inf).max(axis=1)


def knot_ddsigma(solution):
    """The integration's σ̈ at each knot: that of the stage starting there (the last: the end
    of the last stage)."""
    u = solution.stage_ddsigma
    return np.append(u[:, 0], u[-1, 1])


def dense_motion(solution, per_stage=16):
    """The integrated motion inside the stages: x by cubic Hermite from x and dx/dσ = 2σ̈
    at the stage ends, σ̈ linear."""
    s, x = solution.sigma, solution.x
    u = solution.stage_ddsigma
    t = (np.arange(1, per_stage) / per_stage)[None, :]
    h = np.diff(s)[:, None]
    m0, m1 = 2 * u[:, :1] * h, 2 * u[:, 1:] * h
    xd = ((2 * t**3 - 3 * t**2 + 1) * x[:-1, None] + (t**3 - 2 * t**2 + t) * m0
          + (-2 * t**3 + 3 * t**2) * x[1:, None] + (t**3 - t**2) * m1)
    ud = (1 - t) * u[:, :1] + t * u[:, 1:]
    return (s[:-1, None] + t * h).ravel(), xd.ravel(), ud.ravel()


# ------------------------------------------------------------------ accuracy
VARIANTS = {
    "demo": lambda s: s,
    "velocity_limits": velocity_limited,
    "speeds_at_ends": lambda s: s,
    "wavy": lambda s: s,
    "acceleration_limits": lambda s: replace_arms(s, joint_acceleration_limits=(8.0, 12.0)),
    "coulomb_friction": lambda s: replace_arms(s, coulomb_friction=(1.0, 0.5)),
    "zero_inertia_start": lambda s: s,
}
#: σ̇² at the ends; x_max(0) = 18.07 comes from robot 2's rows with A = 0 (ds2/dσ = 0 there)
SPEEDS = {"speeds_at_ends": (5.0, 2.0), "zero_inertia_start": (18.0, 3.9)}


@needs_reachability
@pytest.mark.parametrize("case", list(VARIANTS))
def test_duration_matches_extrapolated_reachability(demo, case):
    scenario = VARIANTS[case](demo)
    system = system_of(scenario, WAVY if case in ("wavy", "coulomb_friction") else SQUARE)
    speeds = SPEEDS.get(case, (0.0, 0.0))
    solution = solve_integration(system, *speeds)
    reference, order = reference_duration(system, x_start=speeds[0], x_end=speeds[1])
    assert order > 1.2  # the remaining error decays faster than the first-order term
    # the Hermite stages: the duration itself is the converged optimum to the reference's
    # own accuracy (the extrapolation of first-order grids, ~1e-7)
    assert abs(solution.duration - reference) <= 2e-7 * reference
    assert solution.x[0] == pytest.approx(speeds[0]) and solution.x[-1] == pytest.approx(speeds[1])


def test_velocity_limited_case_has_arcs_of_both_kinds(demo):
    system = system_of(velocity_limited(demo))
    solution = solve_integration(system)
    smp = system.evaluate(solution.sigma)
    x_vel, which = velocity_bound(smp, system.limits)
    on_arc = solution.x >= x_vel * (1 - 1e-6)
    m = len(system.limits.torque_lower)
    assert np.any(on_arc & (which < m))  # a joint velocity limit
    assert np.any(on_arc & (which >= m))  # a path-speed limit
    assert any(p.kind == "velocity_limit" for p in solution.info.switching_points)
    assert np.all(solution.x <= x_vel * (1 + 1e-7))  # 1e-7: the coefficient splines


def test_tolerance_study(demo):
    system = system_of(demo)
    coarse = solve_integration(system)
    fine = solve_integration(system, knot_tolerance=1e-8)
    fine_grid = solve_integration(system, knot_tolerance=1e-8, grid_points=1024)
    assert fine.info.steps > 5 * coarse.info.steps
    actual = abs(coarse.duration - fine_grid.duration)
    assert actual <= 1e-7 * fine_grid.duration
    # the error estimate bounds the actual error (coefficient splines aside, below)
    assert abs(coarse.duration - fine.duration) <= coarse.info.error_estimate + 1e-12
    # coefficient splines: 256 vs 1024 samples
    assert abs(fine.duration - fine_grid.duration) <= 1e-7 * fine_grid.duration


@needs_reachability
def test_touches_the_mvc_at_tangent_switching_points(demo):
    system = system_of(demo, WAVY)
    solution = solve_integration(system)
    points = solution.info.switching_points
    assert [p.kind for p in points] == ["tangent", "tangent"]
    for p in points:
        k = int(np.argmin(np.abs(solution.sigma - p.sigma)))
        assert solution.x[k] == pytest.approx(solution.max_velocity[k], rel=1e-9)
        assert 0 < p.sigma < 1
    assert len(solution.info.control_switches) == 3  # β → α before each tangent and at the end


@needs_reachability
def test_stops_at_corners(demo):
    curve = CoordinationCurve.from_waypoints([(0, 0), (0.5, 0.2), (1, 1)])
    system = system_of(demo, curve)
    solution = solve_integration(system)
    k = int(np.argmin(np.abs(solution.sigma - curve.corners[0])))
    assert solution.sigma[k] == curve.corners[0] and solution.x[k] == 0.0
    reference, _ = reference_duration(system, corners=curve.corners)
    assert abs(solution.duration - reference) <= 1e-6 * reference


@needs_reachability
def test_sigma_acceleration_may_jump_at_breakpoints(demo):
    """At a breakpoint of a spline curve d²s/dσ² jumps, and so may σ̈. The integration
    allows the jump; dynamic programming (each stage with its own coefficients) approaches
    it from above; TOPP-RA, one σ̈ over the stage across the breakpoint, stays above."""
    curve = CoordinationCurve.from_spline([(0, 0), (0.3, 0.1), (0.7, 0.8), (1, 1)])
    system = system_of(demo, curve)
    solution = solve_integration(system)
    dp = [solve_dynamic_programming(system, n, 8 * n).duration for n in (100, 200)]
    assert solution.duration < dp[1] < dp[0] < 1.03 * solution.duration
    cons = linear_constraints(system.evaluate(np.linspace(0.0, 1.0, 16000)), system.limits)
    assert solve_reachability(cons).duration > 1.01 * solution.duration
    # the motion meets the limits at its knots, with its own σ̈ (jumping at the breakpoint)
    ratio = torque_ratio(system, solution.sigma, solution.x, knot_ddsigma(solution))
    assert ratio.max() <= 1 + 1e-5


# ------------------------------------------------------------------ limits
def test_torque_speed_lines_hold_at_knots_and_between(demo):
    system = system_of(with_motors(demo))
    solution = solve_integration(system)
    ratio = torque_ratio(system, solution.sigma, solution.x, knot_ddsigma(solution))
    assert ratio.max() <= 1 + 1e-6
    # between the knots to the error of interpolating σ̈ linearly over a stage (h² σ̈''/8)
    sigma, x, ddsigma = dense_motion(solution)
    assert torque_ratio(system, sigma, x, ddsigma).max() <= 1 + 1e-4
    # the lines matter: where a torque saturates, its bound is well below τ_max
    smp = system.evaluate(solution.sigma)
    speed = np.sqrt(solution.x)[:, None]
    shrink = 1 - np.abs(smp.dq * speed) / system.limits.no_load_speed
    assert np.any((ratio >= 1 - 1e-6) & (shrink.min(axis=1) < 0.8))
    # the constant-σ̈ stages of the PhaseSolution miss the limits only by O(step)
    chord = torque_ratio(system, solution.sigma, solution.x, np.append(solution.u, 0.0))
    assert chord[:-1].max() <= 1.01


@pytest.mark.parametrize("limited", [False, True])
def test_a_torque_saturates_off_velocity_arcs(demo, limited):
    """The paper's claim (Chen & Desrochers): at any time one joint is saturated — off the
    velocity-limit arcs, where no torque need be."""
    system = system_of(velocity_limited(demo) if limited else demo)
    solution = solve_integration(system)
    ratio = torque_ratio(system, solution.sigma, solution.x, knot_ddsigma(solution))
    x_vel, _ = velocity_bound(system.evaluate(solution.sigma), system.limits)
    on_arc = solution.x >= x_vel * (1 - 1e-6)
    saturated = ratio >= 1 - 1e-6
    assert saturated[~on_arc].mean() >= 0.99
    # the share of the time spent on velocity-limit arcs (stages starting on one)
    time_on_arc = np.diff(solution.t)[on_arc[:-1]].sum() / solution.duration
    assert time_on_arc > (0.2 if limited else -1)


def test_vertical_arm_whose_holding_torque_exceeds_its_limit(demo):
    # robot 2's second joint must hold ~3 N m at the start, where it does not move yet
    # (ds2/dσ = 0 on s2 = s1²), with only 2 N m
    weak = replace_arms(demo, gravity=9.81, torque_limits=((-25, 25), (-2, 2)))
    with pytest.raises(InfeasibleError) as info:
        solve_integration(system_of(weak))
    exc = info.value
    assert exc.sigma == 0.0 and (exc.s1, exc.s2) == (0.0, 0.0)
    assert exc.constraint == "torque of joint 2 of robot 2 (right)"
    assert "σ = 0 (s1 = 0, s2 = 0)" in str(exc) and "holding torque" in str(exc)
    # a weak first joint: x_max reaches 0 inside the curve
    weak = replace_arms(demo, gravity=9.81, torque_limits=((-5, 5), (-7, 7)))
    with pytest.raises(InfeasibleError) as info:
        solve_integration(system_of(weak))
    exc = info.value
    assert 0 < exc.sigma < 0.1 and exc.s1 == pytest.approx(exc.sigma)
    assert exc.s2 == pytest.approx(exc.sigma**2, rel=1e-6)
    assert "torque of joint 1 of robot 1 (left)" in exc.constraint
    assert f"σ = {exc.sigma:.6g}" in str(exc)


def test_end_speed_above_the_mvc_raises(demo):
    with pytest.raises(InfeasibleError) as info:
        solve_integration(system_of(demo), x_end=100.0)
    assert info.value.sigma == 1.0
    assert info.value.constraint == "velocity of joint 2 of robot 2 (right)"


# ------------------------------------------------------------------ the result
def test_solution_is_consistent(demo):
    system = system_of(velocity_limited(demo))
    solution = solve_integration(system)
    s, x = solution.sigma, solution.x
    assert solution.method == "integration"
    assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
    assert x[0] == 0.0 and x[-1] == 0.0 and np.all(x >= 0)
    assert np.all(x <= solution.max_velocity * (1 + 1e-9))
    np.testing.assert_allclose(solution.u, np.diff(x) / (2 * np.diff(s)))
    assert solution.info.steps == len(s) - 1
    assert solution.ddsigma.shape == (len(s) - 1, 2)


def test_runs_in_milliseconds(demo):
    system = system_of(demo)
    solve_integration(system)
    best = min(_timed(solve_integration, system) for _ in range(5))
    assert best < 0.05  # about 5 ms on a current desktop CPU


def _timed(fn, *args):
    start = time.perf_counter()
    fn(*args)
    return time.perf_counter() - start


@pytest.mark.parametrize("arguments", [{"x_start": -1.0}, {"tolerance": 0.0},
                                       {"knot_tolerance": 2.0}, {"grid_points": 4}])
def test_bad_arguments(demo, arguments):
    with pytest.raises(ModelError):
        solve_integration(system_of(demo), **arguments)
