"""The backward and forward sweeps of the integration method, as numba kernels.

:func:`backward_pass` integrates the braking curve B from the end, capped by the MVC;
:func:`forward_pass` integrates with σ̈ = β from the start, capped by the MVC (the first
sweep) or by B (the last sweep, which follows B and leaves it at the switching points). See
:mod:`~coordspace.timing.integration` for the method. The sweeps return one of the status
codes below and where it arose.
"""

from __future__ import annotations

from typing import NamedTuple

import numba as nb
import numpy as np

from coordspace.timing.integration_stages import (
    Sweep,
    above_cap,
    add_braking_stage,
    add_stage,
    bang_to_cap,
    brake_to_curve,
    brake_to_mvc,
    braking_accel,
    cross_down,
    meets_curve,
    slide_error,
    slide_onto_curve,
    slide_to_leave,
    start_backward,
)
from coordspace.timing.integration_steps import (
    FREE_STAGE,
    MVC_STAGE,
    BangStep,
    bang_slope,
    step_errors,
    step_factor,
)
from coordspace.timing.phase_plane import above, on_mvc, scratch
from coordspace.timing.switching import slide_end

__all__ = [
    "CANNOT_BRAKE",
    "END_TOO_FAST",
    "END_UNREACHABLE",
    "OK",
    "START_TOO_FAST",
    "TOO_MANY",
    "ForwardKnots",
    "backward_pass",
    "forward_pass",
]

#: stage types of B: a braking arc (σ̈ = α) or along the MVC
_FREE, _ON_MVC = FREE_STAGE, MVC_STAGE
#: status codes of the sweeps
OK, END_TOO_FAST, CANNOT_BRAKE, TOO_MANY, END_UNREACHABLE, START_TOO_FAST = range(6)


class ForwardKnots(NamedTuple):
    """Buffers that :func:`forward_pass` fills, of one capacity n_max each."""

    #: σ of the knots, ascending, shape (n_max,).
    sigma: np.ndarray
    #: x = σ̇² [1/s²] at the knots, shape (n_max,).
    x: np.ndarray
    #: σ̈ [1/s²] at the lower end of each stage, shape (n_max,).
    accel_start: np.ndarray
    #: σ̈ [1/s²] at the upper end of each stage, shape (n_max,).
    accel_end: np.ndarray
    #: Knots where the motion leaves B (negative −k: where it passes at knot k from a
    #: velocity-limit arc of B to a braking arc), int64, shape (n_max,).
    leaves: np.ndarray
    #: Knots where the motion meets B (σ̈ switches from β to α), int64, shape (n_max,).
    meets: np.ndarray


