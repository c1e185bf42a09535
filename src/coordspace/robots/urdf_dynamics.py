r"""Compiled inverse dynamics (RNEA) of serial revolute chains over many configurations.

:class:`~coordspace.robots.urdf.UrdfArm` gets its joint torques and the path torque
coefficients here, N configurations per call, instead of one pinocchio call per
configuration; the tests check them against pinocchio's RNEA to 1e-12 (relative to the
torque scale).

The recursive Newton–Euler algorithm in the world frame: with the world frames of the
joints (:mod:`~coordspace.robots.urdf_kinematics`; origin o_k, axis z_k), the outward pass

.. math::

    \omega_k = \omega_{k-1} + z_k \dot q_k, \quad
    \alpha_k = \alpha_{k-1} + (\omega_{k-1} \times z_k)\,\dot q_k + z_k \ddot q_k, \quad
    a_k = a_{k-1} + \alpha_{k-1} \times d_k + \omega_{k-1} \times (\omega_{k-1} \times d_k),

d_k = o_k − o_{k−1}, a_0 = −g (gravity as an upward acceleration of the base), gives each
body's centre-of-mass acceleration and so its force f_k = m_k a_{c,k} and moment about its
origin n_k = I_k α_k + ω_k × (I_k ω_k) + r_k × f_k (r_k the centre of mass from o_k, I_k the
inertia about it, world axes); the inward pass sums them,
N_k = n_k + N_{k+1} + (o_{k+1} − o_k) × F_{k+1}, F_k = f_k + F_{k+1}, and τ_k = z_k · N_k.
Friction is not part of it. Kernels here take the frames as arrays (no call into another
module's kernels, so numba's ``cache=True`` stays sound).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit

from coordspace.robots import urdf_kernels as _k
from coordspace.robots.urdf_kinematics import Chain

__all__ = ["Inertias", "coefficients", "inertias_from_model", "inverse_dynamics"]


class Inertias(NamedTuple):
    """The bodies' inertias, each in its joint's frame.

    Attributes:
        mass: Masses [kg], (n,).
        com: Centres of mass [m], (n, 3).
        inertia: Rotational inertias about the centres of mass [kg m²], (n, 3, 3).
    """

    mass: np.ndarray
    com: np.ndarray
    inertia: np.ndarray


def inertias_from_model(model: pin.Model) -> Inertias:
    """The body inertias of a pinocchio model (fixed links already merged into them)."""
    bodies = [model.inertias[k] for k in range(1, model.njoints)]
    return Inertias(np.array([b.mass for b in bodies], dtype=np.float64),
                    np.ascontiguousarray([b.lever for b in bodies], dtype=np.float64),
                    np.ascontiguousarray([b.inertia for b in bodies], dtype=np.float64))


@njit(cache=True)
def _cross(u, v, out):  # pragma: no cover - numba
    out[0] = u[1] * v[2] - u[2] * v[1]
    out[1] = u[2] * v[0] - u[0] * v[2]
    out[2] = u[0] * v[1] - u[1] * v[0]


@njit(cache=True)
def _rnea(rot, org, zw, mass, com, inertia, v, acc, gravity, tau, w):  # pragma: no cover
    """τ (n,) of one configuration (frames rot, org, zw), rates v and accelerations acc."""
    om, al, ao, f, nn, t1, t2, t3, r, big_f, big_n, d = w
    n = tau.shape[0]
    for a in range(3):
        om[0, a], al[0, a], ao[0, a] = 0.0, 0.0, -gravity[a]
    for k in range(1, n + 1):
        for a in range(3):
            d[a] = org[k, a] - org[k - 1, a]
        _cross(al[k - 1], d, t1)
        _cross(om[k - 1], d, t2)
        _cross(om[k - 1], t2, t3)
        _cross(om[k - 1], zw[k], t2)
        for a in range(3):
            ao[k, a] = ao[k - 1, a] + t1[a] + t3[a]
            al[k, a] = al[k - 1, a] + t2[a] * v[k - 1] + zw[k, a] * acc[k - 1]
            om[k, a] = om[k - 1, a] + zw[k, a] * v[k - 1]
        for a in range(3):  # centre of mass from the origin, world axes
            r[a] = rot[k, a, 0] * com[k - 1, 0] + rot[k, a, 1] * com[k - 1, 1] \
                + rot[k, a, 2] * com[k - 1, 2]
        _cross(al[k], r, t1)
        _cross(om[k], r, t2)
        _cross(om[k], t2, t3)
        for a in range(3):
            f[k, a] = mass[k - 1] * (ao[k, a] + t1[a] + t3[a])
        _inertia_times(rot[k], inertia[k - 1], al[k], t1)
        _inertia_times(rot[k], inertia[k - 1], om[k], t2)
        _cross(om[k], t2, t3)
        _cross(r, f[k], t2)
        for a in range(3):
            nn[k, a] = t1[a] + t3[a] + t2[a]
    for a in range(3):
        big_f[a], big_n[a] = 0.0, 0.0
    for k in range(n, 0, -1):
        if k < n:
            for a in range(3):
                d[a] = org[k + 1, a] - org[k, a]
            _cross(d, big_f, t1)
        else:
            t1[:] = 0.0
        s = 0.0
        for a in range(3):
            big_n[a] = nn[k, a] + big_n[a] + t1[a]
            big_f[a] = f[k, a] + big_f[a]
            s += zw[k, a] * big_n[a]
        tau[k - 1] = s


@njit(cache=True)
def _inertia_times(rot, inertia, x, out):  # pragma: no cover - numba
    """out = R I Rᵀ x: a body-frame inertia applied to a world vector."""
    y0 = rot[0, 0] * x[0] + rot[1, 0] * x[1] + rot[2, 0] * x[2]
    y1 = rot[0, 1] * x[0] + rot[1, 1] * x[1] + rot[2, 1] * x[2]
    y2 = rot[0, 2] * x[0] + rot[1, 2] * x[1] + rot[2, 2] * x[2]
    z0 = inertia[0, 0] * y0 + inertia[0, 1] * y1 + inertia[0, 2] * y2
    z1 = inertia[1, 0] * y0 + inertia[1, 1] * y1 + inertia[1, 2] * y2
    z2 = inertia[2, 0] * y0 + inertia[2, 1] * y1 + inertia[2, 2] * y2
    for a in range(3):
        out[a] = rot[a, 0] * z0 + rot[a, 1] * z1 + rot[a, 2] * z2


@njit(cache=True)
def _work(n):  # pragma: no cover - numba
    return (np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty((n + 1, 3)),
            np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty(3), np.empty(3), np.empty(3),
            np.empty(3), np.empty(3), np.empty(3), np.empty(3))


@njit(cache=True)
def rnea_kernel(rot, org, zw, mass, com, inertia, v, acc, gravity, tau):  # pragma: no cover
    """τ (N, n) at N configurations' frames, rates and accelerations (N, n)."""
    w = _work(tau.shape[1])
    for i in range(tau.shape[0]):
        _rnea(rot[i], org[i], zw[i], mass, com, inertia, v[i], acc[i], gravity, tau[i], w)


