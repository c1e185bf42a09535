"""Every plan the tool writes passes ``coordspace verify``: a property test over random scenarios.

Seeded random two-SCARA scenarios mix every supported feature: viscous and Coulomb friction,
DC-motor torque–speed lines, joint acceleration and velocity limits, path-speed limits,
gravity, arcs, corners (stops) and blends, boundary speeds (start_speed, end_speed), curves of
every shape and the methods auto, integration and reachability. Each case is planned as
``coordspace plan`` plans it (:func:`coordspace.workflow.plan_scenario`), exported as it
exports (trajectory.csv, summary.json and the scenario.yaml) at a moderate rate, and
re-checked by :func:`coordspace.verify.verify_plan`, which must pass. A case that cannot be
planned for a reason the user would be told (an infeasible start speed, a curve that collides,
a path out of reach) is drawn again; only planned cases count.

A motion that fails its own continuous-time audit is never written (``AuditError``, exit 2).
That is a planner failure, not a plan that fails verify: the exact integration, asked for by
name, still fails its audit on about 1 % of these scenarios (near a joint's turn where only
some joints have acceleration limits: zero-inertia points of the acceleration rows, where
the backward sweep grazes a steep maximum-velocity curve). ``auto`` falls back and plans
them; the test allows at most 2 % of such refusals and lists them.

``COORDSPACE_PROPERTY_CASES`` sets the number of planned cases (default 200).
"""

from __future__ import annotations

import copy
import itertools
import json
import math
import os
import shutil
import time
from collections import Counter
from pathlib import Path

import numpy as np
import pytest
import yaml

from coordspace.cli import main
from coordspace.exceptions import (
    AuditError,
    CurveCollisionError,
    JointLimitError,
    ResourceLimitError,
    ScenarioError,
    SingularityError,
    UnreachableError,
)
from coordspace.io import demo_scenario_path, scenario_from_dict
from coordspace.timing import InfeasibleError
from coordspace.verify import verify_plan
from coordspace.workflow import plan_scenario, write_plan_files

with open(demo_scenario_path(), encoding="utf-8") as _fh:
    DEMO = yaml.safe_load(_fh)

CASES = int(os.environ.get("COORDSPACE_PROPERTY_CASES", "200"))

#: Monotone curves s2 = f(s1) from (0, 0) to (1, 1), with finite slopes: straight, convex,
#: concave, sqrt-like, S-shaped, wavy, and one that starts flat (robot 2 waits at the start).
CURVES = (
    "s1",
    "s1**2",
    "1 - (1 - s1)**2",
    "(sqrt(s1 + 0.25) - 0.5) / (sqrt(1.25) - 0.5)",
    "s1**3",
    "(s1 + s1**2) / 2",
    "sin(pi * s1 / 2)",
    "s1 + 0.1 * sin(2 * pi * s1)",
    "3 * s1**2 - 2 * s1**3",
    "(exp(s1) - 1) / (exp(1) - 1)",
    "log(1 + 3 * s1) / log(4)",
)

#: Reasons a drawn case is not planned, that a user would be told (exit 2), not a bug.
EXPECTED = (CurveCollisionError, InfeasibleError, ScenarioError, JointLimitError,
            SingularityError, UnreachableError, ResourceLimitError)


def _sector_point(rng, base, angle):
    """A point 0.4–0.8 m in front of ``base`` (±0.6 rad): reachable, away from singularity."""
    r, phi = rng.uniform(0.4, 0.8), angle + rng.uniform(-0.6, 0.6)
    return [round(base[0] + r * math.cos(phi), 4), round(base[1] + r * math.sin(phi), 4)]


def _points(rng, base, angle, count, spacing=0.1):
    for _ in range(1000):
        pts = [_sector_point(rng, base, angle) for _ in range(count)]
        if all(math.dist(a, b) > spacing for a, b in itertools.pairwise(pts)):
            return pts
    raise AssertionError("no points")


def _path(rng, base, angle, features):
    """A random path: a line, a corner, a blended polyline, an arc, or lines and arcs."""
    kind = rng.choice(["line", "corner", "blend", "arc", "line-arc"], p=[0.2, 0.25, 0.2, 0.2,
                                                                          0.15])
    features.add(f"path:{kind}")
    if kind == "line":
        return {"waypoints": _points(rng, base, angle, 2)}
    if kind == "corner":
        return {"waypoints": _points(rng, base, angle, 3)}
    if kind == "blend":
        return {"waypoints": _points(rng, base, angle, int(rng.integers(3, 5)), 0.15),
                "blend_radius": round(float(rng.uniform(0.01, 0.06)), 3)}
    if kind == "arc":
        start, via, to = _points(rng, base, angle, 3)
        return {"start": start, "moves": [{"arc": {"via": via, "to": to}}]}
    start, p1, p2, p3 = _points(rng, base, angle, 4)
    if rng.random() < 0.5:
        moves = [{"line": p1}, {"arc": {"via": p2, "to": p3}}]
    else:
        moves = [{"arc": {"via": p1, "to": p2}}, {"line": p3}]
    return {"start": start, "moves": moves}


