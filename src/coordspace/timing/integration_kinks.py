r"""Knots where the binding limit of a bang arc changes, for the integration method.

On a bang arc σ̈ = β(σ, x) = min_k β_k (or α = max_k α_k): where the minimising row k
changes — one joint's torque limit taking over from another's — σ̈ is continuous but its
slope jumps. The sweeps step across such points; a stage whose σ̈(t) is smooth then rounds
the corner and misses the limits by O(h · the slope's jump) (a few 1e-6 of the torque
limit on the demo). :func:`kink_knots` finds, on every stage that follows a bang arc,
whether the binding row at its end differs from the one at its start, and locates the
change by bisection on the difference of the two rows' bounds along the arc (x integrated
from the stage's start by a Dormand–Prince step, exact to the sweeps' tolerance on the
smooth part before the change). The knots it returns split those stages so that each piece
is smooth.

Along a velocity-limit arc of the maximum-velocity curve (a joint velocity, a path speed or
a torque–speed line binding, σ̈ = x_max'/2) a change of the binding limit is a corner of
x_max, where σ̈ jumps: one robot's path-speed limit (flat in σ) taking over from the
other's (falling), say. A stage across it would smooth the jump (a 5.7 % torque excess on
the demo with path-speed and acceleration limits). There the knot goes where the two caps
are equal (bisection on their difference), with x on the cap and σ̈ from each side's slope.
Torque-bound slides along the MVC are left as they are (the final audit's slowdown covers
them).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from coordspace.timing.coefficient_splines import field_slope, fields
from coordspace.timing.integration_steps import bang_slope, dopri_step
from coordspace.timing.phase_plane import (
    PATH_SPEED,
    TORQUE,
    TORQUE_SPEED,
    _row,
    accel_bounds,
    mvc,
    scratch,
    velocity_cap,
)

__all__ = ["kink_knots"]


@nb.njit(cache=True)
def _hermite(x0, x1, m0, m1, h, t):
    """Cubic Hermite of x on a stage of length h at fraction t, slopes m = dx/dσ."""
    return (((2 * t - 3) * t * t + 1) * x0 + ((t - 2) * t + 1) * t * h * m0
            + (3 - 2 * t) * t * t * x1 + (t - 1) * t * t * h * m1)


@nb.njit(cache=True)
def _bound(model, f, k, x, upper):
    """Row k's bound on u (upper or lower) at x, fields ``f`` already at σ."""
    a, b, lo, hi = _row(model, f, k, x, math.sqrt(max(x, 0.0)))
    u_lo, u_hi = (lo - b) / a, (hi - b) / a
    if a < 0:
        u_lo, u_hi = u_hi, u_lo
    return u_hi if upper else u_lo


@nb.njit(cache=True)
def _cap(model, f, kind, which):
    """σ̇² allowed by one velocity-type limit (kind, index) at the fields ``f`` (inf: none)."""
    joint, robot = model.joint, model.robot
    m = len(joint.torque_lower)
    y = np.inf
    if kind == PATH_SPEED:
        ds = f[6 * m + which]
        if ds > 0:
            y = robot.path_speed[which] / (robot.path_length[which] * ds)
    else:
        dq = f[4 * m + which]
        if kind == TORQUE_SPEED:
            if (abs(dq) > joint.velocity_field_zero[which]
                    and joint.inverse_no_load_speed[which] > 0):
                y = 1.0 / (abs(dq) * joint.inverse_no_load_speed[which])
        elif dq > joint.velocity_field_zero[which]:
            y = joint.velocity_upper[which] / dq
        elif dq < -joint.velocity_field_zero[which]:
            y = joint.velocity_lower[which] / dq
    return y * y


@nb.njit(cache=True)
def _cap_ddsigma(model, f, sigma, kind, which, x):
    """σ̈ = x'/2 sliding along one velocity-type cap x = (limit / g)²: x' = −2 x g' / g."""
    m = len(model.joint.torque_lower)
    k = 6 * m + which if kind == PATH_SPEED else 4 * m + which
    return -x * field_slope(model, sigma, k) / f[k]


