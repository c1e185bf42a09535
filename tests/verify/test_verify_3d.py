"""``coordspace verify`` on 3-D plan folders: arms from URDF pass every check, tampering fails.

The SCARA given as URDF (tests/timing/scenes/scara_urdf.yaml) is planned once by the library;
its folder must pass, and copies broken between samples (a velocity jump, a stretched time
column, missing rows, a pose off the path, a robot moved into the other) must fail the check
that sees it. Two UR5e arms follow their crossing tool paths one after the other on an exact
motion built from the joint paths and pinocchio's inverse dynamics alone (no planner): it
passes, and a turned wrist fails the orientation check. Oracles: shapely for the SCARA's
capsule distances, finite differences of the capsule points for the speed bound, the 2-D
formula for a planar arm.
"""

from __future__ import annotations

import dataclasses
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from shapely.geometry import LineString

from coordspace.cli import main
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.io.exports import csv_header
from coordspace.verify import (
    check_consistency,
    check_sampling,
    check_steps,
    load_plan,
    verify_plan,
)
from coordspace.verify.chain import capsule_speed_bound, speed_terms
from coordspace.verify.interpolation import _hermite
from coordspace.verify.path_distance import distance_to_path
from coordspace.workflow.folders import write_plan_folder
from coordspace.workflow.plan import plan_scenario

ROOT = Path(__file__).resolve().parents[2]
SCARA = ROOT / "tests" / "timing" / "scenes" / "scara_urdf.yaml"
UR5E = ROOT / "examples" / "two_ur5e.yaml"


# ----------------------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def scara_dir(tmp_path_factory):
    """The SCARA-URDF scene planned by the library, written as a plan folder (1000 Hz)."""
    out = tmp_path_factory.mktemp("verify3d") / "scara"
    write_plan_folder(plan_scenario(load_scenario(SCARA)), out,
                      scenario_text=SCARA.read_text(), figures=False)
    return out


@pytest.fixture(scope="module")
def scara_report(scara_dir):
    return verify_plan(scara_dir, require_manifest=True)


@pytest.fixture(scope="module")
def scara_motion(scara_dir):
    return load_plan(scara_dir)


def _minimum_jerk(t: np.ndarray, t0: float, t1: float):
    """s, ṡ, s̈ of a rest-to-rest minimum-jerk motion from 0 to 1 over [t0, t1]."""
    x = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    on = (t > t0) & (t < t1)
    d = t1 - t0
    s = 10 * x**3 - 15 * x**4 + 6 * x**5
    return (s, np.where(on, 30 * x**2 * (1 - x) ** 2 / d, 0.0),
            np.where(on, 60 * x * (1 - x) * (1 - 2 * x) / d**2, 0.0))


@pytest.fixture(scope="module")
def ur5e_dir(tmp_path_factory):
    """Two UR5e arms one after the other (robot 2 first), minimum jerk, 500 Hz, 3 s.

    The exact motion q(t) = θ(s(t)): q̇ = θ′ ṡ, q̈ = θ″ ṡ² + θ′ s̈, τ = inverse dynamics.
    """
    folder = tmp_path_factory.mktemp("verify3d") / "ur5e"
    folder.mkdir()
    shutil.copy(UR5E, folder / "scenario.yaml")
    scenario = load_scenario(folder / "scenario.yaml")
    rate, leg = 500.0, 1.5
    t = np.arange(round(2 * leg * rate) + 1) / rate
    laws = (_minimum_jerk(t, leg, 2 * leg), _minimum_jerk(t, 0.0, leg))
    columns, parts = [t[:, None]], []
    for task, (s, ds, dds) in zip(scenario.robots, laws, strict=True):
        path = task.joint_path.evaluate(s)
        q, dq = path.q, path.dq * ds[:, None]
        ddq = path.ddq * ds[:, None] ** 2 + path.dq * dds[:, None]
        columns.append(s[:, None])
        parts += [q, dq, ddq, task.arm.inverse_dynamics(q, dq, ddq)]
    np.savetxt(folder / "trajectory.csv", np.hstack(columns + parts) + 0.0, delimiter=",",
               header=",".join(csv_header((6, 6))), comments="", fmt="%.17g")
    (folder / "summary.json").write_text(json.dumps({"rate_hz": rate}))
    return folder


@pytest.fixture(scope="module")
def ur5e_report(ur5e_dir):
    return verify_plan(ur5e_dir)