def random_case(seed: int) -> tuple[dict, float, set[str]]:
    """A scenario (as its YAML mapping), an export rate [Hz] and its features, from a seed.

    The scenario may still be invalid (a path out of reach, past a joint limit) or its curve
    collide: the caller draws again.
    """
    rng = np.random.default_rng(seed)
    data = copy.deepcopy(DEMO)
    features: set[str] = set()
    apart = rng.random() < 0.8
    gravity = float(rng.uniform(1.0, 9.81)) if rng.random() < 0.25 else 0.0
    if gravity:
        data["gravity"] = round(gravity, 3)
        features.add("gravity")
    if apart:  # robot 2 far to the right: the robots never meet, any curve is clear
        data["robots"][1]["base"] = [2.5, 0.0]
        data["robots"][1]["base_angle"] = round(math.pi, 6)
    nonlinear = False
    for r, robot in enumerate(data["robots"]):
        scale = rng.uniform(0.5, 2.0) * (1.0 + gravity / 3.0)  # gravity needs holding torque
        robot["torque_limits"] = [round(25.0 * scale, 3), round(7.0 * scale, 3)]
        for link in robot["links"]:
            link["mass"] = round(link["mass"] * float(rng.uniform(0.6, 1.6)), 3)
        if rng.random() < 0.7:
            robot["joint_velocity_limits"] = rng.uniform(2.5, 10.0, 2).round(2).tolist()
        else:
            robot.pop("joint_velocity_limits")
        if rng.random() < 0.6:
            robot["path_speed_limit"] = round(float(rng.uniform(0.8, 5.0)), 2)
            features.add("path_speed_limit")
        else:
            robot.pop("path_speed_limit")
        if rng.random() < 0.35:
            robot["viscous_friction"] = (rng.uniform(0.0, 0.1) * np.array([1.0, 0.4])).round(
                4).tolist()
            features.add("viscous")
            nonlinear = True
        if rng.random() < 0.35:
            robot["coulomb_friction"] = (rng.uniform(0.02, 0.06) * scale
                                         * np.array([25.0, 7.0]) / 2).round(4).tolist()
            features.add("coulomb")
        if rng.random() < 0.3:
            robot["no_load_speeds"] = rng.uniform(8.0, 30.0, 2).round(2).tolist()
            features.add("torque_speed")
            nonlinear = True
        if rng.random() < 0.3:
            limit = 1000.0 if rng.random() < 0.2 else float(rng.uniform(20.0, 300.0))
            robot["joint_acceleration_limits"] = [round(limit, 2), round(limit * 1.5, 2)]
            features.add("acceleration_limits")
        if apart:  # else the demo's crossing paths
            base, angle = ((0.0, 0.0), 0.0) if r == 0 else ((2.5, 0.0), math.pi)
            robot["path"] = _path(rng, base, angle, features)
    # the demo's crossing paths collide along most curves: there the paper's s2 = s1²
    coordination: dict = {"curve": str(rng.choice(CURVES)) if apart else "s1**2"}
    methods = ["auto", "integration"] + ([] if nonlinear else ["reachability"])
    coordination["method"] = str(rng.choice(methods))
    for key in ("start_speed", "end_speed"):
        if rng.random() < 0.25:
            coordination[key] = round(float(rng.uniform(0.1, 1.5)), 3)
            features.add(key)
    data["coordination"] = coordination
    features.add(f"method:{coordination['method']}")
    rate = float(rng.choice([250.0, 400.0, 500.0]))
    return data, rate, features


def write_plan(data: dict, rate: float, folder: Path):
    """Plan ``data`` as ``coordspace plan`` does and write its files into ``folder``.

    The exports of :func:`coordspace.workflow.write_plan_files`, without the figures.

    Returns:
        The :class:`~coordspace.workflow.PlanOutcome`.

    Raises:
        CoordspaceError: The scenario is invalid, its curve collides, or no motion exists.
    """
    outcome = plan_scenario(scenario_from_dict(data))
    write_plan_files(outcome, folder, rate=rate, figures=False,
                     scenario_text=yaml.safe_dump(data, sort_keys=False))
    return outcome


