r"""Fillet geometry: the circular arc of radius r tangent to two adjacent path pieces.

The closed-form constructions behind :func:`~coordspace.paths.blends.blend_corners`, for a
corner between line and line, line and arc, arc and line, or arc and arc (all lengths [m],
angles [rad], points and directions shape (2,)):

* **line–line** (:func:`_line_line`): the arc touches each line at t = r tan(|φ|/2) from the
  corner, φ the signed turn of the tangent.
* **next to an arc** (:func:`_general`): the centre of the fillet is an intersection of the
  two pieces offset by r towards the inside of the turn (offset line ∩ offset circle, or two
  offset circles, :func:`_offset` and :func:`_intersections`); the feet of the fillet on the
  pieces (:func:`_foot`) and the lengths it consumes along them (:func:`_along`) follow, and
  a candidate is kept only where it is tangent to both pieces and turns the tangent as much
  as the part of the path it replaces.

No clipping here: :mod:`coordspace.paths.blends` fits the radius to each piece's budget.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coordspace.paths.pieces import Arc, Line, Piece

__all__: list[str] = []

_TANGENT_TOLERANCE = 1e-9  # [rad] tangency check of a candidate blend


# ---------------------------------------------------------------- local geometry of a piece
def _perp(v: np.ndarray) -> np.ndarray:
    return np.array([-v[1], v[0]])


def _turn(t0: np.ndarray, t1: np.ndarray) -> float:
    """Signed angle [rad] from direction t0 to t1."""
    return math.atan2(float(t0[0] * t1[1] - t0[1] * t1[0]), float(np.dot(t0, t1)))


def _foot(piece: Piece, centre: np.ndarray, rel: np.ndarray, side: float,
          r: float) -> tuple[np.ndarray, np.ndarray]:
    """Where the circle (centre, r) on ``side`` touches ``piece``, and the unit direction to it.

    ``rel`` is ``centre`` minus the arc piece's centre, formed without cancellation; the
    direction comes from the piece's own geometry, so that it stays exact however small r is.
    """
    if isinstance(piece, Line):
        a, u = np.asarray(piece.start), piece.start_tangent
        return a + float(np.dot(centre - a, u)) * u, -side * _perp(u)
    c = np.asarray(piece.center)
    d = rel / max(float(np.linalg.norm(rel)), 1e-300)
    # the contact lies on the ray from the piece's centre through the blend's centre, except
    # when the blend (inside the turn, r > R) encloses the piece's circle
    towards = math.copysign(1.0, piece.sweep) == side
    inside = towards and r < piece.radius
    sign = -1.0 if towards and r > piece.radius else 1.0
    return c + sign * piece.radius * d, (d if inside else -d)


def _curvature(piece: Piece) -> float:
    """Signed curvature [1/m] (positive counter-clockwise, 0 on lines)."""
    return 0.0 if isinstance(piece, Line) else math.copysign(1.0, piece.sweep) / piece.radius


def _tangent_at(piece: Piece, point: np.ndarray) -> np.ndarray:
    """Unit tangent of ``piece`` at its ``point``, shape (2,)."""
    if isinstance(piece, Line):
        return piece.start_tangent
    radial = (point - piece.center) / piece.radius
    return math.copysign(1.0, piece.sweep) * _perp(radial)


def _along(piece: Piece, point: np.ndarray, from_end: bool) -> float:
    """Arc length [m] along ``piece`` between ``point`` and its end (or start)."""
    if isinstance(piece, Line):
        a, b = np.asarray(piece.start), np.asarray(piece.end)
        u = piece.start_tangent
        return float(np.dot(b - point, u)) if from_end else float(np.dot(point - a, u))
    c = np.asarray(piece.center)
    angle = math.atan2(point[1] - c[1], point[0] - c[0])
    end = piece.start_angle + piece.sweep
    sign = math.copysign(1.0, piece.sweep)
    offset = (sign * (end - angle) if from_end else sign * (angle - piece.start_angle))
    offset = offset % (2 * math.pi)
    if offset > math.pi + abs(piece.sweep) / 2:  # just before the reference point
        offset -= 2 * math.pi
    return piece.radius * offset


def _offset(piece: Piece, side: float, r: float) -> tuple:
    """``piece`` offset by r to ``side``: ("line", point, direction) or ("circle", centre, ρ)."""
    if isinstance(piece, Line):
        u = piece.start_tangent
        return "line", np.asarray(piece.start) + side * r * _perp(u), u
    towards = math.copysign(1.0, piece.sweep) == side
    rho = abs(piece.radius - r) if towards else piece.radius + r
    return "circle", np.asarray(piece.center), rho


def _intersections(a: tuple, b: tuple) -> list[tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Intersections c of two offset curves (line–circle, circle–line or circle–circle).

    Each comes with c minus the centres of ``a`` and ``b`` (for a line, its point), formed
    without cancellation: a blend centred near an arc's centre still gets exact directions.
    """
    swap = a[0] == "circle" and b[0] == "line"
    if swap:
        a, b = b, a
    out = []
    if a[0] == "line":
        p, u = a[1], a[2]
        c, rho = b[1], b[2]
        n = _perp(u)
        h = float(np.dot(p - c, n))
        disc = rho * rho - h * h
        if disc >= 0 and rho > 0.0:
            for mu in (-math.sqrt(disc), math.sqrt(disc)):
                rel = h * n + mu * u
                out.append((c + rel, c + rel - p, rel))
    else:
        (c1, r1), (c2, r2) = (a[1], a[2]), (b[1], b[2])
        d = float(np.linalg.norm(c2 - c1))
        if d > 0.0 and r1 > 0.0 and r2 > 0.0 and abs(r1 - r2) <= d <= r1 + r2:
            x = (d * d + r1 * r1 - r2 * r2) / (2 * d)
            x2 = (r1 * r1 - r2 * r2 - d * d) / (2 * d)  # x − d, from c2
            e = (c2 - c1) / d
            # the height above the line of centres, from the smaller circle (no cancellation)
            height = math.sqrt(max(r1 * r1 - x * x, 0.0) if r1 <= r2
                               else max(r2 * r2 - x2 * x2, 0.0))
            for h in (height, -height):
                out.append((c1 + x * e + h * _perp(e), x * e + h * _perp(e),
                            x2 * e + h * _perp(e)))
    return [(c, rb, ra) for c, ra, rb in out] if swap else out


