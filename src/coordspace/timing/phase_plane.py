r"""The phase plane (σ, x = σ̇²) of a coupled system, as numba kernels for the integration method.

At a state (σ, x) every torque row k and every joint-acceleration row gives
:math:`\ell_k(y) \le A_k u + B_k(y) \le h_k(y)` with u = σ̈, y = σ̇ = √x and

.. math::

    A_k = a_k, \quad B_k = b_k y^2 + c_k + v_k y, \quad
    [\ell_k, h_k] = [\tau^-_k, \tau^+_k]\,\max(0, 1 - |q'_k| y / \omega_{0,k})

(torque with viscous friction and the torque–speed line), or :math:`A_k = q'_k`,
:math:`B_k = q''_k y^2` (joint acceleration). Rows with A_k ≠ 0 bound u, so the admissible
accelerations are an interval :math:`\alpha(\sigma, x) \le u \le \beta(\sigma, x)`; rows with
A_k = 0 (zero-inertia points) constrain x alone. Every bound is a quadratic in y divided by
A_k, so the maximum-velocity curve (MVC) — the largest x with α ≤ β, capped by the velocity
and path-speed limits — is the smallest positive root of the pairwise differences, exactly.

A *model* is the :class:`PhaseModel` that :func:`build_model` returns: the coefficient
splines of :mod:`~coordspace.timing.coefficient_splines`, then the per-joint limits (M, 10),
the robots' path-speed limits and path lengths (2, 2) and whether acceleration limits apply.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba as nb
import numpy as np

from coordspace.timing.coefficient_splines import (
    build_splines,
    coulomb_friction,
    field_slope,
    fields,
)

__all__ = [
    "PATH_SPEED",
    "TORQUE",
    "TORQUE_SPEED",
    "VELOCITY",
    "JointTable",
    "PhaseModel",
    "RobotTable",
    "above",
    "accel_bounds",
    "build_model",
    "grid_mvc",
    "mvc",
    "mvc_at",
    "on_mvc",
    "row_name",
    "scratch",
    "velocity_cap",
]

# kinds of the maximum-velocity curve's binding limit
TORQUE, VELOCITY, PATH_SPEED, TORQUE_SPEED = 0, 1, 2, 3


class JointTable(NamedTuple):
    """Per-joint limits of the M joints of both robots (robot 1's first), each shape (M,)."""

    #: Torque limits [N m] at rest (the torque–speed curve scales them).
    torque_lower: np.ndarray
    torque_upper: np.ndarray
    #: 1 / no-load speed [s/rad] of the torque–speed curve; 0 where there is none.
    inverse_no_load_speed: np.ndarray
    #: Joint velocity limits [rad/s].
    velocity_lower: np.ndarray
    velocity_upper: np.ndarray
    #: Joint acceleration limits [rad/s²] (infinite where none).
    acceleration_lower: np.ndarray
    acceleration_upper: np.ndarray
    #: Coulomb friction torque [N m].
    coulomb: np.ndarray
    #: Below this |a| the torque row does not bound σ̈ (1e-12 of the joint's largest |a|).
    torque_field_zero: np.ndarray
    #: Below this |q'| the joint is taken as not moving (1e-12 of its largest |q'|).
    velocity_field_zero: np.ndarray


class RobotTable(NamedTuple):
    """Per-robot data of the path-speed limit, each shape (2,)."""

    #: Path-speed limit [m/s] of the tool point (infinite where none).
    path_speed: np.ndarray
    #: Length of the tool path [m].
    path_length: np.ndarray


class PhaseModel(NamedTuple):
    """What the phase-plane kernels read of a coupled system (M joints, P smooth pieces)."""

    #: Cubic coefficients of the fields (a, b, c without Coulomb, v, q', q'' per joint, then
    #: s' of both robots) on every interval of every piece, shape (R, 6 M + 2, 4).
    table: np.ndarray
    #: First σ of each piece, shape (P,).
    piece_start: np.ndarray
    #: Grid step in σ of each piece, shape (P,).
    piece_step: np.ndarray
    #: Index of each piece's first interval in ``table``, int64, shape (P,).
    piece_first: np.ndarray
    #: Number of intervals of each piece, int64, shape (P,).
    piece_count: np.ndarray
    #: Per-joint limits (M joints of both robots).
    joint: JointTable
    #: Per-robot path-speed limits and path lengths.
    robot: RobotTable
    #: 1 when joint-acceleration limits apply, else 0 (int64).
    has_acceleration: np.int64


def build_model(system, grid_points: int = 400):
    """Spline tables of the coefficients and the limits, for the kernels.

    Args:
        system: The :class:`~coordspace.timing.system.CoupledSystem`.
        grid_points: Number of σ samples over [0, 1] (shared among the smooth pieces).

    Returns:
        ``(model, sample, breaks)``: the :class:`PhaseModel`, the :class:`SystemSample` at the grid
        (one vectorised evaluation) and the σ breakpoints.
    """
    splines, sample, breaks = build_splines(system, grid_points)
    limits = system.limits
    def column(values) -> np.ndarray:
        return np.ascontiguousarray(values, dtype=float)

    joint = JointTable(
        torque_lower=column(limits.torque_lower),
        torque_upper=column(limits.torque_upper),
        inverse_no_load_speed=column(np.where(np.isfinite(limits.no_load_speed),
                                              1.0 / limits.no_load_speed, 0.0)),
        velocity_lower=column(limits.velocity_lower),
        velocity_upper=column(limits.velocity_upper),
        acceleration_lower=column(limits.acceleration_lower),
        acceleration_upper=column(limits.acceleration_upper),
        coulomb=column(coulomb_friction(system)),
        torque_field_zero=column(1e-12 * np.maximum(np.abs(sample.a).max(axis=0), 1e-300)),
        velocity_field_zero=column(1e-12 * np.maximum(np.abs(sample.dq).max(axis=0), 1e-300)),
    )
    robot = RobotTable(path_speed=column(limits.path_speed),
                       path_length=column(limits.path_length))
    model = PhaseModel(*splines, joint, robot, np.int64(1 if limits.has_acceleration else 0))
    return model, sample, breaks


@nb.njit(cache=True)
def scratch(model):
    """Work array of the kernels: the fields, then room for :func:`mvc`."""
    return np.empty(model.table.shape[1] + 14 * len(model.joint.torque_lower))


@nb.njit(cache=True)
def _row(model, f, k, x, y):
    """(A, B, lower, upper) of constraint row k at (x, y = √x)."""
    joint = model.joint
    m = len(joint.torque_lower)
    if k < m:
        dq = f[4 * m + k]
        zero = joint.velocity_field_zero[k]
        sign = 1.0 if dq > zero else (-1.0 if dq < -zero else 0.0)
        c = f[2 * m + k] + joint.coulomb[k] * sign
        scale = max(0.0, 1.0 - abs(dq) * y * joint.inverse_no_load_speed[k])
        return (f[k], f[m + k] * x + c + f[3 * m + k] * y, joint.torque_lower[k] * scale,
                joint.torque_upper[k] * scale)
    j = k - m
    return f[4 * m + j], f[5 * m + j] * x, joint.acceleration_lower[j], joint.acceleration_upper[j]


@nb.njit(cache=True)
def accel_bounds(model, f, x):
    """α, β at (σ, x) for fields ``f`` at σ; rows binding them; rows with A = 0 violated.

    Returns:
        ``(alpha, beta, lower_row, upper_row, violated_row)`` (violated_row −1 when none).
    """
    joint = model.joint
    m = len(joint.torque_lower)
    rows = 2 * m if model.has_acceleration else m
    y = math.sqrt(max(x, 0.0))
    alpha, beta = -np.inf, np.inf
    ilo, ihi, bad = -1, -1, -1
    for k in range(rows):
        a, b, lo, hi = _row(model, f, k, x, y)
        eps = joint.torque_field_zero[k % m] if k < m else joint.velocity_field_zero[k - m]
        if abs(a) > eps:
            u_lo, u_hi = (lo - b) / a, (hi - b) / a
            if a < 0:
                u_lo, u_hi = u_hi, u_lo
            if u_lo > alpha:
                alpha, ilo = u_lo, k
            if u_hi < beta:
                beta, ihi = u_hi, k
        elif b < lo - 1e-12 * (1.0 + abs(lo)) or b > hi + 1e-12 * (1.0 + abs(hi)):
            bad = k
    return alpha, beta, ilo, ihi, bad


@nb.njit(cache=True)
def velocity_cap(model, f):
    """Largest σ̇ allowed by velocity, path-speed and torque–speed limits; kind and index."""
    joint, robot = model.joint, model.robot
    m = len(joint.torque_lower)
    cap, kind, which = np.inf, -1, -1
    for k in range(m):
        dq = f[4 * m + k]
        y = np.inf
        if dq > joint.velocity_field_zero[k]:
            y = joint.velocity_upper[k] / dq
        elif dq < -joint.velocity_field_zero[k]:
            y = joint.velocity_lower[k] / dq
        if y < cap:
            cap, kind, which = y, VELOCITY, k
        if joint.inverse_no_load_speed[k] > 0 and abs(dq) > joint.velocity_field_zero[k]:
            y = 1.0 / (abs(dq) * joint.inverse_no_load_speed[k])
            if y < cap:
                cap, kind, which = y, TORQUE_SPEED, k
    for r in range(2):
        ds = f[6 * m + r]
        if ds > 0 and np.isfinite(robot.path_speed[r]):
            y = robot.path_speed[r] / (robot.path_length[r] * ds)
            if y < cap:
                cap, kind, which = y, PATH_SPEED, r
    return cap, kind, which


@nb.njit(cache=True)
def _first_root(p2, p1, p0, cap):
    """Smallest y ≥ 0 where p2 y² + p1 y + p0 turns positive (given p0 ≤ 0), else cap.

    p0 = −inf is a limit that does not exist (a joint without acceleration limits, in a
    system where another joint has them): it never binds.
    """
    if p0 > 0:
        return 0.0
    if p0 == -np.inf:
        return cap
    if p0 == 0.0:
        if p1 > 0 or (p1 == 0 and p2 > 0):
            return 0.0
        if p2 > 0:
            return min(-p1 / p2, cap)
        return cap
    if p2 == 0.0:
        return min(-p0 / p1, cap) if p1 > 0 else cap
    disc = p1 * p1 - 4.0 * p2 * p0
    if disc < 0:
        return cap
    q = -0.5 * (p1 + math.copysign(math.sqrt(disc), p1))
    r1 = q / p2
    r2 = p0 / q if q != 0 else r1
    small, large = min(r1, r2), max(r1, r2)
    if p2 > 0:
        return min(large, cap)
    return min(small, cap) if small >= 0 else cap


@nb.njit(cache=True)
def _quadratic(model, f, k, side):
    """Coefficients (p2, p1, p0) in y of limit − B_k(y) for row k's lower (0) or upper (1) limit.

    Divided by A_k this is the row's bound on u; for A_k = 0 its sign says whether it holds.
    """
    joint = model.joint
    m = len(joint.torque_lower)
    if k < m:
        dq = f[4 * m + k]
        zero = joint.velocity_field_zero[k]
        sign = 1.0 if dq > zero else (-1.0 if dq < -zero else 0.0)
        c = f[2 * m + k] + joint.coulomb[k] * sign
        lim = joint.torque_upper[k] if side else joint.torque_lower[k]
        w = abs(dq) * joint.inverse_no_load_speed[k]
        # lim (1 − w y) − b y² − c − v y
        return -f[m + k], -lim * w - f[3 * m + k], lim - c
    j = k - m
    lim = joint.acceleration_upper[j] if side else joint.acceleration_lower[j]
    return -f[5 * m + j], 0.0, lim


@nb.njit(cache=True)
def mvc(model, sigma, f):
    """The maximum-velocity curve at σ: x_max, kind of the binding limit, its row(s).

    Returns:
        ``(x_max, kind, row_i, row_j, rest_ok)``; for a torque MVC rows i and j are the rows
        whose lower and upper bounds on u meet; ``rest_ok`` is False where even x = 0 is
        infeasible (then rows i, j are the conflicting rows).
    """
    fields(model, sigma, f)
    joint = model.joint
    m = len(joint.torque_lower)
    rows = 2 * m if model.has_acceleration else m
    cap, kind, ri = velocity_cap(model, f)
    rj = -1
    y = cap
    worst, wi, wj = 0.0, -1, -1  # largest violation at rest and its rows
    # scratch after the fields: each row's bounds on u, lower (p2, p1, p0) and upper, and
    # whether its A is 0
    q = f[len(f) - 7 * rows:len(f) - rows].reshape((rows, 6))
    pure = f[len(f) - rows:]
    for i in range(rows):
        a_i = f[i] if i < m else f[4 * m + i - m]
        eps_i = joint.torque_field_zero[i] if i < m else joint.velocity_field_zero[i - m]
        lo2, lo1, lo0 = _quadratic(model, f, i, 0)
        hi2, hi1, hi0 = _quadratic(model, f, i, 1)
        pure[i] = 0.0
        if abs(a_i) <= eps_i:
            pure[i] = 1.0
            # lower limit − B ≤ 0 and B − upper limit ≤ 0, a condition on y alone
            for g2, g1, g0 in ((lo2, lo1, lo0), (-hi2, -hi1, -hi0)):
                if g0 > 1e-12 * (1.0 + abs(g0)) and g0 > worst:
                    worst, wi, wj = g0, i, i
                root = _first_root(g2, g1, min(g0, 0.0), y)
                if root < y:
                    y, kind, ri, rj = root, TORQUE, i, i
            continue
        if a_i < 0:
            lo2, lo1, lo0, hi2, hi1, hi0 = hi2, hi1, hi0, lo2, lo1, lo0
        q[i, 0], q[i, 1], q[i, 2] = lo2 / a_i, lo1 / a_i, lo0 / a_i
        q[i, 3], q[i, 4], q[i, 5] = hi2 / a_i, hi1 / a_i, hi0 / a_i
    for i in range(rows):
        if pure[i] > 0:
            continue
        for j in range(rows):
            if j == i or pure[j] > 0:
                continue
            g0 = q[i, 2] - q[j, 5]
            if g0 > 1e-12 * (abs(q[i, 2]) + abs(q[j, 5])) and g0 > worst:
                worst, wi, wj = g0, i, j
            root = _first_root(q[i, 0] - q[j, 3], q[i, 1] - q[j, 4], min(g0, 0.0), y)
            if root < y:
                y, kind, ri, rj = root, TORQUE, i, j
    if worst > 0:
        return 0.0, TORQUE, wi, wj, False
    return y * y, kind, ri, rj, True


@nb.njit(cache=True)
def mvc_at(model, sigma, f, lo, hi):
    """x_max at σ clipped to [lo, hi]."""
    return mvc(model, min(max(sigma, lo), hi), f)[0]


@nb.njit(cache=True)
def on_mvc(model, sigma, f, lo, hi, direction):
    """(x_max, σ̈ sliding along it, margin) at σ; sliding is admissible while margin ≤ 0.

    Backward (direction < 0) margin = 2α − x_max' with x_max' to the left of σ: B may stay
    on the MVC; forward margin = x_max' − 2β with x_max' to the right: the motion can
    follow it. On a torque MVC α = β and x_max' is a one-sided difference; on a velocity
    limit it is exact.
    """
    x, kind, which, _, _ = mvc(model, sigma, f)
    alpha, beta, _, _, _ = accel_bounds(model, f, x)
    if kind == TORQUE:  # one-sided difference
        d = 1e-7
        a, b = (max(sigma - d, lo), sigma) if direction < 0 else (sigma, min(sigma + d, hi))
        slope = 0.0
        if b > a:
            slope = (mvc_at(model, b, f, lo, hi) - mvc_at(model, a, f, lo, hi)) / (b - a)
    else:  # x = (limit / g)² with g = q'_k or L_r s_r': x' = −2 x g' / g, exactly
        m = len(model.joint.torque_lower)
        k = 6 * m + which if kind == PATH_SPEED else 4 * m + which
        slope = -2.0 * x * field_slope(model, sigma - 1e-13 if direction < 0 else sigma,
                                       k) / f[k]
    u = 0.5 * (alpha + beta) if kind == TORQUE else (beta if direction > 0 else alpha)
    margin = (slope - 2.0 * u) if direction > 0 else (2.0 * u - slope)
    return x, 0.5 * slope, margin


@nb.njit(cache=True)
def above(model, f, sigma, x):
    """Whether (σ, x) lies above the MVC (α > β, a zero-inertia row or a velocity cap fails)."""
    fields(model, sigma, f)
    cap = velocity_cap(model, f)[0]
    if x > cap * cap * (1.0 + 1e-13):
        return True
    alpha, beta, _, _, bad = accel_bounds(model, f, x)
    return bad >= 0 or alpha > beta + 1e-12 * (abs(alpha) + abs(beta))


@nb.njit(cache=True)
def grid_mvc(model, sigma):
    """x_max, its kind and rows, and whether rest is feasible, at each σ of a grid (N,)."""
    f = scratch(model)
    n = len(sigma)
    x, kind = np.empty(n), np.empty(n, dtype=np.int64)
    rows = np.empty((n, 2), dtype=np.int64)
    ok = np.empty(n, dtype=np.bool_)
    for i in range(n):
        x[i], kind[i], rows[i, 0], rows[i, 1], ok[i] = mvc(model, sigma[i], f)
    return x, kind, rows, ok


def row_name(limits, kind: int, row: int) -> str:
    """Name of the limit that binds the MVC (kind) or of constraint row ``row``."""
    m = len(limits.torque_lower)
    if kind == VELOCITY:
        return f"velocity of {limits.joint_name(row)}"
    if kind == PATH_SPEED:
        return f"path speed of robot {row + 1} ({limits.names[row]})"
    if kind == TORQUE_SPEED:
        return f"torque–speed line of {limits.joint_name(row)}"
    if row < 0:
        return "limits"
    return (f"torque of {limits.joint_name(row)}" if row < m
            else f"acceleration of {limits.joint_name(row - m)}")
