"""The pieces of 3-D tool paths: lines, circular arcs, and the fillets that blend corners.

:class:`Line3D` and :class:`Arc3D` by arc length, each with its tangent at both ends; the
fillet of a corner between two lines and its clipping (see :mod:`coordspace.paths.path3d`).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import PathError, short_repr
from coordspace.paths.blends import REVERSAL_TOLERANCE
from coordspace.paths.cartesian import CORNER_ANGLE

__all__ = ["Arc3D", "Line3D", "Piece3D", "angle_between", "blend", "check_radius", "point",
           "waypoints"]

_MIN_LEFTOVER = 1e-3  # fraction of a line kept between two fillets, unless they consume it all
_FRAME_TOLERANCE = 1e-9  # orthonormality of an arc's frame


def point(p: object, name: str) -> np.ndarray:
    """A finite 3-D point [m], shape (3,) (``name`` in the error)."""
    try:
        arr = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise PathError(f"{name}: must be a finite point [x, y, z] in metres, got "
                        f"{short_repr(p)}")
    return arr


def angle_between(t0: np.ndarray, t1: np.ndarray) -> float:
    """Unsigned angle [rad] between unit directions, exact for small and for near-π angles."""
    return math.atan2(float(np.linalg.norm(np.cross(t0, t1))), float(np.dot(t0, t1)))


@dataclass(frozen=True, eq=False)
class Line3D:
    """Straight segment from ``start`` to ``end`` [m], shape (3,) each."""

    start: np.ndarray
    end: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", point(self.start, "Line3D.start"))
        object.__setattr__(self, "end", point(self.end, "Line3D.end"))
        if self.length == 0.0:
            raise PathError(f"Line3D: must have a length > 0 m, got a line from "
                            f"{tuple(self.start.tolist())} to itself")

    @property
    def length(self) -> float:
        """Length [m]."""
        return float(np.linalg.norm(self.end - self.start))

    @property
    def start_tangent(self) -> np.ndarray:
        """Unit tangent, shape (3,)."""
        return (self.end - self.start) / self.length

    end_tangent = start_tangent

    def sub(self, lo: float, hi: float) -> Line3D:
        """The part between arc lengths ``lo`` < ``hi`` [m]."""
        u = self.start_tangent
        return Line3D(self.start + lo * u, self.start + hi * u)


@dataclass(frozen=True, eq=False)
class Arc3D:
    """Circular arc in 3-D: p(θ) = c + r (cos θ e1 + sin θ e2), θ from θ0 to θ0 + sweep.

    Attributes:
        center: Centre c [m], shape (3,).
        radius: r [m], > 0.
        e1: First axis of the arc's plane, unit, shape (3,).
        e2: Second axis, unit and orthogonal to ``e1``.
        start_angle: θ0 [rad].
        sweep: Signed angle swept [rad], 0 < |sweep| < 2π (positive from e1 towards e2).
    """

    center: np.ndarray
    radius: float
    e1: np.ndarray
    e2: np.ndarray
    start_angle: float
    sweep: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "center", point(self.center, "Arc3D.center"))
        for name in ("radius", "start_angle", "sweep"):
            value = getattr(self, name)
            if (isinstance(value, bool) or not isinstance(value, numbers.Real)
                    or not math.isfinite(value)):
                raise PathError(f"Arc3D.{name}: must be a finite number, got {short_repr(value)}")
            object.__setattr__(self, name, float(value))
        if self.radius <= 0:
            raise PathError(f"Arc3D.radius: must be > 0 m, got {self.radius:.6g}")
        if not 0 < abs(self.sweep) < 2 * math.pi:
            raise PathError(f"Arc3D.sweep: must satisfy 0 < |sweep| < 2π rad, got "
                            f"{self.sweep:.6g}")
        e1, e2 = point(self.e1, "Arc3D.e1"), point(self.e2, "Arc3D.e2")
        if (abs(np.linalg.norm(e1) - 1) > _FRAME_TOLERANCE
                or abs(np.linalg.norm(e2) - 1) > _FRAME_TOLERANCE
                or abs(np.dot(e1, e2)) > _FRAME_TOLERANCE):
            raise PathError(f"Arc3D.e1, Arc3D.e2: must be orthonormal, got "
                            f"{short_repr(e1.tolist())}, {short_repr(e2.tolist())}")
        object.__setattr__(self, "e1", e1)
        object.__setattr__(self, "e2", e2)

    @classmethod
    def through(cls, start: object, via: object, end: object, name: str = "arc") -> Arc3D:
        """The arc from ``start`` through ``via`` to ``end`` [m] (MOVE C), with sweep > 0.

        Raises:
            PathError: The three points are collinear or two of them coincide.
        """
        p0, p1, p2 = (point(p, f"{name}.{n}") for p, n in
                      ((start, "start"), (via, "via"), (end, "end")))
        a, b = p1 - p0, p2 - p0
        n = np.cross(a, b)
        scale = max(np.linalg.norm(a), np.linalg.norm(b), np.linalg.norm(p2 - p1))
        n_norm = float(np.linalg.norm(n))
        if scale == 0 or n_norm <= 1e-12 * scale * scale:
            raise PathError(
                f"{name}: the points {tuple(p0.tolist())}, {tuple(p1.tolist())}, "
                f"{tuple(p2.tolist())} are collinear or coincide; must have a via point off "
                "the chord")
        c = p0 + np.cross(np.dot(a, a) * b - np.dot(b, b) * a, n) / (2 * n_norm * n_norm)
        radius = float(np.linalg.norm(p0 - c))
        e1 = (p0 - c) / radius
        e2 = np.cross(n / n_norm, e1)
        rel = p2 - c
        sweep = math.atan2(float(np.dot(rel, e2)), float(np.dot(rel, e1))) % (2 * math.pi)
        return cls(c, radius, e1, e2, 0.0, sweep)

    @property
    def length(self) -> float:
        """Length [m]."""
        return self.radius * abs(self.sweep)

    @property
    def normal(self) -> np.ndarray:
        """Unit normal of the plane about which the arc turns counter-clockwise, shape (3,)."""
        return math.copysign(1.0, self.sweep) * np.cross(self.e1, self.e2)

    def _at(self, angle: float) -> np.ndarray:
        return self.center + self.radius * (math.cos(angle) * self.e1 + math.sin(angle) * self.e2)

    def _tangent(self, angle: float) -> np.ndarray:
        sign = math.copysign(1.0, self.sweep)
        return sign * (-math.sin(angle) * self.e1 + math.cos(angle) * self.e2)

    @property
    def start(self) -> np.ndarray:
        """Start point [m], shape (3,)."""
        return self._at(self.start_angle)

    @property
    def end(self) -> np.ndarray:
        """End point [m], shape (3,)."""
        return self._at(self.start_angle + self.sweep)

    @property
    def start_tangent(self) -> np.ndarray:
        """Unit tangent at the start, shape (3,)."""
        return self._tangent(self.start_angle)

    @property
    def end_tangent(self) -> np.ndarray:
        """Unit tangent at the end, shape (3,)."""
        return self._tangent(self.start_angle + self.sweep)


Piece3D = Line3D | Arc3D


def _fillet(prev: Line3D, nxt: Line3D, phi: float, t: float) -> Arc3D:
    """The arc tangent to both lines at ``t`` [m] from their corner, in their plane."""
    u0, u1 = prev.start_tangent, nxt.start_tangent
    n = np.cross(u0, u1)
    w = np.cross(n / np.linalg.norm(n), u0)  # in the plane, towards the inside of the turn
    w /= np.linalg.norm(w)
    r = t / math.tan(phi / 2)
    foot = prev.end - t * u0
    return Arc3D(foot + r * w, r, -w, u0, 0.0, phi)


def check_radius(radius: object) -> float:
    """A blend radius: a finite number ≥ 0 [m]."""
    if (isinstance(radius, bool) or not isinstance(radius, numbers.Real)
            or not math.isfinite(radius) or radius < 0):
        raise PathError(f"blend_radius: must be a finite number ≥ 0 [m] (0 keeps the "
                        f"corners), got {short_repr(radius)}")
    return float(radius)


def waypoints(points: object) -> np.ndarray:
    """Waypoints (K, 3), K ≥ 2, finite, no two consecutive ones equal [m]."""
    try:
        pts = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        raise PathError(f"waypoints: must be points [x, y, z] [m], got {short_repr(points)}"
                        ) from None
    if pts.ndim != 2 or pts.shape[1] != 3 or pts.shape[0] < 2:
        raise PathError("waypoints: must be at least two points [x, y, z] [m] (shape (K, 3), "
                        f"K ≥ 2), got shape {pts.shape}")
    for k, p in enumerate(pts):
        if not np.all(np.isfinite(p)):
            raise PathError(f"waypoints[{k}]: must be finite numbers [m], got "
                            f"{short_repr(p.tolist())}")
        if k > 0 and np.array_equal(p, pts[k - 1]):
            raise PathError(f"waypoints[{k}]: must differ from waypoints[{k - 1}], got the same "
                            f"point {short_repr(p.tolist())} twice")
    return pts


def _fillet_lengths(lines: list[Line3D], turns: dict[int, float], radius: float
                    ) -> dict[int, float]:
    """t [m] of each blended corner, clipped to half of each adjacent line (and no sliver)."""
    lengths = [line.length for line in lines]
    budgets = {k: [lengths[k - 1] / 2, lengths[k] / 2] for k in turns}
    ts: dict[int, float] = {}
    todo = set(turns)
    for _ in range(8):
        for k in todo:
            ts[k] = min(radius * math.tan(turns[k] / 2), *budgets[k])
        todo = set()
        for i in (i for i in range(1, len(lines) - 1) if i in ts and i + 1 in ts):
            left = lengths[i] - ts[i] - ts[i + 1]
            if 1e-14 * lengths[i] < left < _MIN_LEFTOVER * lengths[i]:
                cap = lengths[i] * (0.5 - _MIN_LEFTOVER)
                budgets[i][1] = min(budgets[i][1], cap)
                budgets[i + 1][0] = min(budgets[i + 1][0], cap)
                todo |= {i, i + 1}
        if not todo:
            break
    return ts


def blend(lines: list[Line3D], radius: float) -> tuple[list[Piece3D], list[float]]:
    """Lines with fillets at their corners, and each waypoint's arc length on the result."""
    turns = {}
    for k in range(1, len(lines)):
        phi = angle_between(lines[k - 1].end_tangent, lines[k].start_tangent)
        if CORNER_ANGLE < phi < math.pi - REVERSAL_TOLERANCE:
            turns[k] = phi
    ts = _fillet_lengths(lines, turns, radius) if radius > 0 else {}
    pieces: list[Piece3D] = []
    at = [0.0]  # arc length of each waypoint's nearest path position
    ell = 0.0
    for i, line in enumerate(lines):
        lo = ts.get(i, 0.0)
        hi = line.length - ts.get(i + 1, 0.0)
        if i > 0 and i not in ts:
            at.append(ell)
        if hi - lo > 1e-14 * line.length:
            pieces.append(line if (lo == 0.0 and hi == line.length) else line.sub(lo, hi))
            ell += pieces[-1].length
        if i + 1 in ts:
            arc = _fillet(line, lines[i + 1], turns[i + 1], ts[i + 1])
            pieces.append(arc)
            at.append(ell + arc.length / 2)
            ell += arc.length
    at.append(ell)
    return pieces, at
