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

import numpy as np

from coordspace.curves.schedule import WaitCurve

__all__ = ["MotionCurve"]

_NO_REST = (np.array([]), np.array([]))


class MotionCurve(WaitCurve):
    """Both robots on their solo optima, robot r starting at ``starts[r]`` [s].

    A :class:`~coordspace.curves.WaitCurve` whose only waits are the start delays (each
    solo motion one piece: it still stops at its corners, it does not wait there).

    Args:
        solos: The two solo motions (:class:`~coordspace.planning.SoloMotion`): each has a
            ``duration`` [s] and a ``trajectory`` with knot times ``t`` [s] and a
            ``solution.state_at(t, stage=k)`` giving s, ṡ, s̈ (and σ̈) at times t.
        starts: Start time of each robot [s] (one of them 0), ≥ 0.
        label: Human-readable name.
    """

    def __init__(self, solos, starts: tuple[float, float], label: str):
        super().__init__(solos, _NO_REST, ((float(starts[0]),), (float(starts[1]),)), label)

    @property
    def starts(self) -> tuple[float, float]:
        """Start time of each robot [s]."""
        return self.waits[0][0], self.waits[1][0]

    def __repr__(self) -> str:
        return f"MotionCurve({self.label!r})"
