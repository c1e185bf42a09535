r"""The result every time-scaling method returns: a motion σ(t) along the curve.

Between knots :math:`\sigma_k < \sigma_{k+1}` the path acceleration σ̈ = u_k is constant, so
x = σ̇² is linear in σ, :math:`x(\sigma) = x_k + 2 u_k (\sigma - \sigma_k)`, and the stage takes

.. math:: t_{k+1} - t_k = \frac{2 (\sigma_{k+1} - \sigma_k)}{\sqrt{x_k} + \sqrt{x_{k+1}}} .

This is the solver's own exact motion between samples (what ``Trajectory.at_time`` evaluates).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coordspace.exceptions import CoordspaceError

__all__ = ["InfeasibleError", "PhaseSolution", "stage_times"]


class InfeasibleError(CoordspaceError):
    """No motion along the curve satisfies the limits.

    Attributes:
        sigma: Curve parameter where it fails.
        s1: Robot 1's path parameter there.
        s2: Robot 2's path parameter there.
        constraint: The constraint that cannot be met, e.g. "torque of joint 2 of robot 1".
    """

    def __init__(self, message: str, sigma: float, s1: float, s2: float, constraint: str):
        self.sigma = float(sigma)
        self.s1 = float(s1)
        self.s2 = float(s2)
        self.constraint = constraint
        super().__init__(
            f"no feasible motion along the curve at σ = {self.sigma:.6g} (s1 = {self.s1:.6g}, "
            f"s2 = {self.s2:.6g}): {constraint}: {message}")


def stage_times(sigma: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Time at each knot [s], shape (K+1,), for constant σ̈ between knots."""
    root = np.sqrt(np.maximum(x, 0.0))
    dt = 2.0 * np.diff(sigma) / (root[:-1] + root[1:])
    return np.concatenate(([0.0], np.cumsum(dt)))


@dataclass(frozen=True)
class PhaseSolution:
    """A time scaling as knots of (σ, σ̇²) with constant σ̈ in between.

    Attributes:
        method: Name of the method that produced it.
        sigma: Knots, shape (K+1,), from 0 to 1.
        x: σ̇² at the knots [1/s²], shape (K+1,).
        u: σ̈ on each stage [1/s²], shape (K,).
        controllable: The controllable sets [x_lo, x_hi] at the knots, shape (K+1, 2),
            where the method computes them (reachability), else None.
        max_velocity: The largest admissible σ̇² at the knots (the maximum-velocity curve),
            shape (K+1,), where the method computes it, else None.
        info: Method-specific figures (iterations, error estimates, timings).
    """

    method: str
    sigma: np.ndarray
    x: np.ndarray
    u: np.ndarray
    controllable: np.ndarray | None = None
    max_velocity: np.ndarray | None = None
    info: dict = field(default_factory=dict, compare=False)

    @property
    def t(self) -> np.ndarray:
        """Time at the knots [s], shape (K+1,)."""
        return stage_times(self.sigma, self.x)

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return float(self.t[-1])
