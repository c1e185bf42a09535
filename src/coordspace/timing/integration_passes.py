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

from coordspace.timing.coefficient_splines import fields
from coordspace.timing.integration_steps import (
    FREE_STAGE,
    MVC_STAGE,
    KnotCurve,
    bang_slope,
    chord_error,
    curve_value,
    dopri_step,
    hermite_mid,
    locate_cap,
    stage_time,
    step_errors,
    step_factor,
)
from coordspace.timing.phase_plane import above, accel_bounds, mvc, mvc_at, on_mvc, scratch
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
    ks, kx, kt = out.sigma, out.x, out.stage_type
    u_upper, u_lower = out.accel_start, out.accel_end
    x_ref, h_max, knot_tol = tolerances.x_ref, tolerances.h_max, tolerances.knot
    f = scratch(model)
    empty = np.empty(0)
    no_curve = KnotCurve(empty, empty, empty, empty, forward.stage_type)  # the MVC as cap
    s = hi
    top = mvc(model, s, f)[0]
    if x_end > top * (1.0 + 1e-9):
        return 0, END_TOO_FAST, s
    x = min(x_end, top)
    ks[0], kx[0] = s, x
    on, u_here = False, 0.0
    if x >= top * (1.0 - 1e-12):
        _, u_here, margin = on_mvc(model, s, f, lo, hi, -1)
        on = margin <= 0.0
    n, h, stuck = 1, min(1e-3, h_max), 0
    f_end = forward.sigma[-1]
    nxt = np.searchsorted(breaks, s, side="left") - 1  # the breakpoint below s
    while s > lo:
        if n >= len(ks) - 4:
            return n, TOO_MANY, s
        stop = max(breaks[nxt], lo) if nxt >= 0 else lo
        h_free = h
        h = min(h, s - stop)  # this step ends at the next breakpoint at the latest
        at_stop = False
        if on:  # along the MVC while B may stay on it
            s1 = s - h
            if h >= s - stop - 1e-15:
                s1, at_stop = stop, True
            x1, u1, margin = on_mvc(model, s1, f, lo, hi, -1)
            xm = hermite_mid(h, x, x1, -2.0 * u_here, -2.0 * u1)
            e_knot = abs(chord_error(h, x, xm, x1)) / (knot_tol * stage_time(h, x, x1))
            if e_knot > 1.0 and h > 1e-12:
                h *= max(0.2, step_factor(0.0, e_knot))
                continue
            if margin > 0.0:  # B leaves the MVC in (s1, s]
                s1 = slide_end(model, f, lo, hi, s1, s, -1, True)[1]
                x1, u1, _ = on_mvc(model, s1, f, lo, hi, -1)
                on, at_stop = False, False
            if s1 <= f_end and x1 >= curve_value(model, f, forward, s1, lo, hi):  # meets F
                a, b = s1, s
                for _ in range(60):
                    mid = 0.5 * (a + b)
                    top_mid = mvc_at(model, mid, f, lo, hi)
                    if top_mid >= curve_value(model, f, forward, mid, lo, hi):
                        a = mid
                    else:
                        b = mid
                    if b - a < 1e-14:
                        break
                x1, u1, _ = on_mvc(model, a, f, lo, hi, -1)
                kt[n - 1], u_upper[n - 1], u_lower[n - 1] = _ON_MVC, u_here, u1
                ks[n], kx[n] = a, x1
                return n + 1, OK, a
            if s1 < s:
                kt[n - 1], u_upper[n - 1], u_lower[n - 1] = _ON_MVC, u_here, u1
                ks[n], kx[n] = s1, x1
                n += 1
            s, x, u_here = s1, x1, u1
            h = min(h_max, h * min(4.0, step_factor(0.0, e_knot)))
        else:
            k1 = bang_slope(model, f, s, x, -1)
            x1, k7, e_ode, e_knot = step_errors(model, f, s, x, k1, h, -1, tolerances)
            if (e_ode > 1.0 or e_knot > 1.0) and h > 1e-12:
                h *= max(0.2, step_factor(e_ode, e_knot))
                continue
            s1 = s - h
            # meets F in this step
            if s1 <= f_end and x1 >= curve_value(model, f, forward, s1, lo, hi):
                ha = locate_cap(model, f, s, x, k1, h, -1, lo, hi, forward, x_ref)[0]
                xc, kc, _ = dopri_step(model, f, s, x, k1, -ha, -1)
                kt[n - 1], u_upper[n - 1], u_lower[n - 1] = _FREE, 0.5 * k1, 0.5 * kc
                ks[n], kx[n] = s - ha, xc
                return n + 1, OK, s - ha
            if above(model, f, s1, x1):  # reaches the MVC in this step
                ha, hb = locate_cap(model, f, s, x, k1, h, -1, lo, hi, no_curve, x_ref)
                if ha <= 1e-12 * max(h, 1e-3):
                    # grazing the MVC where B just left it (e.g. at a zero-inertia point):
                    # a short capped step B(σ − h) = min(x_max, B − 2αh), longer if repeated
                    stuck += 1
                    ha = hb = min(s - stop, 1e-9 * 2.0 ** min(stuck, 40))
                xc, kc, _ = dopri_step(model, f, s, x, k1, -ha, -1)
                sc = s - ha
                top_here = mvc_at(model, sc, f, lo, hi)
                top, u_here, _ = on_mvc(model, s - hb, f, lo, hi, -1)
                kt[n - 1], u_upper[n - 1], u_lower[n - 1] = _FREE, 0.5 * k1, 0.5 * kc
                if xc > top_here:  # capped by the MVC: the stage's σ̈ is its chord's
                    chord = 0.5 * (x - top_here) / ha
                    kt[n - 1], u_upper[n - 1], u_lower[n - 1] = _ON_MVC, chord, chord
                ks[n], kx[n] = sc, min(xc, top_here)
                n += 1
                x = min(xc, top_here)
                if top < x - 1e-9 * x_ref and stuck == 0:  # the MVC jumps down here
                    kt[n - 1], u_upper[n - 1], u_lower[n - 1] = _ON_MVC, u_here, u_here
                    ks[n], kx[n] = sc, top
                    n += 1
                    x = top
                s = sc
                on = stuck == 0
                at_stop = sc <= stop + 1e-15
                if at_stop:
                    s = stop
            else:
                if x1 <= 0.0 and s1 > lo + 1e-12:
                    return n, CANNOT_BRAKE, s1
                at_stop = s1 <= stop + 1e-15
                if at_stop:
                    s1 = stop
                kt[n - 1], u_upper[n - 1], u_lower[n - 1] = _FREE, 0.5 * k1, 0.5 * k7
                ks[n], kx[n] = s1, max(x1, 0.0)
                n += 1
                s, x, stuck = s1, max(x1, 0.0), 0
                h = min(h_max, h * min(4.0, step_factor(e_ode, e_knot)))
        if at_stop and s > lo:
            n, x, on, u_here, s = _cross(model, f, lo, hi, stop, x, n, out)
            nxt -= 1
            h = max(h, h_free)
    return n, START_TOO_FAST, lo