def test_every_plan_passes_verify(tmp_path):
    """≥ CASES planned random scenarios, each verified; every feature is exercised."""
    planned, skipped, seen = 0, Counter(), Counter()
    failures, refused = [], []
    start = time.perf_counter()
    seed = 0
    while planned < CASES:
        data, rate, features = random_case(seed)
        folder = tmp_path / f"case{seed}"
        seed += 1
        try:
            write_plan(data, rate, folder)
        except EXPECTED as exc:
            skipped[type(exc).__name__] += 1
            continue
        except AuditError as exc:  # the tool refuses (exit 2): see the module notes
            refused.append((seed - 1, sorted(features), str(exc)))
            continue
        planned += 1
        seen.update(features)
        report = verify_plan(folder)
        if not report.passed:
            failures.append((seed - 1, rate, sorted(features), report.reasons))
        shutil.rmtree(folder)
    elapsed = time.perf_counter() - start
    print(f"{planned} planned cases of {seed} drawn in {elapsed:.1f} s; skipped {dict(skipped)}; "
          f"refused {refused}; features {dict(seen)}")
    assert not failures, failures
    assert len(refused) <= max(1, 0.02 * seed), refused
    # the draw is not degenerate: most cases plan, and every feature is exercised
    assert planned >= 0.6 * seed
    if CASES >= 100:
        wanted = {"gravity", "viscous", "coulomb", "torque_speed", "acceleration_limits",
                  "path_speed_limit", "start_speed", "end_speed", "path:arc", "path:corner",
                  "path:blend", "path:line-arc", "method:auto", "method:integration",
                  "method:reachability"}
        assert wanted <= set(seen), wanted - set(seen)
        assert min(seen[f] for f in wanted) >= 5, seen


# ----------------------------------------------------------------------------- the cases
def _demo_with(tmp_path: Path, name: str, robots: dict | None = None,
               coordination: dict | None = None) -> Path:
    data = copy.deepcopy(DEMO)
    for robot in data["robots"]:
        robot.update(robots or {})
    data["coordination"].update(coordination or {})
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


def _plan_and_verify(tmp_path: Path, scenario: Path) -> None:
    out = tmp_path / "plan"
    assert main(["plan", str(scenario), "-o", str(out)]) == 0
    assert main(["verify", str(out)]) == 0
    report = verify_plan(out)
    assert report.passed, report.reasons


def test_coulomb_friction_plan_verifies(tmp_path):
    """Issue 10: the demo with coulomb_friction [0.1, 0.05] failed its own verify (the Coulomb
    term at the final rest sample, sign(0) taken differently by the planner and the verifier)."""
    scenario = _demo_with(tmp_path, "coulomb", {"coulomb_friction": [0.1, 0.05]})
    _plan_and_verify(tmp_path, scenario)
    report = verify_plan(tmp_path / "plan")
    assert report.consistency.dynamics.value < 1e-9  # was 0.00714 of the limit at the end


@pytest.mark.parametrize(("method", "viscous"), [("integration", None), ("auto", [0.05, 0.02])])
def test_high_acceleration_limits_with_a_path_speed_limit_plan_and_verify(tmp_path, method,
                                                                          viscous):
    """Issue 10: method integration, path_speed_limit 2.0 and joint_acceleration_limits
    [1000, 1000] raised ZeroDivisionError in the backward pass (also via auto with viscous
    friction set)."""
    robots = {"path_speed_limit": 2.0, "joint_acceleration_limits": [1000, 1000]}
    if viscous is not None:
        robots["viscous_friction"] = viscous
    scenario = _demo_with(tmp_path, "accel", robots, {"method": method})
    _plan_and_verify(tmp_path, scenario)
    summary_ = json.loads((tmp_path / "plan" / "summary.json").read_text())
    assert summary_["audit_passed"]


@pytest.mark.parametrize("seed", [3, 11])
def test_random_cases_through_the_cli(tmp_path, seed):
    """A few drawn cases end to end through ``coordspace plan`` and ``coordspace verify``."""
    while True:
        data, rate, _ = random_case(seed)
        try:
            plan_scenario(scenario_from_dict(data))
            break
        except EXPECTED:
            seed += 1000
    path = tmp_path / "case.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    out = tmp_path / "plan"
    assert main(["plan", str(path), "-o", str(out), "--rate", f"{rate:g}"]) == 0
    assert main(["verify", str(out)]) == 0


def test_the_generator_is_seeded():
    assert random_case(5) == random_case(5)
    assert random_case(5) != random_case(6)
