r"""Corner blends (zones): each corner of a path replaced by a tangent circular arc.

At a corner of a :class:`~coordspace.paths.CartesianPath` the tangent turns by φ, so θ′(s)
jumps and the robot must stop there. A blend of radius r replaces the corner by the arc of
radius r tangent to both adjacent pieces, so that the tangent is continuous and the robot
passes without stopping. Between two lines the arc touches each line at the distance

.. math::

    t = r \tan(|\varphi| / 2)

from the corner and passes at r (1 / cos(φ/2) − 1) from it. Next to an arc piece the centre
of the blend is the intersection of the two pieces offset by r towards the inside of the turn
(offset line ∩ offset circle, or two offset circles), in closed form
(:mod:`coordspace.paths.fillets`).

**Clipping.** A blend consumes at most half of each adjacent piece, measured along it (for two
lines: t ≤ half of the shorter segment), so that the blends of neighbouring corners never
overlap. Where the requested radius would consume more (or next to an arc, where no tangent
arc of that radius exists), the radius is reduced to the largest one that fits; the
:class:`Blend` records the effective radius and that it was clipped. Two blends that would
leave a sliver (under 0.1 %) of the piece between them, but not nothing, are clipped a
little more to leave 0.1 % of it: a sliver's direction is inexact.

**Reversals.** A turn of π (within 1e-9 rad) has no tangent arc: it stays a corner (a stop),
recorded as a :class:`KeptCorner`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import PathError, short_repr
from coordspace.paths.cartesian import CORNER_ANGLE, CartesianPath
from coordspace.paths.fillets import _Fillet, _general, _line_line, _turn
from coordspace.paths.pieces import Arc, Line, Piece

__all__ = ["REVERSAL_TOLERANCE", "Blend", "BlendedPath", "KeptCorner", "blend_corners"]

#: A turn within this angle [rad] of π is a reversal, which cannot be blended.
REVERSAL_TOLERANCE = 1e-9
_SCAN = 64  # radii tried from 0 to the requested one before bisecting to the largest that fits
_MIN_LEFTOVER = 1e-3  # fraction of a piece left between two blends, unless they consume it all


@dataclass(frozen=True)
class Blend:
    """One corner replaced by a tangent circular arc.

    Attributes:
        index: Junction k of the original path where the corner was: the end of piece k − 1
            and start of piece k (waypoint k of a waypoint path, the end of move k − 1).
        point: The original corner point [m].
        turn_angle: Signed turn of the tangent at the corner [rad], in (−π, π), positive
            counter-clockwise.
        radius: The requested radius [m].
        effective_radius: The radius of the arc [m], ≤ ``radius``.
        clipped: Whether ``effective_radius`` < ``radius`` (the arc would have consumed more
            than half of an adjacent piece, or no tangent arc of ``radius`` exists).
        s_start: s on the blended path where the arc begins.
        s_end: s on the blended path where the arc ends.
        trimmed: Lengths [m] of the pieces before and after the corner that the arc replaces,
            measured along each piece from the corner.
        arc: The blend arc.
    """

    index: int
    point: tuple[float, float]
    turn_angle: float
    radius: float
    effective_radius: float
    clipped: bool
    s_start: float
    s_end: float
    trimmed: tuple[float, float]
    arc: Arc

    @property
    def deviation(self) -> float:
        """Distance [m] from the original corner point to the arc, exactly."""
        return self.arc.distance_range(np.asarray(self.point))[0]


@dataclass(frozen=True)
class KeptCorner:
    """A corner that could not be blended and stays a corner (the robot stops there).

    Attributes:
        index: Junction k of the original path (as :attr:`Blend.index`).
        point: The corner point [m].
        turn_angle: Signed turn of the tangent there [rad].
        s: s of the corner on the blended path.
        reason: Why it was kept, e.g. ``"a reversal: a turn of π has no tangent arc"``.
    """

    index: int
    point: tuple[float, float]
    turn_angle: float
    s: float
    reason: str


@dataclass(frozen=True)
class BlendedPath:
    """A path whose corners were blended, with a record of each blend.

    Attributes:
        path: The blended path (its ``corners`` are the kept corners only).
        original: The path before blending.
        radius: The requested blend radius [m].
        blends: One record per blended corner, in path order.
        kept: The corners that were kept (reversals), in path order.
    """

    path: CartesianPath
    original: CartesianPath
    radius: float
    blends: tuple[Blend, ...] = ()
    kept: tuple[KeptCorner, ...] = ()

    def blend_containing(self, s: float, tolerance: float = 1e-12) -> Blend | None:
        """The blend whose arc contains ``s`` of the blended path (within ``tolerance``), if any."""
        for blend in self.blends:
            if blend.s_start - tolerance <= s <= blend.s_end + tolerance:
                return blend
        return None


def _fits(prev: Piece, nxt: Piece, turn: float, r: float,
          budget: tuple[float, float]) -> _Fillet | None:
    fillet = _general(prev, nxt, turn, r)
    if fillet is None or fillet.before > budget[0] or fillet.after > budget[1]:
        return None
    return fillet


def _blend_one(prev: Piece, nxt: Piece, turn: float, r: float, index: int,
               budget: tuple[float, float]) -> tuple[_Fillet, float, bool]:
    """The blend of one corner (fillet, effective radius, clipped), using at most ``budget``."""
    if isinstance(prev, Line) and isinstance(nxt, Line):
        t_max = min(budget)
        t = r * math.tan(abs(turn) / 2)
        if t <= t_max:
            return _line_line(prev, nxt, turn, r), r, False
        r_eff = t_max / math.tan(abs(turn) / 2)
        fillet = _line_line(prev, nxt, turn, r_eff)
        return _Fillet(fillet.arc, t_max, t_max), r_eff, True
    fillet = _fits(prev, nxt, turn, r, budget)
    if fillet is not None:
        return fillet, r, False
    lo, hi = 0.0, r
    for i in range(1, _SCAN + 1):
        if _fits(prev, nxt, turn, r * i / _SCAN, budget) is None:
            lo, hi = r * (i - 1) / _SCAN, r * i / _SCAN
            break
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if _fits(prev, nxt, turn, mid, budget) is None:
            hi = mid
        else:
            lo = mid
    if lo > 0 and _general(prev, nxt, turn, hi) is None:
        # the limit is where the tangent arc ceases to exist (the offsets touch): there the
        # feet move like the square root of r, so step back from it to keep them well apart
        lo *= 1 - 1e-6
    fillet = _fits(prev, nxt, turn, lo, budget) if lo > 0 else None
    if fillet is None:
        point = tuple(float(v) for v in prev.end)
        raise PathError(
            f"corner {index} at ({point[0]:.6g}, {point[1]:.6g}) m (turn "
            f"{math.degrees(turn):.6g}°): no arc tangent to both adjacent pieces fits within "
            "half of each; use blend radius 0 (a stop) for this path"
        )
    return fillet, lo, True


def _check_radius(radius: object) -> float:
    if isinstance(radius, bool) or not isinstance(radius, numbers.Real):
        raise PathError(f"blend radius must be a number [m], got {short_repr(radius)}")
    if not math.isfinite(radius):
        raise PathError(f"blend radius must be a finite number [m], got {short_repr(radius)}")
    if radius < 0:
        raise PathError("blend radius must be ≥ 0 [m] (0 keeps the corners), got "
                        f"{short_repr(radius)}")
    return float(radius)


def blend_corners(path: CartesianPath, radius: float) -> BlendedPath:
    """Replace every corner of ``path`` by a tangent arc of ``radius``, clipped to fit.

    Args:
        path: The path.
        radius: Requested blend radius [m], ≥ 0; 0 returns the path unchanged.

    Returns:
        A :class:`BlendedPath`: the new path, and one :class:`Blend` per blended corner and
        one :class:`KeptCorner` per reversal.

    Raises:
        PathError: ``radius`` is not a finite number ≥ 0, or no tangent arc fits at a corner
            next to an arc piece (the message names the corner).
    """
    radius = _check_radius(radius)
    if not isinstance(path, CartesianPath):
        raise PathError(f"blend_corners needs a CartesianPath, got {short_repr(path)}")
    pieces = path.pieces
    n = len(pieces)
    if radius == 0.0:
        return BlendedPath(path, path, 0.0)
    turns, reversals = {}, {}
    for k in range(1, n):
        turn = _turn(pieces[k - 1].end_tangent, pieces[k].start_tangent)
        if abs(turn) >= math.pi - REVERSAL_TOLERANCE:
            reversals[k] = turn
        elif abs(turn) > CORNER_ANGLE:
            turns[k] = turn
    budgets = {k: (pieces[k - 1].length / 2, pieces[k].length / 2) for k in turns}
    fillets: dict[int, tuple[_Fillet, float, bool, float]] = {}
    todo = set(turns)
    for _ in range(8):
        for k in todo:
            fillets[k] = (*_blend_one(pieces[k - 1], pieces[k], turns[k], radius, k,
                                      budgets[k]), turns[k])
        # a sliver of a piece left between two blends would have an inexact tangent: leave
        # at least _MIN_LEFTOVER of the piece there (or nothing)
        todo = set()
        for i in (i for i in range(1, n - 1) if i in fillets and i + 1 in fillets):
            left = pieces[i].length - fillets[i][0].after - fillets[i + 1][0].before
            if 1e-14 * pieces[i].length < left < _MIN_LEFTOVER * pieces[i].length:
                cap = pieces[i].length * (0.5 - _MIN_LEFTOVER)
                budgets[i] = (budgets[i][0], min(budgets[i][1], cap))
                budgets[i + 1] = (min(budgets[i + 1][0], cap), budgets[i + 1][1])
                todo |= {i, i + 1}
        if not todo:
            break
    new: list[Piece] = []
    arc_at: dict[int, int] = {}  # junction → index of its arc in ``new``
    junction_at: dict[int, int] = {}  # kept junction → index of the piece that starts there
    for i, piece in enumerate(pieces):
        lo = fillets[i][0].after if i in fillets else 0.0
        hi = piece.length - (fillets[i + 1][0].before if i + 1 in fillets else 0.0)
        if i in reversals:
            junction_at[i] = len(new)
        if hi - lo > 1e-14 * piece.length:  # else both halves are consumed (up to rounding)
            new.append(piece if (lo == 0.0 and hi == piece.length) else piece.sub(lo, hi))
        if i + 1 in fillets:
            arc_at[i + 1] = len(new)
            new.append(fillets[i + 1][0].arc)
    out = CartesianPath(tuple(new))
    breaks = out.breakpoints
    blends = tuple(
        Blend(index=k, point=tuple(float(v) for v in pieces[k - 1].end), turn_angle=turn,
              radius=radius, effective_radius=float(r_eff), clipped=clipped,
              s_start=float(breaks[arc_at[k]]), s_end=float(breaks[arc_at[k] + 1]),
              trimmed=(float(fillet.before), float(fillet.after)), arc=fillet.arc)
        for k, (fillet, r_eff, clipped, turn) in sorted(fillets.items()))
    kept = tuple(
        KeptCorner(index=k, point=tuple(float(v) for v in pieces[k - 1].end), turn_angle=turn,
                   s=float(breaks[junction_at[k]]),
                   reason="a reversal: a turn of π has no tangent arc")
        for k, turn in sorted(reversals.items()))
    return BlendedPath(out, path, radius, blends, kept)
