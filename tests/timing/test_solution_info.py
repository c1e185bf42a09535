"""SolutionInfo: the named, immutable figures of how a time scaling was found (issue 11)."""

from __future__ import annotations

import dataclasses

import pytest

from coordspace.io import demo_scenario_path, load_scenario
from coordspace.timing import CoordinationCurve, SolutionInfo, SwitchingPoint, time_scale


@pytest.fixture(scope="module")
def demo():
    return load_scenario(demo_scenario_path())


@pytest.fixture(scope="module")
def curve():
    return CoordinationCurve.from_expression("s1**2")


def test_solution_info_is_frozen():
    info = SolutionInfo(time_stretch=1.5)
    with pytest.raises(dataclasses.FrozenInstanceError):
        info.time_stretch = 2.0  # type: ignore[misc]
    changed = dataclasses.replace(info, fallback="why")
    assert (info.fallback, changed.fallback, changed.time_stretch) == (None, "why", 1.5)
    assert SolutionInfo() == SolutionInfo(time_stretch=1.0)


def test_the_demo_duration_is_unchanged_and_its_info_named(demo, curve):
    trajectory = time_scale(demo, curve)
    assert trajectory.duration == pytest.approx(0.4672450988, abs=5e-11)
    info = trajectory.solution.info
    assert isinstance(info, SolutionInfo)
    assert info.method_requested == "auto" and info.fallback is None
    assert info.time_stretch >= 1.0
    assert info.steps == len(trajectory.solution.sigma) - 1
    assert info.error_estimate > 0 and info.run_time > 0 and info.grid_points >= 8
    assert isinstance(info.switching_points, tuple)
    assert all(isinstance(p, SwitchingPoint) for p in info.switching_points)
    assert isinstance(info.control_switches, tuple)


@pytest.mark.parametrize("method", ["integration", "reachability", "dynamic_programming"])
def test_each_method_fills_its_fields(demo, curve, method):
    options = {"n_sigma": 60, "n_velocity": 240} if method == "dynamic_programming" else {}
    trajectory = time_scale(demo, curve, method=method, gridpoints=200, **options)
    info = trajectory.solution.info
    assert isinstance(info, SolutionInfo)
    assert info.method_requested == method and info.fallback is None
    assert info.time_stretch >= 1.0
    if info.time_stretch > 1.0:
        assert info.duration_unstretched == pytest.approx(trajectory.duration
                                                          / info.time_stretch, rel=1e-9)
    else:
        assert info.duration_unstretched is None
    if method == "integration":
        assert info.steps > 0 and info.error_estimate > 0 and info.solve_time is None
    elif method == "reachability":
        assert info.scheme == "interpolation" and info.solve_time >= 0
        assert info.continuous_iterations >= 0 and info.steps is None
    else:
        assert (info.n_sigma, info.n_velocity) == (60, 240) and info.solve_time >= 0
        assert info.scheme is None


def test_the_mapping_access_is_deprecated_but_works():
    info = SolutionInfo(time_stretch=1.25, method_requested="auto")
    with pytest.warns(DeprecationWarning):
        assert info["time_stretch"] == 1.25
    with pytest.warns(DeprecationWarning):
        assert info.get("fallback", "none") == "none"
    with pytest.warns(DeprecationWarning):
        assert info.get("not_a_field") is None
    with pytest.warns(DeprecationWarning), pytest.raises(KeyError):
        info["fallback"]
    with pytest.warns(DeprecationWarning):
        assert "method_requested" in info and "fallback" not in info


def test_switching_points_are_named_and_frozen(demo):
    wavy = CoordinationCurve.from_expression("s1+0.15*sin(2*pi*s1)")
    points = time_scale(demo, wavy, method="integration").solution.info.switching_points
    assert points and all(isinstance(p, SwitchingPoint) for p in points)
    assert [p.sigma for p in points] == sorted(p.sigma for p in points)
    kinds = {"tangent", "discontinuity", "zero_inertia", "velocity_limit"}
    for p in points:
        assert 0 < p.sigma < 1 and p.x > 0 and p.kind in kinds
        assert isinstance(p.sigma, float) and isinstance(p.x, float)
    point = points[0]
    with pytest.raises(dataclasses.FrozenInstanceError):
        point.kind = "tangent"  # type: ignore[misc]
    assert point == SwitchingPoint(point.sigma, point.x, point.kind)
    with pytest.warns(DeprecationWarning):
        assert point["kind"] == point.kind
    with pytest.warns(DeprecationWarning), pytest.raises(KeyError):
        point["speed"]
