"""Hostile use of the command line: exit codes, one line, no traceback, no partial folder.

Each reproduction of issue 10 (runaway work, folders that lie, signals, broken pipes) is
run as a user would, and the test asserts the exit code, that stderr is one line without a
traceback, and what is (not) left on disk.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import yaml

from cli_scenarios import swap_scenario
from coordspace.cli import main
from coordspace.io import demo_scenario_path
from coordspace.io.plan_folder import MANIFEST_NAME

DEMO = str(demo_scenario_path())


def _scenario(tmp_path: Path, file: str = "s.yaml", **changes) -> Path:
    data = yaml.safe_load(demo_scenario_path().read_text())
    for key, value in changes.items():
        if key.startswith("robots."):
            _, field = key.split(".", 1)
            for robot in data["robots"]:
                robot[field] = value
        elif key == "curve":
            if value is None:
                data["coordination"].pop("curve", None)
            else:
                data["coordination"]["curve"] = value
        else:
            data[key] = value
    path = tmp_path / file
    path.write_text(yaml.safe_dump(data, allow_unicode=True), encoding="utf-8")
    return path


def _one_line(err: str) -> str:
    assert err.count("\n") == 1, err
    assert "Traceback" not in err
    return err


def _no_temporaries(folder: Path) -> None:
    assert not [p.name for p in folder.iterdir() if p.name.startswith(".")]


def _cli(*args: str, **kwargs) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "coordspace.cli", *args], capture_output=True,
                          text=True, timeout=600, **kwargs)


# --- exit codes -------------------------------------------------------------------------

def test_an_internal_error_is_one_line_exit_3_and_the_traceback_only_with_debug(
        tmp_path, capsys, monkeypatch):
    import coordspace.io.summary as summary

    def broken(scenario):
        raise RuntimeError("boom")

    monkeypatch.setattr(summary, "scenario_summary", broken)
    assert main(["check", DEMO]) == 3
    err = _one_line(capsys.readouterr().err)
    assert "internal error: RuntimeError: boom" in err and "--debug" in err
    assert main(["--debug", "check", DEMO]) == 3
    err = capsys.readouterr().err
    assert "Traceback" in err and "RuntimeError: boom" in err
    assert main(["check", DEMO, "--debug"]) == 3  # also after the command
    assert "Traceback" in capsys.readouterr().err


def test_ctrl_c_exits_130_with_one_line(capsys, monkeypatch):
    import coordspace.io as io

    def interrupted(path):
        raise KeyboardInterrupt

    monkeypatch.setattr(io, "load_scenario", interrupted)
    assert main(["check", DEMO]) == 130
    assert "interrupted" in _one_line(capsys.readouterr().err)


def test_usage_errors_are_one_line_exit_2(capsys):
    with pytest.raises(SystemExit) as info:
        main(["plan", DEMO, "--rate", "fast"])
    assert info.value.code == 2
    assert "--rate: must be a number > 0 [Hz]" in _one_line(capsys.readouterr().err)


# --- limits before work -----------------------------------------------------------------

def test_a_huge_map_is_refused_before_any_work(tmp_path, capsys):
    start = time.perf_counter()
    out = tmp_path / "map"
    assert main(["map", DEMO, "--resolution", "100000", "-o", str(out)]) == 2
    err = _one_line(capsys.readouterr().err)
    assert "resolution 100000" in err and "--force" in err and "GB" in err
    assert time.perf_counter() - start < 30  # refused from an estimate, not after the work
    assert not out.exists()
    _no_temporaries(tmp_path)


def test_an_export_rate_beyond_the_budget_is_refused_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "plan"
    assert main(["plan", DEMO, "-o", str(out), "--rate", "1e9", "--gridpoints", "200"]) == 2
    err = _one_line(capsys.readouterr().err)
    assert "1e+09 Hz" in err and "lower --rate" in err and "--force" in err
    assert not out.exists()
    _no_temporaries(tmp_path)


def test_a_plan_longer_than_the_duration_budget_is_refused(tmp_path, capsys):
    path = _scenario(tmp_path, **{"robots.torque_limits": [1e-6, 1e-6]})
    out = tmp_path / "plan"
    assert main(["plan", str(path), "-o", str(out)]) == 2
    err = _one_line(capsys.readouterr().err)
    assert "lasts 2336" in err and "longer than the limit of 600 s" in err
    assert "torque_limits" in err and "--force" in err
    assert not out.exists()
    # the limit is configurable
    assert main(["plan", str(path), "-o", str(out), "--max-duration", "3000", "--rate",
                 "1"]) == 0
    assert json.loads((out / "summary.json").read_text())["duration_s"] > 2000


def test_a_huge_animation_is_refused_before_rendering(tmp_path, capsys):
    out = tmp_path / "plan"
    assert main(["plan", DEMO, "-o", str(out), "--gridpoints", "200"]) == 0
    capsys.readouterr()
    start = time.perf_counter()
    assert main(["animate", str(out), "--dpi", "5000"]) == 2
    err = _one_line(capsys.readouterr().err)
    assert "--dpi" in err and "--force" in err
    assert time.perf_counter() - start < 60
    assert not (out / "animation.gif").exists()


@pytest.mark.parametrize("value", [["x"] * 100_000, "x" * 5_000_000, {"k": ["y" * 1000] * 50}])
def test_an_enormous_value_is_not_echoed(tmp_path, capsys, value):
    path = _scenario(tmp_path, name=value)
    assert main(["check", str(path)]) == 2
    err = _one_line(capsys.readouterr().err)
    assert len(err) < 400 and "name" in err


# --- one folder, one run ----------------------------------------------------------------

def test_a_failed_plan_leaves_the_earlier_run_whole(tmp_path, capsys):
    out = tmp_path / "plan"
    assert main(["plan", DEMO, "-o", str(out), "--gridpoints", "200"]) == 0
    before = {p.name: p.read_bytes() for p in out.iterdir()}
    colliding = _scenario(tmp_path, curve="s1")
    assert main(["plan", str(colliding), "-o", str(out)]) == 2
    assert {p.name: p.read_bytes() for p in out.iterdir()} == before
    _no_temporaries(tmp_path)
    assert main(["verify", str(out)]) == 0


def test_a_curve_plan_removes_the_stale_comparison_of_an_auto_plan(tmp_path, capsys):
    out = tmp_path / "plan"
    auto = _scenario(tmp_path, file="auto.yaml", curve=None)
    assert main(["plan", str(auto), "-o", str(out), "--gridpoints", "200"]) == 0
    assert (out / "comparison.csv").exists()
    (out / "notes.txt").write_text("mine")  # a file of the user's
    assert main(["plan", DEMO, "-o", str(out), "--gridpoints", "200"]) == 0
    assert not (out / "comparison.csv").exists()
    assert (out / "notes.txt").read_text() == "mine"
    manifest = json.loads((out / MANIFEST_NAME).read_text())
    assert "comparison.csv" not in manifest["files"] and "notes.txt" not in manifest["files"]
    assert main(["verify", str(out)]) == 0


def test_verify_refuses_files_of_two_runs(tmp_path, capsys):
    a, b = tmp_path / "a", tmp_path / "b"
    assert main(["plan", DEMO, "-o", str(a), "--gridpoints", "200"]) == 0
    other = _scenario(tmp_path, safety_margin=0.01)
    assert main(["plan", str(other), "-o", str(b), "--gridpoints", "200"]) == 0
    (a / "scenario.yaml").write_bytes((b / "scenario.yaml").read_bytes())
    capsys.readouterr()
    assert main(["verify", str(a)]) == 1
    err = _one_line(capsys.readouterr().err)
    assert "scenario.yaml is not the file of run" in err
    (b / MANIFEST_NAME).unlink()  # an interrupted write
    assert main(["verify", str(b)]) == 1
    assert "has no manifest.json" in _one_line(capsys.readouterr().err)
    assert main(["verify", str(b), "--unsealed"]) == 0  # a folder made by hand


@pytest.mark.parametrize(("signum", "code", "word"), [(signal.SIGTERM, 143, "terminated"),
                                                    (signal.SIGINT, 130, "interrupted")])
def test_a_signal_while_writing_removes_the_staging_folder(tmp_path, capsys, monkeypatch,
                                                           signum, code, word):
    import coordspace.workflow.folders as workflow

    real = workflow.write_plan_files

    def killed_midway(outcome, folder, **kwargs):
        (Path(folder) / "scenario.yaml").write_text("half")
        os.kill(os.getpid(), signum)
        time.sleep(5)  # the handler raises here
        return real(outcome, folder, **kwargs)

    monkeypatch.setattr(workflow, "write_plan_files", killed_midway)
    out = tmp_path / "plan"
    assert main(["plan", DEMO, "-o", str(out), "--gridpoints", "200"]) == code
    assert word in _one_line(capsys.readouterr().err)
    assert not out.exists()
    _no_temporaries(tmp_path)


def test_a_closed_pipe_is_quiet_and_the_plan_is_still_written(tmp_path):
    out = tmp_path / "plan"
    proc = subprocess.Popen([sys.executable, "-m", "coordspace.cli", "plan", DEMO, "-o",
                             str(out), "--gridpoints", "200"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    first = proc.stdout.readline()  # `| head -1`
    proc.stdout.close()
    err = proc.stderr.read().decode()
    proc.wait(timeout=300)
    assert first.startswith(b"plan along")
    assert proc.returncode == 0 and err == ""
    assert (out / MANIFEST_NAME).exists() and (out / "trajectory.csv").exists()


def test_an_output_path_that_is_a_file_is_a_user_error(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["plan", DEMO, "-o", str(target), "--gridpoints", "200"]) == 2
    assert "exists and is not a folder" in _one_line(capsys.readouterr().err)
    assert target.read_text() == "x"


# --- report ------------------------------------------------------------------------------

def test_report_exits_1_when_its_checks_fail(tmp_path, capsys):
    path = swap_scenario(tmp_path)
    out = tmp_path / "report"
    assert main(["report", str(path), "-o", str(out)]) == 1
    captured = capsys.readouterr()
    assert "checks passed 0 of 1" in captured.out
    assert "no monotone collision-free coordination curve" in _one_line(captured.err)
    assert (out / "report.html").exists()


def test_report_plans_the_scenarios_curve_like_plan(tmp_path, capsys):
    out = tmp_path / "report"
    assert main(["report", DEMO, "-o", str(out)]) == 0
    text = (out / "report.html").read_text(encoding="utf-8")
    assert "s2 = s1**2" in text
    assert "checks passed 3 of 3" in capsys.readouterr().out


@pytest.mark.skipif(os.name != "posix", reason="POSIX signals")
def test_console_script_exit_code_of_a_failed_verification(tmp_path):
    result = _cli("verify", str(tmp_path))
    assert result.returncode == 1 and "has no manifest.json" in _one_line(result.stderr)


BAD_INPUTS = {
    "missing file": None,
    "invalid YAML": "robots: [1\n",
    "alias bomb": "a: &a [x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a]\n"
                  "c: &c [*b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c]\n"
                  "e: &e [*d, *d, *d, *d, *d, *d, *d, *d]\nf: [*e, *e, *e, *e, *e, *e, *e]\n",
    "wrong type": "robots: 3\n",
    "not a mapping": "- 1\n- 2\n",
}


@pytest.mark.parametrize("command", ["check", "map", "plan", "report"])
@pytest.mark.parametrize("kind", sorted(BAD_INPUTS))
def test_every_command_gives_one_line_exit_2_and_no_folder_on_bad_input(
        tmp_path, capsys, command, kind):
    path = tmp_path / "bad.yaml"
    if BAD_INPUTS[kind] is not None:
        path.write_text(BAD_INPUTS[kind])
    out = tmp_path / "out"
    args = [command, str(path)] + ([] if command == "check" else ["-o", str(out)])
    assert main(args) == 2
    err = _one_line(capsys.readouterr().err)
    assert err.startswith("coordspace: error: ") and len(err) < 600
    assert not out.exists()
    _no_temporaries(tmp_path)


@pytest.mark.parametrize("command", ["verify", "animate"])
@pytest.mark.parametrize("kind", ["missing", "empty", "garbage csv"])
def test_plan_folder_commands_on_bad_folders(tmp_path, capsys, command, kind):
    folder = tmp_path / "plan"
    if kind != "missing":
        folder.mkdir()
        (folder / "scenario.yaml").write_text(demo_scenario_path().read_text())
    if kind == "garbage csv":
        (folder / "trajectory.csv").write_text("t,s1\n1,2,3\n")
    code = main([command, str(folder)])
    err = _one_line(capsys.readouterr().err)
    if command == "verify" and kind != "missing":
        assert code == 1 and "has no manifest.json" in err  # not one run: not verified
    else:
        assert code == 2 and err.startswith("coordspace: error: ")
    assert not (folder / "animation.gif").exists()


def test_planning_into_the_empty_current_folder_keeps_it(tmp_path, capsys, monkeypatch):
    here = tmp_path / "here"
    here.mkdir()
    monkeypatch.chdir(here)
    assert main(["plan", DEMO, "-o", ".", "--gridpoints", "200"]) == 0
    assert here.is_dir() and (here / MANIFEST_NAME).exists() and Path.cwd() == here
    _no_temporaries(tmp_path)