@pytest.fixture(scope="module")
def ur5e_motion(ur5e_dir):
    return load_plan(ur5e_dir)


def _tampered(motion, r: int, **changes):
    """``motion`` with robot r's samples changed."""
    robots = list(motion.robots)
    robots[r] = dataclasses.replace(robots[r], **changes)
    return dataclasses.replace(motion, robots=tuple(robots))


def _rewrite_csv(folder: Path, transform) -> None:
    path = folder / "trajectory.csv"
    header = path.read_text().splitlines()[0]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    transform(header.split(","), data)
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.17g")


# ----------------------------------------------------------------------------- passes
def test_scara_urdf_plan_passes_every_check(scara_report):
    report = scara_report
    assert report.passed, report.reasons
    assert report.tools == ("TCP", "TCP")
    consistency = report.consistency
    assert consistency.orientation is None  # a 2-joint arm follows x, y only
    assert consistency.dynamics.value < 1e-12 and consistency.path.value < 1e-9
    assert {r.kind for r in report.limits.ratios} == {"torque", "velocity", "position",
                                                       "path_speed"}
    assert report.limits.by_kind("torque").sample_ratio == pytest.approx(1.0, abs=1e-6)
    assert report.steps.sampling.longest == pytest.approx(1e-3, rel=1e-9)
    # the planner's binding contact (safety margin 0) is certified between the samples
    assert 0.0 < report.clearance.lower_bound <= report.clearance.sampled_minimum < 1e-4
    assert report.drift.engine == "scipy"  # pinocchio's ABA, not the planar kernels
    assert max(d.max_path_drift for d in report.drift.robots) < report.drift_tolerance / 10
    text = "\n".join(report.lines())
    assert ": passed" in text and "FAILED" not in text and "orientation" not in text


def test_scara_capsule_distances_match_shapely(scara_report, scara_motion):
    """The SCARA's capsules lie in z = 0: their distances are shapely's between segments."""
    arms, (r1, r2) = scara_motion.scenario.arms, scara_motion.robots
    p1, p2 = arms[0].capsule_points(r1.q), arms[1].capsule_points(r2.q)
    assert np.all(p1[..., 2] == 0) and np.all(p2[..., 2] == 0)
    radii1, radii2 = arms[0].capsule_radii, arms[1].capsule_radii
    clearance = scara_report.clearance
    for k in range(0, scara_motion.n_samples, 7):
        pairs = {(i, j): LineString(p1[k, i, :, :2]).distance(LineString(p2[k, j, :, :2]))
                 - radii1[i] - radii2[j] for i in range(len(radii1)) for j in range(len(radii2))}
        best = min(pairs, key=pairs.get)
        assert clearance.distance[k] == pytest.approx(pairs[best], abs=1e-12)
        assert pairs[tuple(clearance.links[k])] == pytest.approx(pairs[best], abs=1e-12)


def test_ur5e_motion_passes_with_the_tcp_on_its_pose(ur5e_report):
    report = ur5e_report
    assert report.passed, report.reasons
    c = report.consistency
    assert c.path.value < 1e-9 and c.orientation is not None and c.orientation.value < 1e-9
    assert report.clearance.lower_bound > report.clearance.safety_margin
    assert report.drift.engine == "scipy" and report.drift_passed
    for d in report.drift.robots:
        assert d.rotation_tracking is not None and d.max_rotation_tracking < 1e-2
    text = "\n".join(report.lines())
    assert "orientation: ∠(R(q), R(s))" in text and "TCP rotation" in text


# ----------------------------------------------------------------------------- the bound
def _finite_difference_speeds(arm, robot, t, fractions=(0.13, 0.5, 0.87)):
    """Largest capsule end speed [m/s] on the Hermite motion inside each step, (N − 1,)."""
    h = np.diff(t)[:, None]
    best = np.zeros(len(h))
    for x in fractions:
        q, dq = _hermite(robot.q[:-1], robot.dq[:-1], robot.q[1:], robot.dq[1:], h, x)
        eps = 1e-6
        ahead, behind = arm.capsule_points(q + eps * dq), arm.capsule_points(q - eps * dq)
        speed = np.linalg.norm((ahead - behind) / (2 * eps), axis=-1)
        best = np.maximum(best, speed.reshape(len(h), -1).max(axis=1))
    return best


