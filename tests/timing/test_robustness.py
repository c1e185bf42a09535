"""The exact method on many random scenarios: it succeeds, it is exact, and auto never fails.

Seeded random two-SCARA scenarios (masses, torque and velocity limits, path-speed limits,
polylines of 2–4 waypoints) along each robot's solo curve, the diagonal and s2 = s1**2. A
failure of the integration here is a bug (reachability finds these motions), and so is a
slowdown above 1e-6 after it (the stages are exact to ~1e-7).
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from coordspace.exceptions import CoordspaceError
from coordspace.io import demo_scenario_path, scenario_from_dict
from coordspace.planning.solo import SoloCurve
from coordspace.timing import CoordinationCurve, CoupledSystem, InfeasibleError, time_scale
from coordspace.timing import timescale as timescale_module
from coordspace.timing.integration import solve_integration

with open(demo_scenario_path(), encoding="utf-8") as _fh:
    DEMO = yaml.safe_load(_fh)


def _polyline(rng, base, angle, count):
    for _ in range(1000):
        r = rng.uniform(0.4, 0.8, count)
        phi = angle + rng.uniform(-0.6, 0.6, count)
        pts = np.asarray(base) + np.stack((r * np.cos(phi), r * np.sin(phi)), axis=1)
        if np.all(np.linalg.norm(np.diff(pts, axis=0), axis=1) > 0.08):
            return pts.round(4).tolist()
    raise AssertionError("no polyline")


def random_scenario(seed):
    rng = np.random.default_rng(seed)
    while True:
        data = copy.deepcopy(DEMO)
        data["robots"][1]["base"] = [2.5, 0.0]
        data["robots"][1]["base_angle"] = float(np.pi)
        for r, robot in enumerate(data["robots"]):
            scale = rng.uniform(0.5, 2.0)
            robot["torque_limits"] = [25.0 * scale, 7.0 * scale]
            robot["joint_velocity_limits"] = rng.uniform(2.5, 10.0, 2).round(2).tolist()
            robot["path_speed_limit"] = round(float(rng.uniform(1.0, 5.0)), 2)
            for link in robot["links"]:
                link["mass"] = float(link["mass"] * rng.uniform(0.5, 2.0))
            base, angle = ((0.0, 0.0), 0.0) if r == 0 else ((2.5, 0.0), np.pi)
            robot["path"] = {"waypoints": _polyline(rng, base, angle, int(rng.integers(2, 5)))}
        try:
            return scenario_from_dict(data)
        except CoordspaceError:
            continue


CURVES = {"robot 1 alone": SoloCurve(0), "robot 2 alone": SoloCurve(1),
          "diagonal": CoordinationCurve.diagonal(),
          "square": CoordinationCurve.from_expression("s1**2")}


@pytest.mark.parametrize("seed", range(12))
def test_the_exact_method_succeeds_and_needs_no_slowdown(seed):
    scenario = random_scenario(seed)
    for name, curve in CURVES.items():
        solution = solve_integration(CoupledSystem(scenario, curve))  # must not raise
        assert solution.sigma[0] == 0.0 and solution.sigma[-1] == 1.0, name
        default = time_scale(scenario, curve)
        assert default.method == "integration" and default.solution.info.fallback is None
        assert default.audit().passed, (name, default.audit())
        assert default.solution.info.time_stretch - 1.0 <= 1e-6, name
        # against an independent method: the discretised TOPP-RA is slower, and not by much
        grid = time_scale(scenario, curve, method="reachability", gridpoints=2000)
        assert default.duration <= grid.duration * (1 + 1e-9), name
        assert grid.duration <= default.duration * 1.01, name


def test_auto_falls_back_when_the_exact_method_fails(monkeypatch, caplog):
    scenario = random_scenario(0)
    curve = CoordinationCurve.from_expression("s1**2")

    def broken(system, **kwargs):
        raise InfeasibleError("a numerical failure", 0.0, 0.0, 0.0, "limits")

    monkeypatch.setattr("coordspace.timing.integration.solve_integration", broken)
    with caplog.at_level("WARNING", logger=timescale_module.__name__):
        tr = time_scale(scenario, curve)
    assert tr.method == "reachability" and tr.audit().passed
    assert "integration failed" in tr.solution.info.fallback
    assert "used reachability" in caplog.text
    with pytest.raises(InfeasibleError):  # asked for by name: no fallback
        time_scale(scenario, curve, method="integration")
