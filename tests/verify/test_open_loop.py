"""The compiled open-loop simulation: the same physics and integrator as scipy's, ~10³ × faster.

Also the torque model's cases that the plan → verify property test found: switches in
adjacent steps, and a bang arc shorter than a step (a pulse at the torque limit), and the
drift's windows.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml

from coordspace.exceptions import ModelError
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.io.exports import write_csv
from coordspace.timing import CoordinationCurve, time_scale
from coordspace.verify import load_plan, open_loop, simulate_open_loop, step_torques
from coordspace.verify.plan_file import RobotMotion
from coordspace.verify.simulate import DRIFT_WINDOW, _pieces, _restarts, _simulate_compiled
from coordspace.verify.torque_model import StepTorque


def _arm(tmp_path_factory, coulomb):
    data = yaml.safe_load(demo_scenario_path().read_text())
    data["gravity"] = 9.81
    data["robots"][0].update(coulomb_friction=coulomb, viscous_friction=[0.05, 0.02],
                             torque_limits=[80.0, 30.0])
    path = tmp_path_factory.mktemp("arm") / "arm.yaml"
    path.write_text(yaml.safe_dump(data))
    return load_scenario(path).arms[0]


@pytest.fixture(scope="module")
def arm(tmp_path_factory):
    """Robot 1 of the demo with gravity and both kinds of friction."""
    return _arm(tmp_path_factory, [0.8, 0.3])


@pytest.fixture(scope="module")
def smooth_arm(tmp_path_factory):
    """The same without Coulomb friction (no static friction at rest to model)."""
    return _arm(tmp_path_factory, [0.0, 0.0])


@pytest.fixture(scope="module")
def demo_plan(tmp_path_factory):
    """The demo's exact plan along s2 = s1², exported at 250 Hz (a short scipy run)."""
    scenario = load_scenario(demo_scenario_path())
    trajectory = time_scale(scenario, CoordinationCurve.from_expression("s1**2"))
    folder = tmp_path_factory.mktemp("demo") / "plan"
    folder.mkdir()
    shutil.copy(demo_scenario_path(), folder / "scenario.yaml")
    write_csv(folder / "trajectory.csv", trajectory.sample(250.0))
    (folder / "summary.json").write_text(json.dumps({"rate_hz": 250.0}))
    return load_plan(folder)


def test_forward_dynamics_is_the_robot_models(arm):
    """The verifier's own kernel (Jacobian mass matrix, Newton–Euler bias, Cholesky) against
    the robot model's numpy forward dynamics, with gravity and friction."""
    rng = np.random.default_rng(4)
    q = rng.uniform(-2.5, 2.5, (300, 2))
    dq = rng.uniform(-6.0, 6.0, (300, 2))
    dq[:30, 0] = 0.0  # sign(0): no Coulomb term on either side
    tau = rng.uniform(-60.0, 60.0, (300, 2))
    ours = open_loop.forward_dynamics(arm, q, dq, tau)
    model = arm.forward_dynamics(q, dq, tau)
    assert np.allclose(ours, model, rtol=1e-12, atol=1e-10)
    # a fixed Coulomb term replaces c·sign(q̇): the robot model with that torque added back
    fixed = np.tile([0.8, -0.3], (300, 1))
    coulomb = arm.friction(dq) - np.asarray(arm.viscous_friction) * dq  # c sign(q̇)
    shifted = arm.forward_dynamics(q, dq, tau - fixed + coulomb)
    assert np.allclose(open_loop.forward_dynamics(arm, q, dq, tau, fixed), shifted,
                       rtol=1e-12, atol=1e-10)


def test_the_compiled_engine_reproduces_scipy(demo_plan):
    compiled = simulate_open_loop(demo_plan)
    scipy = simulate_open_loop(demo_plan, engine="scipy")
    assert compiled.engine == "compiled" and scipy.engine == "scipy"
    for a, b in zip(compiled.robots, scipy.robots, strict=True):
        assert a.evaluations == b.evaluations  # the same steps, accepted and rejected
        assert np.allclose(a.q, b.q, rtol=0, atol=1e-12)
        assert np.allclose(a.dq, b.dq, rtol=0, atol=1e-11)
        assert a.max_path_drift == pytest.approx(b.max_path_drift, abs=1e-12)
    assert compiled.seconds < scipy.seconds


