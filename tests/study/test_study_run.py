"""Running a study: the demo's rows against separate ``coordspace plan`` runs, resuming after
an interrupt, local processes and a Dask LocalCluster giving identical rows, refusals.

The study is the planar demo with robot 2's path and base x varied (3 × 3): its crossing path
(the straight coordination collides; the planner coordinates), a path clear of robot 1, and
robot 1's path reversed (head-on: a proven deadlock); base x = 1.05 puts the crossing path
out of reach (an invalid variant). The fast variants come first, so that the interrupt test
is cheap.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from concurrent.futures import Executor, Future
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
import yaml

from coordspace.cli import main
from coordspace.exceptions import FolderError
from coordspace.io import demo_scenario_path
from coordspace.study.engines import SerialExecutor
from coordspace.study.run import StudyIncompleteError, run_study
from coordspace.study.runner import RESULT_COLUMNS
from coordspace.study.spec import load_study

ENGINE_RUNS = Path(__file__).with_name("engine_runs.py")
HEAD_ON = [[0.529, -0.186], [0.681, 0.246]]
CLEAR = [[0.85, -0.25], [0.62, -0.45]]
CROSSING = [[0.85, 0.15], [0.30, -0.03]]
STUDY = {
    "scenario": "two_scara.yaml",
    "set": {"coordination": "auto"},
    "vary": {"robots[1].path.waypoints": [HEAD_ON, CLEAR, CROSSING],
             "robots[1].base[0]": [0.9, 0.95, 1.05]},
}
INTERRUPT_AFTER = 4


def _write_study(folder, study=STUDY):
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy(demo_scenario_path(), folder / "two_scara.yaml")
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(study, sort_keys=False))
    return path


def _comparable(row: dict) -> dict:
    """A row without its timing, NaN as None (NaN != NaN)."""
    return {k: (None if isinstance(v, float) and math.isnan(v) else v)
            for k, v in row.items() if k != "planning_time_s"}


class _Counting(Executor):
    """Serial, and records which variants it was given."""

    def __init__(self):
        self.inner, self.indices = SerialExecutor(), []

    def submit(self, fn, /, *args, **kwargs) -> Future:
        self.indices.append(args[0].index)
        return self.inner.submit(fn, *args, **kwargs)


class _Interrupt:
    def __init__(self, after: int):
        self.after, self.calls = after, 0

    def __call__(self, done, total, row):
        if row is not None and done >= self.after:
            raise KeyboardInterrupt


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The study run serially, interrupted after 4 rows, then resumed in the same folder."""
    base = tmp_path_factory.mktemp("study")
    path = _write_study(base)
    out = base / "out"
    with pytest.raises(KeyboardInterrupt):
        run_study(path, directory=out, progress=_Interrupt(INTERRUPT_AFTER))
    stored = sorted(p.name for p in (out / "variants").iterdir())
    tables_after_interrupt = (out / "results.csv").exists()
    counting = _Counting()
    result = run_study(path, counting, directory=out)
    return {"path": path, "out": out, "result": result, "stored": stored,
            "tables_after_interrupt": tables_after_interrupt, "resumed": counting.indices}


def test_an_interrupted_study_resumes_computing_only_what_is_missing(reference):
    assert reference["stored"] == [f"{i:06d}.json" for i in range(INTERRUPT_AFTER)]
    assert not reference["tables_after_interrupt"]  # tables only once every row is there
    assert reference["resumed"] == list(range(INTERRUPT_AFTER, 9))
    result = reference["result"]
    assert result.complete and result.computed == 9 - INTERRUPT_AFTER
    assert [r["variant"] for r in result.rows] == list(range(9))


