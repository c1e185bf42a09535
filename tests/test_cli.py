"""The command line: summaries, the demo, one-line errors with exit code 2."""

from __future__ import annotations

import subprocess
import sys

import pytest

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
    assert (out_dir / "scenario.yaml").read_text() == demo_scenario_path().read_text()
    png = (out_dir / "workspace.png").read_bytes()
    assert png.startswith(b"\x89PNG") and len(png) > 10_000
    for name in ("cspace.png", "dr_space.png", "boundary.png", "map.npz"):
        assert (out_dir / name).exists()
    assert not [p for p in out_dir.iterdir() if p.name.startswith(".")]  # no temporary left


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
    for text in ("120 × 120 grid", "collision region:", "minimum distance: -5", "components: 1",
                 "monotone collision-free curve from (0, 0) to (1, 1): exists", "GL1"):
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
