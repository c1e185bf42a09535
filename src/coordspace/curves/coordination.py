r"""Coordination curves σ ↦ (s1(σ), s2(σ)), σ ∈ [0, 1], from (0, 0) to (1, 1).

A coordination curve fixes where robot 2 is (s2) when robot 1 is at s1; a time scaling σ(t)
along it then gives both motions. Both coordinates are non-decreasing in σ (neither robot
backs up), so that the curve stays in the unit square. The derivatives with respect to σ
are exact:

.. math::

    s_i'(σ) = \frac{ds_i}{dσ}, \qquad s_i''(σ) = \frac{d^2 s_i}{dσ^2}, \qquad i = 1, 2.

At a :attr:`CoordinationCurve.breakpoints` σ the second derivatives may jump; at a
:attr:`CoordinationCurve.corners` σ the tangent *direction* jumps, so a time scaling must
stop there (σ̇ = 0). Where derivatives jump, :meth:`CoordinationCurve.evaluate` gives those
of the following piece.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import PchipInterpolator

from coordspace.curves.expression import Expression, parse_expression
from coordspace.curves.protocol import CurveSample
from coordspace.curves.waypoints import (
    CORNER_ANGLE,
    ENDPOINT_TOLERANCE,
    check_points,
    check_radius,
    format_points,
    polyline_pieces,
    repr_points,
)
from coordspace.exceptions import CurveError
from coordspace.paths import CartesianPath

__all__ = ["CORNER_ANGLE", "ENDPOINT_TOLERANCE", "EXPRESSION_CHECK_POINTS", "SLOPE_TOLERANCE",
           "CoordinationCurve", "CurveSample"]

#: Points of the grid on which an expression s2 = f(s1) is checked.
EXPRESSION_CHECK_POINTS = 4097
#: A slope f'(s1) below minus this counts as decreasing.
SLOPE_TOLERANCE = 1e-9

_Evaluator = Callable[[np.ndarray], tuple[np.ndarray, ...]]
"""σ (N,) ↦ (s1, s2, ds1, ds2, dds1, dds2), each (N,)."""


@dataclass(frozen=True, eq=False, repr=False)
class CoordinationCurve:
    """A monotone curve in the coordination space from (0, 0) to (1, 1).

    Build one with :meth:`from_expression`, :meth:`from_waypoints`, :meth:`from_spline` or
    :meth:`diagonal`, which validate their input.

    Attributes:
        label: Human-readable description, e.g. ``s2 = s1**2``.
    """

    label: str
    _evaluator: _Evaluator
    _breakpoints: tuple[float, ...]
    _corners: tuple[float, ...]
    _source: str

    # ---------------------------------------------------------------- constructors
    @classmethod
    def from_expression(
        cls, expression: str | Expression, field: str = "coordination.curve"
    ) -> CoordinationCurve:
        """The graph s2 = f(s1), parameterised by σ = s1.

        So s1 = σ, ds1 = 1, dds1 = 0, ds2 = f'(σ) and dds2 = f''(σ). The expression is
        checked on a grid of :data:`EXPRESSION_CHECK_POINTS` points of [0, 1], ends
        included: f, f' and f'' finite, f' ≥ 0 and f(0) = 0, f(1) = 1 (within
        :data:`ENDPOINT_TOLERANCE`), hence f in [0, 1]. Values of s2 are clipped to [0, 1].
        A dip narrower than the grid's spacing (1/4096) can go unnoticed.

        Args:
            expression: f as text (see :mod:`coordspace.curves.expression`), e.g.
                ``"s1**2"``, or an already parsed :class:`Expression`.
            field: Name of the input in error messages.

        Raises:
            CurveError: The text does not parse, or f fails a check; the message says
                where (s1) and with which value.
        """
        expr = (expression if isinstance(expression, Expression)
                else parse_expression(expression, field))
        _check_graph(expr, field)
        source = (f"{cls.__name__}.diagonal()" if expr.text == "s1"
                  else f"{cls.__name__}.from_expression({expr.text!r})")
        return cls(f"s2 = {expr.text}", _Graph(expr), (0.0, 1.0), (), source)

    @classmethod
    def diagonal(cls) -> CoordinationCurve:
        """The diagonal s2 = s1, σ = s1: both robots advance together."""
        return cls.from_expression("s1")

    @classmethod
    def from_waypoints(cls, points: object, blend_radius: float = 0.0) -> CoordinationCurve:
        """The polyline through ``points``, σ its normalised length.

        Its interior waypoints where the direction turns are :attr:`corners`, unless
        ``blend_radius`` > 0: then each of them is replaced by a circular arc of that
        radius tangent to both segments. An arc stays in the cone of its two segments, so
        the curve stays monotone and in the square; its tangent direction is continuous
        (the curvature jumps at the arc ends, which are :attr:`breakpoints`).

        Args:
            points: (s1, s2) points, shape (K, 2), K ≥ 2, from (0, 0) to (1, 1), each
                step non-decreasing in both coordinates, consecutive points distinct.
            blend_radius: Radius of the corner blends in the (s1, s2) plane, ≥ 0; 0 keeps
                the corners.

        Raises:
            CurveError: Invalid points, or a negative radius, or one so large that blends
                would overlap (the message gives the largest radius that fits).
        """
        pts = check_points(points)
        radius = check_radius(blend_radius)
        pieces, turns = polyline_pieces(pts, radius)
        path = CartesianPath(tuple(pieces))
        breakpoints = path.breakpoints
        # without blends, piece k is segment k; with them, no corner is left
        corners = breakpoints[1:-1][turns[1:-1] > 0] if radius == 0 else ()

        label = "polyline through " + format_points(pts)
        if radius > 0:
            label += f", corners blended with radius {radius:.6g}"
        source = (f"{cls.__name__}.from_waypoints({repr_points(pts)}, "
                  f"blend_radius={radius!r})")
        return cls(label, _Planar(path), tuple(float(b) for b in breakpoints),
                   tuple(float(c) for c in corners), source)

    @classmethod
    def from_spline(cls, points: object) -> CoordinationCurve:
        """A monotone C¹ spline through ``points``.

        σ is the normalised cumulative chord length of the points; s1(σ) and s2(σ) are
        separate monotone cubic Hermite (PCHIP) interpolants, so both are non-decreasing.
        The second derivatives jump at the points (the :attr:`breakpoints`). Where both
        first derivatives vanish at an interior point (a step along s1 followed by one
        along s2, or the reverse) the curve turns while stopped: a corner.

        Args:
            points: (s1, s2) points, shape (K, 2), K ≥ 2, from (0, 0) to (1, 1), each
                step non-decreasing in both coordinates, consecutive points distinct.

        Raises:
            CurveError: Invalid points.
        """
        pts = check_points(points)
        chord = np.concatenate(([0.0], np.cumsum(np.hypot(*np.diff(pts, axis=0).T))))
        knots = chord / chord[-1]
        knots[-1] = 1.0
        spline = _Spline.through(knots, pts)
        inner = knots[1:-1]
        slopes = spline(inner)[2:4]
        stopped = (np.abs(slopes[0]) <= 1e-12) & (np.abs(slopes[1]) <= 1e-12)
        return cls("monotone spline through " + format_points(pts), spline,
                   tuple(float(k) for k in knots), tuple(float(k) for k in inner[stopped]),
                   f"{cls.__name__}.from_spline({repr_points(pts)})")

    # ---------------------------------------------------------------- properties
    @property
    def breakpoints(self) -> np.ndarray:
        """σ where derivatives may jump, shape (B,), from 0 to 1 (corners included)."""
        return np.array(self._breakpoints)

    @property
    def corners(self) -> np.ndarray:
        """Interior σ where the tangent direction jumps, shape (C,); σ̇ must be 0 there."""
        return np.array(self._corners)

    def __repr__(self) -> str:
        return self._source

    def __str__(self) -> str:
        return self.label

    # ---------------------------------------------------------------- evaluation
    def evaluate(self, sigma: np.ndarray | float) -> CurveSample:
        """s1, s2 and their first and second derivatives with respect to σ.

        Args:
            sigma: Curve parameters in [0, 1], any shape (typically (N,)), or a scalar.

        Returns:
            A :class:`CurveSample` of arrays of the shape of ``sigma`` (floats for a
            scalar). s1 and s2 are exactly 0 at σ = 0 and 1 at σ = 1.

        Raises:
            CurveError: A σ outside [0, 1] or not finite.
        """
        sig = np.asarray(sigma, dtype=float)
        flat = sig.ravel()
        bad = ~((flat >= 0.0) & (flat <= 1.0))
        if bad.any():
            raise CurveError("sigma", float(flat[bad][0]), "must lie in [0, 1]")
        with np.errstate(all="ignore"):
            s1, s2, ds1, ds2, dds1, dds2 = (np.array(a, dtype=float)
                                            for a in self._evaluator(flat))
        for s in (s1, s2):
            np.clip(s, 0.0, 1.0, out=s)
            s[flat == 0.0] = 0.0
            s[flat == 1.0] = 1.0
        out = [a.reshape(sig.shape) for a in (s1, s2, ds1, ds2, dds1, dds2)]
        if sig.ndim == 0:
            return CurveSample(*(float(a) for a in out))
        return CurveSample(*out)

    def __call__(self, sigma: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """(s1(σ), s2(σ)), each of the shape of ``sigma``: the curve as a function."""
        smp = self.evaluate(sigma)
        return smp.s1, smp.s2


# -------------------------------------------------------------------- evaluators
# (small objects rather than closures, so that curves can be pickled)
@dataclass(frozen=True)
class _Graph:
    expression: Expression

    def __call__(self, sigma: np.ndarray) -> tuple[np.ndarray, ...]:
        v = self.expression.evaluate(sigma)
        return sigma.copy(), v.value, np.ones_like(sigma), v.first, np.zeros_like(sigma), v.second


@dataclass(frozen=True)
class _Planar:
    path: CartesianPath

    def __call__(self, sigma: np.ndarray) -> tuple[np.ndarray, ...]:
        smp = self.path.evaluate(sigma)
        return (smp.position[:, 0], smp.position[:, 1], smp.first[:, 0], smp.first[:, 1],
                smp.second[:, 0], smp.second[:, 1])


@dataclass(frozen=True, eq=False)
class _Spline:
    pieces: tuple[PchipInterpolator, ...]  # s1, s2, ds1, ds2, dds1, dds2

    @classmethod
    def through(cls, knots: np.ndarray, pts: np.ndarray) -> _Spline:
        s = [PchipInterpolator(knots, pts[:, j]) for j in (0, 1)]
        return cls((*s, *(p.derivative(1) for p in s), *(p.derivative(2) for p in s)))

    def __call__(self, sigma: np.ndarray) -> tuple[np.ndarray, ...]:
        return tuple(p(sigma) for p in self.pieces)


# -------------------------------------------------------------------- validation
def _check_graph(expr: Expression, field: str) -> None:
    """Check s2 = f(s1) on a grid: finite, non-decreasing, from 0 to 1 (so within [0, 1])."""
    s1 = np.linspace(0.0, 1.0, EXPRESSION_CHECK_POINTS)
    v = expr.evaluate(s1)
    curve = f"s2 = {expr.text}"
    for name, values in (("s2", v.value), ("its slope ds2/ds1", v.first),
                         ("its second derivative d²s2/ds1²", v.second)):
        bad = np.flatnonzero(~np.isfinite(values))
        if len(bad):
            at, got = float(s1[bad[0]]), float(values[bad[0]])
            raise CurveError(field, got, f"{name} must be finite on [0, 1]",
                             message=f"{curve}: {name} is not finite at s1 = {at:.6g} (got "
                                     f"{got}); it must be finite on all of [0, 1]")
    step_down = np.diff(v.value) < -SLOPE_TOLERANCE / (EXPRESSION_CHECK_POINTS - 1)
    down = (v.first < -SLOPE_TOLERANCE) | np.append(step_down, False)
    if down.any():
        start = int(np.argmax(down))
        rest = np.flatnonzero(~down[start:])
        end = start + int(rest[0]) - 1 if len(rest) else len(s1) - 1
        worst = start + int(np.argmin(v.first[start:end + 1]))
        raise CurveError(
            field, float(s1[start]), "f'(s1) ≥ 0 on [0, 1]",
            message=f"{curve} decreases for s1 in [{s1[start]:.6g}, {s1[end]:.6g}] (slope "
                    f"{v.first[worst]:.6g} at s1 = {s1[worst]:.6g}); a coordination curve "
                    "must be non-decreasing, ds2/ds1 ≥ 0 on [0, 1]")
    ends = (float(v.value[0]), float(v.value[-1]))
    if abs(ends[0]) > ENDPOINT_TOLERANCE or abs(ends[1] - 1) > ENDPOINT_TOLERANCE:
        raise CurveError(field, ends, "f(0) = 0 and f(1) = 1",
                         message=f"{curve} gives s2 = {ends[0]:.10g} at s1 = 0 and s2 = "
                                 f"{ends[1]:.10g} at s1 = 1; the curve must run from (0, 0) "
                                 f"to (1, 1): s2 = 0 at s1 = 0 and s2 = 1 at s1 = 1 (within "
                                 f"{ENDPOINT_TOLERANCE:g})")
