"""The planner against a brute-force resolution-optimal oracle (tests/planning/oracle.py).

The oracle searches a time-discretised lattice of both robots' (s, ṡ) built from the robot
model alone (no time-scaling or planning code), so it is an independent check of the
planner's lower bound and of its best motion on small scenes.

Tolerances. A lattice motion meets the limits at the ends of its steps and the clearance at
the ends and midpoints of its steps, not in between; between samples the torques change by
O(δs) of the step and the clearance by at most the arms' point speed over a quarter step,
so a lattice motion can beat the continuous optimum only by a small amount: ``BEAT`` = 2%
(in every run so far the lattice was slower, never faster, than the continuous optimum).
On the other side the lattice is slower than the continuous optimum by its resolution: the
path acceleration only takes multiples of δv/dt (about 10–25% of the largest admissible
at the resolutions here) and every motion between rests lasts a whole number of steps.
"""

from __future__ import annotations

import itertools
import sys
from pathlib import Path

import numpy as np
import pytest

from coordspace.cspace import CoordinationSpace
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.planning import plan, solo_motions

sys.path.insert(0, str(Path(__file__).parent))
from oracle import oracle, path_corners, robot_lattice, solo_steps

SCENES = Path(__file__).parent / "scenes"
#: How much a lattice motion may beat the continuous optimum (see the module docstring).
BEAT = 0.02
DT = 0.02
#: Feasible makespan × this is the oracle's pruning bound (only its speed depends on it).
UPPER = 1.3


@pytest.fixture(scope="module")
def scenes():
    return {"demo": load_scenario(demo_scenario_path()),
            "yield_arc": load_scenario(SCENES / "yield_arc.yaml"),
            "yield_zigzag": load_scenario(SCENES / "yield_zigzag.yaml")}


@pytest.fixture(scope="module")
def plans(scenes):
    return {}


def _plan(scenes, plans, name):
    if name not in plans:
        plans[name] = plan(scenes[name])
    return plans[name]


def test_corners_found_by_the_oracle_are_the_paths(scenes):
    for sc in scenes.values():
        for task in sc.robots:
            np.testing.assert_allclose(path_corners(task.path), task.path.corners, atol=1e-12)
    assert len(path_corners(scenes["yield_zigzag"].robots[0].path)) == 2


@pytest.mark.parametrize(("name", "robot"), [("demo", 0), ("demo", 1), ("yield_zigzag", 0),
                                             ("yield_zigzag", 1)])
def test_solo_lattice_converges_to_the_exact_solo_optimum(scenes, name, robot):
    """A robot alone on its lattice approaches T_r* from above as the lattice refines.

    yield_zigzag's robot 0 stops at two corners, so this checks the corner rests too.
    """
    sc = scenes[name]
    exact = solo_motions(sc)[robot].optimum
    gaps = []
    for dt, levels in ((0.02, 25), (0.01, 50), (0.01, 100)):
        lattice = robot_lattice(sc.robots[robot], dt, levels)
        gaps.append(solo_steps(lattice) * dt / exact - 1)
    assert min(gaps) > -BEAT, gaps
    assert all(b < a for a, b in itertools.pairwise(gaps)), gaps
    assert gaps[-1] < 0.15, gaps


def test_oracle_refuses_a_search_over_its_memory_cap(scenes):
    with pytest.raises(ValueError, match="exceeds"):
        oracle(scenes["demo"], DT, 50, memory_bytes=1e6)
    with pytest.raises(ValueError, match="visited over"):
        oracle(scenes["demo"], DT, 25, memory_bytes=5e6)


def _check_motion(sc, res) -> None:
    """The oracle's motion runs from rest at 0 to rest at 1, clear at its samples."""
    assert res.s[:, 0].tolist() == [0.0, 0.0] and res.s[:, -1].tolist() == [1.0, 1.0]
    assert res.speed[:, 0].tolist() == [0.0, 0.0] and res.speed[:, -1].tolist() == [0.0, 0.0]
    assert np.all(np.diff(res.s, axis=1) >= 0)
    # constant acceleration per step: Δs = (ṡ + ṡ') dt / 2
    np.testing.assert_allclose(np.diff(res.s, axis=1),
                               (res.speed[:, 1:] + res.speed[:, :-1]) * res.dt / 2, atol=1e-12)
    d = CoordinationSpace(sc).distance(res.s[0], res.s[1]).distance
    assert np.all(d > sc.safety_margin)
    for r, task in enumerate(sc.robots):
        for c in path_corners(task.path):
            at = np.isclose(res.s[r], c, rtol=0, atol=1e-12)
            assert at.any() and np.all(res.speed[r][at] == 0)  # rests at each corner


@pytest.mark.parametrize(("name", "levels"), [("yield_arc", 50), ("yield_zigzag", 25)])
def test_planner_against_brute_force_on_yield_scenes(scenes, plans, name, levels):
    """The proven lower bound never exceeds, and the best motion is never beaten by, brute force.

    Brute force's lattice optimum lies above the continuous optimum by its resolution, and
    below it by at most BEAT; so the planner's bound must be ≤ T_oracle (1 + BEAT), and a
    planner at the optimum is ≤ T_oracle (1 + BEAT) too (a planner motion slower than that
    is beaten by brute force beyond its resolution).
    """
    sc = scenes[name]
    res = _plan(scenes, plans, name)
    found = oracle(sc, DT, levels, upper=UPPER * res.best.makespan)
    _check_motion(sc, found)
    assert res.optimum_bound <= found.makespan * (1 + BEAT)
    assert res.best.makespan <= found.makespan * (1 + BEAT), (
        f"{name}: planner {res.best.makespan:.4f} s, brute force {found.makespan:.4f} s")


def test_brute_force_agrees_with_the_least_delay_optimum_on_the_demo(scenes, plans):
    """One collision component: the least delay is optimal; brute force lands on it.

    From below by at most BEAT; from above within the lattice's own resolution error,
    measured on the same lattices: the worst solo excess over T_r* plus one time step.
    """
    sc = scenes["demo"]
    res = _plan(scenes, plans, "demo")
    best = res.best.makespan
    found = oracle(sc, DT, 50, upper=UPPER * best)
    _check_motion(sc, found)
    solo = solo_motions(sc)
    excess = max(solo_steps(lat) * DT / m.optimum - 1
                 for lat, m in zip(found.lattices, solo, strict=True))
    assert found.makespan >= best * (1 - BEAT)
    assert found.makespan <= best * (1 + excess) + DT, (found.makespan, best, excess)
