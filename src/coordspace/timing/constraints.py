r"""Constraints of the time scaling in the variables u = σ̈ and x = σ̇².

Torque and joint-acceleration limits are linear in (u, x) (eq. 3 with constant bounds):

.. math:: \ell_k \le A_k(\sigma)\,u + B_k(\sigma)\,x + C_k(\sigma) \le h_k,

velocity limits (eq. 4) and end-effector path-speed limits (eq. 21–22, as L_r ṡ_r ≤ V_r) bound x:
:math:`x \le x_{max}(\sigma)`. Viscous friction (a term in √x) and torque–speed lines make the
torque constraints non-linear in x; :func:`linear_constraints` reports them so that methods
that need linear constraints can refuse them.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from coordspace.timing.system import SystemLimits, SystemSample

__all__ = ["LinearConstraints", "linear_constraints", "velocity_bound"]


@dataclass(frozen=True)
class LinearConstraints:
    """Rows ℓ ≤ A u + B x + C ≤ h at N grid points, and x ≤ x_max.

    Attributes:
        sigma: Grid, shape (N,).
        A: shape (N, K).
        B: shape (N, K).
        C: shape (N, K).
        lower: shape (N, K) (−inf where none).
        upper: shape (N, K) (+inf where none).
        x_max: Upper bound of σ̇² from velocity limits [1/s²], shape (N,) (inf where none).
        names: Name of each row, e.g. "torque of joint 1 of robot 2 (right)".
        nonlinear: Why the true constraints are not linear in (u, x), or "" when they are.
        left: (A, B, C) at the knots from the left, for curves whose second derivatives jump
            at knots: the end of a stage sees these (interpolation scheme); None when they
            equal A, B, C.
    """

    sigma: np.ndarray
    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    x_max: np.ndarray
    names: tuple[str, ...]
    nonlinear: str
    left: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    def with_left(self, left: LinearConstraints) -> LinearConstraints:
        """These constraints with the left-hand rows of ``left`` (same knots and rows)."""
        return dataclasses.replace(self, left=(left.A, left.B, left.C))


def velocity_bound(sample: SystemSample, limits: SystemLimits) -> tuple[np.ndarray, np.ndarray]:
    """Largest σ̇² allowed by joint velocity and path-speed limits, and which limit binds.

    Returns:
        x_max, shape (N,) [1/s²], and the index of the binding limit: k < m for joint k's
        velocity limit, m + r for robot r's path speed, −1 where nothing binds.
    """
    dq = sample.dq
    with np.errstate(divide="ignore", invalid="ignore"):
        vel = np.where(dq > 0, limits.velocity_upper / dq,
                       np.where(dq < 0, limits.velocity_lower / dq, np.inf))
        path = limits.path_speed / (limits.path_length * sample.ds)
    vel = np.where(np.isnan(vel), np.inf, np.abs(vel))
    path = np.where(np.isnan(path) | (sample.ds <= 0), np.inf, np.abs(path))
    allv = np.concatenate((vel, path), axis=1)
    which = np.argmin(allv, axis=1)
    bound = allv[np.arange(len(allv)), which] ** 2
    which = np.where(np.isfinite(bound), which, -1)
    return bound, which


def linear_constraints(sample: SystemSample, limits: SystemLimits) -> LinearConstraints:
    """The constraints of ``sample``'s grid in (u, x) form."""
    n, m = sample.a.shape
    rows_a, rows_b, rows_c, lo, hi = [sample.a], [sample.b], [sample.c], [], []
    lo.append(np.broadcast_to(limits.torque_lower, (n, m)))
    hi.append(np.broadcast_to(limits.torque_upper, (n, m)))
    names = [f"torque of {limits.joint_name(k)}" for k in range(m)]
    if limits.has_acceleration:
        rows_a.append(sample.dq)
        rows_b.append(sample.ddq)
        rows_c.append(np.zeros((n, m)))
        lo.append(np.broadcast_to(limits.acceleration_lower, (n, m)))
        hi.append(np.broadcast_to(limits.acceleration_upper, (n, m)))
        names += [f"acceleration of {limits.joint_name(k)}" for k in range(m)]
    reasons = []
    if np.any(sample.v != 0):
        reasons.append("viscous friction")
    if limits.has_torque_speed:
        reasons.append("torque–speed limits")
    x_max, _ = velocity_bound(sample, limits)
    return LinearConstraints(
        sample.sigma, np.concatenate(rows_a, axis=1), np.concatenate(rows_b, axis=1),
        np.concatenate(rows_c, axis=1), np.concatenate(lo, axis=1).copy(),
        np.concatenate(hi, axis=1).copy(), x_max, tuple(names),
        " and ".join(reasons))
