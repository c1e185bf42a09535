"""Exact distance from points to a tool path of lines and arcs, 2-D or 3-D."""

from __future__ import annotations

import math

import numpy as np

from coordspace.paths.cartesian import CartesianPath
from coordspace.paths.pieces import Arc, Line
from coordspace.paths.pieces3d import Arc3D, Line3D
from coordspace.verify.tool import follows_orientation, path_rows, rotation_angle, tool_positions

__all__ = ["distance_to_path", "drift_distances"]


def _to_segment(a: np.ndarray, b: np.ndarray, points: np.ndarray) -> np.ndarray:
    d = b - a
    t = np.clip((points - a) @ d / (d @ d), 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * d - points, axis=1)


def _to_arc(arc: Arc, points: np.ndarray) -> np.ndarray:
    rel = points - np.asarray(arc.center)
    angle = np.arctan2(rel[:, 1], rel[:, 0])
    # angular offset from the start in the sweep's direction, in [0, 2π)
    offset = np.mod(angle - arc.start_angle if arc.sweep > 0 else arc.start_angle - angle,
                    2 * math.pi)
    inside = offset <= abs(arc.sweep)
    radial = np.abs(np.hypot(rel[:, 0], rel[:, 1]) - arc.radius)
    ends = np.minimum(np.linalg.norm(points - np.asarray(arc.start), axis=1),
                      np.linalg.norm(points - np.asarray(arc.end), axis=1))
    return np.where(inside, radial, ends)


def _to_arc_3d(arc: Arc3D, points: np.ndarray) -> np.ndarray:
    """Distance from points (N, 3) to a 3-D arc, (N,).

    The nearest point of the full circle lies along the point's projection onto the arc's
    plane; within the sweep it is the arc's, else the nearer end is (the distance to the
    circle grows monotonically from that point to its antipode). A point on the axis is at
    the same distance from every point of the circle.
    """
    rel = points - arc.center
    x, y = rel @ arc.e1, rel @ arc.e2
    height = rel @ np.cross(arc.e1, arc.e2)
    angle = np.arctan2(y, x)
    offset = np.mod(angle - arc.start_angle if arc.sweep > 0 else arc.start_angle - angle,
                    2 * math.pi)
    inside = offset <= abs(arc.sweep)
    circle = np.hypot(np.hypot(x, y) - arc.radius, height)
    ends = np.minimum(np.linalg.norm(points - arc.start, axis=1),
                      np.linalg.norm(points - arc.end, axis=1))
    return np.where(inside, circle, ends)


def _to_piece(piece, points: np.ndarray) -> np.ndarray:
    if isinstance(piece, Arc3D):
        return _to_arc_3d(piece, points)
    if isinstance(piece, Arc):
        return _to_arc(piece, points)
    if isinstance(piece, (Line, Line3D)):
        return _to_segment(np.asarray(piece.start, dtype=float),
                           np.asarray(piece.end, dtype=float), points)
    raise TypeError(f"not a path piece: {type(piece).__name__}")


def distance_to_path(path: CartesianPath, points: np.ndarray) -> np.ndarray:
    """Euclidean distance [m] from each point to the nearest point of ``path``.

    Exact per piece: the clamped projection onto each line, and for each arc the distance to
    its circle where the point's angle (in the arc's plane) lies within the arc's sweep,
    else to the nearer end point.

    Args:
        path: The path: a 2-D :class:`~coordspace.paths.CartesianPath` or a 3-D
            :class:`~coordspace.paths.path3d.Path3D`.
        points: Points [m], shape (N, 2) or (N, 3), the path's dimension.

    Returns:
        Distances [m], shape (N,).
    """
    dim = 3 if isinstance(path.pieces[0], (Line3D, Arc3D)) else 2
    points = np.asarray(points, dtype=float).reshape(-1, dim)
    best = np.full(len(points), np.inf)
    for piece in path.pieces:
        best = np.minimum(best, _to_piece(piece, points))
    return best


def drift_distances(task, robot, q: np.ndarray
                    ) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """How far a simulated motion's tool is from its path and from the planned tool.

    The rows the path does not fix (a SCARA's tool height, :mod:`coordspace.verify.tool`)
    are the arm's own: they are compared at the plan's own offset from the path at the same
    instant.

    Args:
        task: The robot's task (arm and path).
        robot: The planned samples (s, q).
        q: The simulated joint angles at the same instants [rad], (N, n).

    Returns:
        The distance from the path [m] (N,), from the planned tool [m] (N,), and for an arm
        that follows its path's orientation the angle from the planned TCP rotation [rad]
        (N,), else None.
    """
    arm = task.arm
    simulated, planned = tool_positions(arm, q), tool_positions(arm, robot.q)
    offset = planned - np.asarray(task.path.position(robot.s))
    offset[:, list(path_rows(arm))] = 0.0
    rotation = None
    if follows_orientation(arm):
        rotation = rotation_angle(arm.tcp_pose(robot.q).rotation, arm.tcp_pose(q).rotation)
    return (distance_to_path(task.path, simulated - offset),
            np.linalg.norm(simulated - planned, axis=1), rotation)
