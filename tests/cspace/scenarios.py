"""Scenario builders shared by the coordination-space tests."""

from __future__ import annotations

import numpy as np

from coordspace import CartesianPath, Link, PlanarArm, RobotTask, Scenario
from coordspace.exceptions import CoordspaceError


def two_arm_scenario(base2, angle2, a1, b1, a2, b2, *, margin=0.0, radii=(0.03, 0.025),
                     elbows=("positive", "positive"), lengths=(0.5, 0.4)):
    def arm(name, base, angle, elbow):
        return PlanarArm(
            links=(Link(lengths[0], 4.0, radius=radii[0]), Link(lengths[1], 2.0, radius=radii[1])),
            torque_limits=(25.0, 7.0), base=base, base_angle=angle, elbow=elbow, name=name)

    r1 = RobotTask(arm("left", (0.0, 0.0), 0.0, elbows[0]), CartesianPath.from_waypoints([a1, b1]))
    r2 = RobotTask(arm("right", base2, angle2, elbows[1]), CartesianPath.from_waypoints([a2, b2]))
    sc = Scenario((r1, r2), safety_margin=margin)
    sc.joint_paths  # noqa: B018 - validate now
    return sc


def random_scenarios(seed: int, count: int, margin: float = 0.0):
    """Random valid two-SCARA scenarios with crossing-ish straight paths."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        x = rng.uniform(0.4, 0.75) * np.array([np.cos(t := rng.uniform(-1, 1)), np.sin(t)])
        ph = rng.uniform(0, 2 * np.pi)
        base2 = x + rng.uniform(0.35, 0.8) * np.array([np.cos(ph), np.sin(ph)])
        if np.linalg.norm(base2) < 0.5:
            continue
        d1, d2 = rng.uniform(0, 2 * np.pi, 2)
        l1, l2 = rng.uniform(0.3, 0.6, 2)
        c1, c2 = rng.uniform(0.3, 0.7, 2)
        u1, u2 = np.array([np.cos(d1), np.sin(d1)]), np.array([np.cos(d2), np.sin(d2)])
        try:
            sc = two_arm_scenario(tuple(base2), float(np.arctan2(-base2[1], -base2[0])),
                                  x - c1 * l1 * u1, x + (1 - c1) * l1 * u1,
                                  x - c2 * l2 * u2, x + (1 - c2) * l2 * u2, margin=margin,
                                  elbows=tuple(rng.choice(["positive", "negative"], 2)))
        except CoordspaceError:
            continue
        out.append(sc)
    return out
