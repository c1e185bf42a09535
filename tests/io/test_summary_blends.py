"""`coordspace check` lists each robot's corners and blends with their s."""

from __future__ import annotations

import copy
import math
import re

import numpy as np
import pytest
import yaml

from coordspace import demo_scenario_path, load_scenario
from coordspace.cli import main
from coordspace.io.summary import blend_summary, robot_summary
from coordspace.paths import CartesianPath, blend_corners

DEMO = yaml.safe_load(demo_scenario_path().read_text())
# corner 1 (37.9°) fits 0.1 m; corner 2 (79.5°) is clipped by its 0.152 m neighbour; at
# waypoint 3 the path turns back on itself: a reversal, kept as a corner
WAYPOINTS = [[0.7, 0.3], [0.6, 0.0], [0.45, -0.1], [0.51, -0.24], [0.48, -0.17]]


@pytest.fixture
def scenario_file(tmp_path):
    data = copy.deepcopy(DEMO)
    data["robots"][0]["path"] = {"waypoints": WAYPOINTS, "blend_radius": 0.1}
    f = tmp_path / "blends.yaml"
    f.write_text(yaml.safe_dump(data))
    return f


def _turn(a, b, c):
    u, v = np.subtract(b, a), np.subtract(c, b)
    return math.degrees(math.acos(u @ v / np.linalg.norm(u) / np.linalg.norm(v)))


def test_check_lists_blends_clipping_and_kept_corners(scenario_file, capsys):
    assert main(["check", str(scenario_file)]) == 0
    out = capsys.readouterr().out
    task = load_scenario(scenario_file).robots[0]
    first, second = task.blended.blends
    (kept,) = task.blended.kept
    # the one corner left is the reversal, at its s on the blended path
    assert f"corners at s = {kept.s:.4f}\n" in out
    assert "  blends (blend_radius 0.1 m): 2\n" in out
    pts = np.array(WAYPOINTS)
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=1)
    # the clipped radius: t = half of the shorter neighbour, r = t / tan(φ/2)
    phi2 = math.radians(_turn(*pts[1:4]))
    clipped = min(seg[1], seg[2]) / 2 / math.tan(phi2 / 2)
    assert second.effective_radius == pytest.approx(clipped, rel=1e-12)
    expected = [
        f"    corner at point 1 (0.6000, 0.0000) m, turn {_turn(*pts[0:3]):.1f}°: radius "
        f"0.1000 m, arc for s = {first.s_start:.4f} to {first.s_end:.4f}, passing "
        f"{0.1 * (1 / math.cos(math.radians(_turn(*pts[0:3])) / 2) - 1) * 1000:.2f} mm from "
        "the corner",
        f"    corner at point 2 (0.4500, -0.1000) m, turn {math.degrees(phi2):.1f}°: radius "
        f"clipped to {clipped:.4f} m (at most half of each adjacent piece), arc for s = "
        f"{second.s_start:.4f} to {second.s_end:.4f}, passing "
        f"{clipped * (1 / math.cos(phi2 / 2) - 1) * 1000:.2f} mm from the corner",
        f"    corner at point 3 (0.5100, -0.2400) m, turn 180.0°: kept as a corner at s = "
        f"{kept.s:.4f} (a reversal: a turn of π has no tangent arc); the robot stops there",
    ]
    lines = out.splitlines()
    start = lines.index("  blends (blend_radius 0.1 m): 2")
    assert lines[start + 1:start + 4] == expected
    # the blends sit between the path's start and the reversal, in order
    s_values = [float(v) for v in re.findall(r"s = (\d\.\d{4})", "\n".join(expected))]
    assert s_values == sorted(s_values) and s_values[-1] < 1.0
    # robot 2 has no blend_radius: no blends line
    robot2 = out[out.index("robot 2 (right)"):]
    assert "blends" not in robot2 and "corners at s = none" in robot2


def test_no_corners_to_blend():
    blended = blend_corners(CartesianPath.from_waypoints([[0, 0], [1, 1], [2, 2]]), 0.02)
    assert blend_summary(blended) == [
        "  blends (blend_radius 0.02 m): none, the path has no corners to blend"]


def test_unblended_corners_are_listed_with_their_s(tmp_path):
    data = copy.deepcopy(DEMO)
    data["robots"][0]["path"] = {"waypoints": WAYPOINTS[:3]}
    f = tmp_path / "corner.yaml"
    f.write_text(yaml.safe_dump(data))
    task = load_scenario(f).robots[0]
    seg = np.linalg.norm(np.diff(WAYPOINTS[:3], axis=0), axis=1)
    lines = robot_summary(0, task)
    assert lines[1].endswith(f"corners at s = {seg[0] / seg.sum():.4f}")
    assert not any("blends" in line for line in lines)
