"""Path-validation benchmark: loading and validating scenarios with many waypoints.

Each robot of the demo scenario gets a path of K waypoints along its demo line, in two
shapes: a smooth wave (few extrema of the joints) and a zigzag (θ' changes sign at every
corner, the case that made the joint-limit check quadratic-looking: one scalar root search
per corner). Prints, for K = 1 000 and 10 000, the time of the whole ``load_scenario``
(YAML, reach, singularity and joint-limit checks), of the joint-limit check alone
(``JointPath`` construction with ``check_limits=True``) and of ``point_speed_bound`` (used by
the coordination-space certification), and the number of ``evaluate`` calls and points
evaluated by the joint-limit check.

Before the vectorised check (one scalar brentq per sign change of θ'_j, 33 scalar
evaluations each), the zigzag at 1 000 waypoints took 73 s for one robot's joint path.

Run: python benchmarks/bench_path_validation.py [--quick]
"""

from __future__ import annotations

import argparse
import dataclasses
import tempfile
import time
from pathlib import Path

import numpy as np
import yaml

from coordspace.io import demo_scenario_path, load_scenario
from coordspace.paths.joint import JointPath


def scenario_with_waypoints(k: int, shape: str) -> dict:
    """The demo scenario with K waypoints per path (``shape``: "wave" or "zigzag")."""
    data = yaml.safe_load(demo_scenario_path().read_text())
    t = np.linspace(0.0, 1.0, k)
    for robot in data["robots"]:
        a, b = np.array(robot["path"]["waypoints"], dtype=float)
        normal = np.array([a[1] - b[1], b[0] - a[0]]) / np.linalg.norm(b - a)
        if shape == "wave":
            offset = 0.02 * np.sin(6 * np.pi * t)
        else:
            offset = 0.005 * ((np.arange(k) % 2) - 0.5)
        points = a + t[:, None] * (b - a) + offset[:, None] * normal
        robot["path"]["waypoints"] = points.round(9).tolist()
    return data


def count_evaluations(task) -> tuple[float, int, int]:
    """Seconds, evaluate calls and points of the joint-limit check of one robot."""
    calls = points = 0
    original = JointPath.evaluate

    def counting(self, s):
        nonlocal calls, points
        calls += 1
        points += int(np.size(s))
        return original(self, s)

    JointPath.evaluate = counting
    try:
        t0 = time.perf_counter()
        JointPath(task.arm, task.path, task.singularity_tolerance)
        seconds = time.perf_counter() - t0
    finally:
        JointPath.evaluate = original
    return seconds, calls, points


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="1 000 waypoints only")
    args = parser.parse_args()
    sizes = (1_000,) if args.quick else (1_000, 10_000)
    print(f"{'shape':>7} {'K':>7} {'load [s]':>9} {'limits [s]':>11} {'calls':>6} "
          f"{'points':>9} {'speed bound [s]':>16}")
    with tempfile.TemporaryDirectory() as tmp:
        for shape in ("wave", "zigzag"):
            for k in sizes:
                f = Path(tmp) / f"{shape}{k}.yaml"
                f.write_text(yaml.safe_dump(scenario_with_waypoints(k, shape)))
                t0 = time.perf_counter()
                scenario = load_scenario(f)
                scenario.joint_paths  # noqa: B018 - validates both paths
                load = time.perf_counter() - t0
                task = scenario.robots[0]
                assert task.arm.joint_limits is not None
                task = dataclasses.replace(task)  # a fresh joint path
                limits, calls, points = count_evaluations(task)
                t0 = time.perf_counter()
                scenario.robots[0].joint_path.point_speed_bound()
                bound = time.perf_counter() - t0
                print(f"{shape:>7} {k:>7} {load:>9.2f} {limits:>11.3f} {calls:>6} {points:>9} "
                      f"{bound:>16.3f}")


if __name__ == "__main__":
    main()