@dataclass(frozen=True)
class _Fillet:
    """A fillet arc and the lengths [m] it consumes along the pieces on either side."""

    arc: Arc
    before: float  # [m] consumed along the piece before the corner
    after: float  # [m] consumed along the piece after it


def _arc_between(centre: np.ndarray, r: float, d0: np.ndarray, d1: np.ndarray,
                 side: float) -> Arc:
    """The arc of radius r about ``centre`` from direction ``d0`` to ``d1``, turning to ``side``."""
    a0, a1 = math.atan2(d0[1], d0[0]), math.atan2(d1[1], d1[0])
    sweep = (a1 - a0) % (2 * math.pi) if side > 0 else -((a0 - a1) % (2 * math.pi))
    return Arc((float(centre[0]), float(centre[1])), r, a0, sweep)


def _line_line(prev: Line, nxt: Line, turn: float, r: float) -> _Fillet:
    """The closed-form blend of two lines (no clipping)."""
    t = r * math.tan(abs(turn) / 2)
    u0 = prev.start_tangent
    side = math.copysign(1.0, turn)
    p0 = np.asarray(prev.end) - t * u0  # the arc ends at corner + t u1: it sweeps the turn
    centre = p0 + side * r * _perp(u0)
    a0 = math.atan2(u0[1], u0[0]) - side * math.pi / 2  # direction centre → p0, exactly
    return _Fillet(Arc((float(centre[0]), float(centre[1])), r, a0, turn), t, t)


def _general(prev: Piece, nxt: Piece, turn: float, r: float) -> _Fillet | None:
    """The blend of radius r next to an arc piece, or None where none of that radius exists."""
    side = math.copysign(1.0, turn)
    best = None
    for centre, rel0, rel1 in _intersections(_offset(prev, side, r), _offset(nxt, side, r)):
        (f0, d0), (f1, d1) = _foot(prev, centre, rel0, side, r), _foot(nxt, centre, rel1, side, r)
        before, after = _along(prev, f0, True), _along(nxt, f1, False)
        if not (0.0 < before <= prev.length and 0.0 < after <= nxt.length):
            continue
        # the arc turns the tangent as much as the part of the path it replaces does
        replaced = turn + _curvature(prev) * before + _curvature(nxt) * after
        if replaced * side <= 0 or abs(replaced) >= 2 * math.pi:
            continue
        arc = _arc_between(centre, r, d0, d1, side)
        ok = (abs(arc.sweep - replaced) < 1e-6
              and abs(_turn(_tangent_at(prev, f0), arc.start_tangent)) < _TANGENT_TOLERANCE
              and abs(_turn(arc.end_tangent, _tangent_at(nxt, f1))) < _TANGENT_TOLERANCE)
        if not ok:
            continue
        if best is None or before + after < best.before + best.after:
            best = _Fillet(arc, before, after)
    return best
