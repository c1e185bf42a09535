"""The verifier cannot be fooled by samples: tampered files fail, correct motions pass.

Every tampering below keeps the file well formed and every sample plausible on its own (the
torques still match inverse dynamics at the samples, the joints still lie on the paths):
only the relation *between* samples, or the relation of the samples to the physics between
them, is broken.
"""

from __future__ import annotations

import dataclasses
import itertools
import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from coordspace.cli import main
from coordspace.exceptions import ModelError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.io.exports import csv_header
from coordspace.verify import (
    acceleration_range,
    check_consistency,
    check_corners,
    check_steps,
    default_drift_tolerance,
    load_plan,
    step_torques,
    verify_plan,
)
from coordspace.verify.plan_file import RobotMotion


# ----------------------------------------------------------------------------- helpers
@pytest.fixture(scope="module")
def plan_dir(tmp_path_factory):
    """The demo's plan folder, written by `coordspace plan` (1000 Hz)."""
    out = tmp_path_factory.mktemp("tamper") / "demo"
    assert main(["plan", str(demo_scenario_path()), "-o", str(out)]) == 0
    return out


@pytest.fixture(scope="module")
def demo_report(plan_dir):
    return verify_plan(plan_dir)


def _copy(plan_dir: Path, tmp_path: Path) -> Path:
    target = tmp_path / "plan"
    shutil.copytree(plan_dir, target)
    return target


def _rewrite(folder: Path, transform) -> None:
    """Apply ``transform(header, data)`` to the CSV's table (rows may be removed: return it)."""
    path = folder / "trajectory.csv"
    header = path.read_text().splitlines()[0]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    out = transform(header.split(","), data)
    data = data if out is None else out
    np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.17g")


def _corner_scenario() -> dict:
    """The demo with a corner in each robot's path (the issue's example)."""
    data = yaml.safe_load(demo_scenario_path().read_text())
    data["robots"][0]["path"]["waypoints"] = [[0.70, 0.30], [0.62, 0.02], [0.51, -0.24]]
    data["robots"][1]["path"]["waypoints"] = [[0.85, 0.15], [0.55, 0.10], [0.30, -0.03]]
    return data


