"""Plans of paths with corners, end to end: exported, verified, never faster than physics.

Random polylines (2–5 waypoints) for both robots; every plan the CLI writes passes
``coordspace verify`` (which fails velocity jumps and robots not at rest at corners), and its
duration is at least max(T1*, T2*), each robot's own minimum time with its corner stops.
"""

from __future__ import annotations

import copy
import json

import numpy as np
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from coordspace.cli import main
from coordspace.exceptions import CoordspaceError
from coordspace.io import demo_scenario_path, load_scenario, scenario_from_dict
from coordspace.planning import plan, solo_durations
from coordspace.verify import verify_plan


def _demo_dict():
    with open(demo_scenario_path(), encoding="utf-8") as fh:
        return yaml.safe_load(fh)


def _polyline(rng, base, angle, count):
    """``count`` waypoints in a 70° sector in front of ``base``, 0.4–0.8 m away from it, with
    segments of at least 8 cm: reachable, away from the singularity and the joint limits."""
    for _ in range(1000):
        r = rng.uniform(0.4, 0.8, count)
        phi = angle + rng.uniform(-0.6, 0.6, count)
        pts = np.asarray(base) + np.stack((r * np.cos(phi), r * np.sin(phi)), axis=1)
        if np.all(np.linalg.norm(np.diff(pts, axis=0), axis=1) > 0.08):
            return pts.round(4).tolist()
    raise AssertionError("no polyline")


def _write(tmp_path, data, name="s.yaml"):
    path = tmp_path / name
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


@settings(max_examples=4, deadline=None, derandomize=True,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(seed=st.integers(0, 10_000), n1=st.integers(2, 5), n2=st.integers(2, 5))
def test_random_polylines_verify_and_respect_the_solo_bound(tmp_path_factory, seed, n1, n2):
    rng = np.random.default_rng(seed)
    data = copy.deepcopy(_demo_dict())
    # robot 2 far to the right: the robots never meet, so any curve is clear
    data["robots"][1]["base"] = [2.5, 0.0]
    data["robots"][1]["base_angle"] = float(np.pi)
    data["robots"][0]["path"] = {"waypoints": _polyline(rng, (0.0, 0.0), 0.0, n1)}
    data["robots"][1]["path"] = {"waypoints": _polyline(rng, (2.5, 0.0), np.pi, n2)}
    data["coordination"] = {"curve": "s1"}
    try:
        scenario = scenario_from_dict(data)
    except CoordspaceError:  # e.g. a joint limit: not this test's concern
        return
    tmp = tmp_path_factory.mktemp("plan")
    folder = tmp / "plan"
    assert main(["plan", str(_write(tmp, data)), "-o", str(folder)]) == 0
    report = verify_plan(folder)
    assert report.passed, report.reasons
    duration = json.loads((folder / "summary.json").read_text())["duration_s"]
    bound = max(solo_durations(scenario))
    assert duration >= bound * (1 - 1e-9)
    corners = [len(t.joint_path.corners) for t in scenario.robots]
    if sum(corners):  # both robots stop at every corner that s2 = s1 passes
        summary = json.loads((folder / "summary.json").read_text())
        assert summary["audit_passed"] and summary["max_velocity_jump_rad_s"] <= 1e-8


@pytest.fixture(scope="module")
def corner_scenario(tmp_path_factory):
    """The demo with a corner in each path: the straight coordination collides."""
    data = copy.deepcopy(_demo_dict())
    data["robots"][0]["path"] = {"waypoints": [[0.70, 0.30], [0.62, 0.02], [0.51, -0.24]]}
    data["robots"][1]["path"] = {"waypoints": [[0.85, 0.15], [0.55, 0.10], [0.30, -0.03]]}
    data["coordination"] = "auto"
    return _write(tmp_path_factory.mktemp("corner"), data, "corner.yaml")


def test_planner_with_corners_never_beats_the_solo_bound(corner_scenario, tmp_path):
    scenario = load_scenario(corner_scenario)
    result = plan(scenario)
    bound = max(solo_durations(scenario))
    assert result.lower_bound == pytest.approx(bound, rel=1e-12)
    for candidate in (result.best, *result.baselines):
        if candidate.feasible:
            assert candidate.makespan >= bound * (1 - 1e-9), candidate.method
    assert result.best.trajectory.audit().passed
    folder = tmp_path / "plan"
    assert main(["plan", str(corner_scenario), "-o", str(folder)]) == 0
    report = verify_plan(folder)
    assert report.passed, report.reasons
