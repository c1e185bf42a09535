"""The SCARA as a URDF along the demo's paths gives the planar model's θ, θ′, θ″ and torques.

An arm of 2 joints follows its tool's x and y (its task rows); the planar model's analytic
inverse kinematics and exact derivatives are the independent reference.
"""

from __future__ import annotations

import numpy as np
import pytest

from coordspace.io import demo_scenario_path, load_scenario
from coordspace.paths import Path3D
from coordspace.paths.joint3d import UrdfArmPath
from coordspace.robots import load_model


@pytest.mark.parametrize("robot", [0, 1])
def test_the_scara_urdf_follows_the_demo_path_as_the_planar_arm(robot):
    task = load_scenario(demo_scenario_path()).robots[robot]
    planar, jp = task.arm, task.joint_path
    urdf = load_model("scara", base={"xyz": [planar.base[0], planar.base[1], 0.0],
                                     "rpy": [0.0, 0.0, planar.base_angle]})
    pts = [task.path.pieces[0].start] + [piece.end for piece in task.path.pieces]
    path = Path3D.from_waypoints([[x, y, 0.0] for x, y in pts])
    s = np.linspace(0.0, 1.0, 401)
    ours = UrdfArmPath(urdf, path, jp.evaluate(0.0).q).evaluate(s)
    ref = jp.evaluate(s)
    np.testing.assert_allclose(ours.q, ref.q, atol=1e-9)
    np.testing.assert_allclose(ours.dq, ref.dq, atol=1e-9)
    np.testing.assert_allclose(ours.ddq, ref.ddq, atol=1e-8)
    # the torques of a path motion (ṡ = 1.3, s̈ = -0.7) by each model's dynamics
    sd, sdd = 1.3, -0.7
    tau_urdf = urdf.inverse_dynamics(ours.q, ours.dq * sd, ours.ddq * sd**2 + ours.dq * sdd)
    tau_planar = planar.inverse_dynamics(ref.q, ref.dq * sd, ref.ddq * sd**2 + ref.dq * sdd)
    np.testing.assert_allclose(tau_urdf, tau_planar, atol=1e-8)