def test_engine_method_and_window_are_checked(demo_plan):
    with pytest.raises(ModelError, match="engine"):
        simulate_open_loop(demo_plan, engine="fast")
    with pytest.raises(ModelError, match="DOP853"):
        simulate_open_loop(demo_plan, method="Radau", engine="compiled")
    for bad in (0.0, -1.0, float("nan"), "1", True):
        with pytest.raises(ModelError, match="window"):
            simulate_open_loop(demo_plan, window=bad)  # type: ignore[arg-type]
    assert simulate_open_loop(demo_plan, method="RK45").engine == "scipy"  # auto


def test_windows_restart_from_the_plan():
    t = np.arange(0.0, 1.2001, 0.01)
    assert _restarts(t, None).tolist() == [0]
    assert _restarts(t, 0.5).tolist() == [0, 50, 100]
    assert _restarts(t, 0.35).tolist() == [0, 35, 70, 105]
    assert _restarts(t[:40], 0.5).tolist() == [0]  # shorter than a window
    assert DRIFT_WINDOW == 0.5


def test_windows_bound_the_drift_of_a_long_plan(demo_plan):
    """Each window starts from the plan's state, so the drift is that of one window: on the
    demo (0.47 s, one window) nothing changes; with 0.1 s windows the drift falls."""
    whole = simulate_open_loop(demo_plan, window=None)
    default = simulate_open_loop(demo_plan)
    short = simulate_open_loop(demo_plan, window=0.1)
    assert default.window == DRIFT_WINDOW
    for a, b, c in zip(whole.robots, default.robots, short.robots, strict=True):
        assert b.max_path_drift == a.max_path_drift
        assert c.max_tracking_drift < a.max_tracking_drift


# ----------------------------------------------------------------------------- the torque model
def _bang_samples(arm, t, pieces, q0, v0):
    """Exact samples of piecewise-constant joint accelerations ``pieces`` [(t_start, a)]."""
    starts = np.array([p[0] for p in pieces] + [np.inf])
    acc = np.array([p[1] for p in pieces])

    def state(time):
        q, v = np.array(q0, dtype=float), np.array(v0, dtype=float)
        for k, a in enumerate(acc):
            dt = np.clip(time - starts[k], 0.0, starts[k + 1] - starts[k])
            q, v = q + v * dt + a * dt * dt / 2, v + a * dt
        return q, v, acc[np.searchsorted(starts, time, side="right") - 1]

    q, dq, ddq = (np.array(x) for x in zip(*(state(x) for x in t), strict=True))
    tau = arm.inverse_dynamics(q, dq, ddq)
    return RobotMotion("left", np.zeros_like(t), q, dq, ddq, tau)


def _velocity_error(arm, t, robot, model=None):
    """|simulated − planned q̇| at every sample, one open loop from the start, (N, n)."""
    planned = np.concatenate((robot.q, robot.dq), axis=1)
    states = np.full_like(planned, np.nan)
    states[0] = planned[0]
    _simulate_compiled(arm, _pieces(arm, t, robot), states, planned, np.array([0]),
                       1e-10, 1e-12, lambda f: None)
    return np.abs(states[:, arm.n_joints:] - robot.dq)


def _linear(arm, t, robot):
    """The torque linear between samples everywhere (the model without its switches)."""
    none = np.full(arm.n_joints, np.nan)
    return [StepTorque(float(t[k]), float(t[k + 1]), robot.tau[k], robot.tau[k + 1], none,
                       none, none) for k in range(len(t) - 1)]