@nb.njit(cache=True)
def _cross(model, f, lo, hi, b, x, n, out):
    """Backward across a breakpoint b: B drops to the left MVC where that is lower.

    ``out`` is the :class:`KnotCurve` of B that :func:`backward_pass` fills.
    Returns (knots, x, on the MVC, σ̈ sliding there, σ just left of b).
    """
    sl = b - 4e-16
    top, u_slide, margin = on_mvc(model, sl, f, lo, hi, -1)
    if x > top * (1.0 + 1e-12):  # a zero-length stage: B jumps up (going forward) at b
        out.stage_type[n - 1] = _ON_MVC
        out.accel_start[n - 1], out.accel_end[n - 1] = u_slide, u_slide
        out.sigma[n], out.x[n] = b, top
        n += 1
        x = top
    return n, x, x >= top * (1.0 - 1e-12) and margin <= 0.0, u_slide, sl


@nb.njit(cache=True)
def forward_pass(model, breaks, braking, lo, hi, x_start, follow, tolerances, out):
    """Forward sweep with u = β from (lo, x_start), capped by B or, without B, the MVC.

    B (``braking``) is a :class:`KnotCurve` with ascending knots, its stages' types and σ̈
    at their ends (empty arrays: no B, the cap is the MVC); ``follow`` starts on it.
    ``tolerances`` is a :class:`StepTolerances`. Fills ``out``, a :class:`ForwardKnots`.
    Steps end at the breakpoints. Returns (knots, leave points, meet points, status, σ of the
    status). Capped by the MVC it stops where it reaches the MVC.
    """
    bs, bx, bt = braking.sigma, braking.x, braking.stage_type
    b0, b1 = braking.accel_start, braking.accel_end
    ks, kx, u0, u1 = out.sigma, out.x, out.accel_start, out.accel_end
    leaves, meets = out.leaves, out.meets
    x_ref, h_max = tolerances.x_ref, tolerances.h_max
    f = scratch(model)
    capped = len(bs) > 1
    s, x = lo, x_start
    ks[0], kx[0] = s, x
    n, n_leave, n_meet, force = 1, 0, 0, 0
    h = min(1e-3, h_max)
    margin_next, margin_at = 0.0, -1.0
    nxt = np.searchsorted(breaks, s, side="right")  # the breakpoint above s
    while s < hi:
        if n >= len(ks) - 3:
            return n, n_leave, n_meet, TOO_MANY, s
        if follow:
            j = min(np.searchsorted(bs, s, side="right") - 1, len(bs) - 2)
            w = (s - bs[j]) / (bs[j + 1] - bs[j])
            start_u = (1.0 - w) * b0[j] + w * b1[j]
            if w > 0.0 and bt[j] == _FREE:  # inside a braking arc of B: its exact σ̈ here
                fields(model, s, f)
                start_u = accel_bounds(model, f, x)[0]
            leave = s == bs[j] and x < bx[j] - 1e-12 * x_ref  # B jumps up here
            if not leave and bt[j] == _ON_MVC and force == 0:
                here = margin_next if margin_at == s else on_mvc(model, s, f, lo, hi, 1)[2]
                margin_next, margin_at = on_mvc(model, bs[j + 1], f, lo, hi, 1)[2], bs[j + 1]
                if here > 0.0:
                    leave = True
                elif margin_next > 0.0:
                    a = slide_end(model, f, lo, hi, s, bs[j + 1], 1, False)[0]
                    if a > s:
                        xa, ua_, _ = on_mvc(model, a, f, lo, hi, 1)
                        u0[n - 1], u1[n - 1] = start_u, ua_
                        ks[n], kx[n] = a, xa
                        n += 1
                        s, x = a, xa
                    leave = True
            if leave:
                leaves[n_leave] = n - 1
                n_leave += 1
                follow = False
                while nxt < len(breaks) and breaks[nxt] <= s:
                    nxt += 1
                continue
            if bt[j] == _ON_MVC and j + 1 < len(bt) and bt[j + 1] == _FREE:
                leaves[n_leave] = -n  # end of a velocity-limit arc (knot n)
                n_leave += 1
            u0[n - 1], u1[n - 1] = start_u, b1[j]
            ks[n], kx[n] = bs[j + 1], bx[j + 1]
            n += 1
            s, x = bs[j + 1], bx[j + 1]
            force = max(force - 1, 0)
            continue
        stop = min(breaks[nxt], hi) if nxt < len(breaks) else hi
        if stop - s < 1e-14:
            s = stop
            nxt += 1
            continue
        hs = min(h, stop - s)  # this step ends at the next breakpoint at the latest
        reach = hs >= stop - s - 1e-15
        h_eff = hs - 4e-16 if reach and stop < hi else hs  # end left of a breakpoint
        k1 = bang_slope(model, f, s, x, 1)
        x1, k7, e_ode, e_knot = step_errors(model, f, s, x, k1, h_eff, 1, tolerances)
        if (e_ode > 1.0 or e_knot > 1.0) and hs > 1e-12:
            h = hs * max(0.2, step_factor(e_ode, e_knot))
            continue
        if (x1 > curve_value(model, f, braking, s + h_eff, lo, hi)) if capped else \
                above(model, f, s + h_eff, x1):
            ha = locate_cap(model, f, s, x, k1, h_eff, 1, lo, hi, braking, x_ref)[0]
            xb = curve_value(model, f, braking, s + ha, lo, hi) if capped else \
                dopri_step(model, f, s, x, k1, ha, 1)[0]
            if ha > 1e-12 * max(hs, 1e-3):
                u0[n - 1], u1[n - 1] = 0.5 * k1, 0.5 * bang_slope(model, f, s + ha, xb, 1)
                ks[n], kx[n] = s + ha, xb
                n += 1
            else:
                force = 1  # met B where it just left it: follow it for one stage
            if not capped:
                return n, n_leave, n_meet, OK, s + ha
            meets[n_meet] = n - 1
            n_meet += 1
            s, x = s + ha, xb
            follow = True
            continue
        s1 = stop if reach else s + hs
        u0[n - 1], u1[n - 1] = 0.5 * k1, 0.5 * k7
        ks[n], kx[n] = s1, x1
        n += 1
        s, x = s1, x1
        if reach:
            nxt += 1
        h = max(h, min(h_max, hs * min(4.0, step_factor(e_ode, e_knot)))) if reach else \
            min(h_max, hs * min(4.0, step_factor(e_ode, e_knot)))
    if capped and not follow and x < bx[-1] * (1.0 - 1e-6) - 1e-12 * x_ref:
        return n, n_leave, n_meet, END_UNREACHABLE, s
    ks[n - 1] = hi
    if capped and follow:
        kx[n - 1] = bx[-1]
    return n, n_leave, n_meet, OK, s
