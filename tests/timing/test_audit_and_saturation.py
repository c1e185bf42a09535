"""The audit sees every limit between knots; saturation is counted on the method's own motion.

Regressions found by the plan → verify property test (tests/test_plan_verify_property.py):
a joint with Coulomb friction turning inside a stage, a torque peaking between the audit's
evenly spread instants in a long stage, acceleration limits on only some joints, and a
stretched motion's saturation.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from coordspace.io import demo_scenario_path, scenario_from_dict
from coordspace.timing import CoordinationCurve, time_scale
from coordspace.timing.phase_plane import _first_root

with open(demo_scenario_path(), encoding="utf-8") as _fh:
    DEMO = yaml.safe_load(_fh)


def _scenario(left: dict, right: dict) -> dict:
    """The demo with robot 2 far to the right (any curve is clear) and the robots changed."""
    data = copy.deepcopy(DEMO)
    data["robots"][1].update(base=[2.5, 0.0], base_angle=3.141593)
    for robot, changes in zip(data["robots"], (left, right), strict=True):
        robot.pop("path_speed_limit")
        robot.update(changes)
    return data


def _links(m1: float, m2: float) -> list[dict]:
    return [{"length": 0.5, "mass": m1, "com": 0.22, "inertia": 0.09, "radius": 0.03},
            {"length": 0.4, "mass": m2, "com": 0.2, "radius": 0.025}]


def _dense_max(trajectory, count: int = 200_001) -> float:
    """The largest constraint ratio on a fine time grid of the exact motion."""
    t = np.linspace(0.0, trajectory.duration, count)
    return float(trajectory.at_time(t).ratios.ratio.max())


# ----------------------------------------------------------------------------- the audit
def test_a_coulomb_turn_inside_a_stage_is_audited():
    """Dynamic programming's long stages: a joint that turns inside one has its friction
    torque jump by 2c there, and the largest torque is right after the jump, which the
    audit's evenly spread instants missed: this plan was 0.27 % over a torque limit
    (random case 96 of the property test, whose auto fell back to this method)."""
    data = _scenario(
        {"links": _links(4.359, 2.264), "torque_limits": [33.061, 9.257],
         "joint_velocity_limits": [3.2, 9.71], "viscous_friction": [0.0815, 0.0326],
         "coulomb_friction": [0.421, 0.1179],
         "path": {"waypoints": [[0.4616, 0.0322], [0.6636, -0.0374], [0.344, -0.2132],
                                [0.758, -0.1636]], "blend_radius": 0.034}},
        {"links": _links(2.585, 3.144), "torque_limits": [43.95, 12.306],
         "joint_velocity_limits": [3.16, 2.92], "path_speed_limit": 3.51,
         "no_load_speeds": [19.23, 22.26],
         "path": {"start": [1.7254, 0.1901],
                  "moves": [{"arc": {"via": [1.8492, 0.226], "to": [1.9464, -0.1827]}}]}})
    tr = time_scale(scenario_from_dict(data), CoordinationCurve.from_expression("s1**3"),
                    method="dynamic_programming")
    turns = tr.audit_states()[2]
    assert len(turns.t) >= 2  # both sides of each turn
    assert tr.audit().passed
    assert _dense_max(tr) <= 1.0 + 1e-7  # was 1.00266


def test_a_peak_between_the_audit_instants_is_found():
    """A torque bending inside a long stage peaks between the evenly spread instants (and the
    stretch made those exactly 1): the audit searches each near-limit stage for its peak.
    This plan was 0.30 % over a torque limit (random case 116 of the property test)."""
    data = _scenario(
        {"links": _links(6.203, 2.215), "torque_limits": [48.394, 13.55],
         "joint_velocity_limits": [4.75, 6.6], "path_speed_limit": 2.91,
         "viscous_friction": [0.0178, 0.0071], "joint_acceleration_limits": [285.38, 428.06],
         "path": {"waypoints": [[0.6769, 0.1619], [0.5623, -0.1618], [0.4912, 0.0937],
                                [0.5658, -0.2153]], "blend_radius": 0.032}},
        {"links": _links(6.093, 2.054), "torque_limits": [12.92, 3.618],
         "joint_velocity_limits": [8.11, 6.84], "path_speed_limit": 4.39,
         "coulomb_friction": [0.1355, 0.0379],
         "path": {"waypoints": [[2.0884, -0.0487], [2.0416, -0.145], [2.0559, 0.2983]]}})
    tr = time_scale(scenario_from_dict(data),
                    CoordinationCurve.from_expression("sin(pi * s1 / 2)"),
                    method="dynamic_programming", end_speed=0.444)
    assert len(tr.audit_states()[3].t) > 0
    assert tr.audit().passed
    assert _dense_max(tr) <= 1.0 + 1e-7  # was 1.00303


def test_acceleration_limits_on_some_joints_only():
    """Joints without acceleration limits have ±inf bounds: in the maximum-velocity curve
    inf − inf gave NaN (ZeroDivisionError in the backward pass, or a wrong infeasibility)."""
    assert _first_root(1.0, 2.0, -np.inf, 7.0) == 7.0  # a limit that does not exist
    data = copy.deepcopy(DEMO)
    data["robots"][1]["joint_acceleration_limits"] = [300.0, 400.0]
    scenario = scenario_from_dict(data)
    curve = CoordinationCurve.from_expression("s1**2")
    tr = time_scale(scenario, curve, method="integration")
    assert tr.audit().passed
    assert tr.solution.info.time_stretch - 1.0 <= 1e-5
    grid = time_scale(scenario, curve, method="reachability", gridpoints=2000)
    assert tr.duration <= grid.duration * (1 + 1e-9)
    assert grid.duration <= tr.duration * 1.01


# ----------------------------------------------------------------------------- saturation
@pytest.fixture(scope="module")
def exact():
    """The demo's exact integration along s2 = s1²: on a torque bang arc all the time."""
    scenario = scenario_from_dict(copy.deepcopy(DEMO))
    return time_scale(scenario, CoordinationCurve.from_expression("s1**2"),
                      method="integration")


