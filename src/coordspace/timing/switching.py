"""Switching points of the time-optimal motion: where it leaves the MVC, and of which kind.

The backward curve B leaves the maximum-velocity curve (see
:mod:`~coordspace.timing.phase_plane`) where sliding along it stops being admissible;
:func:`slide_end` brackets that point, :func:`classify` names its kind.
"""

from __future__ import annotations

import numba as nb
import numpy as np

from coordspace.timing.phase_plane import TORQUE, mvc, on_mvc, scratch

__all__ = ["classify", "slide_end"]


@nb.njit(cache=True)
def slide_end(model, f, lo, hi, a, b, direction, leaving_at_a):
    """Where the slide along the MVC stops being admissible between a < b (bisection)."""
    for _ in range(60):
        mid = 0.5 * (a + b)
        if (on_mvc(model, mid, f, lo, hi, direction)[2] > 0.0) == leaving_at_a:
            a = mid
        else:
            b = mid
        if b - a < 1e-14:
            break
    return a, b


def classify(model, sigma: float, breaks: np.ndarray) -> str:
    """Kind of the switching point at σ on the MVC.

    "velocity_limit" (end of a velocity-limit arc), "zero_inertia" (a binding row has
    A_k = 0), "discontinuity" (the MVC or its slope jumps: a breakpoint, or the binding rows
    change) or "tangent".
    """
    f = scratch(model)
    _, kind, ri, rj, _ = mvc(model, sigma, f)
    if kind != TORQUE:
        return "velocity_limit"
    m = len(model.joint.torque_lower)
    scale = np.abs(model.table[:, :m, 3]).max(axis=0)
    if any(0 <= r < m and abs(f[r]) <= 1e-6 * scale[r] for r in (ri, rj)):
        return "zero_inertia"
    if np.min(np.abs(breaks - sigma)) < 1e-6:
        return "discontinuity"
    left = mvc(model, max(sigma - 1e-6, 0.0), f)
    right = mvc(model, min(sigma + 1e-6, 1.0), f)
    return "discontinuity" if (left[2], left[3]) != (right[2], right[3]) else "tangent"
