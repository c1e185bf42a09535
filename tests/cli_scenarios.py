"""Scenario files the CLI tests share."""

from __future__ import annotations

from pathlib import Path

import yaml

from coordspace.io import demo_scenario_path


def swap_scenario(folder: Path) -> Path:
    """The demo's arms swapping places head-on: a true deadlock (no monotone free curve)."""
    data = yaml.safe_load(demo_scenario_path().read_text())
    data["coordination"] = "auto"
    left, right = data["robots"]
    left.update(base=[0.0, 0.0], base_angle=0.0, elbow="positive",
                path={"waypoints": [[-0.3, 0.5], [0.3, 0.5]]})
    right.update(base=[0.0, 1.0], base_angle=-1.5707963267948966, elbow="negative",
                 path={"waypoints": [[0.3, 0.5], [-0.3, 0.5]]})  # they swap places
    for robot in (left, right):
        robot.pop("joint_limits")
    path = folder / "swap.yaml"
    path.write_text(yaml.safe_dump(data))
    return path