def test_the_exact_motion_is_saturated_all_the_time(exact):
    sat = exact.saturation()
    assert sat.torque_saturated == pytest.approx(1.0, abs=1e-9)
    assert sat.stretch == exact.solution.info.time_stretch
    assert sat.shortfall <= 1e-6


def test_saturation_is_counted_before_the_methods_stretch(exact):
    """Issue 10: a motion the method stretched by k (here 1.00125, as the least slowdown does
    where the integration is not exact) has its bang-arc torques ~2(k − 1) = 0.25 % below
    the limits; it was reported saturated 2.4 % of the time. Counted on the method's own
    motion it is saturated all the time, and the report says how far below the limits the
    exported torques lie."""
    k = 1.00125
    stretched = exact.slowed(k).with_info(time_stretch=k * exact.solution.info.time_stretch)
    sat = stretched.saturation()
    assert sat.torque_saturated == pytest.approx(1.0, abs=1e-9)
    assert sat.stretch == pytest.approx(k, rel=1e-6)
    # the exported torques: the dynamic part scaled by 1/k², some 2(k − 1) below the limit
    assert 1.5 * (k - 1) < sat.shortfall < 2.5 * (k - 1)
    ratios = stretched.knots.ratios
    torque = np.array(ratios.kinds) == "torque"
    assert ratios.ratio[:, torque].max() < 1.0 - 1.5 * (k - 1)  # at the knots, honestly below


def test_a_deliberately_slowed_motion_is_not_claimed_saturated(exact):
    """Slowed by 5 % by hand (not the method's stretch): no torque is at its limit."""
    sat = exact.slowed(1.05).saturation()
    assert sat.torque_saturated == 0.0
    assert sat.neither == pytest.approx(1.0)
    assert sat.stretch == exact.solution.info.time_stretch
