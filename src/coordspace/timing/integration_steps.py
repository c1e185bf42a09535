r"""Steps of the phase-plane sweeps: Dormand–Prince 5(4) on dx/dσ = 2σ̈, with error control.

A step integrates x = σ̇² over σ with σ̈ = β (forward) or α (backward), see
:mod:`~coordspace.timing.phase_plane`. Its length is limited by the integration error and by
the time error of the stage representation (x linear between knots, :func:`chord_error`);
:func:`locate_cap` finds, by regula falsi on the step length, where a step reaches its cap
(the MVC, or a curve of knots evaluated by :func:`curve_value`).
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from coordspace.timing.coefficient_splines import fields
from coordspace.timing.phase_plane import accel_bounds, mvc_at

__all__ = [
    "FREE_STAGE",
    "MVC_STAGE",
    "BangStep",
    "KnotCurve",
    "StepTolerances",
    "bang_slope",
    "chord_error",
    "curve_value",
    "dopri_step",
    "hermite_mid",
    "locate_cap",
    "stage_errors",
    "stage_time",
    "step_errors",
    "step_factor",
]


class StepTolerances(NamedTuple):
    """Error control of the sweeps' steps."""

    #: Relative integration error per unit step (of x_ref).
    ode: float
    #: Time error [s] per unit time of a stage taken with x linear (:func:`chord_error`).
    knot: float
    #: Scale of x = σ̇² [1/s²] for the absolute errors.
    x_ref: float
    #: Longest step in σ.
    h_max: float


class BangStep(NamedTuple):
    """A step of a bang arc (σ̈ = β forward, α backward) from one point of the phase plane."""

    #: σ at the start of the step.
    sigma: float
    #: x = σ̇² [1/s²] at the start.
    x: float
    #: dx/dσ = 2σ̈ [1/s²] at the start (:func:`bang_slope`, the first Dormand–Prince stage).
    slope: float
    #: Length of the step in σ (> 0; it goes to σ + direction · length).
    length: float
    #: +1 forward (σ̈ = β), −1 backward (σ̈ = α).
    direction: int


class KnotCurve(NamedTuple):
    """A curve of knots in the (σ, x = σ̇²) plane, as a sweep integrated it; n knots.

    The forward curve F has no stage types (an empty array); the braking curve B has one per
    stage (FREE_STAGE or MVC_STAGE). Empty arrays throughout: no curve (the cap is the MVC).
    """

    #: σ of the knots, shape (n,), in the curve's order (ascending, or descending while the
    #: backward sweep fills it).
    sigma: np.ndarray
    #: x = σ̇² [1/s²] at the knots, shape (n,).
    x: np.ndarray
    #: σ̈ [1/s²] at the first knot of each stage (in the curve's order), shape (n − 1,).
    accel_start: np.ndarray
    #: σ̈ [1/s²] at the last knot of each stage, shape (n − 1,).
    accel_end: np.ndarray
    #: Stage types (int64, FREE_STAGE or MVC_STAGE), shape (n − 1,), or empty for F.
    stage_type: np.ndarray


@nb.njit(cache=True)
def bang_slope(model, f, sigma, x, direction):
    """dx/dσ = 2β (forward, direction > 0) or 2α (backward)."""
    fields(model, sigma, f)
    alpha, beta, _, _, _ = accel_bounds(model, f, x)
    return 2.0 * (beta if direction > 0 else alpha)


