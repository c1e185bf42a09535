r"""Rigid-body dynamics of planar arms, vectorised over N configurations.

Link j has mass :math:`m_j`, its centre of mass at distance :math:`c_j` along the link from
joint j, and inertia :math:`I_j` about the centre of mass. Gravity g acts along −y of the
plane. The recursive Newton–Euler algorithm gives

.. math::

    \tau = M(q)\ddot q + C(q, \dot q)\dot q + g(q),

to which :meth:`PlanarArm.inverse_dynamics` adds friction. The mass matrix is assembled from
the centre-of-mass Jacobians, :math:`M = \sum_j m_j J_{v,j}^T J_{v,j} + I_j J_{\omega,j}^T
J_{\omega,j}`, independently of the recursion.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, NamedTuple

import numba as nb
import numpy as np

from coordspace.robots.kinematics import _as_configurations, absolute_angles

if TYPE_CHECKING:
    from coordspace.robots.arm import PlanarArm

__all__ = ["ArmLinks", "LinkFrames", "coefficients", "friction_torque", "mass_matrix", "rnea"]


class ArmLinks(NamedTuple):
    """The links of a planar arm (n joints), as the compiled :func:`coefficients` reads them."""

    #: Direction of the first link at q = 0 [rad].
    base_angle: float
    #: Link lengths [m], shape (n,).
    lengths: np.ndarray
    #: Distance of each centre of mass from its joint, along the link [m], shape (n,).
    coms: np.ndarray
    #: Link masses [kg], shape (n,).
    masses: np.ndarray
    #: Inertias about the centres of mass [kg m²], shape (n,).
    inertias: np.ndarray


class LinkFrames(NamedTuple):
    """One configuration's link directions, and the work arrays of a Newton–Euler pass."""

    #: cos of each link's absolute angle, shape (n,).
    ux: np.ndarray
    #: sin of it, shape (n,).
    uy: np.ndarray
    #: Work: x of each centre of mass' acceleration [m/s²], shape (n,).
    com_ax: np.ndarray
    #: Work: y of it [m/s²], shape (n,).
    com_ay: np.ndarray


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Z component of the cross product of planar vectors, shape (..., 2) → (...)."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def rnea(
    arm: PlanarArm, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray, gravity: float
) -> np.ndarray:
    """Recursive Newton–Euler inverse dynamics without friction.

    Args:
        arm: The arm.
        q: Joint angles [rad], shape (N, n) or (n,).
        dq: Joint velocities [rad/s], same shape.
        ddq: Joint accelerations [rad/s²], same shape.
        gravity: Gravity along −y [m/s²].

    Returns:
        Joint torques [N m], same shape.
    """
    q2, single = _as_configurations(arm, q)
    dq2, _ = _as_configurations(arm, dq, "dq")
    ddq2, _ = _as_configurations(arm, ddq, "ddq")
    n_pts, n = q2.shape
    phi = absolute_angles(arm, q2)
    omega = np.cumsum(dq2, axis=1)
    alpha = np.cumsum(ddq2, axis=1)
    u = np.stack((np.cos(phi), np.sin(phi)), axis=-1)  # (N, n, 2) along each link
    e = np.stack((-u[..., 1], u[..., 0]), axis=-1)  # normal to each link
    lengths, coms, masses, inertias = arm.lengths, arm.coms, arm.masses, arm.inertias

    # forward pass: accelerations of joint points and centres of mass (gravity as base accel.)
    acc_joint = np.zeros((n_pts, 2))
    acc_joint[:, 1] = gravity
    acc_com = np.empty((n_pts, n, 2))
    for j in range(n):
        tangential = alpha[:, j, None] * e[:, j]
        centripetal = -(omega[:, j, None] ** 2) * u[:, j]
        acc_com[:, j] = acc_joint + coms[j] * (tangential + centripetal)
        acc_joint = acc_joint + lengths[j] * (tangential + centripetal)

    # backward pass: force and moment that link j-1 exerts on link j at joint j
    force = np.zeros((n_pts, 2))
    moment = np.zeros(n_pts)
    tau = np.empty((n_pts, n))
    for j in range(n - 1, -1, -1):
        inertial = masses[j] * acc_com[:, j]
        moment = (
            inertias[j] * alpha[:, j]
            + moment
            + _cross(coms[j] * u[:, j], inertial)
            + _cross(lengths[j] * u[:, j], force)
        )
        force = inertial + force
        tau[:, j] = moment
    return tau[0] if single else tau


def friction_torque(viscous: object, coulomb: object, dq: np.ndarray) -> np.ndarray:
    """Friction torques b q̇ + c sign(q̇) [N m], shape of ``dq`` (b, c per joint)."""
    dq = np.asarray(dq, dtype=float)
    return np.asarray(viscous) * dq + np.asarray(coulomb) * np.sign(dq)


