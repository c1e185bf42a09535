r"""3-D tool paths: lines and circular arcs by normalised arc length, with the tool's orientation.

The 2-D :class:`~coordspace.paths.CartesianPath` generalised. A :class:`Path3D` is a chain of
:class:`Line3D` and :class:`Arc3D` pieces; with L the total length, ℓ the arc length and
s = ℓ / L,

.. math::

    p'(s) = L\,t(\ell), \qquad p''(s) = L^2\,\kappa(\ell)\,n(\ell),

t the unit tangent, κ n the curvature vector (0 on lines). An arc lies in the plane of its
orthonormal frame (e1, e2) about its centre c: p = c + r (cos θ e1 + sin θ e2),
θ = θ0 + sign(sweep) ℓ / r.

The tool's rotation R(s), its angular velocity ω = dR/ds Rᵀ (world frame, per unit s) and ω′
come from :mod:`coordspace.paths.orientation`. All derivatives are exact, from the piece
formulas; at a breakpoint they are those of the following piece (or segment).

**Blends** (``blend_radius`` > 0 in :meth:`Path3D.from_waypoints`): each corner whose lines
turn by φ, CORNER_ANGLE < φ < π − REVERSAL_TOLERANCE, is replaced by the circular fillet of
radius r in the plane of its two lines, tangent to both at t = r tan(φ/2) from the corner.
*Clipping* as in 2-D: a fillet takes at most half of each adjacent (original) line, so
t ≤ min(ℓ_before, ℓ_after) / 2 and r_eff = t / tan(φ/2) where that bound binds; a line
left between two fillets is either consumed entirely or keeps at least 0.1 % of its length
(the fillets are clipped a little more), so that no sliver with an inexact direction
remains. Collinear corners need no fillet; reversals (φ ≈ π) have none and stay corners.

**Per-waypoint orientation on a blended path.** Waypoint k's rotation is reached at the
waypoint's nearest path position: the waypoint itself where it lies on the path, the
midpoint of its fillet where the corner was blended (the point of the fillet nearest to the
corner). Between those knots the slerp runs linearly in s, so ω is constant between knots
and jumps at a knot where consecutive segments turn differently: such a knot is a corner
of the path (in :attr:`Path3D.corners`) even where the position is smooth, since the joint
velocities jump there and the robot must stop.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from coordspace.exceptions import PathError, short_repr
from coordspace.paths.blends import REVERSAL_TOLERANCE
from coordspace.paths.cartesian import CORNER_ANGLE
from coordspace.paths.orientation import Orientation, OrientationProfile

__all__ = ["Arc3D", "Line3D", "Path3D", "Piece3D", "PoseSample"]

_MIN_LEFTOVER = 1e-3  # fraction of a line kept between two fillets, unless they consume it all
_FRAME_TOLERANCE = 1e-9  # orthonormality of an arc's frame


def _point(p: object, name: str) -> np.ndarray:
    try:
        arr = np.asarray(p, dtype=float)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise PathError(f"{name}: must be a finite point [x, y, z] in metres, got "
                        f"{short_repr(p)}")
    return arr


def _angle(t0: np.ndarray, t1: np.ndarray) -> float:
    """Unsigned angle [rad] between unit directions, exact for small and for near-π angles."""
    return math.atan2(float(np.linalg.norm(np.cross(t0, t1))), float(np.dot(t0, t1)))


@dataclass(frozen=True)
class PoseSample:
    """Tool pose and its derivatives with respect to s.

    Shapes (N, 3) and (N, 3, 3), or (3,) and (3, 3) for a scalar s.

    Attributes:
        position: p(s) [m].
        first: p′(s) [m].
        second: p″(s) [m].
        rotation: R(s), tool frame → world frame.
        omega: ω(s) [rad per unit s], world frame: dR/ds = [ω]× R.
        omega_dot: ω′(s) [rad per unit s²].
    """

    position: np.ndarray
    first: np.ndarray
    second: np.ndarray
    rotation: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray


@dataclass(frozen=True, eq=False)
class Line3D:
    """Straight segment from ``start`` to ``end`` [m], shape (3,) each."""

    start: np.ndarray
    end: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "start", _point(self.start, "Line3D.start"))
        object.__setattr__(self, "end", _point(self.end, "Line3D.end"))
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
        object.__setattr__(self, "center", _point(self.center, "Arc3D.center"))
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
        e1, e2 = _point(self.e1, "Arc3D.e1"), _point(self.e2, "Arc3D.e2")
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
        p0, p1, p2 = (_point(p, f"{name}.{n}") for p, n in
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


def _check_radius(radius: object) -> float:
    if (isinstance(radius, bool) or not isinstance(radius, numbers.Real)
            or not math.isfinite(radius) or radius < 0):
        raise PathError(f"blend_radius: must be a finite number ≥ 0 [m] (0 keeps the "
                        f"corners), got {short_repr(radius)}")
    return float(radius)


def _waypoints(points: object) -> np.ndarray:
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


def _blend(lines: list[Line3D], radius: float) -> tuple[list[Piece3D], list[float]]:
    """Lines with fillets at their corners, and each waypoint's arc length on the result."""
    turns = {}
    for k in range(1, len(lines)):
        phi = _angle(lines[k - 1].end_tangent, lines[k].start_tangent)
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


