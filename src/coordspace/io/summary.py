"""Plain-text summaries of a scenario, as printed by ``coordspace check``."""

from __future__ import annotations

import math

import numpy as np

from coordspace.paths.blends import Blend, BlendedPath
from coordspace.scenario import RobotTask, Scenario

__all__ = ["blend_summary", "models_summary", "robot3d_summary", "robot_summary",
           "scenario_summary"]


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


#: Random configurations that estimate a 3-D arm's reach.
REACH_SAMPLES = 4096


def _shoulder(arm) -> np.ndarray:
    """The arm's shoulder [m], world frame.

    The origin at q = 0 of its first joint whose axis is not parallel to the first joint's
    (a UR's joint 2; a SCARA's joint 1).
    """
    q0 = np.zeros(arm.n_joints)
    axes = arm.tcp_jacobian(q0)[3:].T  # each joint's axis in the world
    j = next((k for k in range(1, arm.n_joints)
              if np.linalg.norm(np.cross(axes[0], axes[k])) > 1e-9), 0)
    return np.asarray(arm.frame_pose(q0, arm.joint_names[j]).position, dtype=float)


def _reach(arm, shoulder: np.ndarray) -> float:
    """The arm's reach [m]: the largest distance of its tool from its shoulder.

    Estimated from :data:`REACH_SAMPLES` seeded random configurations within the joint limits
    (±π where a joint has none): a lower bound of the true reach, within a few mm for a
    six-axis arm.
    """
    rng = np.random.default_rng(0)
    limits = np.array(arm.joint_limits if arm.joint_limits is not None
                      else [(-math.pi, math.pi)] * arm.n_joints, dtype=float)
    lo, hi = np.maximum(limits[:, 0], -math.pi), np.minimum(limits[:, 1], math.pi)
    q = rng.uniform(lo, hi, (REACH_SAMPLES, arm.n_joints))
    return float(np.max(np.linalg.norm(arm.tcp_pose(q).position - shoulder, axis=1)))


def robot3d_summary(index: int, task: RobotTask) -> list[str]:
    """Lines describing one arm from URDF and its 3-D tool path."""
    arm, jp, path = task.arm, task.joint_path, task.path
    xyz = arm.base[:3, 3]
    shoulder = _shoulder(arm)
    far = float(np.max(np.linalg.norm(path.evaluate(np.linspace(0.0, 1.0, 2001)).position
                                      - shoulder, axis=1)))
    reach = _reach(arm, shoulder)
    margin, s_margin = jp.singularity_margin
    lines = [
        f"robot {index + 1} ({arm.name}): {arm.n_joints} joints from {arm.urdf_path.name}, "
        f"tool frame {arm.tcp_frame}, base ({xyz[0]:g}, {xyz[1]:g}, {xyz[2]:g}) m",
        f"  path: {len(path.pieces)} piece(s), length {path.length:.4f} m, corners at "
        f"s = {_fmt_s(jp.corners)}",
        f"  reach: the path goes {far:.4f} m from the shoulder at most, the arm reaches "
        f"{reach:.4f} m (sampled; margin {reach - far:.4f} m)",
        f"  singularity margin: smallest singular value of the Jacobian {margin:.4g} at "
        f"s = {s_margin:.4f} (tolerance {task.singularity_tolerance:g})",
    ]
    ranges = jp.joint_ranges()
    for j, (lo, hi) in enumerate(ranges):
        lim = arm.joint_limits[j] if arm.joint_limits is not None else None
        bounds = "" if lim is None else f", limits [{lim[0]:.4f}, {lim[1]:.4f}] rad"
        lines.append(f"  joint {j + 1} ({arm.joint_names[j]}) range: [{lo:.4f}, {hi:.4f}] rad "
                     f"([{math.degrees(lo):.1f}°, {math.degrees(hi):.1f}°]){bounds}")
    lines.append(f"  capsules: {len(arm.capsules)}")
    for c in arm.capsules:
        a, b = (", ".join(f"{v:g}" for v in p) for p in (c.a, c.b))
        lines.append(f"    {c.frame}: ({a}) to ({b}) m, radius {c.radius:g} m")
    if task.path_speed_limit is not None:
        lines.append(f"  path speed limit: {task.path_speed_limit:g} m/s")
    return lines


def scenario_summary(scenario: Scenario) -> str:
    """The summary of a scenario, one robot after the other."""
    down = "−y" if scenario.dimension == 2 else "−z"
    lines = [
        f"scenario: {scenario.name} ({'planar' if scenario.dimension == 2 else '3-D'} arms)",
        f"  gravity {scenario.gravity:g} m/s² along {down}, safety margin "
        f"{scenario.safety_margin:g} m",
    ]
    for i, task in enumerate(scenario.robots):
        lines += robot_summary(i, task) if task.planar else robot3d_summary(i, task)
    return "\n".join(lines)


def models_summary() -> str:
    """The bundled robot models (``coordspace models``): name, joints, limits, URDF file."""
    from coordspace.robots.models import bundled_models, load_model, model_path

    lines = ["bundled robot models (use `model: NAME` in a scenario file):"]
    for name in bundled_models():
        arm = load_model(name)
        torque = ", ".join(f"{v:g}" for v in arm.torque_upper)
        lines += [f"  {name}: {arm.n_joints} revolute joints, tool frame {arm.tcp_frame}, "
                  f"{len(arm.capsules)} capsules, torque limits [{torque}] N m",
                  f"    {model_path(name)}"]
    return "\n".join(lines)
