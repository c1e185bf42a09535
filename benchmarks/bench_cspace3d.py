"""3-D distance-map benchmark: capsule sets of two UR5e arms, our kernel against numpy and coal.

Two UR5e arms face each other 0.9 m apart; each follows a straight joint-space path
(fixed seed) sampled at R = 300 and 1000 points, so the coordination space has R² points.
Capsule end points come from FK once per sample (``UrdfArm.capsule_points``), as the
pipeline will precompute them. Two pair sets: 4 × 4 = 16 pairs (upper arm, forearm and the
two last wrist capsules of each arm) and every pair, 9 × 9 = 81.

For each, the kernel with its exact bounding-sphere pruning and without (brute force,
``prune=False``) is timed; "pairs/pt" is the number of pairs tested, "eval/pt" the number
the pruned kernel actually evaluated. Peers on the same pairs: a plain numpy vectorised
version (Ericson's scheme with numpy broadcasting, from tests/geometry/reference.py) on all
or a subset of the rows, and coal's capsule–capsule distance on a random subset of points
(shapes and placements built before timing; only the ``coal.distance`` calls are timed).
Every peer must agree with the kernel to 1e-9 m.

Run: python benchmarks/bench_cspace3d.py [--quick] [--threads N]
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from functools import partial
from pathlib import Path

import numba
import numpy as np

from coordspace.geometry.capsule_sets import _grid
from coordspace.robots import load_model

# the plain-numpy segment distance is the tests' oracle, kept under tests/
sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "geometry"))
from reference import _segment_distance

TARGET_POINTS_PER_S = 2e7  # with 16 capsule pairs, on two cores
TARGET_X_COAL = 100.0
AGREEMENT = 1e-9  # [m]
SUBSET = np.array([3, 5, 7, 8])  # upper arm, forearm, wrist 2, wrist 3 of the UR5e sidecar


def timed(fn, repeats):
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def scenario(res, seed=0):
    """Capsule end points (R, 9, 2, 3) and radii of two facing UR5e arms on joint lines."""
    base = np.eye(4)
    base[:3, :3] = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]]
    base[0, 3] = 0.9
    arms = [load_model("ur5e"), load_model("ur5e", base=base)]
    rng = np.random.default_rng(seed)
    s = np.linspace(0.0, 1.0, res)[:, None]
    out = []
    for arm in arms:
        qa, qb = rng.uniform(-2.0, 2.0, (2, 6))
        # each arm reaches towards the other (at zero joint angles a UR5e points along its
        # base's -x), the shoulders lifted above the table
        qa[:3] = rng.uniform([np.pi - 0.6, -1.0, 0.3], [np.pi + 0.6, -0.2, 1.5])
        qb[:3] = rng.uniform([np.pi - 0.6, -1.0, 0.3], [np.pi + 0.6, -0.2, 1.5])
        out += [arm.capsule_points(qa + (qb - qa) * s), arm.capsule_radii]
    return out


def numpy_grid(ends1, radii1, ends2, radii2, pairs, rows):
    """Plain numpy, broadcast over (rows, R2), one capsule pair at a time."""
    best = np.full((len(rows), ends2.shape[0]), np.inf)
    for c1, c2 in pairs:
        p1 = ends1[rows, None, c1, 0]
        d1 = ends1[rows, None, c1, 1] - p1
        p2 = ends2[None, :, c2, 0]
        d2 = ends2[None, :, c2, 1] - p2
        value = _segment_distance(p1, d1, p2, d2) - radii1[c1] - radii2[c2]
        np.minimum(best, value, out=best)
    return best


def coal_points(ends1, radii1, ends2, radii2, pairs, idx1, idx2):
    """Coal's capsule distance, minimum over the pairs at the points (idx1[k], idx2[k])."""
    import coal

    def frame(u):
        z = u / np.linalg.norm(u)
        helper = np.array([1.0, 0.0, 0.0]) if abs(z[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        x = np.cross(helper, z)
        x /= np.linalg.norm(x)
        return np.column_stack([x, np.cross(z, x), z])

    def placed(a, b, r):
        d = b - a
        length = float(np.linalg.norm(d))
        tf = coal.Transform3s()
        tf.setTranslation(0.5 * (a + b))
        if length > 0.0:
            tf.setRotation(frame(d))
        return coal.Capsule(float(r), length), tf  # coal.Capsule(radius, full length)

    used1, used2 = sorted({int(c) for c, _ in pairs}), sorted({int(c) for _, c in pairs})
    shapes1 = {(i, c): placed(*ends1[i, c], radii1[c]) for i in set(idx1) for c in used1}
    shapes2 = {(j, c): placed(*ends2[j, c], radii2[c]) for j in set(idx2) for c in used2}
    request = coal.DistanceRequest()
    result = coal.DistanceResult()
    out = np.empty(len(idx1))
    t0 = time.perf_counter()
    for k, (i, j) in enumerate(zip(idx1, idx2, strict=True)):
        best = np.inf
        for c1, c2 in pairs:
            g1, t1 = shapes1[i, c1]
            g2, t2 = shapes2[j, c2]
            best = min(best, coal.distance(g1, t1, g2, t2, request, result))
        out[k] = best
    return (time.perf_counter() - t0) / len(idx1), out


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer repeats, smaller peers")
    parser.add_argument("--threads", type=int, default=2, help="numba threads (default 2)")
    args = parser.parse_args()
    numba.set_num_threads(min(args.threads, numba.config.NUMBA_NUM_THREADS))
    rng = np.random.default_rng(0)
    print(f"coordspace 3-D distance-map benchmark: two UR5e capsule sets, numba threads "
          f"{numba.get_num_threads()} (cpu_count {os.cpu_count()}, load average "
          f"{os.getloadavg()[0]:.2f}: other processes skew the rates)")
    header = (f"{'R':>5} {'pairs/pt':>8} {'eval/pt':>7} {'ours pts/s':>11} {'brute pts/s':>11} "
              f"{'numpy pts/s':>11} {'coal pts/s':>10} {'x brute':>7} {'x numpy':>7} "
              f"{'x coal':>7} {'|d-brute|':>9} {'|d-numpy|':>9} {'|d-coal|':>8} {'min d':>7}")
    print(header)
    ok, final = True, {}
    for res in (300, 1000):
        ends1, radii1, ends2, radii2 = scenario(res)
        for name, cap in (("16", SUBSET), ("81", np.arange(9))):
            pairs = np.array([(a, b) for a in cap for b in cap])
            points = res * res
            _grid(ends1, radii1, ends2, radii2, pairs, True)  # compile / warm
            repeats = 3 if args.quick else 11
            grid = partial(_grid, ends1, radii1, ends2, radii2, pairs)
            t_ours, (ours, work) = timed(partial(grid, True), repeats)
            t_brute, (brute, _) = timed(partial(grid, False), max(repeats // 2, 1))
            d = ours.distance
            err_brute = float(np.abs(brute.distance - d).max())
            n_rows = res if res <= 300 and not args.quick else 60
            rows = np.sort(rng.choice(res, n_rows, replace=False))
            t0 = time.perf_counter()
            ref = numpy_grid(ends1, radii1, ends2, radii2, pairs, rows)
            t_np = (time.perf_counter() - t0) / (n_rows * res)
            err_np = float(np.abs(ref - d[rows]).max())
            n_coal = 200 if args.quick else 1000
            i1, i2 = rng.integers(0, res, n_coal), rng.integers(0, res, n_coal)
            t_coal, fc = coal_points(ends1, radii1, ends2, radii2, pairs, i1, i2)
            err_coal = float(np.abs(fc - d[i1, i2]).max())
            rate, rate_brute = points / t_ours, points / t_brute
            rate_np, rate_coal = 1.0 / t_np, 1.0 / t_coal
            print(f"{res:>5} {len(pairs):>8} {work.sum() / points:>7.2f} {rate:>11.3e} "
                  f"{rate_brute:>11.3e} {rate_np:>11.3e} {rate_coal:>10.3e} "
                  f"{rate / rate_brute:>7.1f} {rate / rate_np:>7.1f} {rate / rate_coal:>7.0f} "
                  f"{err_brute:>9.1e} {err_np:>9.1e} {err_coal:>8.1e} {d.min():>7.3f}")
            ok &= err_brute == 0.0 and err_np <= AGREEMENT and err_coal <= AGREEMENT
            final[res, name] = (rate, rate_brute, rate / rate_coal, rate_brute / rate_coal)
    for res in (300, 1000):
        rate, rate_brute, x_coal, x_coal_brute = final[res, "16"]
        print(f"targets at R = {res}, 16 pairs, {numba.get_num_threads()} threads: "
              f">= 2e7 points/s: {rate:.3e} ({'ok' if rate >= TARGET_POINTS_PER_S else 'MISSED'}"
              f"; brute force {rate_brute:.3e}, "
              f"{'ok' if rate_brute >= TARGET_POINTS_PER_S else 'MISSED'}); "
              f">= 100x coal: {x_coal:.0f}x ({'ok' if x_coal >= TARGET_X_COAL else 'MISSED'}; "
              f"brute force {x_coal_brute:.0f}x)")
    print(f"agreement: pruned == brute force bit for bit, numpy and coal within {AGREEMENT:g} m: "
          + ("ok" if ok else "FAILED"))
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
