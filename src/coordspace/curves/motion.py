"""Timed motion pairs (each robot on its solo optimum, possibly started later) as curves.

A pair of motions s1(t), s2(t) over [0, T] is the coordination curve σ ↦ (s1(σT), s2(σT)),
with exact derivatives ds_r/dσ = T ṡ_r and d²s_r/dσ² = T² s̈_r from the solo time
scalings (their own stages, :meth:`~coordspace.timing.PhaseSolution.state_at`). Each solo
motion stops at its robot's path corners, so the curve reaches every corner with
ds_r/dσ = 0: the robot halts at its corner while the other may keep moving, and a time
scaling along the curve needs no stop there. Followed at σ̇ = 1/T it *is* the motion pair
(:func:`coordspace.planning.exact_trajectory`); time-scaled optimally along the same curve
it can only be faster.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.curves.protocol import CurveSample

__all__ = ["MotionCurve"]


def _profile(solo, t: np.ndarray, k: np.ndarray):
    """s, ṡ, s̈ of a solo motion at times t in its stages k (at rest outside [0, T_r])."""
    sol = solo.trajectory.solution
    tk = solo.trajectory.t
    inside = np.clip(t, 0.0, tk[-1])
    s, v, a, _ = sol.state_at(inside, stage=k)
    before, after = t < 0, t >= tk[-1]  # right-continuous, as the stage lookup
    v = np.where(before | after, 0.0, v)
    a = np.where(before | after, 0.0, a)
    return np.where(before, 0.0, np.where(after, 1.0, s)), v, a


@dataclass(frozen=True, eq=False, repr=False)
class MotionCurve:
    """Both robots on their solo optima, robot r starting at ``starts[r]`` [s].

    Attributes:
        solos: The two solo motions (:class:`~coordspace.planning.SoloMotion`): each has a
            ``duration`` [s] and a ``trajectory`` with knot times ``t`` [s] and a
            ``solution.state_at(t, stage=k)`` giving s, ṡ, s̈ (and σ̈) at times t.
        starts: Start time of each robot [s] (one of them 0).
        label: Human-readable name.
    """

    solos: tuple
    starts: tuple[float, float]
    label: str

    def __repr__(self) -> str:
        return f"MotionCurve({self.label!r})"

    def __str__(self) -> str:
        return self.label

    @property
    def makespan(self) -> float:
        """Time until both have arrived [s]."""
        return max(st + so.duration for st, so in zip(self.starts, self.solos, strict=True))

    def _knots(self, robot: int) -> np.ndarray:
        """σ of robot ``robot``'s solo knots (the same numbers for breakpoints and lookups)."""
        return (self.starts[robot] + self.solos[robot].trajectory.t) / self.makespan

    @property
    def breakpoints(self) -> np.ndarray:
        """σ of every knot of both solo time scalings (s̈ jumps there)."""
        pts = [self._knots(r) for r in (0, 1)]
        return np.unique(np.clip(np.concatenate([[0.0, 1.0], *pts]), 0.0, 1.0))

    corners = np.array([])

    def evaluate(self, sigma) -> CurveSample:
        """(s1, s2) and their σ-derivatives at ``sigma``."""
        sigma = np.asarray(sigma, dtype=float)
        T = self.makespan
        t = sigma * T
        out = []
        for r, (st, so) in enumerate(zip(self.starts, self.solos, strict=True)):
            # the stage is found in σ, on the very numbers of the breakpoints, so that a
            # knot of the time-scaling grid sees the stage that starts there
            k = np.searchsorted(self._knots(r), sigma, side="right") - 1
            s, v, a = _profile(so, t - st, k)
            out.append((s, v * T, a * T * T))
        (s1, d1, dd1), (s2, d2, dd2) = out
        s1 = np.where(sigma >= 1.0, 1.0, s1)
        s2 = np.where(sigma >= 1.0, 1.0, s2)
        return CurveSample(s1, s2, d1, d2, dd1, dd2)

    def __call__(self, sigma):
        """(s1(σ), s2(σ))."""
        smp = self.evaluate(sigma)
        return smp.s1, smp.s2