def _minimum_jerk(t: np.ndarray, legs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """s, ṡ, s̈ of rest-to-rest minimum-jerk legs ``(t0, t1, s0, s1)``, at rest between."""
    s, ds, dds = np.zeros_like(t), np.zeros_like(t), np.zeros_like(t)
    for t0, t1, s0, s1 in legs:
        duration = t1 - t0
        x = np.clip((t - t0) / duration, 0.0, 1.0)
        on = (t > t0) & (t < t1)
        s = np.where(t >= t0, s0 + (s1 - s0) * (10 * x**3 - 15 * x**4 + 6 * x**5), s)
        ds = np.where(on, (s1 - s0) * 30 * x**2 * (1 - x) ** 2 / duration, ds)
        dds = np.where(on, (s1 - s0) * 60 * x * (1 - x) * (1 - 2 * x) / duration**2, dds)
    return s, ds, dds


def _write_motion(folder: Path, data: dict, t: np.ndarray, laws, rate: float) -> Path:
    """A plan folder of the exact motion q(t) = θ(s(t)) for the given time laws s_r(t).

    Built from the scenario's joint paths and inverse dynamics alone, independently of the
    planner: q̇ = θ′ ṡ, q̈ = θ″ ṡ² + θ′ s̈, τ = inverse dynamics (q, q̇, q̈).
    """
    folder.mkdir(parents=True)
    (folder / "scenario.yaml").write_text(yaml.safe_dump(data))
    scenario = load_scenario(folder / "scenario.yaml")
    columns, parts = [t[:, None]], []
    for task, (s, ds, dds) in zip(scenario.robots, laws, strict=True):
        path = task.joint_path.evaluate(s)
        q, dq = path.q, path.dq * ds[:, None]
        ddq = path.ddq * ds[:, None] ** 2 + path.dq * dds[:, None]
        columns.append(s[:, None])
        parts += [q, dq, ddq, task.arm.inverse_dynamics(q, dq, ddq)]
    table = np.hstack(columns + parts) + 0.0
    np.savetxt(folder / "trajectory.csv", table, delimiter=",",
               header=",".join(csv_header((2, 2))), comments="", fmt="%.17g")
    (folder / "summary.json").write_text(json.dumps({"rate_hz": rate}))
    return folder


def _corners(data: dict, tmp_path: Path) -> tuple[float, float]:
    (tmp_path / "corners.yaml").write_text(yaml.safe_dump(data))
    scenario = load_scenario(tmp_path / "corners.yaml")
    return tuple(float(task.joint_path.corners[0]) for task in scenario.robots)


# ----------------------------------------------------------------------------- the demo
def test_demo_plan_passes_every_new_check(plan_dir, demo_report):
    report = demo_report
    assert report.passed, report.reasons
    steps = report.steps
    # a time-optimal plan uses much of the torque-limited acceleration range, never more
    assert 0.5 < steps.dynamics.ratio < 1.0
    assert steps.dynamics.failures == steps.kinematics.failures == 0
    assert steps.kinematics.ratio < 1.0
    assert steps.sampling.passed
    assert steps.sampling.longest == pytest.approx(1e-3, rel=1e-9)  # the export period
    assert report.corners.passed and report.corners.visits == ()  # straight paths
    # the drift rule at 1000 Hz, and the demo far inside it (measured ~0.05 mm)
    assert report.drift_tolerance == pytest.approx(2e-3)
    assert max(d.max_path_drift for d in report.drift.robots) < report.drift_tolerance / 10
    lines = report.lines()
    for head in ("  step dynamics (", "  step kinematics (", "  sampling: ", "  corners (",
                 "  open-loop drift ("):
        assert sum(line.startswith(head) for line in lines) == 1, head
    assert "tolerance 2 mm from the path" in "\n".join(lines)


def test_acceleration_range_is_the_exact_range_over_the_torque_box(tmp_path):
    """Against brute force: forward dynamics at every vertex of the torque box, and inside."""
    data = yaml.safe_load(demo_scenario_path().read_text())
    data["robots"][0].update(coulomb_friction=[0.8, 0.3], viscous_friction=[0.05, 0.02],
                             no_load_speeds=[12.0, 15.0])
    (tmp_path / "friction.yaml").write_text(yaml.safe_dump(data))
    arm = load_scenario(tmp_path / "friction.yaml").arms[0]
    rng = np.random.default_rng(11)
    q = rng.uniform(-2.0, 2.0, (200, 2))
    dq = rng.uniform(-6.0, 6.0, (200, 2))
    dq[:20, 1] = 0.0  # at rest: static Coulomb friction anywhere in [−c, c]
    lower, upper = acceleration_range(arm, q, dq)
    scale = np.clip(1 - np.abs(dq) / np.array([12.0, 15.0]), 0.0, None)
    static = np.where(dq == 0, [0.8, 0.3], 0.0)
    lo, hi = arm.torque_lower * scale - static, arm.torque_upper * scale + static
    corners = []
    for pick in itertools.product((0, 1), repeat=2):
        tau = np.where(np.array(pick) == 0, lo, hi)
        corners.append(arm.forward_dynamics(q, dq, tau))
    corners = np.stack(corners)  # a linear function of τ: its extremes at the vertices
    assert np.allclose(lower, corners.min(axis=0), rtol=0, atol=1e-9)
    assert np.allclose(upper, corners.max(axis=0), rtol=0, atol=1e-9)
    inside = arm.forward_dynamics(q, dq, lo + rng.uniform(0, 1, q.shape) * (hi - lo))
    assert np.all((lower - 1e-9 <= inside) & (inside <= upper + 1e-9))


def test_trapezoid_bound_is_attained_by_bang_bang():
    """|Δq − h(q̇_k + q̇_k+1)/2| ≤ h²/8 (a_hi − a_lo) for any q̈ in the box; bang-bang is tight."""
    rng = np.random.default_rng(5)
    h, a_lo, a_hi = 1e-3, -20.0, 35.0
    u = np.linspace(0.0, h, 20_001)
    for trial in range(50):
        if trial == 0:
            a = np.where(u < h / 2, a_hi, a_lo)  # the extreme
        else:
            a = rng.uniform(a_lo, a_hi, 8)[np.minimum((u / h * 8).astype(int), 7)]
        v = np.concatenate(([0.0], np.cumsum((a[1:] + a[:-1]) / 2 * np.diff(u))))
        dq = np.sum((v[1:] + v[:-1]) / 2 * np.diff(u))
        residual = dq - h * (v[0] + v[-1]) / 2
        bound = h * h / 8 * (a_hi - a_lo)
        assert abs(residual) <= bound * (1 + 1e-6)
        if trial == 0:
            assert residual == pytest.approx(bound, rel=1e-6)


# ----------------------------------------------------------------------------- tampering
def test_one_velocity_jump_fails_through_the_cli_naming_the_step(plan_dir, tmp_path, capsys):
    folder = _copy(plan_dir, tmp_path)
    motion = load_plan(folder)
    k = motion.n_samples // 3  # an interior row, CSV line k + 2

    def jump(header, data):
        data[k, header.index("r1_dq2")] += 0.5  # [rad/s]

    _rewrite(folder, jump)
    assert main(["verify", str(folder), "--unsealed"]) == 1  # made by hand: no manifest
    captured = capsys.readouterr()
    assert "FAILED: step dynamics" in captured.out and "step dynamics" in captured.err
    report = verify_plan(folder)
    dyn, kin = report.steps.dynamics, report.steps.kinematics
    # the two steps next to the tampered row, joint 2 of robot 1, and nothing else
    assert (dyn.robot, dyn.joint) == (kin.robot, kin.joint) == (0, 1)
    assert dyn.k in (k - 1, k) and dyn.failures == 2
    h = 1e-3
    # 0.5 rad/s in 1 ms: ±500 rad/s² on top of the plan's own mean acceleration (inside the
    # band), against a band ~220 rad/s² wide for the light link: ≥ 280 rad/s² outside it
    excess = max(dyn.value - dyn.upper, dyn.lower - dyn.value)
    assert excess > 500 - (dyn.upper - dyn.lower) - 1 and dyn.ratio > 2
    assert f"t = {motion.t[dyn.k]:.6f} → {motion.t[dyn.k + 1]:.6f} s" in dyn.reason()
    assert f"CSV lines {dyn.k + 2}–{dyn.k + 3}" in dyn.reason()
    # Δq did not change: the trapezoid is off by h · 0.5 / 2 = 2.5e-4 rad, bound ~1e-5 rad
    assert abs(kin.value) == pytest.approx(h * 0.5 / 2, rel=0.1)
    assert kin.failures == 2 and not report.passed
    assert report.clearance.passed and report.drift_passed  # q and τ untouched
    # the old checks see the jump only through C(q, q̇) q̇ at row k; with τ there recomputed
    # by inverse dynamics they pass, and the step checks still fail
    scenario = load_scenario(folder / "scenario.yaml")
    arm = scenario.arms[0]

    def consistent(header, data):
        cols = [header.index(f"r1_{name}{j}") for name in ("q", "dq", "ddq", "tau")
                for j in (1, 2)]
        q, dq, ddq = data[k, cols[0:2]], data[k, cols[2:4]], data[k, cols[4:6]]
        data[k, cols[6:8]] = arm.inverse_dynamics(q, dq, ddq)

    _rewrite(folder, consistent)
    motion = load_plan(folder)
    assert check_consistency(motion).passed
    steps = check_steps(motion)
    assert not steps.dynamics.passed and not steps.kinematics.passed
    assert steps.dynamics.k in (k - 1, k)


@pytest.mark.parametrize("with_summary", [True, False])
def test_stretched_time_column_fails(plan_dir, tmp_path, with_summary):
    folder = _copy(plan_dir, tmp_path)

    def stretch(header, data):
        data[:, 0] *= 1.05  # t only: q, q̇, q̈, τ unchanged

    _rewrite(folder, stretch)
    if not with_summary:
        (folder / "summary.json").unlink()  # the rate from the samples: 1 / 1.05 ms
    motion = load_plan(folder)
    steps = check_steps(motion)
    kin = steps.kinematics
    assert not kin.passed and kin.ratio > 5
    # independently: Δq is the original h·q̄̇ and the stretched h is 5 % longer, so the
    # residual at the reported step is −5 % of h (q̇_k + q̇_k+1)/2 (to the trapezoid error)
    robot = motion.robots[kin.robot]
    h = motion.t[kin.k + 1] - motion.t[kin.k]
    mean_velocity = (robot.dq[kin.k, kin.joint] + robot.dq[kin.k + 1, kin.joint]) / 2
    assert kin.value == pytest.approx(-h * mean_velocity * 0.05 / 1.05, rel=0.05)
    # with the declared 1000 Hz, every step is 5 % too long as well
    assert steps.sampling.passed is not with_summary
    if with_summary:
        report = verify_plan(folder)
        assert not report.passed
        assert any(r.startswith("step kinematics") for r in report.reasons)
        assert any(r.startswith("sampling") for r in report.reasons)


def test_missing_rows_fail_on_sampling_naming_the_gap(plan_dir, tmp_path):
    folder = _copy(plan_dir, tmp_path)
    k = 200  # rows k+1 .. k+5 go (CSV lines k + 3 .. k + 7), a smooth stretch of the plan
    _rewrite(folder, lambda header, data: np.delete(data, np.s_[k + 1:k + 6], axis=0))
    report = verify_plan(folder)
    assert not report.passed
    sampling = report.steps.sampling
    assert sampling.failures == 1 and sampling.k == k
    assert sampling.longest == pytest.approx(6e-3, rel=1e-9)  # six periods of 1 ms
    assert sampling.t == pytest.approx((k * 1e-3, (k + 6) * 1e-3), abs=1e-12)
    reason = next(r for r in report.reasons if r.startswith("sampling"))
    assert f"from t = {k * 1e-3:.6f} to {(k + 6) * 1e-3:.6f} s" in reason


def test_scaled_torques_fail_on_dynamics_and_drift(plan_dir, tmp_path):
    folder = _copy(plan_dir, tmp_path)

    def scale(header, data):
        data[:, [i for i, name in enumerate(header) if "_tau" in name]] *= 1.02

    _rewrite(folder, scale)
    report = verify_plan(folder)
    assert not report.passed
    assert not report.consistency.dynamics.passed  # 2 % of a saturated torque
    # 2 % more torque is ~2 % more acceleration: over the 0.47 s open loop that is ~9 to
    # 21 mm off the path (measured), 5 to 10 times the 2 mm tolerance at 1000 Hz
    assert not report.drift_passed
    worst = max(d.max_path_drift for d in report.drift.robots)
    assert worst > 2 * report.drift_tolerance
    assert any(r.startswith("drift: robot 1") for r in report.reasons)


# ----------------------------------------------------------------------------- corners
def test_a_robot_passing_its_corner_at_speed_fails_naming_the_corner(tmp_path):
    """Both robots cross their corners in one smooth leg: the velocity jumps there."""
    data = _corner_scenario()
    corners = _corners(data, tmp_path)
    rate = 250.0
    t = np.append(np.arange(0.0, 2.6, 1 / rate), 2.6)
    laws = [_minimum_jerk(t, [(0.3, 1.6, 0.0, 1.0)]), _minimum_jerk(t, [(1.0, 2.6, 0.0, 1.0)])]
    folder = _write_motion(tmp_path / "speed", data, t, laws, rate)
    report = verify_plan(folder)
    assert not report.passed
    failures = report.corners.failures
    assert [v.robot for v in failures] == [0, 1]
    legs = [(0.3, 1.6), (1.0, 2.6)]
    for visit, corner, (s, _, _), (t0, t1) in zip(failures, corners, laws, legs, strict=True):
        assert visit.corner == corner
        # independently: the instant s(t) = c, by bisection of the exact time law
        lo, hi = t0, t1
        for _ in range(60):
            middle = (lo + hi) / 2
            below = _minimum_jerk(np.array([middle]), [(t0, t1, 0.0, 1.0)])[0][0] < corner
            lo, hi = (middle, hi) if below else (lo, middle)
        k = int(np.searchsorted(s, corner)) - 1
        assert visit.k == k and t[k] <= lo <= t[k + 1]
        # s is nearly linear over a 4 ms step of a moving robot: the linear crossing is close
        assert visit.t == pytest.approx(lo, abs=0.01 / rate)
        speed = _minimum_jerk(np.array([lo]), [(t0, t1, 0.0, 1.0)])[1][0]
        assert speed > 0.1  # ṡ at the crossing [1/s]: the robot is moving
        assert np.linalg.norm(visit.velocity) > 0.5  # [rad/s], nowhere near rest
        assert visit.ratio > 5  # stopping takes tens of ms, the step is 4 ms
        text = next(r for r in report.reasons if f"robot {visit.robot + 1}" in r
                    and r.startswith("corner"))
        assert f"s = {corner:.9g}" in text and f"t ≈ {visit.t:.6f} s" in text
    # the velocity jumps at the corners show between samples too
    assert not report.steps.passed


def test_robots_at_rest_at_their_corners_pass(tmp_path):
    """Robot 1 stops at its corner and waits while robot 2 moves; robot 2 waits at its corner
    while robot 1 moves. An exact motion built without the planner: it passes everything."""
    data = _corner_scenario()
    c1, c2 = _corners(data, tmp_path)
    rate = 250.0
    t = np.append(np.arange(0.0, 2.6, 1 / rate), 2.6)
    laws = [_minimum_jerk(t, [(0.3, 0.8, 0.0, c1), (1.1, 1.6, c1, 1.0)]),
            _minimum_jerk(t, [(1.0, 1.5, 0.0, c2), (2.1, 2.6, c2, 1.0)])]
    folder = _write_motion(tmp_path / "rest", data, t, laws, rate)
    report = verify_plan(folder)
    assert report.passed, report.reasons
    visits = report.corners.visits
    assert [v.robot for v in visits] == [0, 1]
    # robot 1 waits at its corner on [0.8, 1.1] s, robot 2 on [1.5, 2.1] s (4 ms steps)
    assert visits[0].steps == pytest.approx(0.3 * rate, abs=3)
    assert visits[1].steps == pytest.approx(0.6 * rate, abs=3)
    assert all(v.ratio < 0.1 for v in visits)
    # minimum-jerk torques are smooth: the open loop stays within a few tenths of a mm
    assert max(d.max_path_drift for d in report.drift.robots) < report.drift_tolerance / 4


def test_a_corner_plan_by_the_planner_passes(tmp_path):
    scenario = tmp_path / "corner.yaml"
    scenario.write_text(yaml.safe_dump(_corner_scenario()))
    out = tmp_path / "plan"
    assert main(["plan", str(scenario), "-o", str(out)]) == 0
    report = verify_plan(out)
    assert report.corners.visits and report.corners.passed
    assert report.passed, report.reasons


# ----------------------------------------------------------------------------- the models
def test_a_torque_jump_inside_a_step_is_placed_where_it_happened():
    """A bang-bang acceleration switching between samples: the torque model finds the switch."""
    scenario = load_scenario(demo_scenario_path())
    arm = scenario.arms[0]
    h, t_switch = 1e-3, 0.0503721  # the switch at 37 % of step 50
    t = np.arange(0.0, 0.1 + h / 2, h)
    a1, a2 = np.array([8.0, -15.0]), np.array([-6.0, 20.0])  # [rad/s²]
    before = t < t_switch
    q0, v0 = np.array([0.3, 1.2]), np.zeros(2)
    v_s, q_s = v0 + a1 * t_switch, q0 + a1 * t_switch**2 / 2
    dt = (t - t_switch)[:, None]
    q = np.where(before[:, None], q0 + a1 * t[:, None] ** 2 / 2, q_s + v_s * dt + a2 * dt**2 / 2)
    dq = np.where(before[:, None], a1 * t[:, None], v_s + a2 * dt)
    ddq = np.where(before[:, None], a1, a2)
    tau = arm.inverse_dynamics(q, dq, ddq)
    samples = RobotMotion("left", np.zeros_like(t), q, dq, ddq, tau)
    model = step_torques(arm, t, samples)
    jumps = [k for k, step in enumerate(model) if np.any(np.isfinite(step.switch))]
    assert jumps == [50]
    # both joints' switch within 1 % of the step (the grid is h/400, the rest is O(h²))
    assert np.allclose(model[50].switch, t_switch, rtol=0, atol=0.01 * h)


def test_drift_rule():
    assert default_drift_tolerance(1000.0) == pytest.approx(2e-3)
    assert default_drift_tolerance(250.0) == pytest.approx(8e-3)
    assert default_drift_tolerance(1e5) == pytest.approx(0.5e-3)  # the floor
    for bad in (0.0, -5.0, float("nan"), "1000", True):
        with pytest.raises(ModelError):
            default_drift_tolerance(bad)  # type: ignore[arg-type]


def test_drift_tolerance_override_and_report_only(plan_dir, tmp_path):
    folder = _copy(plan_dir, tmp_path)

    def scale(header, data):
        data[:, [i for i, name in enumerate(header) if "_tau" in name]] *= 1.02

    _rewrite(folder, scale)
    assert check_corners(load_plan(folder)).visits == ()  # no corners: vacuously at rest
    loose = verify_plan(folder, drift_tolerance=1.0)  # [m]: larger than any drift here
    assert loose.drift_passed and loose.drift_tolerance == 1.0 and loose.drift_rule == "given"
    assert not loose.passed  # the torques still do not match inverse dynamics
    only = dataclasses.replace(loose, drift_tolerance=None, drift_rule="reported only")
    assert only.drift_passed and not any(r.startswith("drift") for r in only.reasons)
    assert "reported only" in "\n".join(only.lines())
    for bad in (-1.0, 0.0, float("inf"), "rate", True):
        with pytest.raises(ModelError, match="drift_tolerance"):
            verify_plan(folder, drift_tolerance=bad)