@nb.njit(cache=True)
def backward_pass(model, breaks, lo, hi, x_end, tolerances, forward, out):
    """Backward sweep: B(σ) from (hi, x_end) down to where it meets the forward curve F.

    ``tolerances`` is a :class:`StepTolerances`. F (``forward``) is a :class:`KnotCurve`
    with ascending knots and no stage types (all integrated up with σ̈ = β). B fills
    ``out``, a :class:`KnotCurve` of buffers: its knots come in decreasing σ; stage k (knot
    k to k + 1) has a stage type and σ̈ ``accel_start[k]`` at its upper end (knot k),
    ``accel_end[k]`` at its lower end; zero-length stages are jumps of B. Steps end at the
    breakpoints. Returns (number of knots, status, σ of the status); B ends where it meets
    F (status OK).
    """
    # (s, x): B's last knot; sliding: B runs along the MVC from there, with σ̈ = accel;
    # n: knots written; h: the next trial step length; stuck: grazing steps in a row
    f = scratch(model)  # work array of the phase-plane kernels
    sweep = Sweep(model, f, lo, hi, tolerances)
    too_fast, x, sliding, accel = start_backward(sweep, x_end, out)
    s, n, h, stuck = hi, 1, min(1e-3, tolerances.h_max), 0
    if too_fast:
        return 0, END_TOO_FAST, s
    break_below = np.searchsorted(breaks, s, side="left") - 1  # the breakpoint below s
    while s > lo:
        if n >= len(out.sigma) - 4:
            return n, TOO_MANY, s
        stop = max(breaks[break_below], lo) if break_below >= 0 else lo
        h_before_stop = h
        h = min(h, s - stop)  # this step ends at the next breakpoint at the latest
        at_stop = False
        if sliding:  # along the MVC while B may stay on it
            s_next = s - h
            if h >= s - stop - 1e-15:
                s_next, at_stop = stop, True
            x_next, accel_next, margin = on_mvc(model, s_next, f, lo, hi, -1)
            e_knot = slide_error(h, x, x_next, accel, accel_next, tolerances.knot)
            if e_knot > 1.0 and h > 1e-12:
                h *= max(0.2, step_factor(0.0, e_knot))
                continue
            if margin > 0.0:  # B leaves the MVC in (s_next, s]
                s_next = slide_end(model, f, lo, hi, s_next, s, -1, True)[1]
                x_next, accel_next, _ = on_mvc(model, s_next, f, lo, hi, -1)
                sliding, at_stop = False, False
            if meets_curve(sweep, forward, s_next, x_next):
                n, s = slide_onto_curve(sweep, forward, s_next, s, accel, out, n)
                return n, OK, s
            if s_next < s:
                n = add_braking_stage(out, n, _ON_MVC, accel, accel_next, s_next, x_next)
            s, x, accel = s_next, x_next, accel_next
            h = min(tolerances.h_max, h * min(4.0, step_factor(0.0, e_knot)))
        else:  # a braking arc, σ̈ = α
            slope = bang_slope(model, f, s, x, -1)  # dx/dσ = 2α at (s, x)
            x_next, slope_end, e_ode, e_knot = step_errors(model, f, s, x, slope, h, -1,
                                                           tolerances)
            if (e_ode > 1.0 or e_knot > 1.0) and h > 1e-12:
                h *= max(0.2, step_factor(e_ode, e_knot))
                continue
            s_next, step = s - h, BangStep(s, x, slope, h, -1)
            if meets_curve(sweep, forward, s_next, x_next):  # meets F in this step
                n, s = brake_to_curve(sweep, step, forward, out, n)
                return n, OK, s
            if above(model, f, s_next, x_next):  # reaches the MVC in this step
                n, s, x, accel, stuck = brake_to_mvc(sweep, step, stop, stuck, out, n)
                sliding = stuck == 0
                at_stop = s <= stop + 1e-15
                if at_stop:
                    s = stop
            else:
                if x_next <= 0.0 and s_next > lo + 1e-12:
                    return n, CANNOT_BRAKE, s_next
                at_stop = s_next <= stop + 1e-15
                if at_stop:
                    s_next = stop
                s, x, stuck = s_next, max(x_next, 0.0), 0
                n = add_braking_stage(out, n, _FREE, 0.5 * slope, 0.5 * slope_end, s, x)
                h = min(tolerances.h_max, h * min(4.0, step_factor(e_ode, e_knot)))
        if at_stop and s > lo:
            n, x, sliding, accel, s = cross_down(sweep, stop, x, n, out)
            break_below -= 1
            h = max(h, h_before_stop)
    return n, START_TOO_FAST, lo


