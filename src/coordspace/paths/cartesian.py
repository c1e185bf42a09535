r"""Cartesian end-effector paths X = G(s), s ∈ [0, 1] the normalised arc length (paper eq. 5).

A path is a chain of :class:`Line` and :class:`Arc` pieces. With L the total length and ℓ the
arc length, s = ℓ / L, so that

.. math::

    G'(s) = L\,t(\ell), \qquad G''(s) = L^2 \kappa(\ell)\,n(\ell),

t the unit tangent, κ the curvature and n the unit normal (0 on lines). At a junction of
pieces, the derivatives are those of the following piece.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from coordspace.exceptions import PathError, short_repr
from coordspace.paths.pieces import Arc, Line, Piece, arc_distance_ranges, line_distance_ranges

if TYPE_CHECKING:
    from coordspace.paths.blends import BlendedPath

__all__ = ["CartesianPath", "PathSample"]

#: Tangent direction change [rad] above which a junction counts as a corner.
CORNER_ANGLE = 1e-9


@dataclass(frozen=True)
class PathSample:
    """Position and derivatives with respect to s, each of shape (N, 2) [m]."""

    position: np.ndarray
    first: np.ndarray
    second: np.ndarray


@dataclass(frozen=True)
class CartesianPath:
    """A continuous chain of lines and arcs.

    Attributes:
        pieces: The pieces, each starting where the previous one ends.
    """

    pieces: tuple[Piece, ...]
    _data: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        pieces = tuple(self.pieces)
        if not pieces:
            raise PathError("a path needs at least one piece")
        for k, piece in enumerate(pieces):
            if not isinstance(piece, (Line, Arc)):
                raise PathError(f"piece {k} must be a Line or an Arc, got {short_repr(piece)}")
        scale = max(p.length for p in pieces)
        for k in range(1, len(pieces)):
            gap = math.dist(pieces[k - 1].end, pieces[k].start)
            if gap > 1e-9 * max(scale, 1.0):
                raise PathError(
                    f"piece {k} starts at {pieces[k].start}, {gap:.3g} m away from the end of "
                    f"piece {k - 1} at {pieces[k - 1].end}; pieces must join"
                )
        object.__setattr__(self, "pieces", pieces)
        lengths = np.array([p.length for p in pieces])
        cum = np.concatenate(([0.0], np.cumsum(lengths)))
        self._data["cum"] = cum
        self._data["breaks"] = cum / cum[-1]
        kind = np.array([isinstance(p, Arc) for p in pieces])
        self._data["is_arc"] = kind
        self._data["start"] = np.array([p.start for p in pieces])
        self._data["end"] = np.array([p.end for p in pieces])
        # unit tangents of the lines, as Line.start_tangent computes them (0 for arcs)
        self._data["dir"] = np.where(kind[:, None], 0.0, (self._data["end"] - self._data["start"])
                                     / lengths[:, None])
        self._data["center"] = np.array(
            [p.center if isinstance(p, Arc) else (0.0, 0.0) for p in pieces])
        self._data["radius"] = np.array([p.radius if isinstance(p, Arc) else 1.0 for p in pieces])
        self._data["a0"] = np.array([p.start_angle if isinstance(p, Arc) else 0.0 for p in pieces])
        self._data["sweep"] = np.array([p.sweep if isinstance(p, Arc) else 0.0 for p in pieces])
        self._data["sign"] = np.array(
            [math.copysign(1.0, p.sweep) if isinstance(p, Arc) else 0.0 for p in pieces])

    # ---------------------------------------------------------------- constructors
    @classmethod
    def from_waypoints(cls, waypoints: object) -> CartesianPath:
        """A polyline through ``waypoints`` [m], shape (K, 2), K ≥ 2.

        Raises:
            PathError: Fewer than two waypoints, or two consecutive ones equal.
        """
        pts = np.asarray(waypoints, dtype=float)
        if pts.ndim != 2 or pts.shape[1] != 2 or pts.shape[0] < 2:
            raise PathError(f"waypoints must be at least two points [x, y], got shape {pts.shape}")
        if not np.all(np.isfinite(pts)):
            raise PathError("waypoints must be finite numbers")
        for k in range(1, len(pts)):
            if np.array_equal(pts[k], pts[k - 1]):
                raise PathError(
                    f"waypoints {k - 1} and {k} are the same point {tuple(pts[k])}; "
                    "consecutive waypoints must differ"
                )
        points = [tuple(p) for p in pts.tolist()]
        return cls(tuple(Line(points[k - 1], points[k]) for k in range(1, len(points))))

    @classmethod
    def from_moves(cls, start: object, moves: Sequence[tuple]) -> CartesianPath:
        """A path from ``start`` [m] by industrial moves.

        Args:
            start: Start point [m].
            moves: Each ``("line", to)`` or ``("arc", via, to)`` (MOVE L / MOVE C).
        """
        pieces: list[Piece] = []
        here = np.asarray(start, dtype=float)
        for k, move in enumerate(moves):
            kind = move[0]
            if kind == "line":
                to = np.asarray(move[1], dtype=float)
                if np.array_equal(to, here):
                    raise PathError(f"move {k} (line) ends where it starts, at {tuple(to)}")
                pieces.append(Line(here, to))
            elif kind == "arc":
                pieces.append(Arc.through(here, move[1], move[2]))
                to = np.asarray(move[2], dtype=float)
            else:
                raise PathError(f"move {k}: unknown kind {short_repr(kind)}, expected 'line' "
                                "or 'arc'")
            here = to
        return cls(tuple(pieces))

    def with_blends(self, radius: float) -> BlendedPath:
        """This path with each corner replaced by a tangent arc of ``radius`` [m].

        Each arc consumes at most half of each adjacent piece (its radius is reduced where
        needed); reversals stay corners. See :func:`coordspace.paths.blends.blend_corners`.

        Returns:
            A :class:`~coordspace.paths.blends.BlendedPath`: the new path and one record per
            blend.
        """
        from coordspace.paths.blends import blend_corners

        return blend_corners(self, radius)

    # ---------------------------------------------------------------- properties
    @property
    def length(self) -> float:
        """Total length L [m]."""
        return float(self._data["cum"][-1])

    @property
    def breakpoints(self) -> np.ndarray:
        """s at the ends of the pieces, shape (K+1,), from 0 to 1."""
        return self._data["breaks"].copy()

    @property
    def corners(self) -> np.ndarray:
        """s at junctions where the tangent turns (tangent discontinuities), shape (C,)."""
        if "corners" not in self._data:
            d = self._data
            t0, t1 = d["dir"][:-1].copy(), d["dir"][1:].copy()
            for k in np.flatnonzero(d["is_arc"]):
                if k > 0:
                    t1[k - 1] = self.pieces[k].start_tangent
                if k < len(self.pieces) - 1:
                    t0[k] = self.pieces[k].end_tangent
            angle = np.arctan2(t0[:, 0] * t1[:, 1] - t0[:, 1] * t1[:, 0],
                               t0[:, 0] * t1[:, 0] + t0[:, 1] * t1[:, 1])
            d["corners"] = d["breaks"][1:-1][np.abs(angle) > CORNER_ANGLE]
        return self._data["corners"].copy()

    @property
    def start(self) -> np.ndarray:
        """Start point [m], shape (2,)."""
        return np.asarray(self.pieces[0].start)

    @property
    def end(self) -> np.ndarray:
        """End point [m], shape (2,)."""
        return np.asarray(self.pieces[-1].end)

    # ---------------------------------------------------------------- evaluation
    def _locate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        s = np.asarray(s, dtype=float)
        if np.any(~np.isfinite(s)) or np.any(s < 0) or np.any(s > 1):
            bad = s[~((s >= 0) & (s <= 1))].ravel()
            raise PathError(f"s must lie in [0, 1], got {bad[0]!r}")
        k = np.clip(np.searchsorted(self._data["breaks"], s, side="right") - 1,
                    0, len(self.pieces) - 1)
        ell = s * self.length - self._data["cum"][k]
        return k, ell

    def evaluate(self, s: np.ndarray) -> PathSample:
        """Position G(s), G'(s) and G''(s).

        Args:
            s: Path parameters in [0, 1], shape (N,) or scalar.

        Returns:
            A :class:`PathSample` of arrays of shape (N, 2) (or (2,) for scalar ``s``).
        """
        s_arr = np.asarray(s, dtype=float)
        scalar = s_arr.ndim == 0
        k, ell = self._locate(np.atleast_1d(s_arr))
        d, total = self._data, self.length
        is_arc = d["is_arc"][k]
        radius, sign = d["radius"][k], d["sign"][k]
        angle = d["a0"][k] + sign * ell / radius
        ca, sa = np.cos(angle), np.sin(angle)
        arc_pos = d["center"][k] + radius[:, None] * np.stack((ca, sa), axis=1)
        arc_tan = sign[:, None] * np.stack((-sa, ca), axis=1)
        arc_nor = -np.stack((ca, sa), axis=1) / radius[:, None]
        line_pos = d["start"][k] + ell[:, None] * d["dir"][k]
        sel = is_arc[:, None]
        pos = np.where(sel, arc_pos, line_pos)
        first = total * np.where(sel, arc_tan, d["dir"][k])
        second = total * total * np.where(sel, arc_nor, 0.0)
        if scalar:
            return PathSample(pos[0], first[0], second[0])
        return PathSample(pos, first, second)

    def position(self, s: np.ndarray) -> np.ndarray:
        """G(s) [m], shape (N, 2) or (2,)."""
        return self.evaluate(s).position

    def _piece_ranges(self, point: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                      index: np.ndarray) -> tuple[np.ndarray, ...]:
        """Exact distance ranges of the parts [lo, hi] (arc lengths) of pieces ``index``.

        Returns dmin, dmax and the arc lengths of both from ``lo``, each of shape (M,).
        """
        d = self._data
        out = [np.empty(len(index)) for _ in range(4)]
        arc = d["is_arc"][index]
        for sel, ranges in ((~arc, self._line_ranges), (arc, self._arc_ranges)):
            if sel.any():
                for o, v in zip(out, ranges(point, lo[sel], hi[sel], index[sel]), strict=True):
                    o[sel] = v
        return tuple(out)

    def _line_ranges(self, point, lo, hi, k):
        d = self._data
        start, end, u = d["start"][k], d["end"][k], d["dir"][k]
        whole = (lo == 0.0) & (hi == d["cum"][k + 1] - d["cum"][k])
        a = np.where(whole[:, None], start, start + lo[:, None] * u)
        b = np.where(whole[:, None], end, start + hi[:, None] * u)
        return line_distance_ranges(a, b, point)

    def _arc_ranges(self, point, lo, hi, k):
        d = self._data
        radius, sign = d["radius"][k], d["sign"][k]
        sweep = d["sweep"][k]
        whole = (lo == 0.0) & (hi == d["cum"][k + 1] - d["cum"][k])
        a0 = np.where(whole, d["a0"][k], d["a0"][k] + sign * lo / radius)
        sw = np.where(whole, sweep, sign * (hi - lo) / radius)
        return arc_distance_ranges(d["center"][k], radius, a0, sw, point)

    def distance_ranges(self, point: object, chunks_per_piece: int) -> np.ndarray:
        """Exact (min, max) distance [m] from ``point`` over equal chunks of every piece.

        Returns:
            Array of shape (pieces · chunks_per_piece, 2).
        """
        point = np.asarray(point, dtype=float)
        n, m = len(self.pieces), int(chunks_per_piece)
        lengths = np.diff(self._data["cum"])
        # the chunk edges of each piece, as np.linspace(0, length, m + 1) makes them
        edges = np.arange(m + 1)[None, :] * (lengths / m)[:, None]
        edges[:, -1] = lengths
        index = np.repeat(np.arange(n), m)
        dmin, dmax, _, _ = self._piece_ranges(point, edges[:, :-1].ravel(),
                                              edges[:, 1:].ravel(), index)
        return np.stack((dmin, dmax), axis=1)

    def distance_range(self, point: object) -> tuple[float, float, float, float]:
        """Exact (min, max) distance [m] of the path from ``point`` and the s where they occur.

        Of equally near (far) pieces, the first.
        """
        point = np.asarray(point, dtype=float)
        cum, total = self._data["cum"], self.length
        index = np.arange(len(self.pieces))
        lo, hi, ell_lo, ell_hi = self._piece_ranges(point, np.zeros(len(index)),
                                                    np.diff(cum), index)
        k_min, k_max = int(np.argmin(lo)), int(np.argmax(hi))
        return (float(lo[k_min]), float(hi[k_max]), float((cum[k_min] + ell_lo[k_min]) / total),
                float((cum[k_max] + ell_hi[k_max]) / total))
