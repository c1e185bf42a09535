"""Planner benchmark: the planner against every baseline on seeded random two-SCARA scenarios.

A seeded generator builds crossing straight paths of two SCARA arms with varied geometry,
torque and speed limits: some where the solo optima are already compatible, most needing
coordination, a few deadlocked. Prints one row per scenario (makespans relative to T_lb) and
a summary: median and worst ratio to T_lb and to the best baseline, planning time, and the
targets (planner ≤ every baseline, ≤ 1.01 T_lb where compatible, median time ≤ 1 s).

Run: python benchmarks/bench_planner.py [--count 50] [--seed 2026]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time

import numpy as np

from coordspace import CartesianPath, Link, PlanarArm, RobotTask, Scenario
from coordspace.cspace import CoordinationSpace, map_coordination_space
from coordspace.exceptions import CoordspaceError, EndpointCollisionError, NoCoordinationError
from coordspace.planning import plan


def _arm(name, base, angle, elbow, rng, torque_scale):
    l1, l2 = rng.uniform(0.4, 0.55), rng.uniform(0.3, 0.45)
    return PlanarArm(
        links=(Link(l1, rng.uniform(3, 6), radius=0.03),
               Link(l2, rng.uniform(1.5, 3), radius=0.025)),
        torque_limits=(25.0 * torque_scale, 7.0 * torque_scale), base=base, base_angle=angle,
        elbow=elbow, joint_velocity_limits=(6.0, 8.0), name=name)


def _scenario(rng, kind: str):
    """One random scenario of the given kind ("crossing", "apart", "swap")."""
    while True:
        try:
            scale = rng.uniform(0.6, 1.6)
            if kind == "swap":  # end effectors swap places along one line: deadlock
                y = rng.uniform(0.45, 0.55)
                a = _arm("left", (0.0, 0.0), 0.0, "positive", rng, scale)
                b = _arm("right", (0.0, 1.0), -np.pi / 2, "negative", rng, scale)
                p1 = [(-0.3, y), (0.3, y)]
                p2 = [(0.3, y), (-0.3, y)]
            else:
                x = rng.uniform(0.4, 0.7) * np.array([np.cos(t := rng.uniform(-1, 1)), np.sin(t)])
                ph = rng.uniform(0, 2 * np.pi)
                far = 1.3 if kind == "apart" else 0.0
                base2 = x + (rng.uniform(0.4, 0.8) + far) * np.array([np.cos(ph), np.sin(ph)])
                if np.linalg.norm(base2) < 0.5:
                    continue
                d1, d2 = rng.uniform(0, 2 * np.pi, 2)
                length1, length2 = rng.uniform(0.35, 0.6, 2)
                u1 = np.array([np.cos(d1), np.sin(d1)])
                u2 = np.array([np.cos(d2), np.sin(d2)])
                c1, c2 = rng.uniform(0.3, 0.7, 2)
                # robot 2's path crosses robot 1's at x, or lies near its own base (apart)
                x2 = x if kind == "crossing" else base2 + 0.55 * (x - base2) / np.linalg.norm(
                    x - base2)
                p1 = [x - c1 * length1 * u1, x + (1 - c1) * length1 * u1]
                p2 = [x2 - c2 * length2 * u2, x2 + (1 - c2) * length2 * u2]
                a = _arm("left", (0.0, 0.0), 0.0, rng.choice(["positive", "negative"]), rng,
                         scale)
                b = _arm("right", tuple(base2), float(np.arctan2(-base2[1], -base2[0])),
                         rng.choice(["positive", "negative"]), rng, scale)
            speeds = rng.uniform(1.5, 5.0, 2)
            sc = Scenario((RobotTask(a, CartesianPath.from_waypoints(p1), float(speeds[0])),
                           RobotTask(b, CartesianPath.from_waypoints(p2), float(speeds[1]))),
                          safety_margin=float(rng.choice([0.0, 0.005, 0.01])))
            sc.joint_paths  # noqa: B018 - reachable, clear of singularities and limits
            CoordinationSpace(sc).check_endpoints()  # start and goal clear of each other
            if kind == "crossing":  # deadlocks come from the "swap" kind only
                cmap = map_coordination_space(sc, resolution=80)
                if not cmap.monotone.exists:
                    continue
            return sc
        except CoordspaceError:
            continue


def scenarios(count: int, seed: int):
    """``count`` scenarios: ~10% apart (compatible), ~6% swaps (deadlock), the rest crossing
    paths that admit a monotone free curve at a coarse resolution."""
    rng = np.random.default_rng(seed)
    kinds = ["apart"] * max(3, count // 10) + ["swap"] * max(2, count // 16)
    kinds += ["crossing"] * (count - len(kinds))
    return [(k, _scenario(rng, k)) for k in kinds]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--count", type=int, default=50)
    parser.add_argument("--seed", type=int, default=2026)
    args = parser.parse_args()
    plan(scenarios(1, 1)[0][1])  # compile and warm the caches outside the timings
    rows, times, lb_ratio, base_ratio, compatible = [], [], [], [], []
    violations, deadlocks, skipped, below_bound, audits_failed = 0, 0, 0, 0, 0
    print(f"{'#':>3} {'kind':<9}{'T_lb s':>8} {'planner':>8} {'straight':>9} {'delay 1':>8} "
          f"{'delay 2':>8} {'diagram':>8} {'time s':>7}  (makespans / T_lb)")
    for i, (kind, sc) in enumerate(scenarios(args.count, args.seed)):
        t0 = time.perf_counter()
        try:
            result = plan(sc)
        except NoCoordinationError:
            deadlocks += 1
            print(f"{i:>3} {kind:<9} deadlock: NoCoordinationError "
                  f"({time.perf_counter() - t0:.2f} s)")
            continue
        except EndpointCollisionError:
            skipped += 1
            print(f"{i:>3} {kind:<9} start or goal in collision: skipped")
            continue
        elapsed = time.perf_counter() - t0
        times.append(elapsed)
        lb = result.lower_bound
        best = result.best.makespan
        feasible = [b.makespan for b in result.baselines if b.feasible]
        if any(best > m + 1e-9 for m in feasible):
            violations += 1
        below_bound += best < lb * (1 - 1e-6)
        audits_failed += not result.best.trajectory.audit().passed
        lb_ratio.append(best / lb)
        if feasible:
            base_ratio.append(best / min(feasible))
        by = {b.method.split(" (")[0] if not b.method.startswith("delay") else b.method: b
              for b in result.baselines}

        def cell(name, by=by, lb=lb):
            b = by.get(name)
            return f"{b.makespan / lb:>8.3f}" if b and math.isfinite(b.makespan) else f"{'—':>8}"

        if "starts 0.000 s later" in by["delay (robot 1 first)"].note:
            compatible.append(best / lb)
        print(f"{i:>3} {kind:<9}{lb:>8.4f} {best / lb:>8.3f} "
              f"{cell('straight s2 = s1'):>9} {cell('delay (robot 1 first)')} "
              f"{cell('delay (robot 2 first)')} {cell('coordination diagram')} {elapsed:>7.2f}")
        rows.append(result)
    print()
    print(f"{len(rows)} planned, {deadlocks} deadlocked (NoCoordinationError), {skipped} skipped")
    print(f"planner / T_lb: median {statistics.median(lb_ratio):.4f}, worst {max(lb_ratio):.4f}")
    if base_ratio:
        print(f"planner / best baseline: median {statistics.median(base_ratio):.4f}, "
              f"worst {max(base_ratio):.4f}")
    print(f"planning time: median {statistics.median(times):.3f} s, worst {max(times):.3f} s")
    print(f"planned makespans below T_lb: {below_bound}; planned trajectories failing the "
          f"continuous-time audit: {audits_failed}")
    comp = max(compatible) if compatible else float("nan")
    print(f"targets: planner <= every baseline on every instance: "
          f"{'ok' if violations == 0 else f'MISSED on {violations}'}; <= 1.01 T_lb where the "
          f"solo optima are compatible ({len(compatible)} instances): worst {comp:.4f} "
          f"({'ok' if compatible and comp <= 1.01 else 'MISSED'}); median planning time <= 1 s: "
          f"{'ok' if statistics.median(times) <= 1.0 else 'MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
