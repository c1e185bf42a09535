"""The exact trajectory of a timed motion pair (:class:`~coordspace.curves.MotionCurve`).

A pair of motions s1(t), s2(t) over [0, T] is the coordination curve σ ↦ (s1(σT), s2(σT)),
with exact derivatives ds_r/dσ = T ṡ_r and d²s_r/dσ² = T² s̈_r from the solo time
scalings (their own stages, :meth:`~coordspace.timing.PhaseSolution.state_at`). Each solo
motion stops at its robot's path corners, so the curve reaches every corner with
ds_r/dσ = 0: the robot halts at its corner while the other may keep moving, and a time
scaling along the curve needs no stop there. Followed at σ̇ = 1/T it *is* the motion pair
(:func:`exact_trajectory`); time-scaled optimally along the same curve it can only be faster.
"""

from __future__ import annotations

import numpy as np

from coordspace.curves.motion import MotionCurve
from coordspace.curves.schedule import WaitCurve
from coordspace.timing import CoupledSystem, PhaseSolution, Trajectory
from coordspace.timing.timescale import least_slowdown

__all__ = ["MotionCurve", "WaitCurve", "exact_trajectory"]


def exact_trajectory(scenario, curve: MotionCurve | WaitCurve, knots: int = 400) -> Trajectory:
    """The motion pair itself: ``curve`` followed at the constant rate σ̇ = 1/T.

    Each solo motion meets its limits on its own audit's instants; the pair is audited at
    other instants, where a solo's stage may exceed a limit by ~1e-9, so the pair is slowed
    down by the least factor that meets every limit at its own (usually 1).
    """
    sigma = np.unique(np.concatenate((np.linspace(0.0, 1.0, knots), curve.breakpoints)))
    x = np.full(len(sigma), 1.0 / curve.makespan**2)
    if isinstance(curve, MotionCurve):  # start delays only
        method = "solo optima" if max(curve.starts) == 0 else "delay"
    else:
        method = "waits at rest points"
    sol = PhaseSolution(method, sigma, x, np.zeros(len(sigma) - 1))
    return least_slowdown(Trajectory.from_solution(CoupledSystem(scenario, curve), sol))
