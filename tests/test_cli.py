"""The command line: summaries, the demo, one-line errors with exit code 2."""

from __future__ import annotations

import subprocess
import sys

import pytest

from cli_scenarios import swap_scenario
from coordspace.cli import main
from coordspace.io import demo_scenario_path


def test_check_prints_summary(capsys):
    assert main(["check", str(demo_scenario_path())]) == 0
    out = capsys.readouterr().out
    for text in ("robot 1 (left)", "robot 2 (right)", "length 0.5725 m", "reach margin",
                 "singularity margin: min |sin θ2|", "joint 1 range", "corners at s = none"):
        assert text in out


def test_demo_writes_outputs(tmp_path, capsys):
    out_dir = tmp_path / "demo"
    assert main(["demo", "-o", str(out_dir)]) == 0
    out = capsys.readouterr().out
    assert "along s2 = s1 (straight)" in out and "collides" in out
    assert "along s2 = s1² (the paper's): minimum distance" in out and "certified clear" in out
    # the folder's scenario is the demo's, with the coordination it planned (the planner's)
    shipped = demo_scenario_path().read_text().splitlines()
    written = (out_dir / "scenario.yaml").read_text().splitlines()
    changed = [(a, b) for a, b in zip(shipped, written, strict=True) if a != b]
    assert len(changed) == 1 and changed[0][1].startswith("  curve: auto ")
    png = (out_dir / "workspace.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
    for name in ("cspace.png", "dr_space.png", "boundary.png", "map.npz"):
        assert (out_dir / name).exists()
    assert not [p for p in out_dir.iterdir() if p.name.startswith(".")]  # no temporary left
    # the demo plans what the library plans for the demo scenario without its curve
    import dataclasses
    import json

    import coordspace as cs

    scenario = cs.load_scenario(demo_scenario_path())
    auto = dataclasses.replace(scenario, coordination=dataclasses.replace(
        scenario.coordination, curve=None))
    summary = json.loads((out_dir / "summary.json").read_text())
    assert summary["duration_s"] == cs.plan_scenario(auto).duration
    # and planning the folder's own scenario.yaml gives that motion again
    again = cs.load_scenario(out_dir / "scenario.yaml")
    assert again.coordination.curve is None
    assert cs.plan_scenario(again).duration == summary["duration_s"]


@pytest.mark.parametrize(
    ("content", "fragment"),
    [
        ("robots: 3\n", "robots: must be a list, got 3"),
        ("gravity: [1\n", "invalid YAML at line"),
        ("nme: x\n", "nme: unknown key; did you mean 'name'?"),
    ],
)
def test_user_errors_print_one_line_and_exit_2(tmp_path, capsys, content, fragment):
    f = tmp_path / "bad.yaml"
    f.write_text(content)
    assert main(["check", str(f)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("coordspace: error: ")
    assert fragment in err


def test_missing_file_exit_2(capsys):
    assert main(["check", "does-not-exist.yaml"]) == 2
    assert "no such scenario file" in capsys.readouterr().err


def test_console_script_runs_as_module(tmp_path):
    res = subprocess.run([sys.executable, "-m", "coordspace.cli", "check", "missing.yaml"],
                         capture_output=True, text=True, cwd=tmp_path)
    assert res.returncode == 2
    assert "Traceback" not in res.stderr
    assert res.stderr.strip().startswith("coordspace: error:")


def test_map_writes_figures_and_prints_the_analysis(tmp_path, capsys):
    out_dir = tmp_path / "map"
    assert main(["map", str(demo_scenario_path()), "-o", str(out_dir), "--resolution", "120"]) == 0
    out = capsys.readouterr().out
    for text in ("grid 120 × 120", "collision region d ≤ d0:", "minimum distance -5",
                 "1 component(s)", "monotone collision-free curve from (0, 0) to (1, 1): exists",
                 "GL1"):
        assert text in out
    for name in ("cspace.png", "dr_space.png", "boundary.png"):
        assert (out_dir / name).read_bytes().startswith(b"\x89PNG")
    import numpy as np

    data = np.load(out_dir / "map.npz")
    assert data["distance"].shape == (120, 120)
    assert data["cell_status"].shape == (119, 119)
    assert float(data["distance"].min()) < -0.01


def test_map_bad_resolution_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        main(["map", str(demo_scenario_path()), "--resolution", "1"])
    assert info.value.code == 2
    assert "must be an integer ≥ 2" in capsys.readouterr().err


def test_plan_writes_exports_and_figures(tmp_path, capsys):
    out_dir = tmp_path / "plan"
    assert main(["plan", str(demo_scenario_path()), "-o", str(out_dir), "--gridpoints", "300",
                 "--rate", "250"]) == 0
    out = capsys.readouterr().out
    assert "plan along s2 = s1**2: duration" in out and "audit passed" in out
    import json

    summary = json.loads((out_dir / "summary.json").read_text())
    for key in ("duration_s", "method", "curve", "min_clearance_m", "max_torque_ratio",
                "max_path_speed_ratio", "saturated_fraction"):
        assert key in summary
    assert summary["min_clearance_m"] > 0.07 and summary["max_torque_ratio"] <= 1 + 1e-9
    header = (out_dir / "trajectory.csv").read_text().splitlines()[0]
    assert header.startswith("t,s1,s2,r1_q1")
    for name in ("trajectory.json", "torques.png", "joint_velocities.png", "path_speeds.png",
                 "phase_plane.png"):
        assert (out_dir / name).stat().st_size > 1000


def test_plan_along_a_colliding_curve_is_a_user_error(tmp_path, capsys):
    text = demo_scenario_path().read_text().replace('curve: "s1**2"', 'curve: "s1"')
    f = tmp_path / "diag.yaml"
    f.write_text(text)
    assert main(["plan", str(f), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "the coordination curve s2 = s1 collides: distance -50" in err


def test_plan_bad_curve_expression(tmp_path, capsys):
    text = demo_scenario_path().read_text().replace('curve: "s1**2"', 'curve: "s1**2 + x"')
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    assert main(["plan", str(f)]) == 2
    err = capsys.readouterr().err
    assert "coordination.curve" in err and "unknown name 'x'" in err


def test_verify_and_animate_a_plan_folder(tmp_path, capsys):
    out_dir = tmp_path / "plan"
    assert main(["plan", str(demo_scenario_path()), "-o", str(out_dir), "--gridpoints", "300"]) == 0
    assert main(["verify", str(out_dir)]) == 0
    assert ": passed" in capsys.readouterr().out
    csv = out_dir / "trajectory.csv"
    lines = csv.read_text().splitlines()
    header = lines[0].split(",")
    k = header.index("r1_tau1")
    rows = [line.split(",") for line in lines[1:]]
    for row in rows:
        row[k] = repr(float(row[k]) * 1.05)  # tampered: torques of one joint 5% up
    csv.write_text("\n".join([lines[0]] + [",".join(r) for r in rows]) + "\n")
    assert main(["verify", str(out_dir)]) == 1  # the file is no longer the run's
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "verification failed" in err and "trajectory.csv is not the file of run" in err
    from coordspace.verify import verify_plan

    report = verify_plan(out_dir, require_manifest=False)  # and its physics fails too
    assert not report.passed and any("torque" in r for r in report.reasons)
    assert main(["animate", str(out_dir), "-o", str(tmp_path / "a.gif")]) == 0
    assert (tmp_path / "a.gif").read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    assert main(["verify", str(tmp_path / "nothing-here")]) == 2


def test_dollar_signs_in_names_are_plain_text(tmp_path):
    import dataclasses

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from coordspace.io import load_scenario
    from coordspace.viz import plot_workspace

    sc = dataclasses.replace(load_scenario(demo_scenario_path()), name="cell $A$1 $unclosed")
    fig, ax = plt.subplots()
    plot_workspace(sc, ax=ax)
    fig.savefig(tmp_path / "w.png")  # mathtext would raise on the unclosed '$'
    assert ax.get_title() == r"cell \$A\$1 \$unclosed"
    plt.close(fig)


def test_plan_of_a_deadlocked_scenario_is_one_line_exit_2(tmp_path, capsys):
    f = swap_scenario(tmp_path)
    assert main(["plan", str(f), "-o", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "no monotone collision-free coordination curve" in err
    assert "one robot must leave its path" in err


def test_a_plan_that_fails_its_audit_is_not_written(tmp_path, capsys, monkeypatch):
    """The audit is the last gate before export: a failing motion gives one line, exit 2,
    and no plan folder."""
    import dataclasses

    from coordspace.timing.trajectory import Trajectory

    real = Trajectory.audit

    def failing(self, *args, **kwargs):
        return dataclasses.replace(real(self, *args, **kwargs), max_ratio=1.5,
                                   constraint="torque of joint 1 of robot 1 (left)")

    monkeypatch.setattr(Trajectory, "audit", failing)
    out = tmp_path / "plan"
    assert main(["plan", str(demo_scenario_path()), "-o", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "fails its audit, so no plan is written" in err
    assert "torque of joint 1 of robot 1 (left) exceeds its limit: ratio 1.5" in err
    assert not out.exists()