@dataclass(frozen=True, eq=False)
class Path3D:
    """A continuous chain of 3-D lines and arcs with the tool's orientation.

    Attributes:
        pieces: The pieces, each starting where the previous one ends.
        orientation: The tool's orientation (None: fixed, R = I).
        knot_lengths: Arc length [m] at which each waypoint's rotation is reached, from 0 to
            the length (None: the ends of the pieces).
    """

    pieces: tuple[Piece3D, ...]
    orientation: Orientation | None = None
    knot_lengths: tuple[float, ...] | None = None
    _data: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        pieces = tuple(self.pieces)
        if not pieces:
            raise PathError("pieces: must be at least one Line3D or Arc3D, got none")
        for k, piece in enumerate(pieces):
            if not isinstance(piece, (Line3D, Arc3D)):
                raise PathError(f"pieces[{k}]: must be a Line3D or an Arc3D, got "
                                f"{short_repr(piece)}")
        scale = max(p.length for p in pieces)
        for k in range(1, len(pieces)):
            gap = float(np.linalg.norm(pieces[k - 1].end - pieces[k].start))
            if gap > 1e-9 * max(scale, 1.0):
                raise PathError(f"pieces[{k}]: must start where pieces[{k - 1}] ends, "
                                f"{gap:.3g} m away")
        object.__setattr__(self, "pieces", pieces)
        orientation = self.orientation if self.orientation is not None else (
            Orientation.identity())
        if not isinstance(orientation, Orientation):
            raise PathError(f"orientation: must be an Orientation or None, got "
                            f"{short_repr(orientation)}")
        object.__setattr__(self, "orientation", orientation)
        self._tabulate()
        cum = self._data["cum"]
        knots = (np.asarray(self.knot_lengths, dtype=float) / cum[-1]
                 if self.knot_lengths is not None else cum / cum[-1])
        if (knots.ndim != 1 or len(knots) < 2 or not np.all(np.isfinite(knots))
                or np.any(np.diff(knots) <= 0) or abs(knots[0]) > 1e-9
                or abs(knots[-1] - 1) > 1e-9):
            raise PathError(f"knot_lengths: must increase from 0 to the length "
                            f"{cum[-1]:.6g} m, got {short_repr(self.knot_lengths)}")
        knots[0], knots[-1] = 0.0, 1.0
        # a knot at a junction of pieces is that junction, exactly (no near-duplicate breaks)
        breaks = self._data["breaks"]
        near = np.clip(np.searchsorted(breaks, knots), 1, len(breaks) - 1)
        near = np.where(np.abs(breaks[near - 1] - knots) < np.abs(breaks[near] - knots),
                        near - 1, near)
        snap = np.abs(breaks[near] - knots) <= 1e-12
        knots[snap] = breaks[near[snap]]
        self._data["knots"] = knots
        self._data["profile"] = orientation.bind(knots)

    def _tabulate(self) -> None:
        pieces, d = self.pieces, self._data
        lengths = np.array([p.length for p in pieces])
        d["cum"] = np.concatenate(([0.0], np.cumsum(lengths)))
        d["breaks"] = d["cum"] / d["cum"][-1]
        arc = [isinstance(p, Arc3D) for p in pieces]
        d["is_arc"] = np.array(arc)
        zero = np.zeros(3)

        def column(of_arc, of_line):
            return np.array([of_arc(p) if a else of_line(p)
                             for p, a in zip(pieces, arc, strict=True)])

        d["start"] = np.array([p.start for p in pieces])
        d["dir"] = column(lambda p: zero, lambda p: p.start_tangent)
        d["center"] = column(lambda p: p.center, lambda p: zero)
        d["e1"] = column(lambda p: p.e1, lambda p: zero)
        d["e2"] = column(lambda p: p.e2, lambda p: zero)
        d["radius"] = column(lambda p: p.radius, lambda p: 1.0)
        d["a0"] = column(lambda p: p.start_angle, lambda p: 0.0)
        d["sign"] = column(lambda p: math.copysign(1.0, p.sweep), lambda p: 0.0)

    # ---------------------------------------------------------------- constructors
    @classmethod
    def from_waypoints(cls, points: object, blend_radius: float = 0.0,
                       orientation: Orientation | None = None) -> Path3D:
        """A polyline through ``points`` [m], shape (K, 3), K ≥ 2, corners optionally blended.

        Args:
            points: The waypoints [m].
            blend_radius: Fillet radius [m] ≥ 0 (0: sharp corners); clipped so that each
                fillet takes at most half of each adjacent line (see the module docstring).
            orientation: Fixed, or per waypoint (K rotations); None: R = I.

        Raises:
            PathError: Fewer than two points, non-finite or repeated consecutive points
                (naming ``waypoints[k]``), a negative blend radius, or a per-waypoint
                orientation without K rotations.
        """
        pts = _waypoints(points)
        radius = _check_radius(blend_radius)
        lines = [Line3D(pts[k - 1], pts[k]) for k in range(1, len(pts))]
        pieces, at = _blend(lines, radius)
        return cls(tuple(pieces), orientation, tuple(at))

    @classmethod
    def from_moves(cls, start: object, moves: Sequence[tuple],
                   orientation: Orientation | None = None) -> Path3D:
        """A path from ``start`` [m] by industrial moves.

        Args:
            start: Start point [m], shape (3,).
            moves: Each ``("line", end)`` (MOVE L) or ``("arc", via, end)`` (MOVE C).
            orientation: Fixed, or per waypoint: one rotation for the start and one per move
                end; None: R = I.

        Raises:
            PathError: A bad point, an unknown move, a move that ends where it starts, or an
                arc whose points are collinear (naming ``moves[k]``).
        """
        here = _point(start, "start")
        pieces: list[Piece3D] = []
        if isinstance(moves, (str, bytes)) or not isinstance(moves, Sequence) or not moves:
            raise PathError(f"moves: must be a non-empty list of moves, got {short_repr(moves)}")
        for k, move in enumerate(moves):
            kind = move[0] if isinstance(move, (tuple, list)) and move else None
            size = {"line": 2, "arc": 3}.get(kind) if isinstance(kind, str) else None
            if size is None or len(move) != size:
                raise PathError(f"moves[{k}]: must be ('line', end) or ('arc', via, end), got "
                                f"{short_repr(move)}")
            end = _point(move[-1], f"moves[{k}].end")
            if np.array_equal(end, here):
                raise PathError(f"moves[{k}].end: must differ from the move's start, got "
                                f"{short_repr(end.tolist())}")
            if kind == "line":
                pieces.append(Line3D(here, end))
            else:
                pieces.append(Arc3D.through(here, move[1], end, name=f"moves[{k}]"))
            here = end
        return cls(tuple(pieces), orientation)

    # ---------------------------------------------------------------- properties
    @property
    def length(self) -> float:
        """Total length L [m]."""
        return float(self._data["cum"][-1])

    @property
    def profile(self) -> OrientationProfile:
        """The orientation as a function of s."""
        return self._data["profile"]

    @property
    def waypoint_s(self) -> np.ndarray:
        """s of each waypoint's nearest path position (where its rotation is reached), (K,)."""
        return self._data["knots"].copy()

    @property
    def breakpoints(self) -> np.ndarray:
        """s of every junction, from 0 to 1: ends of pieces and orientation knots, (B,)."""
        if "all_breaks" not in self._data:
            knots = self.profile.knots if self.orientation.kind != "fixed" else []
            self._data["all_breaks"] = np.unique(np.concatenate((self._data["breaks"], knots)))
        return self._data["all_breaks"].copy()

    @property
    def tangent_corners(self) -> np.ndarray:
        """s of junctions where the tangent direction jumps, shape (C,)."""
        if "tangent_corners" not in self._data:
            p = self.pieces
            angles = np.array([_angle(p[k - 1].end_tangent, p[k].start_tangent)
                               for k in range(1, len(p))])
            self._data["tangent_corners"] = self._data["breaks"][1:-1][angles > CORNER_ANGLE]
        return self._data["tangent_corners"].copy()

    @property
    def corners(self) -> np.ndarray:
        """s where the robot must stop: the tangent or ω jumps, shape (C,), sorted."""
        return np.unique(np.concatenate((self.tangent_corners, self.profile.jumps)))

    @property
    def start(self) -> np.ndarray:
        """Start point [m], shape (3,)."""
        return self.pieces[0].start.copy()

    @property
    def end(self) -> np.ndarray:
        """End point [m], shape (3,)."""
        return self.pieces[-1].end.copy()

    # ---------------------------------------------------------------- evaluation
    def _locate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if np.any(~((s >= 0) & (s <= 1))):
            bad = s[~((s >= 0) & (s <= 1))].ravel()
            raise PathError(f"s: must lie in [0, 1], got {bad[0]!r}")
        k = np.clip(np.searchsorted(self._data["breaks"], s, side="right") - 1,
                    0, len(self.pieces) - 1)
        return k, s * self.length - self._data["cum"][k]

    def evaluate(self, s: object) -> PoseSample:
        """Pose and its exact derivatives with respect to s.

        Args:
            s: Path parameters in [0, 1], shape (N,) or scalar.

        Returns:
            A :class:`PoseSample`, arrays of shape (N, 3) / (N, 3, 3), or (3,) / (3, 3).

        Raises:
            PathError: An s outside [0, 1] or not finite.
        """
        s_arr = np.asarray(s, dtype=float)
        scalar = s_arr.ndim == 0
        s1 = np.atleast_1d(s_arr).ravel()
        k, ell = self._locate(s1)
        d, total = self._data, self.length
        radius, sign = d["radius"][k], d["sign"][k]
        angle = d["a0"][k] + sign * ell / radius
        ca, sa = np.cos(angle)[:, None], np.sin(angle)[:, None]
        e1, e2 = d["e1"][k], d["e2"][k]
        radial = ca * e1 + sa * e2
        sel = d["is_arc"][k][:, None]
        pos = np.where(sel, d["center"][k] + radius[:, None] * radial,
                       d["start"][k] + ell[:, None] * d["dir"][k])
        tangent = np.where(sel, sign[:, None] * (-sa * e1 + ca * e2), d["dir"][k])
        second = total * total * np.where(sel, -radial / radius[:, None], 0.0)
        rot, omega, omega_dot = self.profile.evaluate(s1)
        out = (pos, total * tangent, second, rot, omega, omega_dot)
        if scalar:
            out = tuple(a[0] for a in out)
        return PoseSample(*out)

    def position(self, s: object) -> np.ndarray:
        """p(s) [m], shape (N, 3) or (3,)."""
        return self.evaluate(s).position