def mass_matrix(arm: PlanarArm, q: np.ndarray) -> np.ndarray:
    """Joint-space mass matrix [kg m²], shape (N, n, n) or (n, n)."""
    q2, single = _as_configurations(arm, q)
    n_pts, n = q2.shape
    phi = absolute_angles(arm, q2)
    e = np.stack((-np.sin(phi), np.cos(phi)), axis=-1)  # (N, n, 2)
    lengths, coms, masses, inertias = arm.lengths, arm.coms, arm.masses, arm.inertias
    mass = np.zeros((n_pts, n, n))
    for j in range(n):
        # velocity Jacobian of the centre of mass of link j: column k ≤ j
        jv = np.zeros((n_pts, 2, n))
        tip = coms[j] * e[:, j]
        for k in range(j, -1, -1):
            jv[:, :, k] = tip
            if k > 0:
                tip = tip + lengths[k - 1] * e[:, k - 1]
        mass += masses[j] * np.einsum("nik,nil->nkl", jv, jv)
        mass[:, : j + 1, : j + 1] += inertias[j]
    return mass[0] if single else mass


def coefficients(arm: PlanarArm, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray,
                 gravity: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""The torques of a path motion, per unit path acceleration, speed² and at rest.

    Along a path q(σ) with q' = dq/dσ and q'' = d²q/dσ², the joint torques are
    :math:`\tau = a\,\ddot\sigma + b\,\dot\sigma^2 + c` (without friction), with

    .. math:: a = M(q)\,q', \qquad b = M(q)\,q'' + C(q, q')\,q', \qquad c = g(q),

    three Newton–Euler passes (:func:`rnea` with (q̇, q̈) = (0, q'), (q', q''), (0, 0)) done
    together in one compiled loop over the configurations.

    Args:
        arm: The arm.
        q: Joint angles [rad], shape (N, n).
        dq: q' [rad], shape (N, n).
        ddq: q'' [rad], shape (N, n).
        gravity: Gravity along −y [m/s²].

    Returns:
        a, b, c [N m s², N m s², N m], each of shape (N, n).
    """
    q2, dq2, ddq2 = (np.ascontiguousarray(np.asarray(v, dtype=float).reshape(-1, arm.n_joints))
                     for v in (q, dq, ddq))
    links = ArmLinks(float(arm.base_angle), *(np.asarray(x, dtype=float) for x in (
        arm.lengths, arm.coms, arm.masses, arm.inertias)))
    return _coefficients(q2, dq2, ddq2, links, float(gravity))


@nb.njit(cache=True)
def _rnea_point(links, frames, omega, alpha, gravity, out):  # pragma: no cover
    """One Newton–Euler pass (as :func:`rnea`) at one configuration, into ``out`` (n,).

    ``links`` the :class:`ArmLinks`; ``frames`` the :class:`LinkFrames` of the
    configuration; ``omega`` and ``alpha`` the links' absolute angular velocities [rad/s]
    and accelerations [rad/s²] (n,); ``gravity`` along −y [m/s²].
    """
    lengths, coms, masses, inertias = links.lengths, links.coms, links.masses, links.inertias
    ux, uy, com_ax, com_ay = frames.ux, frames.uy, frames.com_ax, frames.com_ay
    n = len(ux)
    ax, ay = 0.0, gravity
    for j in range(n):
        tx = -alpha[j] * uy[j] - omega[j] * omega[j] * ux[j]
        ty = alpha[j] * ux[j] - omega[j] * omega[j] * uy[j]
        com_ax[j], com_ay[j] = ax + coms[j] * tx, ay + coms[j] * ty
        ax, ay = ax + lengths[j] * tx, ay + lengths[j] * ty
    fx, fy, moment = 0.0, 0.0, 0.0
    for j in range(n - 1, -1, -1):
        ix, iy = masses[j] * com_ax[j], masses[j] * com_ay[j]
        moment = (inertias[j] * alpha[j] + moment + coms[j] * (ux[j] * iy - uy[j] * ix)
                  + lengths[j] * (ux[j] * fy - uy[j] * fx))
        fx, fy = ix + fx, iy + fy
        out[j] = moment


@nb.njit(cache=True)
def _coefficients(q, dq, ddq, links, gravity):  # pragma: no cover
    """a, b, c of :func:`coefficients` at the N configurations (N, n) of ``q``, ``dq``, ``ddq``."""
    n_pts, n = q.shape
    a, b, c = np.empty((n_pts, n)), np.empty((n_pts, n)), np.empty((n_pts, n))
    omega, alpha, zero = np.empty(n), np.empty(n), np.zeros(n)
    frames = LinkFrames(np.empty(n), np.empty(n), np.empty(n), np.empty(n))
    ux, uy = frames.ux, frames.uy
    for i in range(n_pts):
        phi, speed, accel = links.base_angle, 0.0, 0.0
        for j in range(n):
            phi += q[i, j]
            speed += dq[i, j]
            accel += ddq[i, j]
            ux[j], uy[j] = math.cos(phi), math.sin(phi)
            omega[j], alpha[j] = speed, accel
        _rnea_point(links, frames, zero, omega, 0.0, a[i])
        _rnea_point(links, frames, omega, alpha, 0.0, b[i])
        _rnea_point(links, frames, zero, zero, gravity, c[i])
    return a, b, c
