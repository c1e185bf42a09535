"""The one place where an expression, (K, 2) points or a function becomes a :class:`Curve`.

:func:`as_curve` accepts what the public API has always accepted for a coordination curve:

- a :class:`~coordspace.curves.Curve` (returned as it is);
- an expression of s1, as text or parsed: the graph s2 = f(s1)
  (:meth:`CoordinationCurve.from_expression`);
- (s1, s2) points, shape (K, 2): the polyline through them
  (:meth:`CoordinationCurve.from_waypoints`);
- a function σ ↦ (s1(σ), s2(σ)) on σ arrays: a :class:`FunctionCurve`, whose derivatives
  are finite differences: for drawing and clearance only; time scaling refuses it (it needs
  exact derivatives and corners: give an expression, points or a :class:`CoordinationCurve`).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from coordspace.curves.coordination import CoordinationCurve
from coordspace.curves.expression import Expression
from coordspace.curves.protocol import Curve, CurveSample
from coordspace.exceptions import CurveError

__all__ = ["FunctionCurve", "as_curve"]

#: Step in σ of :class:`FunctionCurve`'s finite differences.
DIFFERENCE_STEP = 1e-5


@dataclass(frozen=True, eq=False)
class FunctionCurve:
    """A curve given as a function σ ↦ (s1(σ), s2(σ)), derivatives by finite differences.

    The function is called on σ arrays (shape (N,)) and returns two arrays (or scalars) of
    that shape. Its derivatives are central differences of step :data:`DIFFERENCE_STEP`
    (one-sided within a step of 0 and 1), accurate to ~1e-10 for smooth functions; the
    function is assumed to have no breakpoints or corners inside.

    Attributes:
        function: σ ↦ (s1, s2).
        label: Human-readable name.
    """

    function: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
    label: str = "σ ↦ (s1(σ), s2(σ))"

    breakpoints = np.array([0.0, 1.0])
    corners = np.array([])

    def __str__(self) -> str:
        return self.label

    def __call__(self, sigma):
        """(s1(σ), s2(σ)), each of the shape of ``sigma``: the function's own values."""
        sig = np.asarray(sigma, dtype=float)
        return tuple(np.asarray(v, dtype=float) * np.ones_like(sig)
                     for v in self.function(sig))

    def evaluate(self, sigma: np.ndarray | float) -> CurveSample:
        """s1, s2 and their σ-derivatives (finite differences) at ``sigma`` in [0, 1]."""
        sig = np.asarray(sigma, dtype=float)
        flat = sig.ravel()
        h = DIFFERENCE_STEP
        # the stencil σ + h·(-1, 0, 1) moved inside [0, 1] near the ends
        centre = np.clip(flat, h, 1.0 - h)
        pts = np.concatenate((centre - h, centre, centre + h))
        s1, s2 = self(pts)
        n = len(flat)
        out = []
        for s in (s1, s2):
            lo, mid, hi = s[:n], s[n:2 * n], s[2 * n:]
            first = (hi - lo) / (2 * h)
            second = (hi - 2 * mid + lo) / h**2
            out.append((first + second * (flat - centre), second))
        v1, v2 = self(flat)
        values = (v1, v2, out[0][0], out[1][0], out[0][1], out[1][1])
        if sig.ndim == 0:
            return CurveSample(*(float(np.reshape(a, -1)[0]) for a in values))
        return CurveSample(*(np.reshape(a, sig.shape) for a in values))


def as_curve(obj: object, label: str | None = None) -> Curve:
    """``obj`` as a :class:`~coordspace.curves.Curve` (see the module's docstring).

    Args:
        obj: A curve, an expression of s1 (text or :class:`Expression`), (K, 2) points or a
            function σ ↦ (s1, s2).
        label: Label of a :class:`FunctionCurve` (its default otherwise); ignored for the
            other kinds, which label themselves.

    Raises:
        CurveError: ``obj`` is none of these, or is an invalid expression or set of points.
    """
    if isinstance(obj, Curve):
        return obj
    if isinstance(obj, (str, Expression)):
        return CoordinationCurve.from_expression(obj)
    if callable(obj):
        return FunctionCurve(obj) if label is None else FunctionCurve(obj, label)
    if isinstance(obj, (np.ndarray, list, tuple)):
        return CoordinationCurve.from_waypoints(obj)
    raise CurveError("curve", type(obj).__name__,
                     "must be a Curve, an expression of s1, (K, 2) points or a function "
                     "σ ↦ (s1, s2)")