@pytest.mark.parametrize("which", ["scara_motion", "ur5e_motion"])
def test_capsule_speed_bound_holds_on_the_interpolated_motion(which, request):
    motion = request.getfixturevalue(which)
    h = np.diff(motion.t)
    for arm, robot in zip(motion.scenario.arms, motion.robots, strict=True):
        bound = capsule_speed_bound(speed_terms(arm), robot.q, robot.dq, robot.ddq, h)
        actual = _finite_difference_speeds(arm, robot, motion.t)
        assert np.all(actual <= bound * (1 + 1e-6) + 1e-9)
        assert actual.max() > 0.3 * bound.max()  # not vacuous


def test_capsule_speed_bound_of_a_planar_arm_is_the_2d_bound():
    """Σ_j l_j ω̄_j with ω̄_j bounding the absolute angle φ_j = Σ_{m≤j} q_m (the 2-D rule)."""
    arm = load_scenario(demo_scenario_path()).arms[0]
    rng = np.random.default_rng(4)
    q, dq, ddq = (rng.normal(size=(40, 2)) for _ in range(3))
    h = rng.uniform(1e-3, 3e-3, 39)
    phi, omega, alpha = (np.cumsum(x, axis=1) for x in (q, dq, ddq))
    slope = np.diff(phi, axis=0) / h[:, None]
    hermite0 = (6 * slope - 4 * omega[:-1] - 2 * omega[1:]) / h[:, None]
    hermite1 = (-6 * slope + 2 * omega[:-1] + 4 * omega[1:]) / h[:, None]
    accel = np.max(np.abs([alpha[:-1], alpha[1:], np.diff(omega, axis=0) / h[:, None],
                           hermite0, hermite1]), axis=0)
    expected = ((np.abs(omega[:-1]) + np.abs(omega[1:]) + accel * h[:, None]) / 2) @ arm.lengths
    got = capsule_speed_bound(speed_terms(arm), q, dq, ddq, h)
    assert np.allclose(got, expected, rtol=1e-14, atol=0)


def test_distance_to_a_3d_path_by_brute_force(scara_motion):
    """Against the nearest of 20 001 points of the path (arcs included)."""
    from coordspace.paths.path3d import Path3D

    path = Path3D.from_moves([0.3, 0.0, 0.1], [("arc", [0.4, 0.1, 0.2], [0.5, 0.0, 0.1]),
                                               ("line", [0.5, -0.2, 0.0])])
    rng = np.random.default_rng(8)
    points = rng.uniform([0.2, -0.3, -0.1], [0.6, 0.2, 0.3], (200, 3))
    dense = path.position(np.linspace(0.0, 1.0, 20_001))
    brute = np.min(np.linalg.norm(points[:, None] - dense[None], axis=2), axis=1)
    exact = distance_to_path(path, points)
    assert np.all(exact <= brute + 1e-12) and np.all(brute - exact < 1e-4)


# ----------------------------------------------------------------------------- tampering
def test_a_velocity_jump_fails_the_step_dynamics(scara_motion):
    k = scara_motion.n_samples // 3
    dq = scara_motion.robots[0].dq.copy()
    dq[k, 0] += 0.5  # [rad/s]
    steps = check_steps(_tampered(scara_motion, 0, dq=dq))
    assert not steps.dynamics.passed
    assert (steps.dynamics.robot, steps.dynamics.joint) == (0, 0)
    assert steps.dynamics.k in (k - 1, k)
    assert check_steps(scara_motion).passed


def test_a_stretched_time_column_fails_kinematics_and_sampling(scara_motion):
    motion = dataclasses.replace(scara_motion, t=scara_motion.t * 1.05)
    steps = check_steps(motion)
    assert not steps.kinematics.passed and not steps.sampling.passed
    assert steps.sampling.longest == pytest.approx(1.05e-3, rel=1e-6)


def test_missing_rows_fail_the_sampling(scara_motion):
    k = scara_motion.n_samples // 2
    keep = np.r_[0:k, k + 4:scara_motion.n_samples]
    robots = tuple(dataclasses.replace(r, s=r.s[keep], q=r.q[keep], dq=r.dq[keep],
                                       ddq=r.ddq[keep], tau=r.tau[keep])
                   for r in scara_motion.robots)
    sampling = check_sampling(dataclasses.replace(scara_motion, t=scara_motion.t[keep],
                                                  robots=robots))
    assert not sampling.passed and sampling.failures == 1 and sampling.k == k - 1
    assert sampling.longest == pytest.approx(5e-3, rel=1e-9)
    assert "rows missing" in sampling.reason()


