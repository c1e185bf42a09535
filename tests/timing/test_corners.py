"""Corners of the robots' paths are stops: solo, along curves, waiting; the audit sees jumps.

Independent references: a stop at a corner decouples the two sides, so a solo motion over
a two-segment path takes exactly as long as the two segments' own rest-to-rest motions; the
audit's jump check is exercised on a motion that does not stop.
"""

from __future__ import annotations

import copy
import dataclasses

import numpy as np
import pytest
import yaml

from coordspace.io import demo_scenario_path, scenario_from_dict
from coordspace.planning.solo import SoloCurve
from coordspace.timing import CoordinationCurve, CoupledSystem, Trajectory, time_scale
from coordspace.timing.reachability import solve_reachability
from coordspace.timing.timescale import reachability_constraints

#: robot 1's path: a 90° turn at B (A→B is (−0.1, −0.3), B→C is (−0.15, 0.05))
A, B, C = (0.70, 0.30), (0.60, 0.00), (0.45, 0.05)


def _unstretched(trajectory) -> float:
    """The duration before the least slowdown [s]."""
    value = trajectory.solution.info.duration_unstretched
    return trajectory.duration if value is None else value


def _demo_dict():
    with open(demo_scenario_path(), encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def scenario_with(path1, path2=None, **coordination):
    data = copy.deepcopy(_demo_dict())
    data["robots"][0]["path"] = {"waypoints": [list(p) for p in path1]}
    if path2 is not None:
        data["robots"][1]["path"] = {"waypoints": [list(p) for p in path2]}
    data["coordination"] = coordination or {"curve": "s1"}
    return scenario_from_dict(data)


@pytest.fixture(scope="module")
def corner():
    return scenario_with((A, B, C))


def test_the_path_has_one_right_angle_corner(corner):
    path = corner.robots[0].path
    (c,) = corner.robots[0].joint_path.corners
    assert c == pytest.approx(np.hypot(0.1, 0.3) / path.length, rel=1e-12)
    d0 = np.subtract(B, A)
    d1 = np.subtract(C, B)
    assert abs(d0 @ d1) < 1e-15  # 90°


def test_solo_motion_stops_at_the_corner_and_equals_the_two_segments(corner):
    solo = time_scale(corner, SoloCurve(0))
    (c,) = corner.robots[0].joint_path.corners
    k = int(np.flatnonzero(solo.solution.sigma == c)[0])  # the corner is a knot ...
    assert solo.solution.x[k] == 0.0  # ... where the robot is at rest
    report = solo.audit()
    assert report.passed, report
    assert report.continuity.corners == 1 and report.continuity.corner.size == 0.0
    # independent: a stop decouples the segments, T(A→B→C) = T(A→B) + T(B→C)
    parts = [time_scale(scenario_with(seg), SoloCurve(0)) for seg in ((A, B), (B, C))]
    total = sum(_unstretched(p) for p in parts)
    own = _unstretched(solo)
    assert own == pytest.approx(total, rel=1e-7)


def test_along_the_diagonal_both_robots_stop_where_robot_1_turns(corner):
    tr = time_scale(corner, CoordinationCurve.diagonal())
    (c,) = corner.robots[0].joint_path.corners
    assert list(tr.system.stops) == [c]  # s1 = σ on the diagonal
    k = int(np.flatnonzero(tr.solution.sigma == c)[0])
    assert tr.solution.x[k] == 0.0
    for robot in tr.robots:
        assert np.all(robot.dq[k] == 0.0)
    report = tr.audit()
    assert report.passed, report
    # a coordination is never faster than either robot alone (corner stops included)
    solo = time_scale(corner, SoloCurve(0))
    assert tr.duration >= _unstretched(solo)


@pytest.mark.parametrize("method", ["reachability", "dynamic_programming"])
def test_every_method_stops_at_the_corner(corner, method):
    tr = time_scale(corner, CoordinationCurve.diagonal(), method=method)
    (c,) = corner.robots[0].joint_path.corners
    k = int(np.flatnonzero(tr.solution.sigma == c)[0])
    assert tr.solution.x[k] == 0.0
    assert tr.audit().continuity.passed


def test_the_audit_fails_a_motion_that_does_not_stop(corner):
    """The discretised solution without the stop: the velocity jumps where robot 1 turns."""
    system = CoupledSystem(corner, CoordinationCurve.diagonal())
    _, cons = reachability_constraints(system, 400)
    moving = dataclasses.replace(cons, x_max=np.full_like(cons.x_max, np.inf))
    solution = solve_reachability(moving)
    report = Trajectory.from_solution(system, solution).audit()
    assert not report.passed and not report.continuity.passed
    event = report.continuity.corner
    (c,) = corner.robots[0].joint_path.corners
    assert event.robot == 0 and event.s == pytest.approx(c, abs=1e-12)
    assert event.size > 0.05  # rad/s: a real jump, not rounding
    text = "; ".join(report.failures)
    assert "robot 1 (left)" in text and "not at rest at its path's corner" in text
    assert f"s = {c:.6f}" in text


def test_a_robot_waiting_at_its_corner_needs_no_stop(corner):
    """Robot 1 halts at its corner s1 = c while robot 2 moves (a vertical piece of the
    curve, blended so that the curve itself has no corner): no stop, no jump."""
    (c,) = corner.robots[0].joint_path.corners
    curve = CoordinationCurve.from_waypoints([(0, 0), (c, 0.3), (c, 0.6), (1, 1)],
                                             blend_radius=0.05)
    system = CoupledSystem(corner, curve)
    assert len(system.stops) == 0
    (passage,) = system.events.corner_passages(0)
    assert passage.waits and passage.slope_in <= 1e-12 and passage.slope_out <= 1e-12
    tr = time_scale(corner, curve)
    inner = tr.solution.x[1:-1]
    assert np.all(inner > 0)  # the robots never both stop
    report = tr.audit()
    assert report.passed, report
    # the same turn taken without waiting (the curve crosses s1 = c moving) must stop there
    crossing = CoordinationCurve.from_waypoints([(0, 0), (c, 0.3), (1, 1)], blend_radius=0.05)
    assert len(CoupledSystem(corner, crossing).stops) == 1


def test_stops_come_from_both_robots_and_the_curve():
    scenario = scenario_with((A, B, C), ((0.85, 0.15), (0.55, 0.10), (0.30, -0.03)))
    c1 = scenario.robots[0].joint_path.corners[0]
    c2 = scenario.robots[1].joint_path.corners[0]
    system = CoupledSystem(scenario, CoordinationCurve.from_expression("s1**2"))
    # s2 = σ² reaches c2 at σ = √c2
    np.testing.assert_allclose(system.stops, sorted([c1, np.sqrt(c2)]), rtol=0, atol=1e-15)
    tr = time_scale(scenario, system.curve)
    assert tr.audit().passed


def test_demo_default_duration_is_the_exact_optimum():
    """The default (auto) against the integration at 100× tighter settings and a 4× finer
    coefficient grid: 1e-6 relative (the issue's bar); it is ~2e-8 here."""
    from coordspace.io import load_scenario
    from coordspace.timing.integration import solve_integration

    demo = load_scenario(demo_scenario_path())
    curve = CoordinationCurve.from_expression("s1**2")
    default = time_scale(demo, curve)
    assert default.method == "integration" and default.audit().passed
    reference = solve_integration(CoupledSystem(demo, curve), knot_tolerance=1e-8,
                                  grid_points=1024).duration
    assert abs(default.duration - reference) <= 1e-6 * reference
    assert default.duration >= reference * (1 - 1e-8)  # never faster than the optimum


def test_a_blend_removes_the_stop_and_shortens_the_motion(corner):
    data = copy.deepcopy(_demo_dict())
    data["robots"][0]["path"] = {"waypoints": [list(p) for p in (A, B, C)],
                                 "blend_radius": 0.02}
    data["coordination"] = {"curve": "s1"}
    blended = scenario_from_dict(data)
    assert len(blended.robots[0].joint_path.corners) == 0  # a blended corner is not a corner
    solo = time_scale(blended, SoloCurve(0))
    assert np.all(solo.solution.x[1:-1] > 0)  # it never stops on the way
    assert solo.audit().passed
    stopping = time_scale(corner, SoloCurve(0))
    assert solo.duration < stopping.duration
    # the arc (r = 2 cm, 90°) is shorter than the corner it cuts by 2r − πr/2
    cut = corner.robots[0].path.length - blended.robots[0].path.length
    assert cut == pytest.approx(0.02 * (2 - np.pi / 2), rel=1e-9)


_MOVES = {"start": [0.70, 0.30], "moves": [{"line": [0.62, 0.02]},
                                         {"arc": {"via": [0.58, -0.12], "to": [0.51, -0.24]}}]}
VARIANTS = {
    "path_speed_and_acceleration": {"path_speed_limit": 2.0,
                                    "joint_acceleration_limits": [1000.0, 1000.0]},
    "velocity_limits": {"joint_velocity_limits": [3.0, 4.0]},
    "viscous_friction": {"viscous_friction": [0.05, 0.02]},
    "coulomb_friction": {"coulomb_friction": [0.3, 0.1]},
    "torque_speed_lines": {"no_load_speeds": [20.0, 25.0]},
    "acceleration_limits": {"joint_acceleration_limits": [30.0, 60.0]},
    "gravity": {"torque_limits": [60.0, 20.0]},
    "corner_and_arc": {},
}


@pytest.mark.parametrize(("variant", "curve"), [(v, c) for v in VARIANTS for c in ("s1**2", "s1")])
def test_default_is_exact_where_the_binding_limit_changes(variant, curve):
    """Where one limit takes over from another (a kink of a bang arc, a corner of the MVC on
    a velocity-limit arc), where the motion joins the braking curve, at corners and at
    arcs, the integration's knots keep the stages consistent: the default needs no
    noticeable slowdown (≤ 1e-6) for any kind of limit."""
    data = copy.deepcopy(_demo_dict())
    for robot in data["robots"]:
        robot.update(VARIANTS[variant])
    if variant == "gravity":
        data["gravity"] = 9.81
    if variant == "corner_and_arc":
        data["robots"][0]["path"] = copy.deepcopy(_MOVES)
        data["robots"][1]["path"] = {"waypoints": [[0.85, 0.15], [0.55, 0.10], [0.30, -0.03]]}
    scenario = scenario_from_dict(data)
    default = time_scale(scenario, CoordinationCurve.from_expression(curve))
    assert default.method == "integration" and default.audit().passed
    assert default.solution.info.time_stretch - 1.0 <= 1e-6
