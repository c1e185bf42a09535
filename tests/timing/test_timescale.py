"""time_scale and Trajectory: exact motion between knots, audit, exports, errors."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from coordspace.curves import as_curve
from coordspace.exceptions import CurveError, ModelError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.io.exports import csv_header, write_csv, write_json
from coordspace.timing import CoordinationCurve, InfeasibleError, time_scale


@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


@pytest.fixture(scope="module")
def trajectory(demo):
    return time_scale(demo, CoordinationCurve.from_expression("s1**2"), gridpoints=400)


def test_audit_passes_in_continuous_time(trajectory):
    report = trajectory.audit(per_stage=32)
    assert report.passed and report.max_ratio <= 1 + 1e-9
    assert report.max_torque_ratio > 1 - 1e-6  # time-optimal: some torque reaches its limit
    assert trajectory.method == "integration"  # what "auto" uses
    assert trajectory.solution.info.method_requested == "auto"


def test_torques_are_the_arms_inverse_dynamics(demo, trajectory):
    smp = trajectory.sample(500.0)
    for robot, arm in zip(smp.robots, demo.arms, strict=True):
        np.testing.assert_allclose(robot.tau, arm.inverse_dynamics(robot.q, robot.dq, robot.ddq),
                                   rtol=0, atol=1e-9)


def test_motion_is_consistent_in_time(demo, trajectory):
    t = np.linspace(0, trajectory.duration, 20001)
    smp = trajectory.at_time(t)
    for robot, jp in zip(smp.robots, demo.joint_paths, strict=True):
        np.testing.assert_allclose(robot.q, jp.q(robot.s), atol=1e-12)
        dq_fd = np.gradient(robot.q, t, axis=0)
        np.testing.assert_allclose(dq_fd[1:-1], robot.dq[1:-1], atol=2e-3)
        ddq_fd = np.gradient(robot.dq, t, axis=0)
        inner = slice(5, -5)
        err = np.abs(ddq_fd[inner] - robot.ddq[inner])
        assert np.median(err) < 1e-3 * np.abs(robot.ddq).max()
    assert np.all(np.diff(smp.sigma) >= 0)
    assert smp.sigma[0] == 0.0 and smp.sigma[-1] == 1.0
    # the knots are reproduced exactly
    knots = trajectory.at_time(trajectory.t)
    np.testing.assert_allclose(knots.sigma, trajectory.solution.sigma, atol=1e-14)


def test_rest_to_rest_and_sampling(trajectory):
    smp = trajectory.sample(1000.0)
    assert smp.t[0] == 0.0 and smp.t[-1] == trajectory.duration
    assert np.allclose(np.diff(smp.t)[:-1], 1e-3)
    assert smp.dsigma[0] == 0.0 and smp.dsigma[-1] == pytest.approx(0.0, abs=1e-12)
    with pytest.raises(ModelError, match="rate_hz"):
        trajectory.sample(0.0)
    with pytest.raises(ModelError, match="must lie in"):
        trajectory.at_time([trajectory.duration * 1.1])


def test_continuous_is_not_faster_than_discrete_and_close(demo):
    curve = CoordinationCurve.from_expression("s1**2")
    plain = time_scale(demo, curve, gridpoints=200, continuous=False)
    cont = time_scale(demo, curve, gridpoints=200)
    assert cont.duration >= plain.duration - 1e-12
    assert cont.duration - plain.duration < 1e-3 * plain.duration
    assert cont.audit(per_stage=64).passed


def test_saturation_claim_holds_almost_always(trajectory):
    sat = trajectory.saturation()
    assert sat.torque_saturated > 0.95
    assert sat.torque_saturated + sat.velocity_limited + sat.neither == pytest.approx(1.0)


def test_corner_of_a_waypoint_curve_is_a_stop(demo):
    curve = CoordinationCurve.from_waypoints([(0, 0), (0.6, 0.3), (1, 1)])
    tr = time_scale(demo, curve, gridpoints=300)
    corner = curve.corners[0]
    k = int(np.argmin(np.abs(tr.solution.sigma - corner)))
    assert tr.solution.sigma[k] == pytest.approx(corner)
    assert tr.solution.x[k] == pytest.approx(0.0, abs=1e-12)
    assert tr.audit().passed


def test_vertical_arms_too_weak_to_hold_are_infeasible(demo):
    weak = []
    for task in demo.robots:
        arm = dataclasses.replace(task.arm, gravity=9.81, torque_limits=((-5.0, 5.0), (-1.0, 1.0)))
        weak.append(dataclasses.replace(task, arm=arm))
    scenario = dataclasses.replace(demo, robots=tuple(weak), gravity=9.81)
    with pytest.raises(InfeasibleError) as info:
        time_scale(scenario, CoordinationCurve.from_expression("s1**2"), gridpoints=100)
    err = info.value
    assert 0 <= err.sigma <= 1 and "robot" in err.constraint
    assert "no feasible motion along the curve at σ =" in str(err)


def test_bad_arguments(demo):
    curve = CoordinationCurve.diagonal()
    with pytest.raises(ModelError, match="method: must be one of"):
        time_scale(demo, curve, method="fast")
    with pytest.raises(ModelError, match="start_speed"):
        time_scale(demo, curve, start_speed=-1.0)


def test_a_finite_difference_curve_is_refused(demo):
    # a function σ ↦ (s1, s2) has no exact derivatives and hides its corners: timing it
    # would give a motion the robots do not execute (the clearance and drawing accept it)
    fn = as_curve(lambda x: (x, np.minimum(2 * x, 1.0)), label="kinked")
    with pytest.raises(CurveError, match="finite-difference derivatives only") as info:
        time_scale(demo, fn)
    assert info.value.field == "curve" and info.value.value == "kinked"


def test_exports(tmp_path, trajectory):
    smp = trajectory.sample(200.0)
    write_csv(tmp_path / "t.csv", smp)
    lines = (tmp_path / "t.csv").read_text().splitlines()
    assert lines[0] == ",".join(csv_header((2, 2)))
    assert lines[0].startswith("t,s1,s2,r1_q1,r1_q2,r1_dq1,r1_dq2,r1_ddq1,r1_ddq2,r1_tau1")
    assert lines[0].endswith("r2_tau1,r2_tau2")
    table = np.loadtxt(tmp_path / "t.csv", delimiter=",", skiprows=1)
    assert table[0, 0] == 0.0 and table[-1, 0] == trajectory.duration
    np.testing.assert_array_equal(table[:, 3:5], smp.robots[0].q)
    assert "-0," not in (tmp_path / "t.csv").read_text()
    write_json(tmp_path / "t.json", smp)
    data = json.loads((tmp_path / "t.json").read_text())
    r2 = data["robots"][1]
    assert r2["joint_names"] == ["r2_joint1", "r2_joint2"]
    last = r2["points"][-1]
    assert set(last) >= {"positions", "velocities", "accelerations", "effort", "time_from_start"}
    t = last["time_from_start"]["sec"] + last["time_from_start"]["nanosec"] * 1e-9
    assert t == pytest.approx(trajectory.duration, abs=1e-9)
