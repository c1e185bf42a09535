r"""Compiled recursive Newton–Euler for the path torques a, b, c of a serial revolute chain.

Along a path q(s) the joint torques are :math:`\tau = a\,\ddot s + b\,\dot s^2 + c` (without
friction), with, in pinocchio's terms (``model0`` the model without gravity):

.. math::

    a = \mathrm{RNEA}_0(q, 0, q'), \qquad b = \mathrm{RNEA}_0(q, q', q''), \qquad
    c = \mathrm{RNEA}(q, 0, 0) = g(q).

:func:`path_coefficients` evaluates the three for all N points in one numba kernel. Per point
one forward pass computes each joint's placement once and carries three motion channels
through it (A: acceleration q' at rest; B: velocity q' and acceleration q''; C: the base
accelerating at −g, everything at rest); one backward pass carries the three link forces back.
The chain's constant data is read from the pinocchio model once (:func:`chain_arrays`).

The algorithm is pinocchio's RNEA in joint frames (the tests check it against pinocchio to
1e-10 relative). Joint k (k = 1..n) sits at the fixed placement (P_k, t_k) in the frame of
joint k − 1 (fixed joints already folded in by pinocchio) and turns by q_k about its unit
axis s_k (in its own frame): R_k = P_k Rot(s_k, q_k). A motion (ω, v) of joint k − 1's frame
reads in joint k's frame as (R_kᵀ ω, R_kᵀ (v + ω × t_k)), a force (n, f) of joint k's frame in
joint k − 1's as (R_k n + t_k × R_k f, R_k f). With S_k = (s_k, 0):

.. math::

    v_k = X_k v_{k-1} + S_k \dot q_k, \quad
    a_k = X_k a_{k-1} + S_k \ddot q_k + v_k \times S_k \dot q_k, \quad
    f_k = I_k a_k + v_k \times^* I_k v_k, \quad
    \tau_k = S_k^\top f_k + \text{armature}_k\,\ddot q_k, \quad f_{k-1} \mathrel{+}= X_k^* f_k,

a_0 = (0, −g) for c (g in the base frame, pinocchio's ``model.gravity``), 0 for a and b. The
link inertia I_k (mass m, centre of mass c, rotational inertia I_c at the centre of mass) acts
as h = m (v + ω × c), I_k (ω, v) = (I_c ω + c × h, h).

The kernel is self-contained in this module (numba's ``cache=True`` follows this file only).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit

from coordspace.exceptions import ModelError
from coordspace.robots.urdf_kinematics import chain_from_model

__all__ = ["RneaChain", "chain_arrays", "path_coefficients"]

_REVOLUTE = ("JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned")


class RneaChain(NamedTuple):
    """A serial chain of revolute joints with its link inertias, in the base frame.

    Attributes:
        rotations: Joint placements' rotations P_k in the previous joint's frame, (n, 3, 3).
        translations: Joint placements' translations t_k [m], (n, 3).
        axes: Unit joint axes s_k in their own frames, (n, 3).
        masses: Link masses [kg] (the bodies moved by joint k, fixed children folded in), (n,).
        coms: Centres of mass in joint k's frame [m], (n, 3).
        inertias: Rotational inertias at the centres of mass, in joint k's axes [kg m²],
            (n, 3, 3).
        armature: Rotor inertias added to the diagonal of M [kg m²], (n,).
        gravity: Gravity acceleration in the base frame [m/s²], (3,).
    """

    rotations: np.ndarray
    translations: np.ndarray
    axes: np.ndarray
    masses: np.ndarray
    coms: np.ndarray
    inertias: np.ndarray
    armature: np.ndarray
    gravity: np.ndarray


def _c(a: object) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def chain_arrays(model: pin.Model) -> RneaChain:
    """The :class:`RneaChain` of a pinocchio model of one serial chain of revolute joints.

    Each joint's axis is the angular part of its motion subspace (pinocchio's joint Jacobian
    in its own frame), so aligned (RX, RY, RZ) and unaligned revolute joints read alike.
    Gravity is the linear part of ``model.gravity`` (set it before calling, as
    :class:`~coordspace.robots.urdf.UrdfArm` does).

    Args:
        model: The pinocchio model.

    Returns:
        The chain's constant arrays.

    Raises:
        ModelError: A joint that is not a one-angle revolute joint, or joints that do not form
            one serial chain.
    """
    n = model.njoints - 1
    names = list(model.names[1:])
    for k in range(1, n + 1):
        kind = model.joints[k].shortname()
        if kind not in _REVOLUTE:
            raise ModelError(f"joints[{k - 1}]", f"{names[k - 1]} ({kind})",
                             f"must be a one-angle revolute joint, one of {list(_REVOLUTE)}")
        if model.parents[k] != k - 1:
            raise ModelError(f"joints[{k - 1}]", names[k - 1],
                             f"must continue one serial chain; it hangs off "
                             f"{model.names[model.parents[k]]!r}")
    chain = chain_from_model(model, np.eye(4))  # placements and axes: one reading of them
    ks = range(1, n + 1)
    return RneaChain(
        rotations=chain.rotations,
        translations=chain.translations,
        axes=chain.axes,
        masses=_c([model.inertias[k].mass for k in ks]),
        coms=_c(np.array([model.inertias[k].lever for k in ks]).reshape(n, 3)),
        inertias=_c(np.array([model.inertias[k].inertia for k in ks]).reshape(n, 3, 3)),
        armature=_c(np.asarray(model.armature, dtype=float).reshape(n)),
        gravity=_c(np.asarray(model.gravity.linear, dtype=float).reshape(3)),
    )


# ---------------------------------------------------------------------------- kernel
@njit(cache=True, nogil=True)
def _abc_kernel(q, d1, d2, rots, trans, axes, mass, com, inert, armature, grav,
                out_a, out_b, out_c):  # pragma: no cover - numba
    """a, b, c (N, n) of the chain at N points; see the module docstring."""
    n_pts, n = q.shape
    rk = np.empty((n, 3, 3))  # R_k = P_k Rot(s_k, q_k) of the current point
    fa = np.empty((n, 6))  # link forces (n; f) of the three channels
    fb = np.empty((n, 6))
    fc = np.empty((n, 6))
    for i in range(n_pts):
        # channel states in the parent's frame: A (acceleration), B (velocity, acceleration),
        # C (linear acceleration only: its angular parts stay zero)
        aw0 = aw1 = aw2 = al0 = al1 = al2 = 0.0
        vw0 = vw1 = vw2 = vl0 = vl1 = vl2 = 0.0
        bw0 = bw1 = bw2 = bl0 = bl1 = bl2 = 0.0
        cl0, cl1, cl2 = -grav[0], -grav[1], -grav[2]
        for k in range(n):
            x, y, z = axes[k, 0], axes[k, 1], axes[k, 2]
            co, si = np.cos(q[i, k]), np.sin(q[i, k])
            v = 1.0 - co
            r00, r01, r02 = co + x * x * v, x * y * v - z * si, x * z * v + y * si
            r10, r11, r12 = x * y * v + z * si, co + y * y * v, y * z * v - x * si
            r20, r21, r22 = x * z * v - y * si, y * z * v + x * si, co + z * z * v
            p = rots[k]
            m00 = p[0, 0] * r00 + p[0, 1] * r10 + p[0, 2] * r20
            m01 = p[0, 0] * r01 + p[0, 1] * r11 + p[0, 2] * r21
            m02 = p[0, 0] * r02 + p[0, 1] * r12 + p[0, 2] * r22
            m10 = p[1, 0] * r00 + p[1, 1] * r10 + p[1, 2] * r20
            m11 = p[1, 0] * r01 + p[1, 1] * r11 + p[1, 2] * r21
            m12 = p[1, 0] * r02 + p[1, 1] * r12 + p[1, 2] * r22
            m20 = p[2, 0] * r00 + p[2, 1] * r10 + p[2, 2] * r20
            m21 = p[2, 0] * r01 + p[2, 1] * r11 + p[2, 2] * r21
            m22 = p[2, 0] * r02 + p[2, 1] * r12 + p[2, 2] * r22
            rk[k, 0, 0], rk[k, 0, 1], rk[k, 0, 2] = m00, m01, m02
            rk[k, 1, 0], rk[k, 1, 1], rk[k, 1, 2] = m10, m11, m12
            rk[k, 2, 0], rk[k, 2, 1], rk[k, 2, 2] = m20, m21, m22
            t0, t1, t2 = trans[k, 0], trans[k, 1], trans[k, 2]
            qd, qdd = d1[i, k], d2[i, k]
            # --- A: acceleration X a + s q' (velocity zero)
            u0 = al0 + aw1 * t2 - aw2 * t1
            u1 = al1 + aw2 * t0 - aw0 * t2
            u2 = al2 + aw0 * t1 - aw1 * t0
            w0 = m00 * aw0 + m10 * aw1 + m20 * aw2 + x * qd
            w1 = m01 * aw0 + m11 * aw1 + m21 * aw2 + y * qd
            w2 = m02 * aw0 + m12 * aw1 + m22 * aw2 + z * qd
            al0 = m00 * u0 + m10 * u1 + m20 * u2
            al1 = m01 * u0 + m11 * u1 + m21 * u2
            al2 = m02 * u0 + m12 * u1 + m22 * u2
            aw0, aw1, aw2 = w0, w1, w2
            # --- B: velocity X v + s q'
            u0 = vl0 + vw1 * t2 - vw2 * t1
            u1 = vl1 + vw2 * t0 - vw0 * t2
            u2 = vl2 + vw0 * t1 - vw1 * t0
            w0 = m00 * vw0 + m10 * vw1 + m20 * vw2 + x * qd
            w1 = m01 * vw0 + m11 * vw1 + m21 * vw2 + y * qd
            w2 = m02 * vw0 + m12 * vw1 + m22 * vw2 + z * qd
            vl0 = m00 * u0 + m10 * u1 + m20 * u2
            vl1 = m01 * u0 + m11 * u1 + m21 * u2
            vl2 = m02 * u0 + m12 * u1 + m22 * u2
            vw0, vw1, vw2 = w0, w1, w2
            # acceleration X a + s q'' + v × s q'
            u0 = bl0 + bw1 * t2 - bw2 * t1
            u1 = bl1 + bw2 * t0 - bw0 * t2
            u2 = bl2 + bw0 * t1 - bw1 * t0
            w0 = m00 * bw0 + m10 * bw1 + m20 * bw2 + x * qdd + (vw1 * z - vw2 * y) * qd
            w1 = m01 * bw0 + m11 * bw1 + m21 * bw2 + y * qdd + (vw2 * x - vw0 * z) * qd
            w2 = m02 * bw0 + m12 * bw1 + m22 * bw2 + z * qdd + (vw0 * y - vw1 * x) * qd
            bl0 = m00 * u0 + m10 * u1 + m20 * u2 + (vl1 * z - vl2 * y) * qd
            bl1 = m01 * u0 + m11 * u1 + m21 * u2 + (vl2 * x - vl0 * z) * qd
            bl2 = m02 * u0 + m12 * u1 + m22 * u2 + (vl0 * y - vl1 * x) * qd
            bw0, bw1, bw2 = w0, w1, w2
            # --- C: the gravity acceleration rotated (no angular part)
            u0 = m00 * cl0 + m10 * cl1 + m20 * cl2
            u1 = m01 * cl0 + m11 * cl1 + m21 * cl2
            u2 = m02 * cl0 + m12 * cl1 + m22 * cl2
            cl0, cl1, cl2 = u0, u1, u2
            # --- link forces: h = m (l + w × c), n = I_c w + c × h
            ms = mass[k]
            c0, c1, c2 = com[k, 0], com[k, 1], com[k, 2]
            j = inert[k]
            # A
            h0 = ms * (al0 + aw1 * c2 - aw2 * c1)
            h1 = ms * (al1 + aw2 * c0 - aw0 * c2)
            h2 = ms * (al2 + aw0 * c1 - aw1 * c0)
            fa[k, 0] = j[0, 0] * aw0 + j[0, 1] * aw1 + j[0, 2] * aw2 + c1 * h2 - c2 * h1
            fa[k, 1] = j[1, 0] * aw0 + j[1, 1] * aw1 + j[1, 2] * aw2 + c2 * h0 - c0 * h2
            fa[k, 2] = j[2, 0] * aw0 + j[2, 1] * aw1 + j[2, 2] * aw2 + c0 * h1 - c1 * h0
            fa[k, 3], fa[k, 4], fa[k, 5] = h0, h1, h2
            # B: I a + v ×* (I v); I v = (nv, hv), v ×* (nv, hv) = (w × nv + l × hv, w × hv)
            h0 = ms * (vl0 + vw1 * c2 - vw2 * c1)
            h1 = ms * (vl1 + vw2 * c0 - vw0 * c2)
            h2 = ms * (vl2 + vw0 * c1 - vw1 * c0)
            n0 = j[0, 0] * vw0 + j[0, 1] * vw1 + j[0, 2] * vw2 + c1 * h2 - c2 * h1
            n1 = j[1, 0] * vw0 + j[1, 1] * vw1 + j[1, 2] * vw2 + c2 * h0 - c0 * h2
            n2 = j[2, 0] * vw0 + j[2, 1] * vw1 + j[2, 2] * vw2 + c0 * h1 - c1 * h0
            e0 = vw1 * n2 - vw2 * n1 + vl1 * h2 - vl2 * h1
            e1 = vw2 * n0 - vw0 * n2 + vl2 * h0 - vl0 * h2
            e2 = vw0 * n1 - vw1 * n0 + vl0 * h1 - vl1 * h0
            g0 = vw1 * h2 - vw2 * h1
            g1 = vw2 * h0 - vw0 * h2
            g2 = vw0 * h1 - vw1 * h0
            h0 = ms * (bl0 + bw1 * c2 - bw2 * c1)
            h1 = ms * (bl1 + bw2 * c0 - bw0 * c2)
            h2 = ms * (bl2 + bw0 * c1 - bw1 * c0)
            fb[k, 0] = (j[0, 0] * bw0 + j[0, 1] * bw1 + j[0, 2] * bw2 + c1 * h2 - c2 * h1
                        + e0)
            fb[k, 1] = (j[1, 0] * bw0 + j[1, 1] * bw1 + j[1, 2] * bw2 + c2 * h0 - c0 * h2
                        + e1)
            fb[k, 2] = (j[2, 0] * bw0 + j[2, 1] * bw1 + j[2, 2] * bw2 + c0 * h1 - c1 * h0
                        + e2)
            fb[k, 3], fb[k, 4], fb[k, 5] = h0 + g0, h1 + g1, h2 + g2
            # C
            h0, h1, h2 = ms * cl0, ms * cl1, ms * cl2
            fc[k, 0] = c1 * h2 - c2 * h1
            fc[k, 1] = c2 * h0 - c0 * h2
            fc[k, 2] = c0 * h1 - c1 * h0
            fc[k, 3], fc[k, 4], fc[k, 5] = h0, h1, h2
        # backward pass: τ_k = s_k · n_k; the parent's force gains (R n + t × R f, R f),
        # carried down the chain in scalars (A: p, B: o, C: u)
        pa0 = pa1 = pa2 = pa3 = pa4 = pa5 = 0.0
        pb0 = pb1 = pb2 = pb3 = pb4 = pb5 = 0.0
        pc0 = pc1 = pc2 = pc3 = pc4 = pc5 = 0.0
        for k in range(n - 1, -1, -1):
            n0, n1, n2 = fa[k, 0] + pa0, fa[k, 1] + pa1, fa[k, 2] + pa2
            h0, h1, h2 = fa[k, 3] + pa3, fa[k, 4] + pa4, fa[k, 5] + pa5
            e0, e1, e2 = fb[k, 0] + pb0, fb[k, 1] + pb1, fb[k, 2] + pb2
            g0, g1, g2 = fb[k, 3] + pb3, fb[k, 4] + pb4, fb[k, 5] + pb5
            u0, u1, u2 = fc[k, 0] + pc0, fc[k, 1] + pc1, fc[k, 2] + pc2
            w0, w1, w2 = fc[k, 3] + pc3, fc[k, 4] + pc4, fc[k, 5] + pc5
            x, y, z = axes[k, 0], axes[k, 1], axes[k, 2]
            out_a[i, k] = x * n0 + y * n1 + z * n2 + armature[k] * d1[i, k]
            out_b[i, k] = x * e0 + y * e1 + z * e2 + armature[k] * d2[i, k]
            out_c[i, k] = x * u0 + y * u1 + z * u2
            if k == 0:
                break
            m = rk[k]
            m00, m01, m02 = m[0, 0], m[0, 1], m[0, 2]
            m10, m11, m12 = m[1, 0], m[1, 1], m[1, 2]
            m20, m21, m22 = m[2, 0], m[2, 1], m[2, 2]
            t0, t1, t2 = trans[k, 0], trans[k, 1], trans[k, 2]
            pa3 = m00 * h0 + m01 * h1 + m02 * h2
            pa4 = m10 * h0 + m11 * h1 + m12 * h2
            pa5 = m20 * h0 + m21 * h1 + m22 * h2
            pa0 = m00 * n0 + m01 * n1 + m02 * n2 + t1 * pa5 - t2 * pa4
            pa1 = m10 * n0 + m11 * n1 + m12 * n2 + t2 * pa3 - t0 * pa5
            pa2 = m20 * n0 + m21 * n1 + m22 * n2 + t0 * pa4 - t1 * pa3
            pb3 = m00 * g0 + m01 * g1 + m02 * g2
            pb4 = m10 * g0 + m11 * g1 + m12 * g2
            pb5 = m20 * g0 + m21 * g1 + m22 * g2
            pb0 = m00 * e0 + m01 * e1 + m02 * e2 + t1 * pb5 - t2 * pb4
            pb1 = m10 * e0 + m11 * e1 + m12 * e2 + t2 * pb3 - t0 * pb5
            pb2 = m20 * e0 + m21 * e1 + m22 * e2 + t0 * pb4 - t1 * pb3
            pc3 = m00 * w0 + m01 * w1 + m02 * w2
            pc4 = m10 * w0 + m11 * w1 + m12 * w2
            pc5 = m20 * w0 + m21 * w1 + m22 * w2
            pc0 = m00 * u0 + m01 * u1 + m02 * u2 + t1 * pc5 - t2 * pc4
            pc1 = m10 * u0 + m11 * u1 + m12 * u2 + t2 * pc3 - t0 * pc5
            pc2 = m20 * u0 + m21 * u1 + m22 * u2 + t0 * pc4 - t1 * pc3


# ---------------------------------------------------------------------------- wrapper
def path_coefficients(chain: RneaChain, q: np.ndarray, dq_ds: np.ndarray, ddq_ds: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""The path torques a, b, c (τ = a s̈ + b ṡ² + c, without friction) at N points.

    a = M(q) q' (+ armature q'), b = M(q) q'' + C(q, q') q' (+ armature q''), c = g(q):
    pinocchio's ``rnea(model0, q, 0, q')``, ``rnea(model0, q, q', q'')`` and
    ``computeGeneralizedGravity(model, q)``, all three from one compiled pass per point.

    Args:
        chain: The chain (:func:`chain_arrays`).
        q: Joint angles [rad], shape (N, n).
        dq_ds: q' [rad], shape (N, n).
        ddq_ds: q'' [rad], shape (N, n).

    Returns:
        a, b, c [N m s², N m s², N m], each (N, n).

    Raises:
        ModelError: An input whose shape is not (N, n), or shapes that differ.
    """
    n = chain.axes.shape[0]
    arrays = []
    for x, field in ((q, "q"), (dq_ds, "dq_ds"), (ddq_ds, "ddq_ds")):
        x = _c(x)
        if x.ndim != 2 or x.shape[1] != n or (arrays and x.shape != arrays[0].shape):
            raise ModelError(field, np.shape(x), f"must have shape (N, {n}), the same for q, "
                             "dq_ds and ddq_ds")
        arrays.append(x)
    shape = arrays[0].shape
    a, b, c = np.empty(shape), np.empty(shape), np.empty(shape)
    _abc_kernel(*arrays, *chain, a, b, c)
    return a, b, c
