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

Stages along the maximum-velocity curve (velocity-limit arcs) are left as they are: a
change of the binding velocity limit there is a jump of σ̈, which the time scaling's final
audit covers by a slight uniform slowdown.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

from coordspace.timing.coefficient_splines import fields
from coordspace.timing.integration_steps import bang_slope, dopri_step
from coordspace.timing.phase_plane import _row, accel_bounds, scratch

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
def kink_knots(model, sigma, x, u0, u1, rtol):
    """Knots to insert where a bang arc's binding row changes inside a stage.

    Args:
        model: The phase-plane model.
        sigma: Knots, shape (K+1,).
        x: σ̇² at the knots, shape (K+1,).
        u0: σ̈ at the start of each stage, shape (K,).
        u1: σ̈ at the end of each stage, shape (K,).
        rtol: Relative agreement of u0 with β (or α) that marks a bang arc.

    Returns:
        ``(stage, sigma, x, ddsigma)``, each of shape (J,): the stage each new knot splits,
        and the knot's σ, x and σ̈ (the common bound of both rows there).
    """
    f = scratch(model)
    n = len(sigma) - 1
    out_k = np.empty(n, dtype=np.int64)
    out_s, out_x, out_u = np.empty(n), np.empty(n), np.empty(n)
    count = 0
    for k in range(n):
        h = sigma[k + 1] - sigma[k]
        if h <= 1e-12:
            continue
        fields(model, sigma[k], f)
        alpha, beta, ilo, ihi, _ = accel_bounds(model, f, x[k])
        scale = 1.0 + abs(alpha) + abs(beta)
        if beta - alpha <= 1e-6 * scale:
            continue  # on the maximum-velocity curve (α = β): not a bang arc
        if ihi >= 0 and abs(u0[k] - beta) <= rtol * scale:
            upper, ra = True, ihi
        elif ilo >= 0 and abs(u0[k] - alpha) <= rtol * scale:
            upper, ra = False, ilo
        else:
            continue
        m0, m1 = 2.0 * u0[k], 2.0 * u1[k]
        t_end = 1.0 - 1e-9
        xe = _hermite(x[k], x[k + 1], m0, m1, h, t_end)
        fields(model, sigma[k] + t_end * h, f)
        alpha, beta, ilo, ihi, _ = accel_bounds(model, f, xe)
        rb = ihi if upper else ilo
        if rb < 0 or rb == ra or beta - alpha <= 1e-6 * (1.0 + abs(alpha) + abs(beta)):
            continue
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
        if t <= 1e-6 or t >= 1.0 - 1e-6:
            continue  # at a knot already
        xs = dopri_step(model, f, sigma[k], x[k], k1, t * h, d)[0]
        if abs(xs - _hermite(x[k], x[k + 1], m0, m1, h, t)) > 1e-6 * (abs(x[k]) + abs(x[k + 1])):
            continue  # the stage is not the bang arc it seemed to be
        fields(model, sigma[k] + t * h, f)
        out_k[count] = k
        out_s[count] = sigma[k] + t * h
        out_x[count] = xs
        out_u[count] = _bound(model, f, ra, xs, upper)
        count += 1
    return out_k[:count], out_s[:count], out_x[:count], out_u[:count]