@nb.njit(cache=True)
def dopri_step(model, f, sigma, x, k1, h, d):
    """One Dormand–Prince 5(4) step of signed length h: x at σ + h, its slope, error."""
    k2 = bang_slope(model, f, sigma + h / 5, x + h * k1 / 5, d)
    k3 = bang_slope(model, f, sigma + 3 * h / 10, x + h * (3 * k1 + 9 * k2) / 40, d)
    k4 = bang_slope(model, f, sigma + 4 * h / 5,
                    x + h * (44 / 45 * k1 - 56 / 15 * k2 + 32 / 9 * k3), d)
    k5 = bang_slope(model, f, sigma + 8 * h / 9,
                    x + h * (19372 / 6561 * k1 - 25360 / 2187 * k2 + 64448 / 6561 * k3
                             - 212 / 729 * k4), d)
    k6 = bang_slope(model, f, sigma + h,
                    x + h * (9017 / 3168 * k1 - 355 / 33 * k2 + 46732 / 5247 * k3
                             + 49 / 176 * k4 - 5103 / 18656 * k5), d)
    x1 = x + h * (35 / 384 * k1 + 500 / 1113 * k3 + 125 / 192 * k4 - 2187 / 6784 * k5
                  + 11 / 84 * k6)
    k7 = bang_slope(model, f, sigma + h, x1, d)
    err = h * (71 / 57600 * k1 - 71 / 16695 * k3 + 71 / 1920 * k4 - 17253 / 339200 * k5
               + 22 / 525 * k6 - 1 / 40 * k7)
    return x1, k7, err


@nb.njit(cache=True)
def step_errors(model, f, s, x, k1, h, d, tolerances):
    """A step of length h in direction d, and its errors relative to their tolerances.

    The integration error is per unit step, with the step floored at 1e-3, so that the √x
    terms of viscous friction at x = 0 do not stall the start.
    """
    x1, k7, err = dopri_step(model, f, s, x, k1, d * h, d)
    e_ode = abs(err) / (tolerances.ode * tolerances.x_ref * max(h, 1e-3))
    xm = hermite_mid(h, x, x1, k1, k7)
    e_knot = abs(chord_error(h, x, xm, x1)) / (tolerances.knot * stage_time(h, x, x1))
    return x1, k7, e_ode, e_knot


@nb.njit(cache=True)
def step_factor(e_ode, e_knot):
    """Step-size factor from the integration error (O(h⁵)) and the stage error (O(h²))."""
    return 0.9 * min(max(e_ode, 1e-10) ** -0.2, 1.0 / math.sqrt(max(e_knot, 1e-10)))


@nb.njit(cache=True)
def stage_time(h, x0, x1):
    """Time [s] of a stage of length |h| with x linear from x0 to x1."""
    r = math.sqrt(max(x0, 0.0)) + math.sqrt(max(x1, 0.0))
    return 2.0 * abs(h) / r if r > 0 else np.inf


@nb.njit(cache=True)
def chord_error(h, x0, xm, x1):
    """Time error [s] of taking x linear over a stage, from x at its ends and midpoint.

    The chord's error is O(h³) per stage, so chord minus the two half-chords is 3/4 of it.
    """
    r0, r1, rm = math.sqrt(max(x0, 0.0)), math.sqrt(max(x1, 0.0)), math.sqrt(max(xm, 0.0))
    if r0 + rm <= 0 or rm + r1 <= 0:
        return 0.0
    h = abs(h)
    return 4.0 / 3.0 * (2.0 * h / (r0 + r1) - h / (r0 + rm) - h / (rm + r1))


@nb.njit(cache=True)
def hermite_mid(h, x0, x1, m0, m1):
    """x at the middle of a stage from x and dx/dσ at its ends."""
    return 0.5 * (x0 + x1) + abs(h) * (m0 - m1) / 8.0


@nb.njit(cache=True)
def stage_errors(sigma, x, u0, u1):
    """Estimated time error [s] of each stage (x linear instead of the integrated curve)."""
    out = np.empty(len(sigma) - 1)
    for k in range(len(out)):
        h = sigma[k + 1] - sigma[k]
        out[k] = chord_error(h, x[k], hermite_mid(h, x[k], x[k + 1], 2 * u0[k], 2 * u1[k]),
                             x[k + 1])
    return out


#: stage types of a curve of knots: a bang arc, integrated from one of its ends, or along
#: the MVC
FREE_STAGE, MVC_STAGE = 0, 1


