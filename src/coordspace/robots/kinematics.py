r"""Forward kinematics of planar arms, vectorised over N configurations.

With absolute link angles :math:`\phi_j = \beta + \sum_{k \le j} q_k` (β the base angle),
unit vectors :math:`u_j = (\cos\phi_j, \sin\phi_j)` and :math:`e_j = (-\sin\phi_j, \cos\phi_j)`:

.. math::

    p_j = b + \sum_{i \le j} l_i u_i, \qquad
    J_{:,k} = \sum_{j \ge k} l_j e_j, \qquad
    \dot J \dot q = -\sum_j l_j \dot\phi_j^2 u_j .
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from coordspace.exceptions import ModelError

if TYPE_CHECKING:
    from coordspace.robots.arm import PlanarArm

__all__ = ["absolute_angles", "jacobian", "jacobian_dot", "jacobian_dot_qdot", "joint_points"]


def _as_configurations(arm: PlanarArm, q: np.ndarray, name: str = "q") -> tuple[np.ndarray, bool]:
    q = np.asarray(q, dtype=float)
    single = q.ndim == 1
    q2 = q[None, :] if single else q
    if q2.ndim != 2 or q2.shape[1] != arm.n_joints:
        raise ModelError(name, q.shape, f"must have shape (N, {arm.n_joints}) or ({arm.n_joints},)")
    return q2, single


def absolute_angles(arm: PlanarArm, q: np.ndarray) -> np.ndarray:
    """Absolute link angles φ_j from the plane's x axis [rad], shape of ``q``."""
    return arm.base_angle + np.cumsum(np.asarray(q, dtype=float), axis=-1)


def joint_points(arm: PlanarArm, q: np.ndarray) -> np.ndarray:
    """Base, joint and end-effector positions [m], shape (N, n+1, 2) or (n+1, 2)."""
    q2, single = _as_configurations(arm, q)
    phi = absolute_angles(arm, q2)
    steps = np.stack((np.cos(phi), np.sin(phi)), axis=-1) * arm.lengths[:, None]
    points = np.empty((q2.shape[0], arm.n_joints + 1, 2))
    points[:, 0, :] = arm.base
    points[:, 1:, :] = np.asarray(arm.base) + np.cumsum(steps, axis=1)
    return points[0] if single else points


def jacobian(arm: PlanarArm, q: np.ndarray) -> np.ndarray:
    """End-effector Jacobian [m/rad], shape (N, 2, n) or (2, n)."""
    q2, single = _as_configurations(arm, q)
    phi = absolute_angles(arm, q2)
    lengths = arm.lengths
    # column k sums over links j >= k: reverse cumulative sum
    ex = -np.sin(phi) * lengths
    ey = np.cos(phi) * lengths
    jac = np.stack(
        (np.cumsum(ex[:, ::-1], axis=1)[:, ::-1], np.cumsum(ey[:, ::-1], axis=1)[:, ::-1]), axis=1
    )
    return jac[0] if single else jac


def jacobian_dot(arm: PlanarArm, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """Time derivative of the end-effector Jacobian [m/(rad s)], shape (N, 2, n) or (2, n)."""
    q2, single = _as_configurations(arm, q)
    dq2, _ = _as_configurations(arm, dq, "dq")
    phi = absolute_angles(arm, q2)
    dphi = np.cumsum(dq2, axis=1)
    lengths = arm.lengths
    cx = -np.cos(phi) * lengths * dphi
    cy = -np.sin(phi) * lengths * dphi
    jd = np.stack(
        (np.cumsum(cx[:, ::-1], axis=1)[:, ::-1], np.cumsum(cy[:, ::-1], axis=1)[:, ::-1]), axis=1
    )
    return jd[0] if single else jd


def jacobian_dot_qdot(arm: PlanarArm, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
    """The term J̇(q, q̇) q̇ of the end-effector acceleration [m/s²], shape (N, 2) or (2,)."""
    q2, single = _as_configurations(arm, q)
    dq2, _ = _as_configurations(arm, dq, "dq")
    phi = absolute_angles(arm, q2)
    w2 = np.cumsum(dq2, axis=1) ** 2 * arm.lengths
    out = -np.stack(((np.cos(phi) * w2).sum(axis=1), (np.sin(phi) * w2).sum(axis=1)), axis=1)
    return out[0] if single else out
