"""Stages of the integration sweeps: appending them to the curves of knots, and caps.

The sweeps of :mod:`~coordspace.timing.integration_passes` build their curves of knots with
:func:`add_braking_stage` (the braking curve B, going down in σ) and :func:`add_stage` (the
forward curves); the other kernels here are the parts of a sweep's step that end it where it
reaches its cap: the MVC, the forward curve F (backward) or B (forward). Each takes the
:class:`Sweep` it belongs to.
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
    StepTolerances,
    bang_slope,
    chord_error,
    curve_value,
    dopri_step,
    hermite_mid,
    locate_cap,
    stage_time,
)
from coordspace.timing.phase_plane import PhaseModel, above, accel_bounds, mvc, mvc_at, on_mvc
from coordspace.timing.switching import slide_end

__all__ = [
    "Sweep",
    "above_cap",
    "add_braking_stage",
    "add_stage",
    "bang_to_cap",
    "brake_to_curve",
    "brake_to_mvc",
    "braking_accel",
    "cross_down",
    "meets_curve",
    "slide_error",
    "slide_onto_curve",
    "slide_to_leave",
    "start_backward",
]


class Sweep(NamedTuple):
    """What every step of one sweep reads."""

    #: The phase-plane model (:func:`~coordspace.timing.phase_plane.build_model`).
    model: PhaseModel
    #: Work array of the phase-plane kernels (:func:`~.phase_plane.scratch`), shape (W,).
    f: np.ndarray
    #: σ where the sweep's range starts; the MVC's one-sided slopes stay in [lo, hi].
    lo: float
    #: σ where it ends.
    hi: float
    #: Error control of the steps.
    tolerances: StepTolerances


@nb.njit(cache=True)
def add_braking_stage(out, n, stage_type, accel_upper, accel_lower, sigma, x):
    """Append to B (``out``, a :class:`KnotCurve`) a stage down to knot n at (σ, x).

    The stage has the type ``stage_type`` (FREE_STAGE or MVC_STAGE) and σ̈ [1/s²]
    ``accel_upper`` at its upper end (knot n − 1), ``accel_lower`` at its lower end.
    Returns the number of knots, n + 1.
    """
    out.stage_type[n - 1] = stage_type
    out.accel_start[n - 1], out.accel_end[n - 1] = accel_upper, accel_lower
    out.sigma[n], out.x[n] = sigma, x
    return n + 1


@nb.njit(cache=True)
def add_stage(out, n, accel_start, accel_end, sigma, x):
    """Append to ``out`` (a :class:`ForwardKnots`) a stage up to knot n at (σ, x).

    σ̈ [1/s²] is ``accel_start`` at its lower end and ``accel_end`` at its upper end.
    Returns the number of knots, n + 1.
    """
    out.accel_start[n - 1], out.accel_end[n - 1] = accel_start, accel_end
    out.sigma[n], out.x[n] = sigma, x
    return n + 1


@nb.njit(cache=True)
def start_backward(sweep, x_end, out):
    """B's first knot, at (hi, x_end): (too fast, x, on the MVC, σ̈ sliding along it).

    ``too fast``: x_end lies above the MVC there (beyond rounding); x is then capped by it.
    """
    model, f, s = sweep.model, sweep.f, sweep.hi
    top = mvc(model, s, f)[0]
    x = min(x_end, top)
    out.sigma[0], out.x[0] = s, x
    sliding, accel = False, 0.0
    if x >= top * (1.0 - 1e-12):
        _, accel, margin = on_mvc(model, s, f, sweep.lo, sweep.hi, -1)
        sliding = margin <= 0.0
    return x_end > top * (1.0 + 1e-9), x, sliding, accel


@nb.njit(cache=True)
def slide_error(h, x, x_next, accel, accel_next, knot_tolerance):
    """Stage error of a step of length h down along the MVC, relative to its tolerance.

    From (σ, x) with σ̈ ``accel`` [1/s²] down to (σ − h, ``x_next``) with σ̈
    ``accel_next``; see :func:`~.integration_steps.chord_error`.
    """
    x_mid = hermite_mid(h, x, x_next, -2.0 * accel, -2.0 * accel_next)
    return abs(chord_error(h, x, x_mid, x_next)) / (knot_tolerance * stage_time(h, x, x_next))


@nb.njit(cache=True)
def meets_curve(sweep, curve, sigma, x):
    """Whether B at (σ, x) has come down onto (or below) ``curve`` (F, a KnotCurve)."""
    return sigma <= curve.sigma[-1] and x >= curve_value(sweep.model, sweep.f, curve, sigma,
                                                         sweep.lo, sweep.hi)


@nb.njit(cache=True)
def slide_onto_curve(sweep, curve, below, above_, accel, out, n):
    """B's last stage along the MVC, down to where the MVC meets ``curve`` (F).

    The MVC lies on or above ``curve`` at σ = ``below`` and under it at ``above_`` (B's
    last knot, where σ̈ slides at ``accel`` [1/s²]); the meeting point is found by bisection
    to 1e-14. Returns (knots, σ of the meeting point).
    """
    model, f, lo, hi = sweep.model, sweep.f, sweep.lo, sweep.hi
    for _ in range(60):
        mid = 0.5 * (below + above_)
        if mvc_at(model, mid, f, lo, hi) >= curve_value(model, f, curve, mid, lo, hi):
            below = mid
        else:
            above_ = mid
        if above_ - below < 1e-14:
            break
    x_meet, accel_meet, _ = on_mvc(model, below, f, lo, hi, -1)
    return add_braking_stage(out, n, MVC_STAGE, accel, accel_meet, below, x_meet), below


@nb.njit(cache=True)
def brake_to_curve(sweep, step, curve, out, n):
    """B's last braking stage: ``step`` (a :class:`BangStep` down) until it meets ``curve``.

    Returns (knots, σ of the meeting point).
    """
    model, f, s = sweep.model, sweep.f, step.sigma
    h_meet = locate_cap(model, f, step, sweep.lo, sweep.hi, curve, sweep.tolerances.x_ref)[0]
    x_meet, slope_meet, _ = dopri_step(model, f, s, step.x, step.slope, -h_meet, -1)
    n = add_braking_stage(out, n, FREE_STAGE, 0.5 * step.slope, 0.5 * slope_meet, s - h_meet,
                          x_meet)
    return n, s - h_meet


@nb.njit(cache=True)
def brake_to_mvc(sweep, step, stop, stuck, out, n):
    """B's braking stage ``step`` (a :class:`BangStep` down) that reaches the MVC.

    The stage ends just below the MVC, or capped by it (a stage of the MVC, σ̈ its
    chord's); where the MVC jumps down there, a zero-length stage follows. Grazing the MVC
    where B just left it (e.g. at a zero-inertia point; ``stuck`` such steps in a row) it is
    a short capped step B(σ − h) = min(x_max, B − 2αh), longer if repeated, not beyond σ =
    ``stop``. Returns (knots, σ, x and σ̈ sliding along the MVC at the end, ``stuck``
    updated).
    """
    model, f, lo, hi = sweep.model, sweep.f, sweep.lo, sweep.hi
    s, x, x_ref = step.sigma, step.x, sweep.tolerances.x_ref
    empty = np.empty(0)
    mvc_cap = KnotCurve(empty, empty, empty, empty, np.empty(0, dtype=np.int64))  # the MVC
    h_below, h_above = locate_cap(model, f, step, lo, hi, mvc_cap, x_ref)
    if h_below <= 1e-12 * max(step.length, 1e-3):
        stuck += 1
        h_below = h_above = min(s - stop, 1e-9 * 2.0 ** min(stuck, 40))
    x_end, slope_end, _ = dopri_step(model, f, s, x, step.slope, -h_below, -1)
    s_end = s - h_below
    top_here = mvc_at(model, s_end, f, lo, hi)
    top, accel, _ = on_mvc(model, s - h_above, f, lo, hi, -1)
    if x_end > top_here:  # capped by the MVC: the stage's σ̈ is its chord's
        chord = 0.5 * (x - top_here) / h_below
        n = add_braking_stage(out, n, MVC_STAGE, chord, chord, s_end, top_here)
    else:
        n = add_braking_stage(out, n, FREE_STAGE, 0.5 * step.slope, 0.5 * slope_end, s_end,
                              x_end)
    x = min(x_end, top_here)
    if top < x - 1e-9 * x_ref and stuck == 0:  # the MVC jumps down here
        n = add_braking_stage(out, n, MVC_STAGE, accel, accel, s_end, top)
        x = top
    return n, s_end, x, accel, stuck


@nb.njit(cache=True)
def cross_down(sweep, b, x, n, out):
    """Backward across a breakpoint b: B drops to the left MVC where that is lower.

    ``out`` is the :class:`KnotCurve` of B that
    :func:`~coordspace.timing.integration_passes.backward_pass` fills.
    Returns (knots, x, on the MVC, σ̈ sliding there, σ just left of b).
    """
    s_left = b - 4e-16
    top, accel, margin = on_mvc(sweep.model, s_left, sweep.f, sweep.lo, sweep.hi, -1)
    if x > top * (1.0 + 1e-12):  # a zero-length stage: B jumps up (going forward) at b
        n = add_braking_stage(out, n, MVC_STAGE, accel, accel, b, top)
        x = top
    return n, x, x >= top * (1.0 - 1e-12) and margin <= 0.0, accel, s_left


@nb.njit(cache=True)
def braking_accel(sweep, braking, j, sigma, x):
    """σ̈ [1/s²] of B (``braking``) at (σ, x) in its stage j: in a braking arc its exact α."""
    w = (sigma - braking.sigma[j]) / (braking.sigma[j + 1] - braking.sigma[j])
    accel = (1.0 - w) * braking.accel_start[j] + w * braking.accel_end[j]
    if w > 0.0 and braking.stage_type[j] == FREE_STAGE:
        fields(sweep.model, sigma, sweep.f)
        accel = accel_bounds(sweep.model, sweep.f, x)[0]
    return accel


@nb.njit(cache=True)
def above_cap(sweep, cap, sigma, x):
    """Whether (σ, x) lies above the cap: the curve of knots ``cap`` (B), or the MVC."""
    if len(cap.sigma) > 1:
        return x > curve_value(sweep.model, sweep.f, cap, sigma, sweep.lo, sweep.hi)
    return above(sweep.model, sweep.f, sigma, x)


@nb.njit(cache=True)
def bang_to_cap(sweep, step, cap, h_scale, out, n):
    """The forward ``step`` (a :class:`BangStep`) up to where it reaches its cap, appended.

    The cap is B (``cap``, a :class:`KnotCurve`), x at the end then B's; or the MVC (empty
    arrays), x then the step's own, just below the MVC. Where the cap is reached within
    1e-12 · max(h_scale, 1e-3) of the step's start no stage is added (the motion grazes B
    where it just left it). Returns (knots, σ and x at the end, whether it grazed).
    """
    model, f, s = sweep.model, sweep.f, step.sigma
    h_meet = locate_cap(model, f, step, sweep.lo, sweep.hi, cap, sweep.tolerances.x_ref)[0]
    if len(cap.sigma) > 1:
        x_meet = curve_value(model, f, cap, s + h_meet, sweep.lo, sweep.hi)
    else:
        x_meet = dopri_step(model, f, s, step.x, step.slope, h_meet, 1)[0]
    grazed = h_meet <= 1e-12 * max(h_scale, 1e-3)
    if not grazed:
        slope_meet = bang_slope(model, f, s + h_meet, x_meet, 1)
        n = add_stage(out, n, 0.5 * step.slope, 0.5 * slope_meet, s + h_meet, x_meet)
    return n, s + h_meet, x_meet, grazed


@nb.njit(cache=True)
def slide_to_leave(sweep, s, x, s_end, accel, out, n):
    """Forward along a velocity-limit arc of B from (σ = s, x) to where the motion leaves it.

    The slide along the MVC is admissible at s (σ̈ ``accel`` [1/s²] there) but no longer
    at ``s_end``; where it stops being so (bisection) a knot is appended, unless that is s.
    Returns (knots, σ and x where the motion leaves the arc).
    """
    model, f, lo, hi = sweep.model, sweep.f, sweep.lo, sweep.hi
    s_leave = slide_end(model, f, lo, hi, s, s_end, 1, False)[0]
    if s_leave > s:
        x_leave, accel_leave, _ = on_mvc(model, s_leave, f, lo, hi, 1)
        n = add_stage(out, n, accel, accel_leave, s_leave, x_leave)
        return n, s_leave, x_leave
    return n, s, x
