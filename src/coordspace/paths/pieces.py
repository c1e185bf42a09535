"""Pieces of Cartesian paths: straight lines (MOVE L) and circular arcs (MOVE C).

Each piece is parameterised by its own arc length ℓ ∈ [0, length] and knows its distance
range from a point exactly (used for reach and singularity margins).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import PathError, short_repr

__all__ = ["Arc", "Line", "Piece", "arc_distance_ranges", "line_distance_ranges"]


def _point(p: object, name: str) -> tuple[float, float]:
    if (type(p) is tuple and len(p) == 2 and type(p[0]) is float and type(p[1]) is float
            and math.isfinite(p[0]) and math.isfinite(p[1])):
        return p  # the common case, without numpy
    arr = np.asarray(p, dtype=float)
    if arr.shape != (2,) or not np.all(np.isfinite(arr)):
        raise PathError(f"{name} must be a finite point [x, y] in metres, got {short_repr(p)}")
    return float(arr[0]), float(arr[1])


def line_distance_ranges(start: np.ndarray, end: np.ndarray, point: np.ndarray
                         ) -> tuple[np.ndarray, ...]:
    """Exact (min, max) distance of segments from ``point``, and the arc lengths ℓ of both.

    Args:
        start: Start points [m], shape (N, 2).
        end: End points [m], shape (N, 2), each different from its start.
        point: The point [m], shape (2,).

    Returns:
        dmin, dmax [m] and ℓ of the nearest and of the farthest point [m] (the start where
        both ends are as far), each of shape (N,).
    """
    d = end - start
    rel = point - start
    t = np.clip((rel[:, 0] * d[:, 0] + rel[:, 1] * d[:, 1]) / (d[:, 0] ** 2 + d[:, 1] ** 2),
                0.0, 1.0)
    near = start + t[:, None] * d - point
    dmin = np.hypot(near[:, 0], near[:, 1])
    d0 = np.hypot(rel[:, 0], rel[:, 1])
    far = end - point
    d1 = np.hypot(far[:, 0], far[:, 1])
    length = np.hypot(d[:, 0], d[:, 1])
    return dmin, np.maximum(d0, d1), t * length, np.where(d0 >= d1, 0.0, length)


def arc_distance_ranges(center: np.ndarray, radius: np.ndarray, start_angle: np.ndarray,
                        sweep: np.ndarray, point: np.ndarray) -> tuple[np.ndarray, ...]:
    """Exact (min, max) distance of arcs from ``point``, and the arc lengths ℓ of both.

    The candidates are the ends and the points of the arc on the line through its centre
    and ``point`` (the nearest and farthest points of the full circle), where they lie on
    the arc; of equally near (far) candidates, the first in that order.

    Args:
        center: Centres [m], shape (N, 2).
        radius: Radii [m], shape (N,).
        start_angle: Angles of the start points seen from the centres [rad], shape (N,).
        sweep: Signed sweeps [rad], shape (N,), 0 < |sweep| < 2π.
        point: The point [m], shape (2,).

    Returns:
        dmin, dmax [m] and ℓ of the nearest and of the farthest point [m], shapes (N,).
    """
    rel = point - center
    toward = np.arctan2(rel[:, 1], rel[:, 0])
    span = np.abs(sweep)
    forward = sweep > 0
    two_pi = 2 * math.pi
    offsets = [np.zeros_like(span), span]
    valid = [np.ones(len(span), bool), np.ones(len(span), bool)]
    has_direction = np.hypot(rel[:, 0], rel[:, 1]) > 0
    for target in (toward, toward + math.pi):
        off = np.where(forward, (target - start_angle) % two_pi, (start_angle - target) % two_pi)
        offsets.append(off)
        valid.append(has_direction & (off <= span))
    off = np.stack(offsets, axis=1)
    ok = np.stack(valid, axis=1)
    angle = start_angle[:, None] + np.where(forward, 1.0, -1.0)[:, None] * off
    px = center[:, 0, None] + radius[:, None] * np.cos(angle) - point[0]
    py = center[:, 1, None] + radius[:, None] * np.sin(angle) - point[1]
    dist = np.hypot(px, py)
    rows = np.arange(len(span))
    i_min = np.argmin(np.where(ok, dist, np.inf), axis=1)
    i_max = np.argmax(np.where(ok, dist, -np.inf), axis=1)
    return (dist[rows, i_min], dist[rows, i_max], off[rows, i_min] * radius,
            off[rows, i_max] * radius)


@dataclass(frozen=True)
class Line:
    """Straight segment from ``start`` to ``end`` [m]."""

    start: tuple[float, float]
    end: tuple[float, float]

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _point(self.start, "Line.start"))
        object.__setattr__(self, "end", _point(self.end, "Line.end"))
        if self.length == 0.0:
            raise PathError(f"Line from {self.start} to itself has zero length")

    @property
    def length(self) -> float:
        """Length [m]."""
        return math.hypot(self.end[0] - self.start[0], self.end[1] - self.start[1])

    @property
    def start_tangent(self) -> np.ndarray:
        """Unit tangent at the start, shape (2,)."""
        return (np.asarray(self.end) - self.start) / self.length

    end_tangent = start_tangent

    def sub(self, lo: float, hi: float) -> Line:
        """The part between arc lengths ``lo`` < ``hi`` [m]."""
        a, u = np.asarray(self.start), self.start_tangent
        return Line(a + lo * u, a + hi * u)

    def distance_range(self, point: np.ndarray) -> tuple[float, float, float, float]:
        """Exact (min, max) distance from ``point`` and the arc lengths ℓ where they occur."""
        out = line_distance_ranges(np.array([self.start]), np.array([self.end]),
                                   np.asarray(point, dtype=float))
        return tuple(float(v[0]) for v in out)  # type: ignore[return-value]


@dataclass(frozen=True)
class Arc:
    """Circular arc of a centre, a radius and a signed sweep.

    Attributes:
        center: Centre [m].
        radius: Radius [m], > 0.
        start_angle: Angle of the start point seen from the centre [rad].
        sweep: Signed angle swept [rad], positive counter-clockwise, 0 < |sweep| < 2π.
    """

    center: tuple[float, float]
    radius: float
    start_angle: float
    sweep: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", _point(self.center, "Arc.center"))
        for name in ("radius", "start_angle", "sweep"):
            value = getattr(self, name)
            if (isinstance(value, bool) or not isinstance(value, numbers.Real)
                    or not math.isfinite(value)):
                raise PathError(f"Arc.{name} must be a finite number, got {short_repr(value)}")
            object.__setattr__(self, name, float(value))
        if self.radius <= 0:
            raise PathError(f"Arc.radius must be > 0 m, got {self.radius:.6g}")
        if not 0 < abs(self.sweep) < 2 * math.pi:
            raise PathError(f"Arc.sweep must satisfy 0 < |sweep| < 2π rad, got {self.sweep:.6g}")

    @classmethod
    def through(cls, start: object, via: object, end: object) -> Arc:
        """The arc from ``start`` through ``via`` to ``end`` (the MOVE C primitive).

        Raises:
            PathError: The three points are collinear or two of them coincide.
        """
        p0, p1, p2 = (np.asarray(_point(p, n)) for p, n in
                      ((start, "arc start"), (via, "arc via"), (end, "arc end")))
        scale = max(np.linalg.norm(p1 - p0), np.linalg.norm(p2 - p1), np.linalg.norm(p2 - p0))
        d1, d2 = p1 - p0, p2 - p0
        cross = d1[0] * d2[1] - d1[1] * d2[0]
        if scale == 0 or abs(cross) <= 1e-12 * scale * scale:
            raise PathError(
                f"arc through {tuple(p0)}, {tuple(p1)}, {tuple(p2)}: the points are collinear "
                "or coincide; give a via point off the chord"
            )
        # circumcentre
        b1, b2 = np.dot(d1, d1) / 2, np.dot(d2, d2) / 2
        c = p0 + np.array([b1 * d2[1] - b2 * d1[1], d1[0] * b2 - d2[0] * b1]) / cross
        radius = float(np.linalg.norm(p0 - c))
        a0 = math.atan2(p0[1] - c[1], p0[0] - c[0])
        a2 = math.atan2(p2[1] - c[1], p2[0] - c[0])
        ccw = cross > 0
        sweep = (a2 - a0) % (2 * math.pi) if ccw else -((a0 - a2) % (2 * math.pi))
        return cls(center=(float(c[0]), float(c[1])), radius=radius, start_angle=a0, sweep=sweep)

    @property
    def length(self) -> float:
        """Length [m]."""
        return self.radius * abs(self.sweep)

    def _at(self, angle: float) -> np.ndarray:
        return np.asarray(self.center) + self.radius * np.array([math.cos(angle), math.sin(angle)])

    @property
    def start(self) -> tuple[float, float]:
        """Start point [m]."""
        return tuple(self._at(self.start_angle))

    @property
    def end(self) -> tuple[float, float]:
        """End point [m]."""
        return tuple(self._at(self.start_angle + self.sweep))

    def _tangent(self, angle: float) -> np.ndarray:
        sign = 1.0 if self.sweep > 0 else -1.0
        return sign * np.array([-math.sin(angle), math.cos(angle)])

    @property
    def start_tangent(self) -> np.ndarray:
        """Unit tangent at the start, shape (2,)."""
        return self._tangent(self.start_angle)

    @property
    def end_tangent(self) -> np.ndarray:
        """Unit tangent at the end, shape (2,)."""
        return self._tangent(self.start_angle + self.sweep)

    def sub(self, lo: float, hi: float) -> Arc:
        """The part between arc lengths ``lo`` < ``hi`` [m]."""
        sign = 1.0 if self.sweep > 0 else -1.0
        return Arc(self.center, self.radius, self.start_angle + sign * lo / self.radius,
                   sign * (hi - lo) / self.radius)

    def distance_range(self, point: np.ndarray) -> tuple[float, float, float, float]:
        """Exact (min, max) distance from ``point`` and the arc lengths ℓ where they occur."""
        out = arc_distance_ranges(np.array([self.center]), np.array([self.radius]),
                                  np.array([self.start_angle]), np.array([self.sweep]),
                                  np.asarray(point, dtype=float))
        return tuple(float(v[0]) for v in out)  # type: ignore[return-value]


Piece = Line | Arc
