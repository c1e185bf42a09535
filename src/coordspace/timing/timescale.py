"""One call for the minimum-time motion along a coordination curve, by any method.

Every method stops where the system requires it (:attr:`CoupledSystem.stops`: the curve's
corners and every corner of a robot's path that the curve passes with ds_r/dσ > 0) and sees
the coefficients of both sides of every breakpoint.

How ``auto`` chooses: the exact ``integration`` (bang-bang, every kind of limit, the
converged optimum to ~1e-8 relative), except where the curve stands still at an end at which
rest is asked (a timed motion pair from rest, e.g. a delay): there σ̇ is free and unbounded,
which the integration cannot start from, and ``reachability`` is used. Where the integration
fails, or its motion fails the audit or needs slowing down by more than 1e-5 (it is not
exact along singular arcs of the torque-limited MVC, which curves that hold one robot still
produce), ``auto`` also runs reachability (dynamic programming for non-linear constraints)
and keeps the faster motion that passes the audit, logging a warning and recording why in
``solution.info.fallback``. The integration's
and dynamic programming's results are then slowed down by the least factor that meets every
limit on the audit's dense states (``solution.info.time_stretch``, ~1e-7 for the
integration).

``reachability`` (TOPP-RA) enforces the limits at both ends of every stage and then, by
default, in continuous time: the exact motion between knots (constant σ̈) is checked at
interior points of every stage, and where a limit is exceeded the bounds of that stage are
tightened by the excess and the problem solved again. The result passes the dense audit
(``Trajectory.audit``) to 1e-9; ``continuous=False`` gives the plain discretised solution (the
one toppra computes at the same grid), which converges to the optimum at first order in the
grid's step (0.11 % slower at N = 1000 on the demo).
"""

from __future__ import annotations

import dataclasses
import logging
import math

import numpy as np

from coordspace.defaults import GRIDPOINTS
from coordspace.exceptions import CoordspaceError, ModelError
from coordspace.scenario import Scenario
from coordspace.timing.audit import worst_ratio
from coordspace.timing.constraints import LinearConstraints, linear_constraints
from coordspace.timing.solution import InfeasibleError, PhaseSolution
from coordspace.timing.system import CoupledSystem, SystemSample
from coordspace.timing.trajectory import AUDIT_PER_STAGE, Trajectory

__all__ = ["METHODS", "least_slowdown", "reachability_constraints", "time_scale", "timing_grid"]

METHODS = ("auto", "reachability", "integration", "dynamic_programming")

logger = logging.getLogger(__name__)


def timing_grid(system: CoupledSystem, gridpoints: int) -> np.ndarray:
    """Uniform knots in σ with the system's breakpoints and stops added, shape (≈ N,)."""
    if gridpoints < 2:
        raise ModelError("gridpoints", gridpoints, "must be ≥ 2")
    return np.unique(np.clip(np.concatenate([np.linspace(0.0, 1.0, gridpoints),
                                             system.breakpoints, system.stops]), 0.0, 1.0))


def reachability_constraints(system: CoupledSystem,
                             gridpoints: int) -> tuple[SystemSample, LinearConstraints]:
    """The system on its timing grid, and its constraints for TOPP-RA.

    Where the system has interior breakpoints the constraints carry the left-hand rows at
    the knots (the end of each stage sees its own piece); at the system's stops x_max = 0.
    """
    grid = timing_grid(system, gridpoints)
    sample = system.evaluate(grid)
    cons = linear_constraints(sample, system.limits)
    inner = system.breakpoints
    if np.any((inner > 0) & (inner < 1)):
        cons = cons.with_left(linear_constraints(system.evaluate(grid, side="left"),
                                                 system.limits))
    if len(system.stops):
        x_max = cons.x_max.copy()
        x_max[np.isin(grid, system.stops)] = 0.0
        cons = dataclasses.replace(cons, x_max=x_max)
    return sample, cons


