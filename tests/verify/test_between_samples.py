"""Limits between samples: the Hermite interpolant's own error at an acceleration jump.

A velocity-limit arc that a bang arc meets inside a step makes the Hermite velocity overshoot
the true one by up to h |Δq̈| / 12: a fixed 1e-3 failed correct plans at 1000 Hz (1.4e-3 of
a path-speed limit, found by the plan → verify property test). The audit takes that error
off between samples; at the samples nothing changes.
"""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import yaml

from coordspace.io import demo_scenario_path, load_scenario
from coordspace.io.exports import write_csv
from coordspace.timing import CoordinationCurve, time_scale
from coordspace.verify import audit_limits, load_plan, verify_plan
from coordspace.verify.limits import JUMP_OVERSHOOT


def test_the_hermite_velocity_error_across_one_jump_is_at_most_h_over_12():
    """True velocity piecewise linear with one kink (the acceleration jumps by 1 at θ = s of
    a unit step); the cubic Hermite through the ends' q and q̇ misses it by at most 1/12."""
    theta = np.linspace(0.0, 1.0, 2001)[:, None]
    s = np.linspace(0.0, 1.0, 2001)[None, :]
    true = np.clip(theta - s, 0.0, None)  # ∫ of the jump: v(θ) − the linear part
    d = -(1 - s) * s / 2  # mean(v) − (v0 + v1)/2
    hermite = (1 - s) * theta + 6 * d * theta * (1 - theta)
    error = np.abs(hermite - true)
    assert error.max() == pytest.approx(JUMP_OVERSHOOT, rel=1e-6)
    i, j = np.unravel_index(np.argmax(error), error.shape)
    assert theta[i, 0] == pytest.approx(s[0, j])  # at the jump, (3 ± √3)/6 of the step
    assert min(theta[i, 0], 1 - theta[i, 0]) == pytest.approx((3 - np.sqrt(3)) / 6, abs=1e-3)


@pytest.fixture(scope="module")
def binding(tmp_path_factory):
    """The demo with velocity limits [3, 4] rad/s that bind, its exact plan at 250 Hz."""
    data = yaml.safe_load(demo_scenario_path().read_text())
    for robot in data["robots"]:
        robot["joint_velocity_limits"] = [3.0, 4.0]
    folder = tmp_path_factory.mktemp("binding") / "plan"
    folder.mkdir()
    (folder / "scenario.yaml").write_text(yaml.safe_dump(data))
    scenario = load_scenario(folder / "scenario.yaml")
    trajectory = time_scale(scenario, CoordinationCurve.from_expression("s1**2"))
    write_csv(folder / "trajectory.csv", trajectory.sample(250.0))
    (folder / "summary.json").write_text(json.dumps({"rate_hz": 250.0}))
    return folder


def test_a_binding_velocity_limit_passes_between_samples(binding):
    audit = audit_limits(load_plan(binding))
    velocity = audit.by_kind("velocity")
    assert velocity.sample_ratio == pytest.approx(1.0, abs=1e-6)  # on the limit
    assert velocity.ratio > 1.001  # the raw Hermite overshoot, which a fixed 1e-3 failed
    assert velocity.between_ratio <= 1.0 + 1e-5  # less the interpolant's own error
    assert audit.passed
    report = verify_plan(binding)
    assert report.passed, report.reasons


def test_a_velocity_over_its_limit_at_a_sample_still_fails(binding, tmp_path):
    folder = tmp_path / "plan"
    shutil.copytree(binding, folder)
    path = folder / "trajectory.csv"
    header = path.read_text().splitlines()[0].split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    columns = [header.index(f"r{r}_dq{j}") for r in (1, 2) for j in (1, 2)]
    ratio = np.abs(data[:, columns]) / np.array([3.0, 4.0, 3.0, 4.0])
    k = int(np.argmax(ratio.max(axis=1)))  # a sample on the limit
    data[k, columns] *= 1.001
    np.savetxt(path, data, delimiter=",", header=",".join(header), comments="", fmt="%.17g")
    audit = audit_limits(load_plan(folder))
    assert not audit.passed
    assert audit.by_kind("velocity").sample_ratio > 1.0009