def test_statuses_of_the_demo_study(reference):
    rows = reference["result"].rows
    by = {(json.dumps(r["robots[1].path.waypoints"]), r["robots[1].base[0]"]): r for r in rows}
    for x in (0.9, 0.95, 1.05):
        assert by[(json.dumps(HEAD_ON), x)]["status"] == "deadlock"
        assert "no monotone collision-free coordination" in by[(json.dumps(HEAD_ON), x)]["reason"]
        clear = by[(json.dumps(CLEAR), x)]
        assert clear["status"] == "planned" and clear["order"] == "none"  # nothing to pass
        assert clear["gap"] == pytest.approx(0.0, abs=1e-6) and clear["min_clearance_m"] > 0.1
    invalid = by[(json.dumps(CROSSING), 1.05)]
    assert invalid["status"] == "invalid" and "out of reach" in invalid["reason"]
    assert math.isnan(invalid["makespan_s"])
    for x in (0.9, 0.95):  # the crossing paths collide when timed alone: robot 1 passes first
        crossing = by[(json.dumps(CROSSING), x)]
        assert crossing["status"] == "planned" and crossing["order"] == "1"
        assert crossing["makespan_s"] >= crossing["lower_bound_s"] * (1 - 1e-12)
        assert crossing["gap"] == pytest.approx(
            crossing["makespan_s"] / crossing["lower_bound_s"] - 1, rel=1e-12)
    assert reference["result"].counts() == {"planned": 5, "deadlock": 3, "invalid": 1,
                                            "error": 0}


def test_the_makespans_equal_separate_coordspace_plan_runs(reference, tmp_path):
    study = load_study(reference["path"])
    for variant, row in zip(study.variants(), reference["result"].rows, strict=True):
        scenario = tmp_path / f"v{variant.index}.yaml"
        scenario.write_text(yaml.safe_dump(variant.scenario))
        out = tmp_path / f"plan{variant.index}"
        code = main(["plan", str(scenario), "-o", str(out)])
        if row["status"] != "planned":
            assert code == 2
            continue
        assert code == 0
        summary = json.loads((out / "summary.json").read_text())
        assert summary["duration_s"] == row["makespan_s"]  # the same planning, bit for bit


def test_the_tables_hold_the_rows(reference):
    result, out = reference["result"], reference["out"]
    frame = pd.read_csv(out / "results.csv")
    assert tuple(frame.columns) == result.columns
    assert tuple(result.columns[-len(RESULT_COLUMNS):]) == RESULT_COLUMNS
    np.testing.assert_array_equal(frame["makespan_s"].to_numpy(),
                                  [r["makespan_s"] for r in result.rows])  # exact: repr
    parquet = pq.read_table(out / "results.parquet").to_pandas()
    pd.testing.assert_frame_equal(parquet, result.to_pandas())
    assert list(parquet["status"]) == [r["status"] for r in result.rows]
    assert json.loads(parquet["robots[1].path.waypoints"][3]) == CLEAR
    assert (out / "heatmap.png").stat().st_size > 10_000
    assert "| variant |" in (out / "best.md").read_text()


