"""The demo scenario tells the paper's story; checked with shapely as an independent oracle."""

from __future__ import annotations

import numpy as np
from shapely.geometry import LineString

from coordspace.io import demo_scenario_path, load_scenario


def _clearance(scenario, s1, s2):
    """Minimum capsule distance [m] between the robots at each (s1, s2), by shapely."""
    (jp1, jp2), (a1, a2) = scenario.joint_paths, scenario.arms
    p1, p2 = jp1.points(s1), jp2.points(s2)
    out = np.empty(len(s1))
    for k in range(len(s1)):
        out[k] = min(
            LineString(p1[k, i:i + 2]).distance(LineString(p2[k, j:j + 2]))
            - a1.radii[i] - a2.radii[j]
            for i in range(a1.n_joints) for j in range(a2.n_joints)
        )
    return out


def test_demo_matches_the_issue_requirements():
    sc = load_scenario(demo_scenario_path())
    left, right = sc.robots
    for task in sc.robots:
        assert task.path.length >= 0.4
        assert task.joint_path.singularity_margin[0] >= 0.2
        assert len(task.path.pieces) == 1  # straight
    assert left.arm.torque_limits == right.arm.torque_limits == ((-25, 25), (-7, 7))
    assert (left.path_speed_limit, right.path_speed_limit) == (3.0, 5.0)
    # the straight paths cross
    a, b = left.path.start, left.path.end
    c, d = right.path.start, right.path.end
    uv = np.linalg.solve(np.column_stack((b - a, c - d)), c - a)
    assert np.all((uv > 0) & (uv < 1))


def test_diagonal_collides_and_square_curve_clears():
    sc = load_scenario(demo_scenario_path())
    s = np.linspace(0.0, 1.0, 2001)
    diagonal = _clearance(sc, s, s)
    square = _clearance(sc, s, s**2)
    assert diagonal.min() <= -0.010  # at least 10 mm penetration
    assert square.min() >= 0.010  # at least 10 mm clearance
