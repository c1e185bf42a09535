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


def _tampered(folder, transform, tmp_path, name):
    """A copy of the plan folder with its CSV table changed by ``transform``."""
    import shutil

    import numpy as np

    copy = tmp_path / name
    shutil.copytree(folder, copy)
    path = copy / "trajectory.csv"
    header = path.read_text().splitlines()[0]
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    np.savetxt(path, transform(data), delimiter=",", header=header, comments="", fmt="%.17g")
    return copy


def test_a_tampered_mixed_order_plan_fails_verify(tmp_path):
    import numpy as np

    scene = next(s for s in scenes(10, "multi") if "wp" in s.label)
    path = tmp_path / "scene.yaml"
    path.write_text(yaml.safe_dump(scenario_mapping(scene.scenario)), encoding="utf-8")
    out = tmp_path / "plan"
    assert main(["plan", str(path), "-o", str(out)]) == 0
    assert verify_plan(out).passed
    table = np.loadtxt(out / "trajectory.csv", delimiter=",", skiprows=1)
    dq = [c for c, h in enumerate((out / "trajectory.csv").read_text().splitlines()[0]
                                  .split(",")) if h.startswith("r2_dq")]
    k = int(np.argmax(np.abs(table[:, dq]).sum(axis=1)))  # where robot 2 moves fastest

    def jump(data):  # robot 2's velocity jumps by 2% from row k on
        data[k:, dq] *= 1.02
        return data

    def stretch(data):  # time runs 5% slower from row k on
        data[k:, 0] = data[k, 0] + 1.05 * (data[k:, 0] - data[k, 0])
        return data

    def gap(data):  # rows k+1 .. k+5 missing
        return np.delete(data, np.s_[k + 1:k + 6], axis=0)

    for name, transform in (("jump", jump), ("stretch", stretch), ("gap", gap)):
        report = verify_plan(_tampered(out, transform, tmp_path, name))
        assert not report.passed, name
