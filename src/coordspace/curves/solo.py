"""The solo curve: one robot moves along its whole path while the other stays at its start."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.curves.protocol import CurveSample

__all__ = ["SoloCurve"]


@dataclass(frozen=True)
class SoloCurve:
    """The curve along which robot ``robot`` (0 or 1) moves its whole path and the other stays.

    s_r = σ for the moving robot r, s = 0 for the other; no breakpoints inside, no corners.
    """

    robot: int

    @property
    def label(self) -> str:
        """Human-readable name."""
        return f"robot {self.robot + 1} alone"

    breakpoints = np.array([0.0, 1.0])
    corners = np.array([])

    def __str__(self) -> str:
        return self.label

    def evaluate(self, sigma) -> CurveSample:
        """s_r = σ for the moving robot, s = 0 for the other (arrays of the shape of σ)."""
        sigma = np.asarray(sigma, dtype=float)
        one, zero = np.ones_like(sigma), np.zeros_like(sigma)
        moving = (sigma.copy(), one, zero)
        still = (zero, zero, zero)
        a, b = (moving, still) if self.robot == 0 else (still, moving)
        return CurveSample(a[0], b[0], a[1], b[1], a[2], b[2])

    def __call__(self, sigma):
        """(s1(σ), s2(σ))."""
        smp = self.evaluate(sigma)
        return smp.s1, smp.s2