@nb.njit(cache=True)
def forward_pass(model, breaks, braking, lo, hi, x_start, follow, tolerances, out):
    """Forward sweep with u = β from (lo, x_start), capped by B or, without B, the MVC.

    B (``braking``) is a :class:`KnotCurve` with ascending knots, its stages' types and σ̈
    at their ends (empty arrays: no B, the cap is the MVC); ``follow`` starts on it.
    ``tolerances`` is a :class:`StepTolerances`. Fills ``out``, a :class:`ForwardKnots`.
    Steps end at the breakpoints. Returns (knots, leave points, meet points, status, σ of the
    status). Capped by the MVC it stops where it reaches the MVC.
    """
    # (s, x): the last knot; n, n_leave, n_meet: knots, leave and meet points written;
    # force: stages of B still to follow before looking for where to leave it again
    f = scratch(model)  # work array of the phase-plane kernels
    sweep = Sweep(model, f, lo, hi, tolerances)
    x_ref, h_max = tolerances.x_ref, tolerances.h_max
    capped = len(braking.sigma) > 1
    s, x = lo, x_start
    out.sigma[0], out.x[0] = s, x
    n, n_leave, n_meet, force = 1, 0, 0, 0
    h = min(1e-3, h_max)
    margin_next, margin_at = 0.0, -1.0  # the slide margin at σ = margin_at, kept for reuse
    break_above = np.searchsorted(breaks, s, side="right")  # the breakpoint above s
    while s < hi:
        if n >= len(out.sigma) - 3:
            return n, n_leave, n_meet, TOO_MANY, s
        if follow:  # along B, a stage at a time
            j = min(np.searchsorted(braking.sigma, s, side="right") - 1, len(braking.sigma) - 2)
            accel = braking_accel(sweep, braking, j, s, x)
            s_next, x_next = braking.sigma[j + 1], braking.x[j + 1]
            on_arc = braking.stage_type[j] == _ON_MVC  # a velocity-limit arc of B
            leave = s == braking.sigma[j] and x < braking.x[j] - 1e-12 * x_ref  # B jumps up
            if not leave and on_arc and force == 0:
                here = margin_next if margin_at == s else on_mvc(model, s, f, lo, hi, 1)[2]
                margin_next, margin_at = on_mvc(model, s_next, f, lo, hi, 1)[2], s_next
                if here > 0.0:
                    leave = True
                elif margin_next > 0.0:  # the motion can follow the MVC part of the way
                    n, s, x = slide_to_leave(sweep, s, x, s_next, accel, out, n)
                    leave = True
            if leave:
                out.leaves[n_leave] = n - 1
                n_leave, follow = n_leave + 1, False
                while break_above < len(breaks) and breaks[break_above] <= s:
                    break_above += 1
                continue
            if on_arc and j + 1 < len(braking.stage_type) and braking.stage_type[j + 1] == _FREE:
                out.leaves[n_leave] = -n  # end of a velocity-limit arc (knot n)
                n_leave += 1
            n = add_stage(out, n, accel, braking.accel_end[j], s_next, x_next)
            s, x, force = s_next, x_next, max(force - 1, 0)
            continue
        stop = min(breaks[break_above], hi) if break_above < len(breaks) else hi
        if stop - s < 1e-14:
            s = stop
            break_above += 1
            continue
        h_try = min(h, stop - s)  # this step ends at the next breakpoint at the latest
        reach = h_try >= stop - s - 1e-15
        h_step = h_try - 4e-16 if reach and stop < hi else h_try  # end left of a breakpoint
        slope = bang_slope(model, f, s, x, 1)  # dx/dσ = 2β at (s, x)
        x_next, slope_end, e_ode, e_knot = step_errors(model, f, s, x, slope, h_step, 1,
                                                       tolerances)
        if (e_ode > 1.0 or e_knot > 1.0) and h_try > 1e-12:
            h = h_try * max(0.2, step_factor(e_ode, e_knot))
            continue
        if above_cap(sweep, braking, s + h_step, x_next):  # meets B (or the MVC)
            step = BangStep(s, x, slope, h_step, 1)
            n, s, x, grazed = bang_to_cap(sweep, step, braking, h_try, out, n)
            if not capped:
                return n, n_leave, n_meet, OK, s
            if grazed:
                force = 1  # met B where it just left it: follow it for one stage
            out.meets[n_meet] = n - 1
            n_meet += 1
            follow = True
            continue
        s_next = stop if reach else s + h_try
        n = add_stage(out, n, 0.5 * slope, 0.5 * slope_end, s_next, x_next)
        s, x = s_next, x_next
        h_grown = min(h_max, h_try * min(4.0, step_factor(e_ode, e_knot)))
        if reach:  # a step cut short by the breakpoint does not shrink the next one
            h = max(h, h_grown)
            break_above += 1
        else:
            h = h_grown
    if capped and not follow and x < braking.x[-1] * (1.0 - 1e-6) - 1e-12 * x_ref:
        return n, n_leave, n_meet, END_UNREACHABLE, s
    out.sigma[n - 1] = hi
    if capped and follow:
        out.x[n - 1] = braking.x[-1]
    return n, n_leave, n_meet, OK, s
