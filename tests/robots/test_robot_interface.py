"""The robot interface: the planar arm and the URDF arm answer the same questions alike."""

from __future__ import annotations

import numpy as np
import pytest

from coordspace.io import demo_scenario_path, load_scenario
from coordspace.robots import PlanarArm, UrdfArm, load_model
from coordspace.robots.protocol import Robot


@pytest.fixture(scope="module")
def arms():
    planar = load_scenario(demo_scenario_path()).robots[0].arm
    return planar, load_model("scara")


def test_both_kinds_of_arm_are_robots(arms):
    planar, urdf = arms
    assert isinstance(planar, PlanarArm) and isinstance(urdf, UrdfArm)
    assert isinstance(planar, Robot) and isinstance(urdf, Robot)
    assert isinstance(load_model("ur5e"), Robot)


def test_the_scara_urdf_answers_as_the_planar_arm(arms):
    """Capsules (the planar links at z = 0), radii and path torques agree to 1e-9."""
    planar, urdf = arms
    rng = np.random.default_rng(5)
    q = rng.uniform(-2.5, 2.5, (200, 2))
    dq, ddq = rng.normal(size=(200, 2)), rng.normal(size=(200, 2))
    np.testing.assert_allclose(urdf.capsule_points(q), planar.capsule_points(q), atol=1e-9)
    np.testing.assert_allclose(urdf.capsule_radii, planar.capsule_radii, atol=0)
    for a, b in zip(urdf.coefficients(q, dq, ddq), planar.coefficients(q, dq, ddq),
                    strict=True):
        np.testing.assert_allclose(a, b, atol=1e-9)
    np.testing.assert_allclose(urdf.inverse_dynamics(q, dq, ddq),
                               planar.inverse_dynamics(q, dq, ddq), atol=1e-9)


def test_planar_capsules_follow_the_links(arms):
    planar, _ = arms
    q = np.array([[0.3, -1.1]])
    ends = planar.capsule_points(q)[0]
    pts = planar.forward_kinematics(q)[0]
    np.testing.assert_array_equal(ends[:, :, :2], np.stack((pts[:-1], pts[1:]), axis=1))
    np.testing.assert_array_equal(ends[:, :, 2], 0.0)
