"""PointMemo (coordspace.paths.memo) against computing every row afresh, and the memo's use
in UrdfArmPath (the same θ, θ′, θ″ and capsule points with and without it)."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

from coordspace.paths.memo import PointMemo

EXAMPLE = Path(__file__).parents[2] / "examples" / "two_ur5e.yaml"


def _rows(s):
    return np.stack((np.sin(3.0 * s), s * s, np.cos(s)), axis=1)


def test_rows_equal_fresh_computation_and_each_s_is_computed_once():
    memo, seen = PointMemo(3), []

    def compute(s):
        assert np.all(np.diff(s) > 0)  # distinct and sorted
        seen.extend(s.tolist())
        return _rows(s)

    rng = np.random.default_rng(0)
    grid = np.linspace(0.0, 1.0, 2001)
    for _ in range(40):
        s = rng.choice(grid, 500)
        np.testing.assert_array_equal(memo.get(s, compute), _rows(s))
    assert len(seen) == len(set(seen)) == len(memo)


def test_negative_zero_is_zero():
    memo = PointMemo(3)
    memo.get(np.array([0.0]), _rows)
    assert memo.lookup(np.array([-0.0]))[0] == 0


def test_a_full_memo_starts_afresh():
    memo = PointMemo(3, max_bytes=3 * 8 * 100)  # 100 rows
    for start in range(0, 1000, 60):
        s = np.arange(start, start + 60) / 1000.0
        np.testing.assert_array_equal(memo.get(s, _rows), _rows(s))
        assert len(memo) <= 100


def test_put_keeps_stored_rows_and_pickling_drops_them():
    memo = PointMemo(3)
    memo.put(np.array([0.25, 0.5]), _rows(np.array([0.25, 0.5])))
    memo.put(np.array([0.5, 0.75]), np.zeros((2, 3)))
    np.testing.assert_array_equal(memo.get(np.array([0.5]), _rows), _rows(np.array([0.5])))
    assert len(memo) == 3
    assert len(pickle.loads(pickle.dumps(memo))) == 0


@pytest.fixture(scope="module")
def ur5e_path():
    from coordspace.io.scenario_file import load_scenario

    return load_scenario(EXAMPLE).joint_paths[0]


def test_urdf_arm_path_with_and_without_memo(ur5e_path):
    """Repeated, shuffled and scalar queries give what a fresh path gives (to rounding)."""
    fresh = pickle.loads(pickle.dumps(ur5e_path))  # no memo rows
    rng = np.random.default_rng(3)
    s = rng.uniform(0.0, 1.0, 300)
    first = ur5e_path.evaluate(s)
    again = ur5e_path.evaluate(np.concatenate((s[::-1], s)))
    np.testing.assert_array_equal(again.q[300:], first.q)
    np.testing.assert_array_equal(again.ddq[:300], first.ddq[::-1])
    ref = fresh.evaluate(s)
    np.testing.assert_allclose(first.q, ref.q, rtol=0, atol=1e-14)
    np.testing.assert_allclose(first.dq, ref.dq, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(ur5e_path.q(s), first.q)
    np.testing.assert_array_equal(ur5e_path.q(float(s[7])), first.q[7])
    repeated = np.repeat(s[:50], 4)
    np.testing.assert_allclose(ur5e_path.points(repeated),
                               ur5e_path.arm.capsule_points(first.q[:50].repeat(4, axis=0)),
                               rtol=0, atol=1e-15)


def test_repeated_pairs_of_the_coordination_space(ur5e_path):
    """Repeated (s1, s2) in one call (the memo serves the repeats): the answers of one each."""
    from coordspace.cspace import CoordinationSpace
    from coordspace.io.scenario_file import load_scenario

    space = CoordinationSpace(load_scenario(EXAMPLE))
    rng = np.random.default_rng(4)
    grid = np.linspace(0.0, 1.0, 9)
    s1, s2 = rng.choice(grid, 200), rng.choice(grid, 200)
    got = space.distance(s1, s2)
    for k in range(0, 200, 23):
        one = space.distance(s1[k:k + 1], s2[k:k + 1])
        assert got.distance[k] == one.distance[0]
        assert (got.link1[k], got.link2[k]) == (one.link1[0], one.link2[0])
