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
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from coordspace.exceptions import PathError, short_repr
from coordspace.paths.cartesian import CORNER_ANGLE
from coordspace.paths.orientation import Orientation, OrientationProfile
from coordspace.paths.pieces3d import (
    Arc3D,
    Line3D,
    Piece3D,
    angle_between,
    blend,
    check_radius,
    point,
    waypoints,
)

__all__ = ["Arc3D", "Line3D", "Path3D", "Piece3D", "PoseSample"]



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
        pts = waypoints(points)
        radius = check_radius(blend_radius)
        lines = [Line3D(pts[k - 1], pts[k]) for k in range(1, len(pts))]
        pieces, at = blend(lines, radius)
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
        here = point(start, "start")
        pieces: list[Piece3D] = []
        if isinstance(moves, (str, bytes)) or not isinstance(moves, Sequence) or not moves:
            raise PathError(f"moves: must be a non-empty list of moves, got {short_repr(moves)}")
        for k, move in enumerate(moves):
            kind = move[0] if isinstance(move, (tuple, list)) and move else None
            size = {"line": 2, "arc": 3}.get(kind) if isinstance(kind, str) else None
            if size is None or len(move) != size:
                raise PathError(f"moves[{k}]: must be ('line', end) or ('arc', via, end), got "
                                f"{short_repr(move)}")
            end = point(move[-1], f"moves[{k}].end")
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
            angles = np.array([angle_between(p[k - 1].end_tangent, p[k].start_tangent)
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
