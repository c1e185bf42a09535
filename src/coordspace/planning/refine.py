"""Local refinement of a coordination curve with the fast time scaling in the loop.

The curve is resampled at a few control points; each interior point may slide across the
diagonal direction (1, −1)/√2. Nelder–Mead moves them to shorten the time-optimal duration
along the monotone spline through them, rejecting any curve that is not monotone or whose
sampled clearance falls to the margin. The caller certifies the result.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import minimize

from coordspace.cspace.space import CoordinationSpace
from coordspace.defaults import REFINE_GRIDPOINTS
from coordspace.exceptions import CoordspaceError
from coordspace.timing import CoordinationCurve, CoupledSystem, time_scale
from coordspace.timing.reachability import solve_reachability
from coordspace.timing.timescale import _free_ends, reachability_constraints

__all__ = ["fast_duration", "refine_curve"]

_NORMAL = np.array([1.0, -1.0]) / np.sqrt(2.0)


def fast_duration(scenario, curve, gridpoints: int = REFINE_GRIDPOINTS) -> float:
    """The discretised minimum time along ``curve`` [s] (inf when infeasible)."""
    try:
        system = CoupledSystem(scenario, curve)
        sample, cons = reachability_constraints(system, gridpoints)
        if cons.nonlinear:
            return time_scale(scenario, curve, gridpoints=gridpoints).duration
        x0, x1 = _free_ends(sample.ds[[0, -1]], 0.0, 0.0)
        return solve_reachability(cons, x_start=x0, x_end=x1).duration
    except CoordspaceError:
        return np.inf


def _points(base: np.ndarray, offsets: np.ndarray) -> np.ndarray | None:
    pts = base.copy()
    pts[1:-1] += offsets[:, None] * _NORMAL
    if np.any(pts < 0) or np.any(pts > 1) or np.any(np.diff(pts, axis=0) < 1e-9):
        return None
    return pts


def refine_curve(
    scenario,
    space: CoordinationSpace,
    curve: CoordinationCurve,
    controls: int = 8,
    evaluations: int = 120,
    gridpoints: int = REFINE_GRIDPOINTS,
    clearance_slack: float = 1e-3,
) -> tuple[CoordinationCurve, float]:
    """A locally faster curve near ``curve`` and its discretised duration.

    Args:
        scenario: The scenario.
        space: Its coordination space.
        curve: A monotone, collision-free starting curve.
        controls: Interior control points.
        evaluations: Budget of duration evaluations.
        gridpoints: Knots of the fast time scaling.
        clearance_slack: Extra sampled clearance [m] required above the margin, so that
            the final certification (between samples) usually succeeds.

    Returns:
        The best curve found and its fast duration (the start curve if nothing was better).
    """
    sigma = np.linspace(0.0, 1.0, controls + 2)
    base = np.column_stack(curve(sigma))
    probe = np.linspace(0.0, 1.0, 400)
    d_min = space.safety_margin + clearance_slack

    def build(offsets):
        pts = _points(base, offsets)
        if pts is None:
            return None
        try:
            return CoordinationCurve.from_spline(pts)
        except CoordspaceError:
            return None

    def cost(offsets):
        c = build(offsets)
        if c is None:
            return 1e3
        s1, s2 = c(probe)
        gap = space.distance(s1, s2).distance.min() - d_min
        if gap <= 0:
            return 1e2 - gap  # infeasible, but graded so the simplex can leave
        return fast_duration(scenario, c, gridpoints)

    start = np.zeros(controls)
    best_cost = cost(start)
    result = minimize(cost, start, method="Nelder-Mead",
                      options={"maxfev": evaluations, "xatol": 1e-4, "fatol": 1e-6,
                               "initial_simplex": np.vstack((start, 0.03 * np.eye(controls)))})
    if result.fun < best_cost and build(result.x) is not None:
        return build(result.x), float(result.fun)
    return build(start) or curve, float(best_cost)
