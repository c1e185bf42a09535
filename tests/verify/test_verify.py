"""verify_plan: an exported plan re-checked from its files alone, against independent truths."""

from __future__ import annotations

import ast
import itertools
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from coordspace.cli import main
from coordspace.geometry.pairs import capsule_distance_pairs
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.io.exports import write_csv
from coordspace.paths import CartesianPath
from coordspace.timing import CoordinationCurve, time_scale
from coordspace.verify import (
    PlanFileError,
    RobotMotion,
    audit_limits,
    certify_clearance,
    dense_motion,
    distance_to_path,
    load_plan,
    simulate_open_loop,
    verify_plan,
)

shapely = pytest.importorskip("shapely")


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def trajectory():
    """The demo's plan along s2 = s1², by the library (the planner's exact motion)."""
    scenario = load_scenario(demo_scenario_path())
    return time_scale(scenario, CoordinationCurve.from_expression("s1**2"))


def _export(trajectory, directory: Path, rate: float) -> Path:
    directory.mkdir(parents=True)
    shutil.copy(demo_scenario_path(), directory / "scenario.yaml")
    write_csv(directory / "trajectory.csv", trajectory.sample(rate))
    (directory / "summary.json").write_text(json.dumps({"rate_hz": rate}))
    return directory


@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory):
    """The demo's plan folder, written by `coordspace plan` (1000 Hz)."""
    out = tmp_path_factory.mktemp("plan") / "demo"
    assert main(["plan", str(demo_scenario_path()), "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def demo_report(plan_dir):
    calls = []
    report = verify_plan(plan_dir, progress=lambda f, m: calls.append((f, m)))
    return report, calls


def _copy(plan_dir: Path, tmp_path: Path) -> Path:
    target = tmp_path / "plan"
    shutil.copytree(plan_dir, target)
    return target


def _rewrite_csv(folder: Path, transform) -> None:
    path = folder / "trajectory.csv"
    header = path.read_text().splitlines()[0]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    transform(header.split(","), data)
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.17g")


# ----------------------------------------------------------------------------- the demo
def test_demo_plan_passes_and_agrees_with_the_planner(plan_dir, demo_report):
    report, _ = demo_report
    assert report.passed, report.reasons
    assert report.reasons == ()
    summary = json.loads((plan_dir / "summary.json").read_text())
    assert report.rate_hz == summary["rate_hz"] == 1000.0
    assert report.duration == pytest.approx(summary["duration_s"], abs=1e-15)
    # the file is self-consistent to rounding
    assert report.consistency.dynamics.value < 1e-12
    assert report.consistency.path.value < 1e-9
    # a time-optimal plan saturates a torque; the other limits match the planner's audit
    limits = report.limits
    # (abs 1e-7: the exact integration method, the default since issue 9, saturates to ~1e-8)
    assert limits.by_kind("torque").ratio == pytest.approx(1.0, abs=1e-7)
    assert limits.by_kind("velocity").ratio == pytest.approx(summary["max_velocity_ratio"],
                                                             abs=1e-4)
    assert limits.by_kind("path_speed").ratio == pytest.approx(
        summary["max_path_speed_ratio"], abs=1e-4)
    assert limits.by_kind("acceleration") is None  # the demo sets no acceleration limits
    assert limits.by_kind("position").ratio < 0.7
    # the samples lie on the certified curve: no closer than its certified bound
    clearance = report.clearance
    assert clearance.sampled_minimum >= summary["min_clearance_m"] - 1e-12
    assert 0.07 < clearance.lower_bound < clearance.sampled_minimum < 0.078
    assert clearance.passed
    for drift in report.drift.robots:
        assert drift.max_tracking_drift < 1e-3 and drift.max_path_drift < 1e-3
    text = "\n".join(report.lines())
    assert ": passed" in text and "FAILED" not in text and "clearance: ≥" in text


def test_progress_reports_rising_fractions(demo_report):
    _, calls = demo_report
    fractions = [f for f, _ in calls]
    assert fractions[0] == 0.0 and fractions[-1] == 1.0
    assert all(b >= a for a, b in itertools.pairwise(fractions))
    assert any("simulating robot 2" in m for _, m in calls)


def test_sampled_distances_match_shapely(plan_dir, demo_report):
    report, _ = demo_report
    scenario = load_scenario(plan_dir / "scenario.yaml")
    motion = load_plan(plan_dir)
    arms = scenario.arms
    for k in range(0, motion.n_samples, 23):
        pts = [arm.forward_kinematics(robot.q[k]) for arm, robot in zip(arms, motion.robots,
                                                                         strict=True)]
        expected = min(
            shapely.LineString(pts[0][i:i + 2]).distance(shapely.LineString(pts[1][j:j + 2]))
            - arms[0].radii[i] - arms[1].radii[j]
            for i in range(2) for j in range(2))
        assert report.clearance.distance[k] == pytest.approx(expected, abs=1e-12)


def test_clearance_bound_holds_on_the_exact_motion(trajectory, tmp_path):
    """The bound from a coarse (250 Hz) export is below the planner's exact distance."""
    certificate = certify_clearance(load_plan(_export(trajectory, tmp_path / "p", 250.0)))
    dense = trajectory.dense(8)
    arms = load_scenario(demo_scenario_path()).arms
    exact = capsule_distance_pairs(arms[0].forward_kinematics(dense.robots[0].q), arms[0].radii,
                                   arms[1].forward_kinematics(dense.robots[1].q),
                                   arms[1].radii).distance
    k = np.clip(np.searchsorted(certificate.t, dense.t, side="right") - 1, 0,
                len(certificate.lower) - 1)
    assert np.all(exact >= certificate.lower[k] - 1e-12)
    assert certificate.lower_bound > 0.05
    # and on the verifier's own model: the Hermite-interpolated motion between the samples
    motion = load_plan(tmp_path / "p")
    dense1, dense2 = (dense_motion(motion.t, robot, 16) for robot in motion.robots)
    model = capsule_distance_pairs(arms[0].forward_kinematics(dense1.q), arms[0].radii,
                                   arms[1].forward_kinematics(dense2.q), arms[1].radii).distance
    k = np.clip(np.searchsorted(certificate.t, dense1.t, side="right") - 1, 0,
                len(certificate.lower) - 1)
    assert np.all(model >= certificate.lower[k] - 1e-12)


# ----------------------------------------------------------------------------- tampering
def test_torques_scaled_up_fail_on_dynamics_and_limits(plan_dir, tmp_path):
    folder = _copy(plan_dir, tmp_path)

    def scale(header, data):
        data[:, [i for i, name in enumerate(header) if "_tau" in name]] *= 1.05

    _rewrite_csv(folder, scale)
    report = verify_plan(folder)
    assert not report.passed
    assert not report.consistency.dynamics.passed
    assert 0.04 < report.consistency.dynamics.value < 0.0501  # 5 % of a saturated torque
    assert report.limits.by_kind("torque").sample_ratio == pytest.approx(1.05, rel=1e-7)
    assert report.clearance.passed  # the joints did not move
    reasons = " | ".join(report.reasons)
    assert "torque does not match inverse dynamics" in reasons
    assert "torque limit exceeded at the samples" in reasons
    # open loop, the stronger torques drive the arms off their paths
    assert max(d.max_tracking_drift for d in report.drift.robots) > 0.01
    assert any(line.startswith("  FAILED: torque") for line in report.lines())


def test_robot_2_moved_into_collision_fails_clearance_at_that_time(plan_dir, tmp_path):
    folder = _copy(plan_dir, tmp_path)
    motion = load_plan(folder)
    arm1, arm2 = motion.scenario.arms
    k = motion.n_samples // 2
    # robot 2's end effector onto robot 1's end effector: their capsules overlap
    target = arm1.end_effector(motion.robots[0].q[k])
    q2 = arm2.inverse_kinematics(target)
    touching = capsule_distance_pairs(arm1.forward_kinematics(motion.robots[0].q[k])[None],
                                      arm1.radii, arm2.forward_kinematics(q2)[None], arm2.radii)
    assert touching.distance[0] < 0

    def move(header, data):
        data[k, [header.index("r2_q1"), header.index("r2_q2")]] = q2

    _rewrite_csv(folder, move)
    report = verify_plan(folder)
    assert not report.passed and not report.clearance.passed
    t_k = float(motion.t[k])
    assert report.clearance.first_collision == t_k
    assert report.clearance.distance[k] == pytest.approx(touching.distance[0], abs=1e-12)
    clearance_reasons = [r for r in report.reasons if r.startswith("clearance")]
    assert len(clearance_reasons) == 1
    assert "collide" in clearance_reasons[0] and f"t = {t_k:.6f} s" in clearance_reasons[0]
    # the moved joints leave robot 2's path and break the dynamics there too
    assert report.consistency.path.t == t_k and report.consistency.path.robot == 1
    assert report.consistency.path.value > 0.01


def test_tighter_scenario_limits_are_caught(plan_dir, tmp_path):
    """The same CSV against a scenario with lower velocity limits and torque–speed lines."""
    folder = _copy(plan_dir, tmp_path)
    data = yaml.safe_load((folder / "scenario.yaml").read_text())
    for robot in data["robots"]:
        robot["joint_velocity_limits"] = [4.5, 8.0]  # below the plan's ~4.94 rad/s
        robot["no_load_speeds"] = [100.0, 100.0]
        robot["joint_acceleration_limits"] = [1000.0, 1000.0]
    (folder / "scenario.yaml").write_text(yaml.safe_dump(data))
    audit = audit_limits(load_plan(folder))
    velocity, torque = audit.by_kind("velocity"), audit.by_kind("torque")
    # the plan's fastest joint (joint 1 of robot 2, limit 6 rad/s) against 4.5 rad/s; from the
    # planner's own summary rather than a number, as the default time scaling may change
    peak = json.loads((plan_dir / "summary.json").read_text())["max_velocity_ratio"] * 6.0
    assert 4.9 < peak < 5.0
    assert velocity.ratio == pytest.approx(peak / 4.5, rel=1e-4)
    assert (velocity.robot, velocity.joint) == (1, 0)
    # |τ| = τ_max while moving: over the shrunk torque–speed bound
    assert torque.sample_ratio > 1.001 and torque.limit < 25.0
    assert audit.by_kind("acceleration").ratio < 0.1
    assert {r.kind for r in audit.violations} == {"velocity", "torque"}


# ----------------------------------------------------------------------------- the rate
def test_drift_and_bound_improve_as_the_export_rate_rises(trajectory, tmp_path):
    drifts, bounds = [], []
    for rate in (250.0, 1000.0, 4000.0):
        motion = load_plan(_export(trajectory, tmp_path / f"r{rate:g}", rate))
        drifts.append(simulate_open_loop(motion).robots)
        bounds.append(certify_clearance(motion).lower_bound)
    for r in range(2):
        tracking = [d[r].max_tracking_drift for d in drifts]
        path = [d[r].max_path_drift for d in drifts]
        assert tracking[0] > tracking[1] > tracking[2], tracking
        assert path[0] > path[1] > path[2], path
        assert tracking[2] < 2e-5  # 4000 Hz: a few µm after 0.47 s open loop
    assert bounds[0] < bounds[1] < bounds[2] < 0.0773


# ----------------------------------------------------------------------------- the models
def test_hermite_interpolation_is_exact_for_cubics():
    rng = np.random.default_rng(3)
    t = np.sort(np.concatenate(([0.0], rng.uniform(0.0, 1.0, 9))))
    c = rng.normal(size=(4, 2))

    def q(x):
        return c[0] + c[1] * x[:, None] + c[2] * x[:, None] ** 2 + c[3] * x[:, None] ** 3

    def dq(x):
        return c[1] + 2 * c[2] * x[:, None] + 3 * c[3] * x[:, None] ** 2

    def ddq(x):
        return 2 * c[2] + 6 * c[3] * x[:, None]

    robot = RobotMotion("r", np.zeros_like(t), q(t), dq(t), ddq(t), ddq(t))
    dense = dense_motion(t, robot, per_interval=7)
    assert np.allclose(dense.q, q(dense.t), atol=1e-12)
    assert np.allclose(dense.dq, dq(dense.t), atol=1e-11)
    assert np.allclose(dense.ddq, ddq(dense.t), atol=1e-12)  # linear in t: exact too
    assert np.array_equal(dense.t[dense.at_sample], t)


def test_distance_to_path_is_exact_on_lines_and_arcs():
    rng = np.random.default_rng(7)
    path = CartesianPath.from_moves((0.0, 0.0), [("line", (0.4, 0.0)),
                                                 ("arc", (0.6, 0.2), (0.4, 0.4)),
                                                 ("line", (0.0, 0.5))])
    points = rng.uniform(-0.3, 0.9, size=(300, 2))
    exact = distance_to_path(path, points)
    s = np.linspace(0.0, 1.0, 10_001)
    sampled = np.linalg.norm(points[:, None] - path.position(s)[None], axis=2).min(axis=1)
    half_step = path.length / 10_000 / 2
    assert np.all(exact <= sampled + 1e-12)
    assert np.all(sampled - exact <= half_step + 1e-12)
    assert distance_to_path(path, path.position(np.linspace(0, 1, 50))).max() < 1e-12
    # polylines: shapely's exact distance
    corners = [(0.0, 0.0), (0.5, 0.1), (0.3, 0.6), (0.9, 0.7)]
    polyline = CartesianPath.from_waypoints(corners)
    line = shapely.LineString(corners)
    expected = [line.distance(shapely.Point(p)) for p in points]
    assert np.allclose(distance_to_path(polyline, points), expected, rtol=0, atol=1e-14)


def test_verify_imports_no_planner():
    """The verifier sits in the io layer: no timing, cspace, planning (nor viz, cli)."""
    package = Path(__file__).parents[2] / "src" / "coordspace" / "verify"
    forbidden = ("coordspace.timing", "coordspace.cspace", "coordspace.planning",
                 "coordspace.viz", "coordspace.cli")
    for file in package.glob("*.py"):
        for node in ast.walk(ast.parse(file.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import)
                     else [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            for name in names:
                assert not name.startswith(forbidden), f"{file.name} imports {name}"


# ----------------------------------------------------------------------------- bad files
def _set_cell(folder: Path, line: int, column: int, text: str) -> None:
    path = folder / "trajectory.csv"
    lines = path.read_text().splitlines()
    fields = lines[line - 1].split(",")
    fields[column - 1] = text
    lines[line - 1] = ",".join(fields)
    path.write_text("\n".join(lines) + "\n")


@pytest.mark.parametrize(
    ("line", "column", "text", "fragment", "name"),
    [
        (1, 5, "r1_theta2", "header: expected column 'r1_q2', got 'r1_theta2'", None),
        (40, 9, "nan", "must be a finite number, got 'nan'", "r1_ddq2"),
        (12, 14, "1.0.0", "not a number: '1.0.0'", "r2_dq1"),
        (30, 1, "0.0265", "t must increase strictly: 0.0265 s follows 0.027", "t"),
        (2, 1, "0.5", "the first sample must be at t = 0 s", "t"),
        (50, 3, "1.5", "must lie in [0, 1], got 1.5", "s2"),
    ],
)
def test_malformed_csv_names_file_line_and_column(plan_dir, tmp_path, line, column, text,
                                                  fragment, name):
    folder = _copy(plan_dir, tmp_path)
    _set_cell(folder, line, column, text)
    with pytest.raises(PlanFileError) as info:
        verify_plan(folder)
    err = info.value
    assert isinstance(err, ValueError)
    assert (err.line, err.column, err.column_name) == (line, column, name)
    assert fragment in str(err)
    assert str(err).startswith(f"{folder / 'trajectory.csv'}, line {line}, column {column}")


def test_short_row_and_missing_files(plan_dir, tmp_path):
    folder = _copy(plan_dir, tmp_path)
    path = folder / "trajectory.csv"
    lines = path.read_text().splitlines()
    lines[6] = lines[6].rsplit(",", 1)[0]
    path.write_text("\n".join(lines))
    with pytest.raises(PlanFileError, match=r"line 7: expected 19 comma-separated values, got 18"):
        load_plan(folder)
    path.write_text(lines[0] + "\n" + lines[1] + "\n")
    with pytest.raises(PlanFileError, match="needs at least two samples, got 1"):
        load_plan(folder)
    path.unlink()
    with pytest.raises(PlanFileError, match=r"trajectory\.csv: no such file"):
        load_plan(folder)
    (folder / "scenario.yaml").unlink()
    with pytest.raises(PlanFileError, match=r"scenario\.yaml: no such file"):
        load_plan(folder)
    with pytest.raises(PlanFileError, match="no such plan folder"):
        verify_plan(tmp_path / "nowhere")


def test_malformed_summary_names_line_and_column(plan_dir, tmp_path):
    folder = _copy(plan_dir, tmp_path)
    (folder / "summary.json").write_text('{\n  "rate_hz": 1000,\n  oops\n}\n')
    with pytest.raises(PlanFileError, match=r"summary\.json, line 3, column 3: invalid JSON"):
        load_plan(folder)
    (folder / "summary.json").unlink()  # optional: the rate comes from the samples then
    assert load_plan(folder).rate_hz == pytest.approx(1000.0)
