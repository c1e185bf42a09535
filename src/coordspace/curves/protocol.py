r"""What every coordination curve σ ↦ (s1(σ), s2(σ)), σ ∈ [0, 1], offers: the :class:`Curve`.

A curve runs from (0, 0) at σ = 0 to (1, 1) at σ = 1 (a :class:`~coordspace.curves.SoloCurve`
to (1, 0) or (0, 1)), non-decreasing in both coordinates.
:meth:`Curve.evaluate` gives the points and their exact derivatives with respect to σ,

.. math::

    s_i'(σ) = \frac{ds_i}{dσ}, \qquad s_i''(σ) = \frac{d^2 s_i}{dσ^2}, \qquad i = 1, 2,

as a :class:`CurveSample`. At a :attr:`Curve.breakpoints` σ the derivatives may jump
(``evaluate`` then gives those of the following piece); at a :attr:`Curve.corners` σ the
tangent *direction* jumps, so a time scaling must stop there (σ̇ = 0).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Curve", "CurveSample"]


@dataclass(frozen=True)
class CurveSample:
    """Points of a coordination curve and their derivatives with respect to σ.

    Each attribute has the shape of σ (floats for a scalar σ).

    Attributes:
        s1: s1(σ).
        s2: s2(σ).
        ds1: ds1/dσ.
        ds2: ds2/dσ.
        dds1: d²s1/dσ².
        dds2: d²s2/dσ².
    """

    s1: np.ndarray
    s2: np.ndarray
    ds1: np.ndarray
    ds2: np.ndarray
    dds1: np.ndarray
    dds2: np.ndarray


@runtime_checkable
class Curve(Protocol):
    """A coordination curve: what time scaling, clearance and drawing need of one.

    Implemented by :class:`~coordspace.curves.CoordinationCurve` (expressions, waypoints,
    splines), :class:`~coordspace.curves.SoloCurve`, :class:`~coordspace.curves.MotionCurve`
    and :class:`~coordspace.curves.FunctionCurve`; :func:`~coordspace.curves.as_curve` turns
    an expression, a (K, 2) array of points or a function σ ↦ (s1, s2) into one.

    Attributes:
        label: Human-readable description, e.g. ``s2 = s1**2``.
        breakpoints: σ where derivatives may jump, shape (B,), including 0 and 1 (corners
            included).
        corners: Interior σ where the tangent direction jumps, shape (C,); σ̇ must be 0
            there.
    """

    @property
    def label(self) -> str:
        """Human-readable description."""
        ...

    @property
    def breakpoints(self) -> np.ndarray:
        """σ where derivatives may jump, shape (B,), from 0 to 1."""
        ...

    @property
    def corners(self) -> np.ndarray:
        """Interior σ where the tangent direction jumps, shape (C,)."""
        ...

    def evaluate(self, sigma: np.ndarray | float) -> CurveSample:
        """s1, s2 and their first and second σ-derivatives at ``sigma`` in [0, 1] (any shape)."""
        ...
