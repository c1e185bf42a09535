r"""One phase of the exact integration (between two stops): its three sweeps.

See :mod:`~coordspace.timing.integration` for the method: :func:`integrate_phase` runs the
forward sweep F from the phase's start, the backward sweep B from its end down to where it
meets F, and the last forward sweep along B from there, and joins F up to the meeting point
with the last sweep into the phase's knots, stage σ̈ and switching points.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from coordspace.timing.integration_passes import (
    END_TOO_FAST,
    END_UNREACHABLE,
    OK,
    START_TOO_FAST,
    TOO_MANY,
    ForwardKnots,
    backward_pass,
    forward_pass,
)
from coordspace.timing.integration_steps import KnotCurve, StepTolerances, dopri_step
from coordspace.timing.phase_plane import TORQUE, accel_bounds, mvc, on_mvc, row_name, scratch
from coordspace.timing.solution import InfeasibleError, SwitchingPoint
from coordspace.timing.switching import classify

__all__ = ["PhaseEnds", "PhaseMotion", "StepArraysFull", "infeasible", "integrate_phase"]


class PhaseEnds(NamedTuple):
    """One phase of the motion: between two stops (the curve's ends or its corners)."""

    #: σ at its start.
    lo: float
    #: σ at its end (just left of a corner, so that it sees the coefficients of its own side).
    hi: float
    #: σ̇² [1/s²] at its start.
    x_start: float
    #: σ̇² [1/s²] at its end.
    x_end: float


class PhaseMotion(NamedTuple):
    """The motion of one phase, as :func:`integrate_phase` integrated it (K stages)."""

    #: Knots, ascending, shape (K + 1,).
    sigma: np.ndarray
    #: σ̇² [1/s²] at the knots, shape (K + 1,).
    x: np.ndarray
    #: σ̈ [1/s²] at the start of each stage, shape (K,).
    accel_start: np.ndarray
    #: σ̈ [1/s²] at the end of each stage, shape (K,).
    accel_end: np.ndarray
    #: Where the motion leaves B, in increasing σ.
    switching_points: list[SwitchingPoint]
    #: σ where the motion meets B (σ̈ switching from β to α; first where B meets F), in
    #: increasing σ.
    control_switches: list[float]


_NO_TYPES = np.empty(0, dtype=np.int64)


def _forward_buffers(cap: int) -> ForwardKnots:
    return ForwardKnots(*(np.empty(cap) for _ in range(4)),
                        *(np.empty(cap, dtype=np.int64) for _ in range(2)))


class StepArraysFull(Exception):
    """The step arrays are full: :func:`integrate_phase` needs a larger capacity."""


def integrate_phase(system, model, breaks, ends: PhaseEnds, tolerances: StepTolerances,
                    cap: int) -> PhaseMotion:
    """The motion of one phase: the three sweeps of the module notes.

    Args:
        system: The :class:`~coordspace.timing.system.CoupledSystem`.
        model: Its :class:`~coordspace.timing.phase_plane.PhaseModel`.
        breaks: The breakpoints of the coefficients in σ, ascending, shape (P,).
        ends: The phase.
        tolerances: Error control of the steps.
        cap: Capacity of the step arrays.

    Raises:
        StepArraysFull: The step arrays are too small.
        InfeasibleError: No motion meets the limits.
    """
    lo, hi = ends.lo, ends.hi
    if ends.x_start > mvc(model, lo, scratch(model))[0] * (1 + 1e-9):
        _check(system, model, START_TOO_FAST, lo)
    forward = _first_forward(system, model, breaks, ends, tolerances, cap)
    braking, meet = _braking_curve(system, model, breaks, ends, tolerances, forward, cap)
    head = _forward_head(model, forward, meet, lo, hi)
    braking.x[0] = head.x[-1]
    # 3. on from the meeting point along B, leaving it with σ̈ = β where it can
    out = _forward_buffers(cap)
    n, n_leave, n_meet, status, where = forward_pass(
        model, breaks, braking, meet, hi, braking.x[0], True, tolerances, out)
    _check(system, model, status, where)
    sigma = np.concatenate((head.sigma[:-1], out.sigma[:n]))
    x = np.concatenate((head.x[:-1], out.x[:n]))
    first = len(head.sigma) - 1  # the knot of the meeting point
    switching = [_switching_point(model, breaks, sigma, x, first + abs(int(i)), i < 0)
                 for i in out.leaves[:n_leave]]
    control = [float(meet)] + [float(sigma[first + i]) for i in out.meets[:n_meet]]
    accel_start = np.concatenate((head.accel_start, out.accel_start[:n - 1]))
    accel_end = np.concatenate((head.accel_end, out.accel_end[:n - 1]))
    keep = np.flatnonzero(np.diff(sigma) > 0)  # no zero-length stages
    last = np.append(keep, len(sigma) - 1)
    return PhaseMotion(sigma[last], x[last], accel_start[keep], accel_end[keep], switching,
                       control)


def _first_forward(system, model, breaks, ends, tolerances, cap) -> KnotCurve:
    """1. Forward from the start with σ̈ = β until the MVC: the curve F (no stage types)."""
    empty = np.empty(0)
    out = _forward_buffers(cap)
    n, _, _, status, _ = forward_pass(model, breaks, KnotCurve(empty, empty, empty, empty, empty),
                                      ends.lo, ends.hi, ends.x_start, False, tolerances, out)
    _check(system, model, status, ends.hi)
    forward = KnotCurve(out.sigma[:n], out.x[:n], out.accel_start[:n - 1],
                        out.accel_end[:n - 1], _NO_TYPES)
    if forward.sigma[-1] >= ends.hi and \
            forward.x[-1] < ends.x_end * (1.0 - 1e-6) - 1e-12 * tolerances.x_ref:
        _check(system, model, END_UNREACHABLE, ends.hi)
    return forward


def _braking_curve(system, model, breaks, ends, tolerances, forward,
                   cap) -> tuple[KnotCurve, float]:
    """2. Backward from the end: B, down to σ where it meets F; B in ascending σ, and σ."""
    # the sweep's buffers, in its (descending) order: accel_start at each stage's upper end
    out = KnotCurve(np.empty(cap), np.empty(cap), np.empty(cap), np.empty(cap),
                    np.empty(cap, dtype=np.int64))
    n, status, meet = backward_pass(model, breaks, ends.lo, ends.hi, ends.x_end, tolerances,
                                    forward, out)
    _check(system, model, status, meet)
    stage_type, accel_start, accel_end = (a[:n - 1][::-1].copy()
                                          for a in (out.stage_type, out.accel_end,
                                                    out.accel_start))
    return KnotCurve(out.sigma[:n][::-1].copy(), out.x[:n][::-1].copy(), accel_start,
                     accel_end, stage_type), meet


def _forward_head(model, forward, meet, lo, hi) -> KnotCurve:
    """F up to the meeting point with B, its last step ending there (no stage types)."""
    sigma, x, accel_start, accel_end = (forward.sigma, forward.x, forward.accel_start,
                                        forward.accel_end)
    k = int(np.searchsorted(sigma, meet, side="left")) - 1
    if k >= 0 and meet > sigma[k] and k == len(sigma) - 1:
        # B meets F beyond its end, where F reached the MVC: F goes on along the MVC
        work = scratch(model)
        accel_here = on_mvc(model, sigma[k], work, lo, hi, 1)[1]
        x_meet, accel_meet, _ = on_mvc(model, meet, work, lo, hi, 1)
        return KnotCurve(np.append(sigma, meet), np.append(x, x_meet),
                         np.append(accel_start, accel_here), np.append(accel_end, accel_meet),
                         _NO_TYPES)
    if k >= 0 and meet > sigma[k]:
        work = scratch(model)
        x_meet, slope_meet, _ = dopri_step(model, work, sigma[k], x[k], 2 * accel_start[k],
                                           meet - sigma[k], 1)
        return KnotCurve(np.append(sigma[:k + 1], meet), np.append(x[:k + 1], x_meet),
                         np.append(accel_start[:k], accel_start[k]),
                         np.append(accel_end[:k], 0.5 * slope_meet), _NO_TYPES)
    empty = np.empty(0)
    return KnotCurve(sigma[:1], x[:1], empty, empty, _NO_TYPES)


def _switching_point(model, breaks, sigma, x, k: int, arc_end: bool) -> SwitchingPoint:
    """The switching point at knot k; ``arc_end``: the end of a velocity-limit arc of B."""
    kind = "velocity_limit" if arc_end else classify(model, float(sigma[k]), breaks)
    return SwitchingPoint(float(sigma[k]), float(x[k]), kind)


def infeasible(system, message: str, sigma: float, constraint: str) -> InfeasibleError:
    """The error for no motion at σ: its message, σ, s1 and s2 there, the constraint."""
    cs = system.curve.evaluate(np.array([float(sigma)]))
    return InfeasibleError(message, sigma, float(cs.s1[0]), float(cs.s2[0]), constraint)


def _check(system, model, status: int, where: float) -> None:
    """Raise for a failed sweep, saying where and which limit."""
    if status == OK:
        return
    if status == TOO_MANY:
        raise StepArraysFull
    limits = system.limits
    f = scratch(model)
    x_max, kind, ri, _, _ = mvc(model, where, f)
    if status == END_TOO_FAST:
        raise infeasible(system, f"the end speed exceeds the maximum-velocity curve (σ̇² ≤ "
                         f"{x_max:.6g} 1/s²)", where, row_name(limits, kind, ri))
    if status == START_TOO_FAST:
        raise infeasible(system, "the start speed is too high to brake in time for the "
                         "limits ahead", where, "deceleration limits")
    if status == END_UNREACHABLE:
        raise infeasible(system, "the end speed cannot be reached: even the largest "
                         "acceleration falls short", where, "acceleration limits")
    row = accel_bounds(model, f, 0.0)[2]
    raise infeasible(system, "the motion cannot brake to the end speed: even the largest "
                     "deceleration is not enough (σ̇ reaches 0 before the end)", where,
                     row_name(limits, TORQUE, row))