def test_a_bang_arc_shorter_than_a_step_becomes_a_pulse(smooth_arm, monkeypatch):
    """A switch, then a bang arc of 30 % of a step, then another arc, all inside one step
    (a short acceleration to a speed limit): the samples see the switch, not the burst; the
    velocity increment does. The model adds a pulse at the torque limit there, as wide as the
    increment needs, so the open loop follows the plan; linear torques miss the burst."""
    arm, h = smooth_arm, 4e-3
    t = np.arange(0.0, 0.2 + h / 2, h)
    k = 20
    pieces = [(0.0, np.array([3.0, -2.0])), (t[k] + 0.4 * h, np.array([60.0, -40.0])),
              (t[k] + 0.7 * h, np.array([-1.0, 2.0]))]
    robot = _bang_samples(arm, t, pieces, [0.3, 1.2], [0.5, -0.4])
    model = step_torques(arm, t, robot)
    assert [i for i, step in enumerate(model) if step.pulse is not None] == [k]
    pulse = model[k].pulse[np.isfinite(model[k].pulse[:, 0])]
    assert len(pulse)
    assert np.all(np.isin(pulse[:, 2], np.concatenate((arm.torque_lower, arm.torque_upper))))
    assert np.all((pulse[:, 1] > pulse[:, 0]) & (pulse[:, 1] - pulse[:, 0] <= h))
    burst = np.abs(np.array([60.0, -40.0]) - np.array([3.0, -2.0])) * 0.3 * h  # [rad/s]
    error = _velocity_error(arm, t, robot)
    assert np.all(error[k + 1] < 0.02 * burst)
    monkeypatch.setattr("coordspace.verify.torque_pieces.step_torques", _linear)
    assert np.all(_velocity_error(arm, t, robot)[k + 1] > 0.2 * burst)


def test_an_impossible_velocity_jump_is_not_explained(smooth_arm):
    """A jump that needs more than the torque limits for a whole step: the pulse is capped
    at the step, and the open loop misses the rest (the drift and the step check see it)."""
    arm, h = smooth_arm, 4e-3
    t = np.arange(0.0, 0.2 + h / 2, h)
    pieces = [(0.0, np.array([3.0, -2.0])), (t[20] + 0.4 * h, np.array([6000.0, -4000.0])),
              (t[20] + 0.7 * h, np.array([-1.0, 2.0]))]
    robot = _bang_samples(arm, t, pieces, [0.3, 1.2], [0.5, -0.4])
    pulse = step_torques(arm, t, robot)[20].pulse
    assert pulse is not None
    assert np.nanmax(pulse[:, 1] - pulse[:, 0]) == pytest.approx(h)
    assert np.all(_velocity_error(arm, t, robot)[21] > 1.0)  # [rad/s], of ~7 and ~5


def test_switches_in_adjacent_steps_use_flat_lines(smooth_arm, monkeypatch):
    """Two switches one step apart: the torque between them is known at one sample only, so
    neither step takes the other's slope (which spans a jump) as its trend."""
    arm, h = smooth_arm, 2e-3
    t = np.arange(0.0, 0.1 + h / 2, h)
    pieces = [(0.0, np.array([5.0, -3.0])), (t[20] + 0.6 * h, np.array([-40.0, 25.0])),
              (t[21] + 0.3 * h, np.array([2.0, 1.0]))]
    robot = _bang_samples(arm, t, pieces, [0.3, 1.2], [0.5, -0.4])
    model = step_torques(arm, t, robot)
    for k in (20, 21):
        assert np.any(np.isfinite(model[k].switch))
    assert np.all(model[20].right_slope == 0.0) and np.all(model[21].left_slope == 0.0)
    error = _velocity_error(arm, t, robot)[22]
    monkeypatch.setattr("coordspace.verify.torque_pieces.step_torques", _linear)
    assert np.all(error < 0.1 * _velocity_error(arm, t, robot)[22])


def test_the_demo_verifies_fast(tmp_path):
    """The demo at 1000 Hz: the open loop in well under a second (scipy: ~8 s)."""
    scenario = load_scenario(demo_scenario_path())
    trajectory = time_scale(scenario, CoordinationCurve.from_expression("s1**2"))
    folder = Path(tmp_path) / "plan"
    folder.mkdir()
    shutil.copy(demo_scenario_path(), folder / "scenario.yaml")
    write_csv(folder / "trajectory.csv", trajectory.sample(1000.0))
    (folder / "summary.json").write_text(json.dumps({"rate_hz": 1000.0}))
    simulation = simulate_open_loop(load_plan(folder))
    assert simulation.seconds < 2.0
    assert max(d.max_path_drift for d in simulation.robots) < 1e-4
