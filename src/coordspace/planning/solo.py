"""Each robot alone, time-optimal along its own path: the lower bound of any coordination.

No coordination can finish before T_lb = max(T1*, T2*), where T_r* is robot r's minimum
time along its path, rest to rest, ignoring the other robot (the dynamics are decoupled,
so the other robot waiting at its start does not change T_r*). A robot stops at every
corner of its path (its joint velocity would jump there otherwise), so T_r* includes
those stops: the solo curve s_r = σ reaches each corner with ds_r/dσ = 1, and the time
scaling stops there (:mod:`coordspace.timing.stops`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.curves.solo import SoloCurve
from coordspace.defaults import GRIDPOINTS
from coordspace.scenario import Scenario
from coordspace.timing import Trajectory, time_scale

__all__ = ["SoloCurve", "SoloMotion", "solo_durations", "solo_motions", "solo_velocity_limits"]


@dataclass(frozen=True)
class SoloMotion:
    """A robot's time-optimal motion along its own path.

    Attributes:
        robot: 0 or 1.
        trajectory: The time scaling (the other robot at rest at its start).
    """

    robot: int
    trajectory: Trajectory

    @property
    def duration(self) -> float:
        """Duration of the motion [s] (it meets every limit in continuous time)."""
        return self.trajectory.duration

    @property
    def optimum(self) -> float:
        """T_r* [s]: the exact minimum time, before any slowing down for the audit.

        The exact method's duration agrees with the converged optimum to ~1e-8 relative, so
        it bounds every coordination's makespan from below; the motion itself may be slowed
        down by a hair (``duration`` ≥ ``optimum``). Where the exact method fell back to
        reachability (``solution.info.fallback``; rare, at zero-inertia and singular
        points it does not resolve) this is the discretised optimum, which lies above T_r*
        by about 0.1%.
        """
        sol = self.trajectory.solution
        unstretched = sol.info.duration_unstretched
        return float(sol.duration if unstretched is None else unstretched)


def solo_motions(scenario: Scenario, gridpoints: int = GRIDPOINTS,
                 method: str = "auto") -> tuple[SoloMotion, SoloMotion]:
    """Both robots' solo time-optimal motions along their paths, rest to rest.

    Args:
        scenario: The scenario.
        gridpoints: Knots of the grid (reachability and dynamic programming only).
        method: The time-scaling method; ``"auto"`` is the exact integration.
    """
    return tuple(SoloMotion(r, time_scale(scenario, SoloCurve(r), method=method,
                                          gridpoints=gridpoints))
                 for r in (0, 1))  # type: ignore[return-value]


def solo_durations(scenario: Scenario) -> tuple[float, float]:
    """T1*, T2* [s]: each robot's exact minimum time along its path, corner stops included."""
    return tuple(m.optimum for m in solo_motions(scenario))  # type: ignore[return-value]


def solo_velocity_limits(scenario: Scenario, n: int = 401) -> tuple[np.ndarray, np.ndarray]:
    """Each robot's velocity limit alone along its own path: the largest ṡ_r at s_r.

    The maximum-velocity curve of robot r moving alone (the other at rest): above it no
    acceleration meets robot r's own torque, velocity, acceleration and path-speed limits, so
    every coordinated motion stays on or below it (robot r's limits involve s_r alone).

    Args:
        scenario: The scenario (each robot's limits and path).
        n: Samples of s_r.

    Returns:
        s, shape (n,), from 0 to 1, and ṡ_r,max [1/s], shape (2, n) (inf where nothing bounds
        it).
    """
    from coordspace.timing.phase_plane import build_model, grid_mvc
    from coordspace.timing.system import CoupledSystem

    s = np.linspace(0.0, 1.0, n)
    limits = np.empty((2, n))
    for r in range(2):
        model, _, _ = build_model(CoupledSystem(scenario, SoloCurve(r)),
                                  max(n - 1, 2))
        limits[r] = np.sqrt(np.maximum(grid_mvc(model, s)[0], 0.0))
    return s, limits