def _in_child(*args: str, cwd=None, env=None) -> object:
    """What ``engine_runs.py`` prints (engines run in a child process: see its docstring)."""
    done = subprocess.run([sys.executable, str(ENGINE_RUNS), *args], capture_output=True,
                          text=True, timeout=600, cwd=cwd,
                          env=None if env is None else {**os.environ, **env})
    assert done.returncode == 0, done.stderr[-3000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_a_dask_local_cluster_gives_identical_rows(reference):
    pytest.importorskip("distributed")
    rows = _in_child("rows", str(reference["path"]), "dask")
    assert [_comparable(r) for r in rows] == [_comparable(r) for r in reference["result"].rows]


def test_local_processes_give_identical_rows(reference, tmp_path):
    fast = dict(STUDY, vary={"robots[1].path.waypoints": [HEAD_ON],
                             "robots[1].base[0]": [0.9, 0.95, 1.05]})
    path = _write_study(tmp_path, fast)
    # a cold numba cache, as after an install: the workers compile (a worker that changed
    # NUMBA_NUM_THREADS once numba was imported failed there, and only there)
    rows = _in_child("rows", str(path), "processes",
                     env={"NUMBA_CACHE_DIR": str(tmp_path / "numba-cache")})
    assert [_comparable(r) for r in rows] == [_comparable(r)
                                              for r in reference["result"].rows[:3]]


def test_a_changed_study_is_refused_in_the_same_folder(reference, tmp_path, capsys):
    changed = dict(STUDY, vary={**STUDY["vary"], "robots[1].base[0]": [0.9, 0.95, 1.0]})
    path = _write_study(tmp_path, changed)
    before = sorted((reference["out"] / "variants").iterdir())
    with pytest.raises(FolderError, match="another study"):
        run_study(path, directory=reference["out"])
    assert sorted((reference["out"] / "variants").iterdir()) == before
    assert main(["study", str(path), "-o", str(reference["out"])]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "holds the results of another study" in err


def test_a_changed_scenario_file_is_refused_too(reference, tmp_path):
    path = _write_study(tmp_path)
    text = (tmp_path / "two_scara.yaml").read_text().replace("path_speed_limit: 3.0",
                                                             "path_speed_limit: 2.5")
    (tmp_path / "two_scara.yaml").write_text(text)
    with pytest.raises(FolderError, match="another study"):
        run_study(path, directory=reference["out"])


def test_a_folder_that_is_not_a_study_folder_is_refused(reference, tmp_path):
    (tmp_path / "other.txt").write_text("mine")
    with pytest.raises(FolderError, match="not a study folder"):
        run_study(reference["path"], directory=tmp_path)


class _Flaky(Executor):
    """Gives the reference rows back, except for the variants whose worker 'dies'."""

    def __init__(self, rows, dead):
        self.rows, self.dead = rows, dead

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future, index = Future(), args[0].index
        if index in self.dead:
            future.set_exception(RuntimeError("worker lost"))
        else:
            future.set_result(dict(self.rows[index]))
        return future


def test_variants_an_engine_could_not_run_are_retried_on_the_next_run(reference, tmp_path):
    rows = reference["result"].rows
    out = tmp_path / "out"
    with pytest.raises(StudyIncompleteError, match="2 of 9 variants could not be run") as exc:
        run_study(reference["path"], _Flaky(rows, {2, 5}), directory=out)
    assert [f for f, _ in exc.value.failures] == [2, 5]
    assert len(list((out / "variants").iterdir())) == 7
    counting = _Flaky(rows, set())
    result = run_study(reference["path"], counting, directory=out)
    assert result.computed == 2 and result.complete
    assert [_comparable(r) for r in result.rows] == [_comparable(r) for r in rows]


def test_a_tampered_row_on_disk_is_not_mixed_in(reference, tmp_path):
    out = tmp_path / "out"
    shutil.copytree(reference["out"], out)
    row = json.loads((out / "variants" / "000003.json").read_text())
    row["robots[1].base[0]"] = 0.5
    (out / "variants" / "000003.json").write_text(json.dumps(row))
    with pytest.raises(FolderError, match="other values than its variant"):
        run_study(reference["path"], directory=out)


def test_the_cli_resumes_a_finished_study_without_computing(reference, tmp_path, capsys):
    out = tmp_path / "out"
    shutil.copytree(reference["out"], out)
    assert main(["study", str(reference["path"]), "-o", str(out)]) == 0
    printed = capsys.readouterr().out
    assert "9 variants (0 computed, 9 resumed" in printed
    assert "| variant |" in printed


def test_without_dask_the_message_says_how_to_install_it(reference, monkeypatch, capsys):
    import sys

    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed fails
    assert main(["study", str(reference["path"]), "-o", "unused", "--dask"]) == 2
    err = capsys.readouterr().err
    assert "pip install 'coordspace[dask]'" in err and err.count("\n") == 1


def test_an_unreachable_scheduler_is_one_line(reference, tmp_path):
    pytest.importorskip("distributed")
    found = _in_child("unreachable", str(reference["path"]), cwd=tmp_path)
    assert found["code"] == 2 and found["stderr"].count("\n") == 1
    assert "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in found["stderr"]


def test_the_example_study_loads_and_its_variants_plan():
    from coordspace.study.runner import VariantTask, run_variant

    example = Path(__file__).resolve().parents[2] / "examples" / "layout_study.yaml"
    study = load_study(example)
    assert len(study) == 49 and [p.name for p in study.parameters] == [
        "robots[1].base[0]", "robots[1].base[1]"]
    assert study.parameters[0].values == (0.75, 0.8, 0.85, 0.9, 0.95, 1.0, 1.05)
    for index, status in ((1, "planned"), (44, "invalid")):  # (0.75, -0.6); (1.05, -0.55)
        v = study.variant(index)
        row = run_variant(VariantTask(index, v.values, v.scenario, study.scenario_source))
        assert row["status"] == status, row["reason"]


def test_an_interrupt_stops_the_local_workers_without_waiting_for_their_variants():
    found = _in_child("interrupt")
    assert found["alive"] and not any(found["alive"])  # the pool starts workers as needed
    assert found["broken"]  # the running variant was stopped, not waited for
