"""Certification in 3-D: soundness against 16× finer sampling on random two-UR5e cells."""

from __future__ import annotations

import numpy as np
import pytest

from coordspace.cspace import COLLIDING, FREE, CoordinationSpace, certify_cells
from coordspace.exceptions import CoordspaceError
from coordspace.io import scenario_from_dict

TOOL_DOWN = {"rpy": [float(np.pi), 0.0, 0.0]}


def _robot(name: str, base: list[float], yaw: float, a: list[float], b: list[float]) -> dict:
    return {"name": name, "model": "ur5e", "base": {"xyz": base, "rpy": [0.0, 0.0, yaw]},
            "configuration": {"shoulder": "left", "elbow": "up", "wrist": "noflip"},
            "path_speed_limit": 1.0,
            "path": {"orientation": TOOL_DOWN, "waypoints": [a, b]}}


def random_cells(seed: int, count: int):
    """Random valid two-UR5e cells: bases facing each other, tool paths crossing near the middle."""
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        gap = rng.uniform(0.85, 1.1)
        mid = np.array([gap / 2 + rng.uniform(-0.05, 0.05), rng.uniform(-0.1, 0.1)])
        half = rng.uniform(0.2, 0.35, 2)
        angle = rng.uniform(0.6, 1.2, 2) * np.array([1.0, -1.0])
        ends = []
        for k, z in enumerate(rng.uniform(0.12, 0.32, 2)):
            u = np.array([np.sin(angle[k]), np.cos(angle[k])]) * half[k]
            ends.append(([*(mid - u), z], [*(mid + u), z]))
        data = {"name": f"random-{seed}", "safety_margin": 0.02,
                "robots": [_robot("left", [0.0, 0.0, 0.0], 0.0, *ends[0]),
                           _robot("right", [float(gap), 0.0, 0.0], float(np.pi), *ends[1])]}
        try:
            sc = scenario_from_dict(data)
            sc.joint_paths  # noqa: B018 - validate now
        except CoordspaceError:
            continue
        out.append(sc)
    return out


@pytest.mark.parametrize("seed", [31, 32])
def test_free_cells_hold_no_collision_at_16x_finer_sampling_in_3d(seed):
    free = colliding = 0
    for sc in random_cells(seed, 2):
        space = CoordinationSpace(sc)
        dmap = space.distance_map(25)
        cert = certify_cells(space, dmap, tolerance=1 / 400)
        fine = space.distance_map(24 * 16 + 1)
        for i in range(24):
            for j in range(24):
                block = np.s_[16 * i:16 * i + 17, 16 * j:16 * j + 17]
                if cert.status[i, j] == FREE:
                    free += 1
                    assert not fine.collision[block].any(), (seed, i, j)
                    assert cert.lower_bound[i, j] <= fine.distance[block].min() + 1e-12
                elif cert.status[i, j] == COLLIDING:
                    colliding += 1
                    assert (fine.collision[block].any()
                            or dmap.distance[i:i + 2, j:j + 2].min() <= sc.safety_margin)
    assert free > 0 and colliding > 0  # the cells have both kinds: the check can fail
