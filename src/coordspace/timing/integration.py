r"""Exact minimum-time scaling by numerical integration (Bobrow–Dubowsky–Gibson, Shin–McKay).

In the phase plane (σ, x = σ̇²) the admissible accelerations are α(σ, x) ≤ σ̈ ≤ β(σ, x)
and x ≤ x_max(σ), the maximum-velocity curve (MVC), see :mod:`~coordspace.timing.phase_plane`.
The time-optimal motion is bang-bang: σ̈ = β or α, except where it slides along a
velocity-limit arc of the MVC. Three sweeps, each an adaptive Dormand–Prince 5(4)
integration of dx/dσ = 2σ̈ with event location (regula falsi on the step length):

1. **Forward** from (0, x_start) with σ̈ = β until the curve F reaches the MVC or the end.
2. **Backward** from (1, x_end) with σ̈ = α, capped by the MVC, until it meets F: where it
   reaches the MVC it follows it as long as 2α ≤ x_max' (the states there can still brake
   to the end) and leaves it, again with α, where 2α > x_max'. This curve B bounds the states
   from which the end can be reached; the points where it leaves the MVC are the switching
   points: tangent points, discontinuity points, zero-inertia points (a row with A_k = 0,
   e.g. σ = 0 on s2 = s1**2) and the ends of velocity-limit arcs.
3. **Forward** from where B meets F, along B (σ̈ = α on braking arcs, x_max'/2 on
   velocity-limit arcs), leaving it with σ̈ = β wherever B runs along the MVC more steeply
   than β can follow (at a switching point), and meeting it again.

The profile is the pointwise minimum of the forward curves and B. Steps end at the
breakpoints of the coefficients (the curve's, and the paths' junctions): σ̈ may jump there,
and the state stays below the MVC of both sides.

The knots of the returned :class:`~coordspace.timing.solution.PhaseSolution` are the accepted
steps, plus a knot wherever the limit that binds a bang arc changes inside a step
(:mod:`~coordspace.timing.integration_kinks`); each stage carries the integrated σ̈ at both
of its ends, and between them σ̇(t) is their cubic Hermite (the solution's second kind of
stage), so that σ̈ follows the bang arcs to high order and the torques meet their limits
between knots to ~1e-8 (the coefficient splines). Steps are limited by the integration
error (``tolerance``) and by ``knot_tolerance``, the relative time error per stage of a
chord (x linear) between the knots, which keeps the knots dense where the arcs bend.
The duration agrees with the converged optimum to ~1e-8 relative on the demo.

The stepping is in :mod:`~coordspace.timing.integration_steps`, the sweeps in
:mod:`~coordspace.timing.integration_passes` (their stages and caps in
:mod:`~coordspace.timing.integration_stages`), the switching points in
:mod:`~coordspace.timing.switching`; :mod:`~coordspace.timing.integration_phase` assembles
the sweeps of one phase (between stops), and this module joins the phases and validates.
"""

from __future__ import annotations

import itertools
import time

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.timing.integration_kinks import kink_knots
from coordspace.timing.integration_phase import (
    PhaseEnds,
    PhaseMotion,
    StepArraysFull,
    infeasible,
    integrate_phase,
)
from coordspace.timing.integration_steps import StepTolerances, stage_errors
from coordspace.timing.phase_plane import TORQUE, build_model, grid_mvc, row_name
from coordspace.timing.solution import PhaseSolution, stage_durations

__all__ = ["solve_integration"]


def _split_kinks(model, sigma, x, u_stage):
    """The knots with those of :func:`~.integration_kinks.kink_knots` inserted."""
    stage, ks, kx, before, after = kink_knots(model, sigma, x, u_stage[0], u_stage[1], 1e-9)
    return _insert(sigma, x, u_stage, stage, ks, kx, before, after)


def _insert(sigma, x, u_stage, stage, ks, kx, before, after):
    """Knots (ks, kx) inserted into the stages ``stage``, with σ̈ ``before`` and ``after``."""
    if not len(stage):
        return sigma, x, u_stage
    at = stage + 1
    u0 = np.insert(u_stage[0], at, after)
    u1 = np.insert(u_stage[1], stage, before)
    return np.insert(sigma, at, ks), np.insert(x, at, kx), np.stack((u0, u1))


