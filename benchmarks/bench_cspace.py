"""Distance-map benchmark: our numba kernel against numpy, shapely and python-fcl, same run.

The demo scenario's joint points at R = 100, 300, 1000 samples per path; every grid point
needs the capsule distance of 4 link pairs. Prints grid points per second, ratios, the
largest disagreement with each peer, the first-call compile time and whether a second
process loads the kernel from numba's cache instead of compiling it again.

Run: python benchmarks/bench_cspace.py [--quick]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import textwrap
import time
from pathlib import Path

import numpy as np

from coordspace.cspace import CoordinationSpace
from coordspace.geometry.grid import capsule_distance_grid

# the plain-numpy peer is the tests' oracle, kept under tests/
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "geometry"))
from reference import capsule_distance_grid_numpy

from coordspace.io import demo_scenario_path, load_scenario

TARGET_POINTS_PER_S = 150e6


def timed(fn, repeats):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def shapely_grid(p1, r1, p2, r2, rows):
    import shapely

    def lines(p):
        return [shapely.linestrings(p[:, k:k + 2, :]) for k in range(p.shape[1] - 1)]

    a, b = lines(p1[rows]), lines(p2)
    best = None
    for i, la in enumerate(a):
        for j, lb in enumerate(b):
            d = shapely.distance(la[:, None], lb[None, :]) - r1[i] - r2[j]
            best = d if best is None else np.minimum(best, d)
    return best


def fcl_points(p1, r1, p2, r2, idx1, idx2):
    import fcl

    def capsule(p, q, r):
        d = q - p
        angle = np.arctan2(d[1], d[0])
        ry = np.array([[0.0, 0, 1], [0, 1, 0], [-1, 0, 0]])  # z axis → x axis
        rz = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0],
                       [0, 0, 1]])
        c = (p + q) / 2
        return fcl.CollisionObject(fcl.Capsule(r, float(np.linalg.norm(d))),
                                   fcl.Transform(rz @ ry, np.array([c[0], c[1], 0.0])))

    request = fcl.DistanceRequest(enable_signed_distance=True)
    out = np.empty(len(idx1))
    for k, (i, j) in enumerate(zip(idx1, idx2, strict=True)):
        a = [capsule(p1[i, m], p1[i, m + 1], r1[m]) for m in range(len(r1))]
        b = [capsule(p2[j, m], p2[j, m + 1], r2[m]) for m in range(len(r2))]
        out[k] = min(fcl.distance(x, y, request, fcl.DistanceResult()) for x in a for y in b)
    return out


COMPILE_PROBE = textwrap.dedent("""
    import time, numpy as np
    t0 = time.perf_counter()
    from coordspace.geometry.grid import capsule_distance_grid, _grid_2d
    t1 = time.perf_counter()
    p = np.random.default_rng(0).uniform(size=(50, 3, 2))
    capsule_distance_grid(p, np.array([0.01, 0.01]), p, np.array([0.01, 0.01]))
    t2 = time.perf_counter()
    hits = sum(_grid_2d.stats.cache_hits.values())
    misses = sum(_grid_2d.stats.cache_misses.values())
    print(f"{t1 - t0:.3f} {t2 - t1:.3f} {hits} {misses}")
""")


def compile_check():
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        rows = []
        for _ in range(2):
            res = subprocess.run([sys.executable, "-c", COMPILE_PROBE], env=env,
                                 capture_output=True, text=True, check=True)
            rows.append(res.stdout.split())
    (_, first, _, _), (_, second, hit2, miss2) = rows
    print(f"first call in a fresh process, empty cache (compiles): {float(first):.2f} s")
    print(f"first call in a second process (numba cache):           {float(second):.3f} s, "
          f"cache hits {hit2}, misses {miss2}")
    recompiled = int(miss2) > 0 or int(hit2) == 0
    print("second process recompiled: " + ("YES (FAIL)" if recompiled else "no (ok)"))
    return not recompiled


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller peers")
    args = parser.parse_args()
    space = CoordinationSpace(load_scenario(demo_scenario_path()))
    r1, r2 = space.radii
    rng = np.random.default_rng(0)
    ok = True
    print("coordspace distance-map benchmark (demo scenario, 2 x 2 links = 4 capsule pairs)")
    print(f"{'R':>5} {'ours pts/s':>12} {'numpy pts/s':>12} {'shapely pts/s':>14} "
          f"{'fcl pts/s':>10} {'x numpy':>8} {'x shapely':>9} {'x fcl':>8} "
          f"{'|d-numpy|':>9} {'|d-shapely|':>11} {'|d-fcl|':>8}")
    for res in (100, 300, 1000):
        s = np.linspace(0.0, 1.0, res)
        p1, p2 = space.points(0, s), space.points(1, s)
        points = res * res
        capsule_distance_grid(p1, r1, p2, r2)  # warm
        t_ours, ours = timed(lambda p1=p1, p2=p2: capsule_distance_grid(p1, r1, p2, r2),
                             5 if args.quick else 21)
        d = ours.distance
        t_np, ref = timed(lambda p1=p1, p2=p2: capsule_distance_grid_numpy(p1, r1, p2, r2),
                          1 if args.quick or res == 1000 else 3)
        err_np = float(np.abs(ref.distance - d).max())
        rows = np.arange(res) if res <= 300 else rng.choice(res, 60, replace=False)
        t0 = time.perf_counter()
        sh = shapely_grid(p1, r1, p2, r2, rows)
        t_sh = (time.perf_counter() - t0) / (len(rows) * res)
        err_sh = float(np.abs(sh - d[rows]).max())
        n_fcl = 300 if args.quick else 1500
        i1, i2 = rng.integers(0, res, n_fcl), rng.integers(0, res, n_fcl)
        t0 = time.perf_counter()
        fc = fcl_points(p1, r1, p2, r2, i1, i2)
        t_fcl = (time.perf_counter() - t0) / n_fcl
        err_fcl = float(np.abs(fc - d[i1, i2]).max())
        rate, rate_np, rate_sh, rate_fcl = points / t_ours, points / t_np, 1 / t_sh, 1 / t_fcl
        print(f"{res:>5} {rate:>12.3e} {rate_np:>12.3e} {rate_sh:>14.3e} {rate_fcl:>10.3e} "
              f"{rate / rate_np:>8.1f} {rate / rate_sh:>9.1f} {rate / rate_fcl:>8.0f} "
              f"{err_np:>9.1e} {err_sh:>11.1e} {err_fcl:>8.1e}")
        ok &= err_np <= 1e-12 and err_sh <= 1e-12
        if res == 1000:
            final = (rate, rate / rate_np, rate / rate_fcl, err_fcl)
    rate, x_np, x_fcl, err_fcl = final
    print(f"targets at R = 1000: >= 1.5e8 points/s: {rate:.3e} "
          f"({'ok' if rate >= TARGET_POINTS_PER_S else 'MISSED'}); >= 15x numpy: {x_np:.1f}x "
          f"({'ok' if x_np >= 15 else 'MISSED'}); >= 500x python-fcl: {x_fcl:.0f}x "
          f"({'ok' if x_fcl >= 500 else 'MISSED'})")
    print("agreement: numpy and shapely within 1e-12 m: " + ("ok" if ok else "FAILED")
          + f"; python-fcl (GJK, its own tolerance) within {err_fcl:.1e} m")
    ok &= compile_check()
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