@nb.njit(cache=True)
def curve_value(model, f, curve, sigma, lo, hi):
    """x at σ on a curve of knots, as its sweep integrated it.

    ``curve`` is a :class:`KnotCurve`. The forward curve F (no stage types) was integrated
    up from each stage's lower knot with σ̈ = β (beyond its last knot, where it reached the
    MVC, it is the MVC), the braking curve B down from each stage's upper knot with σ̈ = α
    (stage type FREE_STAGE) or along the MVC (MVC_STAGE); one Dormand–Prince step from that
    knot gives its value to the sweeps' tolerance, where a cubic Hermite of the knots would be
    off by O(h⁴) (~1e-8 of x on long stages) — enough to make a short stage that starts where
    two curves meet inconsistent (σ̈ off by that error / the stage's length).
    """
    cs, cx, ctype = curve.sigma, curve.x, curve.stage_type
    if len(ctype) == 0 and sigma > cs[-1]:
        return mvc_at(model, sigma, f, lo, hi)  # F ended on the MVC: it goes on along it
    j = min(max(np.searchsorted(cs, sigma, side="right") - 1, 0), len(cs) - 2)
    if cs[j + 1] - cs[j] <= 0:
        return cx[j + 1]
    if len(ctype) == 0:
        if sigma == cs[j]:
            return cx[j]
        return dopri_step(model, f, cs[j], cx[j], 2.0 * curve.accel_start[j], sigma - cs[j], 1)[0]
    if ctype[j] == MVC_STAGE:
        return mvc_at(model, sigma, f, lo, hi)
    if sigma == cs[j + 1]:
        return cx[j + 1]
    return dopri_step(model, f, cs[j + 1], cx[j + 1], 2.0 * curve.accel_end[j],
                      sigma - cs[j + 1], -1)[0]


@nb.njit(cache=True)
def _gap(model, f, sigma, x, lo, hi, cap):
    """x minus its cap: the MVC (empty curve), F (backward) or B (forward)."""
    if len(cap.sigma) > 1:
        return x - curve_value(model, f, cap, sigma, lo, hi)
    return x - mvc_at(model, sigma, f, lo, hi)


@nb.njit(cache=True)
def locate_cap(model, f, step, lo, hi, cap, x_ref):
    """Bracket [ha, hb] of the step length at which ``step`` reaches its cap (Illinois).

    ``step`` is a :class:`BangStep` (its length the longest tried); ``cap`` is a
    :class:`KnotCurve` (F or B), or one with empty arrays for the MVC; ``x_ref`` [1/s²] is
    the scale of x (:class:`StepTolerances`). For the MVC, ha lies below it and hb above;
    for a curve of knots (F or B) the point on it is returned as both ends as soon as it is
    found to 1e-14 · x_ref.
    """
    s, x, k1, d = step.sigma, step.x, step.slope, step.direction
    ha, hb = 0.0, step.length
    pa = _gap(model, f, s, x, lo, hi, cap)
    pb = _gap(model, f, s + d * hb, dopri_step(model, f, s, x, k1, d * hb, d)[0], lo, hi, cap)
    side = 0
    for _ in range(100):
        hc = hb - pb * (hb - ha) / (pb - pa) if pb != pa else 0.5 * (ha + hb)
        if not (ha < hc < hb):
            hc = 0.5 * (ha + hb)
        pc = _gap(model, f, s + d * hc, dopri_step(model, f, s, x, k1, d * hc, d)[0], lo, hi,
                  cap)
        if abs(pc) < 1e-14 * x_ref and len(cap.sigma) > 1:
            return hc, hc  # on a curve: its callers take this point (the bracket may be wide)
        if pc > 0:
            hb, pb = hc, pc
            if side == 1:
                pa *= 0.5
            side = 1
        else:
            ha, pa = hc, pc
            if side == -1:
                pb *= 0.5
            side = -1
        if hb - ha < 1e-15 or abs(pc) < 1e-14 * x_ref:
            break
    return ha, hb