@nb.njit(cache=True)
def _bang_kink(model, f, sigma, x, u0, u1, k, rtol):
    """(t, x, σ̈) of the binding row's change inside bang stage k, or t = −1."""
    h = sigma[k + 1] - sigma[k]
    fields(model, sigma[k], f)
    alpha, beta, ilo, ihi, _ = accel_bounds(model, f, x[k])
    scale = 1.0 + abs(alpha) + abs(beta)
    if beta - alpha <= 1e-6 * scale:
        return -1.0, 0.0, 0.0  # on the maximum-velocity curve (α = β): not a bang arc
    if ihi >= 0 and abs(u0[k] - beta) <= rtol * scale:
        upper, ra = True, ihi
    elif ilo >= 0 and abs(u0[k] - alpha) <= rtol * scale:
        upper, ra = False, ilo
    else:
        return -1.0, 0.0, 0.0
    m0, m1 = 2.0 * u0[k], 2.0 * u1[k]
    t_end = 1.0 - 1e-9
    xe = _hermite(x[k], x[k + 1], m0, m1, h, t_end)
    fields(model, sigma[k] + t_end * h, f)
    alpha, beta, ilo, ihi, _ = accel_bounds(model, f, xe)
    rb = ihi if upper else ilo
    if rb < 0 or rb == ra or beta - alpha <= 1e-6 * (1.0 + abs(alpha) + abs(beta)):
        return -1.0, 0.0, 0.0
    d = 1 if upper else -1
    k1 = bang_slope(model, f, sigma[k], x[k], d)
    lo, hi = 0.0, t_end
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        xm = dopri_step(model, f, sigma[k], x[k], k1, mid * h, d)[0]
        fields(model, sigma[k] + mid * h, f)
        gap = _bound(model, f, ra, xm, upper) - _bound(model, f, rb, xm, upper)
        if (gap <= 0.0) if upper else (gap >= 0.0):
            lo = mid  # row ra still binds
        else:
            hi = mid
    t = 0.5 * (lo + hi)
    xs = dopri_step(model, f, sigma[k], x[k], k1, t * h, d)[0]
    if abs(xs - _hermite(x[k], x[k + 1], m0, m1, h, t)) > 1e-6 * (abs(x[k]) + abs(x[k + 1])):
        return -1.0, 0.0, 0.0  # the stage is not the bang arc it seemed to be
    fields(model, sigma[k] + t * h, f)
    return t, xs, _bound(model, f, ra, xs, upper)


@nb.njit(cache=True)
def _cap_kink(model, f, sigma, x, u0, u1, k, rtol):
    """Where the binding velocity limit changes inside stage k of a velocity-limit arc.

    Returns (t, x, σ̈ before, σ̈ after), t = −1 for none.
    """
    h = sigma[k + 1] - sigma[k]
    t_end = 1.0 - 1e-9
    ends = (sigma[k], sigma[k] + t_end * h)
    kinds = np.empty(2, dtype=np.int64)
    rows = np.empty(2, dtype=np.int64)
    u = (u0[k], u1[k])
    for i in range(2):
        top, kind, _, _, _ = mvc(model, ends[i], f)
        if kind == TORQUE or abs(x[k + i] - top) > 1e-9 * max(top, 1e-300):
            return -1.0, 0.0, 0.0, 0.0  # not on a velocity-limit arc
        _, kinds[i], rows[i] = velocity_cap(model, f)
        slide = _cap_ddsigma(model, f, ends[i], kinds[i], rows[i], x[k + i])
        if abs(u[i] - slide) > rtol * (1.0 + abs(slide)):
            return -1.0, 0.0, 0.0, 0.0  # it touches the MVC at its ends, but brakes between
    if kinds[0] == kinds[1] and rows[0] == rows[1]:
        return -1.0, 0.0, 0.0, 0.0
    lo, hi = 0.0, t_end
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        fields(model, sigma[k] + mid * h, f)
        if _cap(model, f, kinds[0], rows[0]) <= _cap(model, f, kinds[1], rows[1]):
            lo = mid  # the first limit still binds
        else:
            hi = mid
    t = 0.5 * (lo + hi)
    s = sigma[k] + t * h
    fields(model, s, f)
    xs = min(_cap(model, f, kinds[0], rows[0]), _cap(model, f, kinds[1], rows[1]))
    before = _cap_ddsigma(model, f, s, kinds[0], rows[0], xs)
    after = _cap_ddsigma(model, f, s, kinds[1], rows[1], xs)
    return t, xs, before, after


@nb.njit(cache=True)
def kink_knots(model, sigma, x, u0, u1, rtol):
    """Knots to insert where the binding limit changes inside a stage.

    Args:
        model: The phase-plane model.
        sigma: Knots, shape (K+1,).
        x: σ̇² at the knots, shape (K+1,).
        u0: σ̈ at the start of each stage, shape (K,).
        u1: σ̈ at the end of each stage, shape (K,).
        rtol: Relative agreement of u0 with β (or α) that marks a bang arc.

    Returns:
        ``(stage, sigma, x, before, after)``, each of shape (J,): the stage each new knot
        splits, the knot's σ and x, and σ̈ at the end of the stage before it and at the start
        of the one after (equal on a bang arc, where σ̈ is continuous).
    """
    f = scratch(model)
    n = len(sigma) - 1
    out_k = np.empty(n, dtype=np.int64)
    out_s, out_x = np.empty(n), np.empty(n)
    out_b, out_a = np.empty(n), np.empty(n)
    count = 0
    for k in range(n):
        h = sigma[k + 1] - sigma[k]
        if h <= 1e-12:
            continue
        t, xs, before = _bang_kink(model, f, sigma, x, u0, u1, k, rtol)
        after = before
        if t < 0:
            t, xs, before, after = _cap_kink(model, f, sigma, x, u0, u1, k, rtol)
        if t <= 1e-6 or t >= 1.0 - 1e-6:
            continue  # none, or at a knot already
        out_k[count] = k
        out_s[count] = sigma[k] + t * h
        out_x[count], out_b[count], out_a[count] = xs, before, after
        count += 1
    return out_k[:count], out_s[:count], out_x[:count], out_b[:count], out_a[:count]
