"""Study benchmark: a 100-variant layout study, serial against 2 local workers against a
2-worker Dask LocalCluster, in the same run.

The study is ``examples/layout_study.yaml`` on a 10 × 10 grid of the right robot's base
(x 0.75–1.05 m, y −0.65–−0.35 m): 100 plans of the planar demo, the planner choosing each
coordination (a few layouts are invalid: out of reach). Each engine runs the whole study from
an empty folder (rows stored as they finish, tables and figures at the end: what ``coordspace
study`` does), the same warm numba cache for all.

Printed per engine:

* wall [s] from the engine's start to the last row (the engine's start-up, the process
  pool's or LocalCluster's, is timed on its own, and so is writing the tables and figures at
  the end), throughput [variants/s], speed-up against serial (target ≥ 1.8× for 2 workers
  on two cores);
* overhead per variant [ms] = (wall × workers − Σ planning_time_s) / variants: the worker
  time not spent planning (sending the task and its row back, storing the row, idle workers
  at the end); Dask's target ≤ 20 ms;
* a no-op round trip per task on the same executor (200 tasks), the engine's own cost.

The rows of every engine must be identical (the planning times aside).

Run: python benchmarks/bench_study.py [--grid 10]
"""

from __future__ import annotations

import argparse
import math
import shutil
import tempfile
import time
from pathlib import Path

import yaml

from coordspace.study import open_executor, run_study

EXAMPLE = Path(__file__).resolve().parents[1] / "examples"
TARGET_SPEEDUP = 1.8
TARGET_DASK_OVERHEAD = 0.020  # [s] per variant


def _noop(x):
    return x


def _study(folder: Path, grid: int) -> Path:
    data = yaml.safe_load((EXAMPLE / "layout_study.yaml").read_text())
    data["vary"] = {"robots[1].base[0]": {"range": [0.75, 1.05, grid]},
                    "robots[1].base[1]": {"range": [-0.65, -0.35, grid]}}
    shutil.copy(EXAMPLE / "two_scara.yaml", folder / "two_scara.yaml")
    path = folder / "study.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _key(row: dict) -> tuple:
    return tuple((k, None if isinstance(v, float) and math.isnan(v) else v)
                 for k, v in sorted(row.items()) if k != "planning_time_s")


def _run(name: str, study: Path, folder: Path, n_workers: int, **engine) -> dict:
    started = time.perf_counter()
    with open_executor(**engine) as executor:
        executor.submit(_noop, 0).result()  # the engine is up (and a worker answers)
        ready = time.perf_counter()
        last = []
        result = run_study(study, executor, directory=folder / name,
                           progress=lambda done, total, row: last.append(time.perf_counter()))
        end = time.perf_counter()
        wall, outputs = last[-1] - ready, end - last[-1]
        t0 = time.perf_counter()
        futures = [executor.submit(_noop, i) for i in range(200)]
        for f in futures:
            f.result()
        noop = (time.perf_counter() - t0) / 200
    planning = sum(r["planning_time_s"] for r in result.rows)
    n = len(result.rows)
    return {"name": name, "startup": ready - started, "wall": wall, "outputs": outputs,
            "rate": n / wall,
            "overhead": (wall * n_workers - planning) / n, "noop": noop,
            "planning": planning / n, "rows": [_key(r) for r in result.rows],
            "counts": result.counts()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--grid", type=int, default=10, help="values per axis (default 10)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        study = _study(folder, args.grid)
        runs = [_run("serial", study, folder, 1),
                _run("2 processes", study, folder, 2, workers=2),
                _run("Dask LocalCluster, 2 workers", study, folder, 2, workers=2, dask=True)]
    serial = runs[0]
    print(f"{args.grid * args.grid} variants: {serial['counts']}")
    print(f"{'engine':<30}{'start s':>9}{'wall s':>9}{'outputs s':>11}{'var/s':>8}"
          f"{'speed-up':>10}{'plan ms':>9}{'overhead ms':>13}{'no-op ms':>10}")
    for r in runs:
        print(f"{r['name']:<30}{r['startup']:>9.2f}{r['wall']:>9.2f}{r['outputs']:>11.2f}"
              f"{r['rate']:>8.2f}"
              f"{serial['wall'] / r['wall']:>9.2f}x{r['planning'] * 1e3:>9.0f}"
              f"{r['overhead'] * 1e3:>13.1f}{r['noop'] * 1e3:>10.2f}")
    same = all(r["rows"] == serial["rows"] for r in runs)
    speedup = serial["wall"] / runs[1]["wall"]
    dask_speedup = serial["wall"] / runs[2]["wall"]
    print(f"rows identical across engines: {same}")
    print(f"target: 2 local workers >= {TARGET_SPEEDUP}x serial: {speedup:.2f}x "
          f"{'PASS' if speedup >= TARGET_SPEEDUP else 'FAIL'}; Dask {dask_speedup:.2f}x")
    ok = runs[2]["overhead"] <= TARGET_DASK_OVERHEAD
    print(f"target: Dask overhead per variant <= {TARGET_DASK_OVERHEAD * 1e3:.0f} ms: "
          f"{runs[2]['overhead'] * 1e3:.1f} ms {'PASS' if ok else 'FAIL'} (no-op round trip "
          f"{runs[2]['noop'] * 1e3:.2f} ms)")
    return 0 if same else 1


if __name__ == "__main__":
    raise SystemExit(main())
