"""Exact distance from points to a Cartesian path of lines and arcs."""

from __future__ import annotations

import math

import numpy as np

from coordspace.paths.cartesian import CartesianPath
from coordspace.paths.pieces import Arc, Line

__all__ = ["distance_to_path"]


def _to_line(line: Line, points: np.ndarray) -> np.ndarray:
    a = np.asarray(line.start)
    d = np.asarray(line.end) - a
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


def distance_to_path(path: CartesianPath, points: np.ndarray) -> np.ndarray:
    """Euclidean distance [m] from each point to the nearest point of ``path``.

    Exact per piece: the clamped projection onto each line, the radial distance to each arc
    where the point's angle lies within the arc's sweep (else the nearer end point).

    Args:
        path: The path.
        points: Points [m], shape (N, 2).

    Returns:
        Distances [m], shape (N,).
    """
    points = np.asarray(points, dtype=float).reshape(-1, 2)
    best = np.full(len(points), np.inf)
    for piece in path.pieces:
        dist = _to_line(piece, points) if isinstance(piece, Line) else _to_arc(piece, points)
        best = np.minimum(best, dist)
    return best