def _free_ends(ds: np.ndarray, x0: float, x1: float):
    """None (free) for an end where the curve stands still (ds1 = ds2 = 0) and rest is asked.

    There both robots are at rest whatever σ̇ is, so "rest to rest" asks nothing of σ̇.

    Args:
        ds: ds_r/dσ at the curve's ends, shape (2, 2) (σ = 0, then σ = 1).
        x0: σ̇² asked at the start.
        x1: σ̇² asked at the end.
    """
    still = np.all(np.abs(ds) <= 1e-12, axis=1)
    return (None if still[0] and x0 == 0 else x0), (None if still[1] and x1 == 0 else x1)


def _end_slopes(curve) -> np.ndarray:
    """ds_r/dσ at σ = 0 and σ = 1, shape (2, 2)."""
    ends = curve.evaluate(np.array([0.0, 1.0]))
    return np.stack((ends.ds1, ends.ds2), axis=1)


def _stage_points(sigma: np.ndarray, per_stage: int) -> tuple[np.ndarray, np.ndarray]:
    # interior points, and the left limit at the stage's end (the curve's second
    # derivatives may jump at a knot: the end of a stage sees the left-hand values)
    frac = np.append(np.arange(1, per_stage) / per_stage, 1.0 - 1e-9)
    pts = sigma[:-1, None] + np.diff(sigma)[:, None] * frac[None, :]
    stage = np.repeat(np.arange(len(sigma) - 1), per_stage)
    return pts.ravel(), stage


