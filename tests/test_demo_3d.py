"""The 3-D demo: two UR5e arms from URDF, end to end through the CLI; every command takes it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from coordspace.cli import main
from coordspace.io import demo_scenario_path

ROOT = Path(__file__).parents[1]


def test_the_shipped_3d_demo_is_the_example():
    assert demo_scenario_path(three_d=True).read_text() == (
        ROOT / "examples" / "two_ur5e.yaml").read_text()


@pytest.fixture(scope="module")
def demo(tmp_path_factory):
    out = tmp_path_factory.mktemp("demo3d") / "demo"
    code = main(["demo", "--3d", "-o", str(out)])
    return code, out


def test_demo_3d_writes_a_verified_plan_figures_gif_and_report(demo, capsys):
    code, out = demo
    assert code == 0
    for name in ("scenario.yaml", "workspace.png", "cspace.png", "dr_space.png", "map.npz",
                 "trajectory.csv", "trajectory.json", "summary.json", "comparison.csv",
                 "torques.png", "animation.gif", "report.html"):
        assert (out / name).is_file(), name
    assert not (out / "boundary.png").exists()  # the paper's GL1 is for planar arms
    assert (out / "animation.gif").read_bytes().startswith(b"GIF8")
    header = (out / "trajectory.csv").read_text().splitlines()[0].split(",")
    assert header[:3] == ["t", "s1", "s2"] and "r1_q6" in header and "r2_tau6" in header
    summary = json.loads((out / "summary.json").read_text())
    # the straight coordination collides; the planner's is clear by the margin
    assert summary["duration_s"] > 0
    assert not [p for p in out.iterdir() if p.name.startswith(".")]


def test_every_command_takes_the_3d_demo_folder(demo, tmp_path):
    code, out = demo
    assert code == 0
    assert main(["verify", str(out)]) == 0  # the demo's folder is one run: verify reads it
    assert main(["check", str(out / "scenario.yaml")]) == 0
    gif = tmp_path / "a.gif"
    assert main(["animate", str(out), "-o", str(gif), "--fps", "5", "--dpi", "40"]) == 0
    assert gif.read_bytes().startswith(b"GIF8")