@njit(cache=True)
def coefficients_kernel(rot, org, zw, mass, com, inertia, d1, d2, gravity,
                        a, b, c):  # pragma: no cover - numba
    """a = RNEA(q, 0, q′) and b = RNEA(q, q′, q″) without gravity, c = RNEA(q, 0, 0)."""
    n = a.shape[1]
    w = _work(n)
    zero, none = np.zeros(n), np.zeros(3)
    for i in range(a.shape[0]):
        _rnea(rot[i], org[i], zw[i], mass, com, inertia, zero, d1[i], none, a[i], w)
        _rnea(rot[i], org[i], zw[i], mass, com, inertia, d1[i], d2[i], none, b[i], w)
        _rnea(rot[i], org[i], zw[i], mass, com, inertia, zero, zero, gravity, c[i], w)


def _frames(chain: Chain, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    count, n = q.shape
    rot, org, zw = (np.empty((count, n + 1, 3, 3)), np.empty((count, n + 1, 3)),
                    np.empty((count, n + 1, 3)))
    _k.frames_kernel(q, *chain, rot, org, zw)
    return rot, org, zw


def _c(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def inverse_dynamics(chain: Chain, inertias: Inertias, gravity: np.ndarray, q: np.ndarray,
                     dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
    """Joint torques M q̈ + C q̇ + g (no friction) [N m], (N, n).

    Args:
        chain: The chain (world frame).
        inertias: Its bodies' inertias.
        gravity: The gravity vector in the world [m/s²], (3,).
        q: Joint angles [rad], (N, n).
        dq: Joint velocities [rad/s], (N, n).
        ddq: Joint accelerations [rad/s²], (N, n).
    """
    q = _c(q)
    tau = np.empty_like(q)
    rnea_kernel(*_frames(chain, q), *inertias, _c(dq), _c(ddq), _c(gravity), tau)
    return tau


def coefficients(chain: Chain, inertias: Inertias, gravity: np.ndarray, q: np.ndarray,
                 d1: np.ndarray, d2: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The path torque coefficients a = M q′, b = M q″ + C(q, q′) q′, c = g(q) [N m], (N, n).

    Args:
        chain: The chain (world frame).
        inertias: Its bodies' inertias.
        gravity: The gravity vector in the world [m/s²], (3,).
        q: Joint angles [rad], (N, n).
        d1: q′, (N, n).
        d2: q″, (N, n).
    """
    q = _c(q)
    a, b, c = np.empty_like(q), np.empty_like(q), np.empty_like(q)
    coefficients_kernel(*_frames(chain, q), *inertias, _c(d1), _c(d2), _c(gravity), a, b, c)
    return a, b, c