def _excess(dense: LinearConstraints, stage: np.ndarray, sol: PhaseSolution):
    """Largest excess of each row (and of x_max) over each stage's interior points."""
    sig0 = sol.sigma[stage]
    u = sol.u[stage] if len(sol.u) else np.zeros_like(sig0)
    x = np.maximum(sol.x[stage] + 2 * u * (dense.sigma - sig0), 0.0)
    value = dense.A * u[:, None] + dense.B * x[:, None] + dense.C
    over = np.maximum(value - dense.upper, 0.0)
    under = np.maximum(dense.lower - value, 0.0)
    vel = np.maximum(x - dense.x_max, 0.0)
    n_stage = len(sol.sigma) - 1
    out_hi = np.zeros((n_stage, over.shape[1]))
    out_lo = np.zeros_like(out_hi)
    out_v = np.zeros(n_stage)
    np.maximum.at(out_hi, stage, over)
    np.maximum.at(out_lo, stage, under)
    np.maximum.at(out_v, stage, vel)
    scale = np.maximum(np.abs(dense.upper), np.abs(dense.lower))
    rel = np.where(np.isfinite(scale) & (scale > 0), np.maximum(over, under) / scale, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        rel_v = np.where(np.isfinite(dense.x_max) & (dense.x_max > 0), vel / dense.x_max, 0.0)
    return out_hi, out_lo, out_v, max(float(rel.max(initial=0)), float(rel_v.max(initial=0)))


def _continuous_reachability(system, cons, s, x0, x1, scheme, per_stage=10, iterations=16):
    from coordspace.timing.reachability import solve_reachability

    pts, stage = _stage_points(cons.sigma, per_stage)
    dense = linear_constraints(system.evaluate(pts), system.limits)
    sol = solve_reachability(cons, x_start=x0, x_end=x1, scheme=scheme, s=s)
    for it in range(iterations):
        hi, lo, vel, worst = _excess(dense, stage, sol)
        if worst <= 1e-12:
            return sol.with_info(continuous_iterations=it)
        upper, lower, x_max = cons.upper.copy(), cons.lower.copy(), cons.x_max.copy()
        for side in (0, 1):  # both knots of each offending stage
            idx = np.arange(len(hi)) + side
            np.subtract.at(upper, idx, 2.0 * hi)
            np.add.at(lower, idx, 2.0 * lo)
            np.subtract.at(x_max, idx, 2.0 * vel)
        cons = dataclasses.replace(cons, upper=upper, lower=lower,
                                   x_max=np.maximum(x_max, 0.0))
        sol = solve_reachability(cons, x_start=x0, x_end=x1, scheme=scheme, s=s)
    return sol.with_info(continuous_iterations=iterations)


def time_scale(
    scenario: Scenario,
    curve,
    method: str = "auto",
    gridpoints: int = GRIDPOINTS,
    start_speed: float = 0.0,
    end_speed: float = 0.0,
    scheme: str = "interpolation",
    continuous: bool = True,
    **options,
) -> Trajectory:
    """The minimum-time motion of both robots along ``curve`` under all their limits.

    Args:
        scenario: The scenario (arms, paths, limits).
        curve: The coordination curve (a :class:`~coordspace.curves.Curve`).
        method: ``"reachability"`` (TOPP-RA), ``"integration"`` (exact bang-bang),
            ``"dynamic_programming"`` (the paper's method) or ``"auto"`` (see the module
            notes: the exact integration, or reachability where the curve stands still at
            an end). The method used is ``trajectory.method``, the one asked for
            ``solution.info.method_requested``.
        gridpoints: Knots of the σ grid (reachability).
        start_speed: σ̇ at the start [1/s] (0: from rest).
        end_speed: σ̇ at the end [1/s] (0: to rest).
        scheme: ``"interpolation"`` (limits at both ends of each stage) or ``"collocation"``.
        continuous: Meet the limits between knots too: reachability tightens its stages,
            the other methods are slowed down by the least factor needed.
        **options: Passed to the integration or dynamic-programming solver.

    Raises:
        ModelError: Unknown method, bad speeds, or constraints the method cannot handle.
        InfeasibleError: No motion along the curve meets the limits (says where).
    """
    if method not in METHODS:
        raise ModelError("method", method, f"must be one of {', '.join(METHODS)}")
    for name, value in (("start_speed", start_speed), ("end_speed", end_speed)):
        if not (np.isfinite(value) and value >= 0):
            raise ModelError(name, value, "must be ≥ 0 [1/s]")
    system = CoupledSystem(scenario, curve)
    x0, x1 = float(start_speed) ** 2, float(end_speed) ** 2
    if method == "auto":
        free = _free_ends(_end_slopes(curve), x0, x1)
        chosen = "reachability" if None in free else "integration"
    else:
        chosen = method
    try:
        trajectory = _timed(system, chosen, gridpoints, x0, x1, scheme, continuous, options)
        failure = (None if method != "auto" or chosen != "integration" or not continuous
                   else _inexact(trajectory))
    except (InfeasibleError, ModelError) as exc:
        if method != "auto" or chosen != "integration":
            raise
        trajectory, failure = None, f"failed ({exc})"
    if failure is not None:
        # the exact method failed where a discretised one may not: never leave a user
        # without a motion that exists, nor give a slower one than another method finds
        nonlinear = system.limits.has_torque_speed or any(
            np.any(np.asarray(arm.viscous_friction) != 0) for arm in system.arms)
        other = "dynamic_programming" if nonlinear else "reachability"
        try:
            fallback = _timed(system, other, gridpoints, x0, x1, scheme, continuous, {})
        except CoordspaceError:
            if trajectory is None:
                raise
        else:
            if (trajectory is None or not trajectory.audit().passed
                    or (fallback.audit().passed and fallback.duration < trajectory.duration)):
                note = f"integration {' '.join(failure.split())[:200]}; used {other}"
                logger.warning("time scaling along %s: %s", curve.label,
                               note)
                trajectory = fallback.with_info(fallback=note)
    return trajectory.with_info(method_requested=method)


#: A slowdown above this after the integration means its stages missed the bang arcs
#: (singular arcs along the torque MVC, where it is not exact): another method is tried.
_INEXACT_STRETCH = 1e-5


def _inexact(trajectory: Trajectory) -> str | None:
    """Why an integration result is not the exact optimum, or None when it is."""
    if not trajectory.audit().passed:
        return "gave a motion that fails the audit: " + "; ".join(trajectory.audit().failures)
    stretch = trajectory.solution.info.time_stretch - 1.0
    if stretch > _INEXACT_STRETCH:
        return f"needed slowing down by {stretch:.3g} to meet the limits"
    return None


def _timed(system, method, gridpoints, x0, x1, scheme, continuous, options) -> Trajectory:
    """The trajectory of one method.

    With ``continuous`` it is slowed down until it meets every limit on the audit's states
    (a no-op where it already does).
    """
    trajectory = Trajectory.from_solution(
        system, _solve(system, method, gridpoints, x0, x1, scheme, continuous, options))
    return least_slowdown(trajectory) if continuous else trajectory


def _solve(system, method, gridpoints, x0, x1, scheme, continuous, options) -> PhaseSolution:
    """The phase-plane solution of one method (see :func:`time_scale`)."""
    if method == "reachability":
        sample, cons = reachability_constraints(system, gridpoints)
        if cons.nonlinear:
            raise ModelError(
                "method", method,
                f"cannot handle {cons.nonlinear} (not linear in σ̈ and σ̇²): use "
                "method='integration' or 'dynamic_programming'")
        x0, x1 = _free_ends(sample.ds[[0, -1]], x0, x1)
        if continuous:
            solution = _continuous_reachability(system, cons, sample.s, x0, x1, scheme)
        else:
            from coordspace.timing.reachability import solve_reachability

            solution = solve_reachability(cons, x_start=x0, x_end=x1, scheme=scheme,
                                          s=sample.s)
        return _at_rest_at_stops(solution, system.stops)
    if method == "integration":
        from coordspace.timing.integration import solve_integration

        return solve_integration(system, x_start=x0, x_end=x1, **options)
    from coordspace.timing.dynamic_programming import solve_dynamic_programming

    return solve_dynamic_programming(system, x_start=x0, x_end=x1, **options)


def _at_rest_at_stops(solution: PhaseSolution, stops: np.ndarray) -> PhaseSolution:
    """The solution with σ̇² exactly 0 at the stops (the LPs leave rounding, ~1e-15 there)."""
    at = np.isin(solution.sigma, stops)
    if not at.any() or not np.any(solution.x[at]):
        return solution
    x = solution.x.copy()
    x[at] = 0.0
    return dataclasses.replace(solution, x=x, u=np.diff(x) / (2.0 * np.diff(solution.sigma)))


def least_slowdown(trajectory: Trajectory, per_stage: int = AUDIT_PER_STAGE,
                   precision: float = 1e-10) -> Trajectory:
    """The trajectory slowed down uniformly by the least factor k ≥ 1 that meets every limit.

    The integration method's stages follow the exact bang-bang σ̈ to high order, but its
    coefficients are splines and its steps have a tolerance, so a limit met at the knots can
    be exceeded by a hair between them (dynamic programming's stages: first order in the
    step). Slowing down by k (σ̇ → σ̇/k, σ̈ → σ̈/k²) shrinks the inertial torques by k² and
    raises torque–speed bounds, so a small k restores every limit. The audit's states are
    evaluated once; the ratios for each trial k follow from them without re-evaluating the
    system. k is found by bisection to ``precision`` and recorded in
    ``solution.info.time_stretch`` (1 when nothing is exceeded); a violation that slowing
    down cannot mend (e.g. a holding torque) is left for the audit to report.
    """
    states = trajectory.audit_states(per_stage)
    limits = trajectory.system.limits
    sol = trajectory.solution
    first = worst_ratio(states, limits)
    if first <= 1.0:
        return trajectory.with_info(time_stretch=1.0)
    # bisect on the violating states: slowing down moves each torque towards its value at
    # rest, c + (τ − c)/k² (a convex combination), so that limits met stay met (checked
    # on all the states at the end, and bisected on all of them where that fails)
    near = tuple(s.take(s.ratios(limits).ratio.max(axis=1, initial=0.0) > 1.0)
                 for s in states)
    k = _bisect_stretch(near, limits, first, precision)
    if k is not None and worst_ratio(states, limits, k) > 1.0:
        k = _bisect_stretch(states, limits, first, precision)
    if k is None:
        # cannot be mended by slowing down (e.g. gravity-bound)
        return trajectory.with_info(time_stretch=1.0)
    return trajectory.slowed(k).with_info(time_stretch=k, duration_unstretched=sol.duration)


def _bisect_stretch(states, limits, first: float, precision: float) -> float | None:
    """The least k ≥ 1 (to ``precision``) with every ratio ≤ 1, or None above 1.5."""
    lo, hi = 1.0, max(math.sqrt(first), 1.0 + precision)
    while worst_ratio(states, limits, hi) > 1.0:
        lo, hi = hi, 1.0 + 2.0 * (hi - 1.0)
        if hi > 1.5:
            return None
    while hi - lo > precision:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if worst_ratio(states, limits, mid) <= 1.0 else (mid, hi)
    return hi