#: Stages shorter than this in σ are slivers (see :func:`_consistent_slivers`).
_SLIVER = 1e-8


def _consistent_slivers(sigma, x, u_stage):
    """x at the end of each sliver made consistent with its integrated σ̈.

    The sweeps leave stages of ~1e-9 in σ (~1e-9 s) at some switching points. Their σ̈ is
    the integrated one, but the difference of x across them is rounding (~1e-14 of x from
    the maximum-velocity curve's roots), which over ~1e-9 s means σ̈ wrong by ~1e-5. There
    x at the far end is set to x + 2 h σ̈ (σ̈ the stage's mean), a change of ~1e-14 that the
    following stage, many orders longer, does not feel. An end at rest (a stop) stays, and
    the near end moves instead.
    """
    x = x.copy()
    for k in np.flatnonzero(np.diff(sigma) < _SLIVER):
        step = (u_stage[0, k] + u_stage[1, k]) * (sigma[k + 1] - sigma[k])
        if x[k + 1] != 0.0:
            x[k + 1] = max(x[k] + step, 0.0)
        elif x[k] != 0.0 and k > 0:
            x[k] = max(x[k + 1] - step, 0.0)
    return sigma, x, u_stage


def solve_integration(
    system,
    x_start: float = 0.0,
    x_end: float = 0.0,
    tolerance: float = 1e-12,
    *,
    knot_tolerance: float = 1e-5,
    grid_points: int = 256,
    max_knots: int = 200_000,
) -> PhaseSolution:
    r"""The exact minimum-time motion along the curve, by bang-bang integration.

    Args:
        system: The :class:`~coordspace.timing.system.CoupledSystem`; every limit applies
            (torque with viscous and Coulomb friction, torque–speed lines, joint velocity,
            acceleration and path-speed limits). At the curve's corners σ̇ = 0.
        x_start: σ̇² at σ = 0 [1/s²].
        x_end: σ̇² at σ = 1 [1/s²].
        tolerance: Integration error of x per unit σ, relative to the largest x_max [−].
        knot_tolerance: Relative time error allowed per stage for a chord (x linear)
            between the accepted steps [−]: it keeps the knots dense where the arcs bend;
            their count grows as 1/√knot_tolerance.
        grid_points: σ samples of the coefficient splines over [0, 1] (error O(h⁴)).
        max_knots: Capacity of the step arrays.

    Returns:
        The solution (method "integration"), knots at the accepted steps, σ̈ at both ends
        of each stage (``solution.ddsigma``). Its ``info`` (a :class:`SolutionInfo`) has
        ``switching_points`` (:class:`~coordspace.timing.solution.SwitchingPoint`: σ, x
        and kind, "tangent", "discontinuity", "zero_inertia" or "velocity_limit"),
        ``control_switches`` (σ where the motion meets B, σ̈ switching from β to α),
        ``steps``, ``error_estimate`` [s] (the difference from a Richardson-extrapolated
        chord time of the stages, plus the integration tolerance times the duration),
        ``grid_points`` and ``run_time`` [s].

    Raises:
        InfeasibleError: No motion meets the limits (e.g. a holding torque above its limit,
            where the MVC reaches 0), with σ, s1, s2 and the binding constraint.
        ModelError: Negative x_start or x_end, tolerances outside (0, 1), fewer than 8 grid
            points, or max_knots too small.
    """
    start_time = time.perf_counter()
    _check_arguments(x_start, x_end, tolerance, knot_tolerance, grid_points)
    model, sample, breaks = build_model(system, grid_points)
    tolerances = StepTolerances(tolerance, knot_tolerance, _x_scale(system, model, sample),
                                0.05)
    stops = np.unique(np.concatenate(([0.0, 1.0], system.stops)))
    phases = [_solve_phase(system, model, breaks,
                           PhaseEnds(lo, hi, float(x_start) if lo == 0.0 else 0.0,
                                     float(x_end) if hi == 1.0 else 0.0),
                           tolerances, max_knots)
              for lo, hi in itertools.pairwise(stops)]
    sigma = np.concatenate([p.sigma[int(i > 0):] for i, p in enumerate(phases)])
    x = np.maximum(np.concatenate([p.x[int(i > 0):] for i, p in enumerate(phases)]), 0.0)
    u_stage = np.stack((np.concatenate([p.accel_start for p in phases]),
                        np.concatenate([p.accel_end for p in phases])))
    sigma, x, u_stage = _consistent_slivers(*_split_kinks(model, sigma, x, u_stage))
    h = np.diff(sigma)
    solution = PhaseSolution("integration", sigma, x, np.diff(x) / (2 * h),
                             max_velocity=grid_mvc(model, sigma)[0],
                             ddsigma=u_stage.T.copy())
    duration = solution.duration
    # the stage time by Richardson's extrapolation of the chord rule, an independent
    # high-order estimate: its difference from the Hermite stages' own time
    richardson = float(np.sum(stage_durations(sigma, x)
                              - stage_errors(sigma, x, u_stage[0], u_stage[1])))
    return solution.with_info(
        switching_points=tuple(itertools.chain.from_iterable(p.switching_points
                                                             for p in phases)),
        control_switches=tuple(itertools.chain.from_iterable(p.control_switches
                                                             for p in phases)),
        steps=len(sigma) - 1,
        error_estimate=float(abs(duration - richardson) + tolerance * duration),
        grid_points=len(sample.sigma), run_time=time.perf_counter() - start_time)