def test_a_pose_off_the_path_fails_the_path_check(scara_motion):
    k = scara_motion.n_samples // 4
    s = scara_motion.robots[1].s.copy()
    s[k] += 1e-4  # the TCP stays where q puts it; the path point moves ~0.06 mm
    c = check_consistency(_tampered(scara_motion, 1, s=s))
    assert not c.path.passed and c.dynamics.passed
    assert (c.path.robot, c.path.t) == (1, scara_motion.t[k])
    length = scara_motion.scenario.robots[1].path.length
    assert c.path.value == pytest.approx(1e-4 * length, rel=1e-6)


def test_a_turned_wrist_fails_the_orientation_check(ur5e_motion):
    motion = ur5e_motion
    k = motion.n_samples // 3
    q = motion.robots[0].q.copy()
    q[k, 5] += 1e-4  # about the tool axis: the TCP turns but stays in place
    c = check_consistency(_tampered(motion, 0, q=q))
    assert c.path.passed and not c.orientation.passed
    assert c.orientation.value == pytest.approx(1e-4, rel=1e-6)
    assert (c.orientation.robot, c.orientation.t) == (0, motion.t[k])


def test_cli_fails_a_velocity_jump_in_the_file(scara_dir, tmp_path, capsys):
    folder = tmp_path / "plan"
    shutil.copytree(scara_dir, folder)

    def jump(header, data):
        data[len(data) // 3, header.index("r2_dq2")] += 0.5

    _rewrite_csv(folder, jump)
    assert main(["verify", str(folder), "--unsealed"]) == 1
    out = capsys.readouterr().out
    assert "FAILED: step dynamics" in out and "joint 2 of robot 2 (right)" in out


def test_a_robot_moved_into_the_other_fails_the_clearance_only(scara_dir, tmp_path):
    """Robot 2 and its path moved 5 cm towards robot 1: the same joints, capsules closer."""
    folder = tmp_path / "plan"
    shutil.copytree(scara_dir, folder)
    data = yaml.safe_load((folder / "scenario.yaml").read_text())
    right = data["robots"][1]
    shift = -0.05 * np.array(right["base"]["xyz"]) / np.linalg.norm(right["base"]["xyz"])
    right["base"]["xyz"] = (np.array(right["base"]["xyz"]) + shift).tolist()
    right["path"]["waypoints"] = (np.array(right["path"]["waypoints"]) + shift).tolist()
    (folder / "scenario.yaml").write_text(yaml.safe_dump(data))
    report = verify_plan(folder)
    assert not report.passed and not report.clearance.passed
    assert report.consistency.passed and report.limits.passed and report.steps.passed
    (reason,) = report.reasons
    assert reason.startswith("clearance: the robots collide at t = ")
    assert "of robot 1 (left) and capsule " in reason and "(link" in reason


def test_the_compiled_engine_refuses_arms_from_urdf(scara_motion):
    from coordspace.exceptions import ModelError
    from coordspace.verify import simulate_open_loop

    with pytest.raises(ModelError, match="planar arms only"):
        simulate_open_loop(scara_motion, engine="compiled")


def test_continuous_joints_have_no_position_limit(scara_motion, tmp_path):
    """A URDF's continuous joints, limits (−inf, inf): the audit gives ratio 0, not NaN."""
    from coordspace.robots.urdf import UrdfArm
    from coordspace.verify import audit_limits

    task = scara_motion.scenario.robots[0]
    arm = task.arm
    urdf = tmp_path / "continuous.urdf"
    urdf.write_text(arm.urdf_path.read_text().replace('type="revolute"', 'type="continuous"'))
    free = UrdfArm(urdf, name=arm.name, base=arm.base, tcp_frame=arm.tcp_frame,
                   torque_limits=arm.torque_limits, capsules=arm.capsules,
                   joint_velocity_limits=arm.joint_velocity_limits)
    assert all(np.isinf(b).all() for b in free.joint_limits)
    robots = (dataclasses.replace(task, arm=free), scara_motion.scenario.robots[1])
    scenario = dataclasses.replace(scara_motion.scenario, robots=robots)
    audit = audit_limits(dataclasses.replace(scara_motion, scenario=scenario))
    position = audit.by_kind("position")
    assert position.robot == 1  # robot 1's joints are free; robot 2's limits still count
    assert audit.passed and np.isfinite(audit.max_ratio)
