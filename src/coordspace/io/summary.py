"""Plain-text summaries of a scenario, as printed by ``coordspace check``."""

from __future__ import annotations

import math

import numpy as np

from coordspace.paths.blends import Blend, BlendedPath
from coordspace.scenario import RobotTask, Scenario

__all__ = ["blend_summary", "robot_summary", "scenario_summary"]


def _fmt_s(values: np.ndarray) -> str:
    return ", ".join(f"{v:.4f}" for v in values) if len(values) else "none"


def _pt(point: tuple[float, float]) -> str:
    return f"({point[0]:.4f}, {point[1]:.4f}) m"


def blend_summary(blended: BlendedPath) -> list[str]:
    """Lines describing the corner blends of a path: one per blend and per kept corner.

    A corner is named by its point k of the original path: waypoint k, or the end of move k − 1.
    """
    count = len(blended.blends)
    lines = [f"  blends (blend_radius {blended.radius:g} m): "
             f"{count if count else 'none, the path has no corners to blend'}"]
    items = sorted([*blended.blends, *blended.kept], key=lambda item: item.index)
    for item in items:
        head = (f"    corner at point {item.index} {_pt(item.point)}, "
                f"turn {math.degrees(abs(item.turn_angle)):.1f}°: ")
        if isinstance(item, Blend):
            radius = f"radius {item.effective_radius:.4f} m"
            if item.clipped:
                radius = (f"radius clipped to {item.effective_radius:.4f} m (at most half of "
                          "each adjacent piece)")
            lines.append(f"{head}{radius}, arc for s = {item.s_start:.4f} to {item.s_end:.4f}, "
                         f"passing {item.deviation * 1000:.2f} mm from the corner")
        else:
            lines.append(f"{head}kept as a corner at s = {item.s:.4f} ({item.reason}); the "
                         "robot stops there")
    return lines


def robot_summary(index: int, task: RobotTask) -> list[str]:
    """Lines describing one robot and its path."""
    arm, jp = task.arm, task.joint_path
    inner, outer = arm.reach
    margin, s_margin = jp.singularity_margin
    lines = [
        f"robot {index + 1} ({arm.name}): {arm.n_joints} links, base ({arm.base[0]:g}, "
        f"{arm.base[1]:g}) m, base angle {arm.base_angle:g} rad, elbow {arm.elbow}",
        f"  path: {len(task.path.pieces)} piece(s), length {task.path.length:.4f} m, "
        f"corners at s = {_fmt_s(jp.corners)}",
    ]
    if task.blended is not None:
        lines += blend_summary(task.blended)
    lines += [
        f"  reach margin: {jp.reach_margin:.4f} m (reachable {inner:g} m ≤ r ≤ {outer:g} m)",
        f"  singularity margin: min |sin θ2| = {margin:.4f} at s = {s_margin:.4f}",
    ]
    ranges = jp.joint_ranges()
    limits = arm.joint_limits
    for j, (lo, hi) in enumerate(ranges):
        lim = ""
        if limits is not None:
            lim = f", limits [{limits[j][0]:.4f}, {limits[j][1]:.4f}] rad"
        lines.append(
            f"  joint {j + 1} range: [{lo:.4f}, {hi:.4f}] rad "
            f"([{math.degrees(lo):.1f}°, {math.degrees(hi):.1f}°]){lim}"
        )
    if task.path_speed_limit is not None:
        lines.append(f"  path speed limit: {task.path_speed_limit:g} m/s")
    return lines


def scenario_summary(scenario: Scenario) -> str:
    """The summary of a scenario, one robot after the other."""
    lines = [
        f"scenario: {scenario.name}",
        f"  gravity {scenario.gravity:g} m/s², safety margin {scenario.safety_margin:g} m",
    ]
    for i, task in enumerate(scenario.robots):
        lines += robot_summary(i, task)
    return "\n".join(lines)
