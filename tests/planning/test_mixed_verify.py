"""Mixed-order plans the user's way: a scenario file, `coordspace plan`, `coordspace verify`."""

from __future__ import annotations

import json

import pytest
import yaml

from coordspace.cli import main
from coordspace.io import scenario_from_dict
from coordspace.io.scenario_mapping import scenario_mapping
from coordspace.scenes import scenes
from coordspace.verify import verify_plan


@pytest.mark.parametrize("family", ["wp", "arc"])
def test_a_mixed_order_plan_passes_verify(tmp_path, capsys, family):
    scene = next(s for s in scenes(10, "multi") if family in s.label)
    path = tmp_path / "scene.yaml"
    mapping = scenario_mapping(scene.scenario)
    again = scenario_from_dict(mapping)  # the file holds the scene
    for a, b in zip(again.robots, scene.scenario.robots, strict=True):
        assert a.arm == b.arm and a.path_speed_limit == b.path_speed_limit
        assert a.path.length == pytest.approx(b.path.length, rel=1e-12)
    path.write_text(yaml.safe_dump(mapping), encoding="utf-8")
    out = tmp_path / "plan"
    assert main(["plan", str(path), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "winning mixed order" in printed or "winning pure order" in printed
    assert "lower bound of every coordination" in printed and "gap: makespan" in printed
    report = verify_plan(out, require_manifest=True)
    assert report.passed, report.reasons
    summary = json.loads((out / "summary.json").read_text())
    assert summary["duration_s"] == pytest.approx(report.duration, abs=1e-3)
