"""Mixed-order plans the user's way: a scenario file, `coordspace plan`, `coordspace verify`."""

from __future__ import annotations

import json
import math

import pytest
import yaml

from coordspace.cli import main
from coordspace.paths.pieces import Arc
from coordspace.scenes import scenes
from coordspace.verify import verify_plan


def _pairs(values):
    return None if values is None else [[float(lo), float(hi)] for lo, hi in values]


def _path(path) -> dict:
    """A scene's path (lines and arcs) as the scenario file's ``start`` and ``moves``."""
    moves = []
    for piece in path.pieces:
        if isinstance(piece, Arc):
            mid = piece.start_angle + piece.sweep / 2
            via = [piece.center[0] + piece.radius * math.cos(mid),
                   piece.center[1] + piece.radius * math.sin(mid)]
            moves.append({"arc": {"via": via, "to": [float(v) for v in piece.end]}})
        else:
            moves.append({"line": [float(v) for v in piece.end]})
    return {"start": [float(v) for v in path.pieces[0].start], "moves": moves}


def _scenario_file(scenario) -> dict:
    """A scene (two SCARA arms, lines and arcs, no friction) as a scenario file's mapping."""
    robots = []
    for task in scenario.robots:
        arm = task.arm
        robots.append({
            "name": arm.name, "base": [float(v) for v in arm.base],
            "base_angle": float(arm.base_angle), "elbow": arm.elbow,
            "links": [{"length": ln.length, "mass": ln.mass, "com": ln.com,
                       "inertia": ln.inertia, "radius": ln.radius} for ln in arm.links],
            "torque_limits": _pairs(arm.torque_limits),
            "joint_velocity_limits": _pairs(arm.joint_velocity_limits),
            "joint_limits": _pairs(arm.joint_limits),
            "path_speed_limit": float(task.path_speed_limit),
            "path": _path(task.path),
        })
    return {"name": scenario.name, "gravity": 0.0,
            "safety_margin": float(scenario.safety_margin), "robots": robots,
            "coordination": {"curve": "auto"}}


@pytest.mark.parametrize("family", ["wp", "arc"])
def test_a_mixed_order_plan_passes_verify(tmp_path, capsys, family):
    scene = next(s for s in scenes(10, "multi") if family in s.label)
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(_scenario_file(scene.scenario)), encoding="utf-8")
    out = tmp_path / "plan"
    assert main(["plan", str(path), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "winning mixed order" in printed or "winning pure order" in printed
    assert "lower bound of every coordination" in printed and "gap: makespan" in printed
    report = verify_plan(out, require_manifest=True)
    assert report.passed, report.reasons
    summary = json.loads((out / "summary.json").read_text())
    assert summary["duration_s"] == pytest.approx(report.duration, abs=1e-3)
