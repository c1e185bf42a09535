"""Waypoints of a coordination curve: their checks, and the polyline through them.

Used by :meth:`~coordspace.curves.CoordinationCurve.from_waypoints` and
:meth:`~coordspace.curves.CoordinationCurve.from_spline`.
"""

from __future__ import annotations

import math
import numbers
from decimal import ROUND_FLOOR, Decimal

import numpy as np

from coordspace.exceptions import CurveError
from coordspace.paths import Arc, Line

__all__ = ["CORNER_ANGLE", "ENDPOINT_TOLERANCE", "check_points", "check_radius",
           "format_points", "polyline_pieces", "repr_points"]

#: Accepted error of the first and last points (then snapped), and of f(0) = 0, f(1) = 1.
ENDPOINT_TOLERANCE = 1e-9
#: Turn [rad] of the tangent below which a waypoint is not a corner.
CORNER_ANGLE = 1e-9
#: Shortest line (in the (s1, s2) plane) kept between two blends; shorter ones are
#: dropped, leaving a gap of at most this (a line's direction comes from its end points, so
#: a much shorter one would have a direction off by rounding / length).
_SHORTEST_LINE = 1e-10


def check_points(points: object) -> np.ndarray:
    """Points (K, 2) from (0, 0) to (1, 1), non-decreasing, consecutive ones distinct."""
    try:
        pts = np.array(points, dtype=float)
    except (TypeError, ValueError) as exc:
        raise CurveError("points", points, "must be a list of (s1, s2) pairs") from exc
    if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
        expected = "must be at least two (s1, s2) pairs, of shape (K, 2) with K ≥ 2"
        raise CurveError("points", points, expected,
                         message=f"{expected}, got shape {pts.shape}")
    if not np.all(np.isfinite(pts)):
        k = int(np.flatnonzero(~np.all(np.isfinite(pts), axis=1))[0])
        raise CurveError(f"points[{k}]", tuple(float(c) for c in pts[k]), "must be finite")
    for k, target in ((0, 0.0), (len(pts) - 1, 1.0)):
        if np.max(np.abs(pts[k] - target)) > ENDPOINT_TOLERANCE:
            raise CurveError(f"points[{k}]", tuple(float(c) for c in pts[k]),
                             f"the {'first' if target == 0 else 'last'} point must be "
                             f"({target:g}, {target:g})")
        pts[k] = target
    for k, point in enumerate(pts):
        if np.any(point < 0) or np.any(point > 1):
            raise CurveError(f"points[{k}]", tuple(float(c) for c in point),
                             "must lie in the unit square [0, 1]²")
    for k in range(1, len(pts)):
        point = tuple(float(c) for c in pts[k])
        for j in (0, 1):
            if pts[k, j] < pts[k - 1, j]:
                raise CurveError(
                    f"points[{k}]", point, f"s{j + 1} ≥ {pts[k - 1, j]:.6g}",
                    message=f"s{j + 1} decreases from {pts[k - 1, j]:.6g} at points[{k - 1}] "
                            f"to {pts[k, j]:.6g} at points[{k}] = ({point[0]:.6g}, "
                            f"{point[1]:.6g}); a coordination curve must be non-decreasing "
                            "in both s1 and s2")
        if np.array_equal(pts[k], pts[k - 1]):
            raise CurveError(f"points[{k}]", point, f"must differ from points[{k - 1}]")
    return pts


def check_radius(radius: object) -> float:
    """A blend radius ≥ 0 as a float."""
    if isinstance(radius, bool) or not isinstance(radius, numbers.Real):
        raise CurveError("blend_radius", radius, "must be a number ≥ 0")
    radius = float(radius)
    if not (math.isfinite(radius) and radius >= 0):
        raise CurveError("blend_radius", radius, "must be a finite number ≥ 0")
    return radius


def polyline_pieces(pts: np.ndarray, radius: float) -> tuple[list[Line | Arc], np.ndarray]:
    """Lines through ``pts``, with corners replaced by arcs of ``radius`` when > 0.

    Returns:
        The pieces, and the turn [rad] at each point, shape (K,) (0 at the ends, and where
        it is below :data:`CORNER_ANGLE`).
    """
    steps = np.diff(pts, axis=0)
    lengths = np.hypot(steps[:, 0], steps[:, 1])
    units = steps / lengths[:, None]
    # tangent length r tan(φ/2) at each waypoint, φ the turn there (0 at the ends)
    turn = np.zeros(len(pts))
    for i in range(1, len(pts) - 1):
        a, b = units[i - 1], units[i]
        turn[i] = math.atan2(abs(a[0] * b[1] - a[1] * b[0]), float(a @ b))
    turn[turn <= CORNER_ANGLE] = 0.0
    half = np.tan(turn / 2) if radius > 0 else np.zeros(len(pts))
    need = radius * (half[:-1] + half[1:])
    over = np.flatnonzero(need > lengths * (1 + 1e-12))
    if len(over):
        k = int(over[0])
        sums = half[:-1] + half[1:]
        fits = _round_down(float(np.min(lengths[sums > 0] / sums[sums > 0])))
        at = [f"points[{i}]" for i in (k, k + 1) if half[i] > 0]
        blends = (f"blends at {at[0]} and {at[1]} need" if len(at) == 2
                  else f"blend at {at[0]} needs")
        raise CurveError(
            "blend_radius", radius, f"must be at most {fits:.6g}",
            message=f"the {blends} {need[k]:.6g} of the segment from "
                    f"points[{k}] to points[{k + 1}], which is only {lengths[k]:.6g} long; "
                    f"blends must not overlap, so blend_radius must be at most {fits:.6g}, "
                    f"got {radius!r}")
    pieces: list[Line | Arc] = []
    here = pts[0]
    for i in range(1, len(pts)):
        t = radius * half[i] if i < len(pts) - 1 else 0.0
        a = units[i - 1]
        entry = pts[i] - t * a
        if radius == 0 or math.dist(here, entry) > _SHORTEST_LINE:
            pieces.append(Line(tuple(here), tuple(entry)))
        here = entry
        if t > 0:
            b = units[i]
            sign = math.copysign(1.0, a[0] * b[1] - a[1] * b[0])
            center = entry + radius * sign * np.array([-a[1], a[0]])
            start = math.atan2(entry[1] - center[1], entry[0] - center[0])
            pieces.append(Arc(tuple(center), radius, start, sign * turn[i]))
            here = pts[i] + t * b
    return pieces, turn


def _round_down(x: float, digits: int = 6) -> float:
    """``x`` > 0 rounded down to ``digits`` significant digits (so that it still fits)."""
    exact = Decimal(repr(x))
    return float(exact.quantize(Decimal(1).scaleb(exact.adjusted() - digits + 1), ROUND_FLOOR))


def format_points(pts: np.ndarray) -> str:
    """(s1, s2) points (K, 2) as text for labels."""
    return ", ".join(f"({p[0]:.6g}, {p[1]:.6g})" for p in pts)


def repr_points(pts: np.ndarray) -> str:
    """(s1, s2) points (K, 2) as a Python literal for reprs."""
    return repr([(float(p[0]), float(p[1])) for p in pts])
