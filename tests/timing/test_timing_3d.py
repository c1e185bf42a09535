"""Time scaling of arms from URDF: the same system, whatever the arm's kind.

The SCARA URDF along the demo's paths (``scenes/scara_urdf.yaml``) must give the planar demo's
durations; a pair of UR5e arms (12 coupled joints, gravity along −z) must be timed and audited.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from coordspace.curves import CoordinationCurve, SoloCurve
from coordspace.io import demo_scenario_path, load_scenario
from coordspace.timing import time_scale

HERE = Path(__file__).parent


@pytest.fixture(scope="module")
def pair():
    return load_scenario(demo_scenario_path()), load_scenario(HERE / "scenes" / "scara_urdf.yaml")


@pytest.mark.parametrize("curve", [SoloCurve(0), SoloCurve(1), CoordinationCurve.diagonal(),
                                   CoordinationCurve.from_expression("s1**2")],
                         ids=str)
def test_the_scara_urdf_gives_the_planar_durations(pair, curve):
    planar, urdf = pair
    assert urdf.dimension == 3
    fast = (time_scale(planar, curve, method="reachability").duration,
            time_scale(urdf, curve, method="reachability").duration)
    assert fast[1] == pytest.approx(fast[0], rel=1e-12)
    exact = time_scale(planar, curve).duration, time_scale(urdf, curve).duration
    # the exact integration's steps adapt to its own round-off: ~1e-8 relative
    assert exact[1] == pytest.approx(exact[0], rel=5e-8)


def test_two_ur5e_arms_are_timed_within_their_limits():
    scenario = load_scenario(Path(__file__).parents[2] / "examples" / "two_ur5e.yaml")
    for robot in (0, 1):
        trajectory = time_scale(scenario, SoloCurve(robot))
        report = trajectory.audit()
        assert report.passed, str(report)
        assert 0.3 < trajectory.duration < 3.0
        # the tool's speed limit (1 m/s along a 0.67 m line) binds from below
        assert trajectory.duration > scenario.robots[robot].path.length / 1.0