def _check_arguments(x_start, x_end, tolerance, knot_tolerance, grid_points) -> None:
    """Raise ModelError for arguments of :func:`solve_integration` out of their range."""
    for name, value in (("x_start", x_start), ("x_end", x_end)):
        if not (np.isfinite(value) and value >= 0):
            raise ModelError(name, value, "must be ≥ 0 [1/s²]")
    for name, value in (("tolerance", tolerance), ("knot_tolerance", knot_tolerance)):
        if not (np.isfinite(value) and 0 < value < 1):
            raise ModelError(name, value, "must lie in (0, 1)")
    if int(grid_points) != grid_points or grid_points < 8:
        raise ModelError("grid_points", grid_points, "must be an integer ≥ 8")


def _x_scale(system, model, sample) -> float:
    """The largest finite x_max [1/s²] on the spline grid (1 where none is finite).

    Raises InfeasibleError where the limits cannot be met even at rest (x_max = 0).
    """
    x_max, _, rows, rest_ok = grid_mvc(model, sample.sigma)
    if not rest_ok.all():
        i = int(np.argmin(rest_ok))
        names = [row_name(system.limits, TORQUE, int(r)) for r in dict.fromkeys(rows[i])]
        raise infeasible(system, "the limits cannot be met even at rest (x_max = 0): a "
                         "holding torque exceeds what the other limits allow",
                         sample.sigma[i], " against ".join(names))
    finite = x_max[np.isfinite(x_max)]
    return float(finite.max()) if len(finite) else 1.0


def _solve_phase(system, model, breaks, ends: PhaseEnds, tolerances: StepTolerances,
                 max_knots: int) -> PhaseMotion:
    """The motion of one phase, the step arrays grown (up to ``max_knots``) until it fits.

    A phase ending at a stop is integrated up to just left of it, so that its end sees the
    coefficients of its own side (they jump at a corner of a path); its last knot is then
    set to the stop.
    """
    top = ends.hi if ends.hi == 1.0 else ends.hi - 4e-16
    cap = min(int(max_knots), 16384)
    while True:
        try:
            motion = integrate_phase(system, model, breaks, ends._replace(hi=top), tolerances,
                                     cap)
        except StepArraysFull:
            if cap >= max_knots:
                raise ModelError("max_knots", max_knots, "is too small for the "
                                 "tolerances") from None
            cap = min(4 * cap, int(max_knots))
        else:
            motion.sigma[-1] = ends.hi
            return motion
