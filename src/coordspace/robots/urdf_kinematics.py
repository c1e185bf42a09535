r"""Compiled forward kinematics of serial revolute chains over many configurations at once.

:class:`~coordspace.robots.urdf.UrdfArm` reads its chain from the pinocchio model once
(:func:`chain_from_model`) and evaluates it here, N configurations per call, in numba kernels:
no Python loop per configuration. The results are pinocchio's (the tests check them against
pinocchio to 1e-12); only the order of the floating-point operations differs.

The chain. Joint k (k = 1..n) sits at the fixed placement (P_k, t_k) in the frame of joint
k − 1 (frame 0: the base, whose world pose (R_0, o_0) is the arm's ``base``; fixed joints are
already folded into the placements by pinocchio) and turns by q_k about its unit axis a_k
(in its own frame):

.. math::

    R_k = R_{k-1} P_k \operatorname{Rot}(a_k, q_k), \qquad o_k = o_{k-1} + R_{k-1} t_k,
    \qquad z_k = R_{k-1} P_k a_k,

z_k the world axis of joint k. A point x fixed to joint J's frame moves at
:math:`\dot x = \sum_{k \le J} \dot q_k\, z_k \times (x - o_k)`, which gives the world-aligned
Jacobian [z_k × (x − o_k); z_k] and, with q̈ = 0, the acceleration bias J̇q̇ by the recursion

.. math::

    \omega_k = \omega_{k-1} + z_k \dot q_k, \quad
    \alpha_k = \alpha_{k-1} + (\omega_{k-1} \times z_k)\,\dot q_k, \quad
    a_k = a_{k-1} + \alpha_{k-1} \times d_k + \omega_{k-1} \times (\omega_{k-1} \times d_k),

d_k = o_k − o_{k−1}, and at the point: p̈ = a_J + α_J × r + ω_J × (ω_J × r), r = x − o_J;
ω̇ = α_J (pinocchio's classical acceleration, ``LOCAL_WORLD_ALIGNED``).

Every kernel is self-contained in this module (numba's ``cache=True`` follows this file only).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin
from numba import njit

__all__ = [
    "Chain",
    "FramePoint",
    "capsule_points",
    "chain_from_model",
    "frame_jacobian",
    "frame_jdot_qdot",
    "frame_point",
    "frame_pose",
    "frame_pose_jacobian",
]


class Chain(NamedTuple):
    """A serial chain of revolute joints in the world frame.

    Attributes:
        rotations: Joint placements' rotations P_k in the previous joint's frame, (n, 3, 3).
        translations: Joint placements' translations t_k [m], (n, 3).
        axes: Unit joint axes a_k in their own frames, (n, 3).
        base_rotation: World rotation R_0 of the base frame, (3, 3).
        base_translation: World position o_0 of the base frame [m], (3,).
    """

    rotations: np.ndarray
    translations: np.ndarray
    axes: np.ndarray
    base_rotation: np.ndarray
    base_translation: np.ndarray


class FramePoint(NamedTuple):
    """A frame fixed to one joint's frame of a chain.

    Attributes:
        joint: The joint k that carries it (0: the base), an int.
        rotation: Its rotation in joint k's frame, (3, 3).
        translation: Its origin in joint k's frame [m], (3,).
    """

    joint: int
    rotation: np.ndarray
    translation: np.ndarray


def _c(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def chain_from_model(model: pin.Model, base: np.ndarray) -> Chain:
    """The chain of a pinocchio model of one-angle revolute joints, placed at ``base`` (4×4).

    Each joint's axis is the angular part of its motion subspace (pinocchio's joint Jacobian
    in its own frame), so aligned (RX, RY, RZ) and unaligned revolute joints read alike.
    """
    n = model.njoints - 1
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    axes = np.empty((n, 3))
    for k in range(1, n + 1):
        col = pin.getJointJacobian(model, data, k, pin.LOCAL)[:, model.idx_vs[k]]
        axes[k - 1] = col[3:] / np.linalg.norm(col[3:])
    rotations = np.array([model.jointPlacements[k].rotation for k in range(1, n + 1)])
    translations = np.array([model.jointPlacements[k].translation for k in range(1, n + 1)])
    base = np.asarray(base, dtype=float)
    return Chain(_c(rotations.reshape(n, 3, 3)), _c(translations.reshape(n, 3)), _c(axes),
                 _c(base[:3, :3]), _c(base[:3, 3]))


def frame_point(model: pin.Model, frame_id: int) -> FramePoint:
    """The :class:`FramePoint` of a pinocchio frame (its parent joint and placement)."""
    frame = model.frames[frame_id]
    return FramePoint(int(frame.parentJoint), _c(frame.placement.rotation),
                      _c(frame.placement.translation))


# ---------------------------------------------------------------------------- kernels
@njit(cache=True)
def _frames(q, rots, trans, axes, base_r, base_p, rot, org, zw):  # pragma: no cover - numba
    """World frames (rot, org) of the base (index 0) and joints 1..n, and world axes zw."""
    n = q.shape[0]
    for a in range(3):
        org[0, a] = base_p[a]
        zw[0, a] = 0.0
        for b in range(3):
            rot[0, a, b] = base_r[a, b]
    m = np.empty((3, 3))
    r = np.empty((3, 3))
    for k in range(n):
        x, y, z = axes[k, 0], axes[k, 1], axes[k, 2]
        c, s = np.cos(q[k]), np.sin(q[k])
        v = 1.0 - c
        r[0, 0], r[0, 1], r[0, 2] = c + x * x * v, x * y * v - z * s, x * z * v + y * s
        r[1, 0], r[1, 1], r[1, 2] = x * y * v + z * s, c + y * y * v, y * z * v - x * s
        r[2, 0], r[2, 1], r[2, 2] = x * z * v - y * s, y * z * v + x * s, c + z * z * v
        for a in range(3):
            acc = org[k, a]
            for b in range(3):
                acc += rot[k, a, b] * trans[k, b]
                m[a, b] = (rot[k, a, 0] * rots[k, 0, b] + rot[k, a, 1] * rots[k, 1, b]
                           + rot[k, a, 2] * rots[k, 2, b])
            org[k + 1, a] = acc
        for a in range(3):
            zw[k + 1, a] = m[a, 0] * x + m[a, 1] * y + m[a, 2] * z
            for b in range(3):
                rot[k + 1, a, b] = m[a, 0] * r[0, b] + m[a, 1] * r[1, b] + m[a, 2] * r[2, b]


@njit(cache=True)
def _point(rot, org, joint, fr, fp, pos, out_rot):  # pragma: no cover - numba
    """World pose (pos, out_rot) of a frame (fr, fp) fixed to joint ``joint``'s frame."""
    for a in range(3):
        acc = org[joint, a]
        for b in range(3):
            acc += rot[joint, a, b] * fp[b]
            out_rot[a, b] = (rot[joint, a, 0] * fr[0, b] + rot[joint, a, 1] * fr[1, b]
                             + rot[joint, a, 2] * fr[2, b])
        pos[a] = acc


@njit(cache=True)
def _jacobian(org, zw, joint, pos, jac):  # pragma: no cover - numba
    """World-aligned Jacobian (6, n) of the point ``pos`` fixed to joint ``joint``'s frame."""
    n = jac.shape[1]
    for k in range(n):
        if k + 1 > joint:
            for a in range(6):
                jac[a, k] = 0.0
            continue
        z = zw[k + 1]
        dx = pos[0] - org[k + 1, 0]
        dy = pos[1] - org[k + 1, 1]
        dz = pos[2] - org[k + 1, 2]
        jac[0, k] = z[1] * dz - z[2] * dy
        jac[1, k] = z[2] * dx - z[0] * dz
        jac[2, k] = z[0] * dy - z[1] * dx
        jac[3, k], jac[4, k], jac[5, k] = z[0], z[1], z[2]


@njit(cache=True)
def _cross(u0, u1, u2, v0, v1, v2):  # pragma: no cover - numba
    return u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0


@njit(cache=True)
def _pose_kernel(q, rots, trans, axes, base_r, base_p, joint, fr, fp,
                 pos, out_rot):  # pragma: no cover - numba
    n = q.shape[1]
    rot = np.empty((n + 1, 3, 3))
    org = np.empty((n + 1, 3))
    zw = np.empty((n + 1, 3))
    for i in range(q.shape[0]):
        _frames(q[i], rots, trans, axes, base_r, base_p, rot, org, zw)
        _point(rot, org, joint, fr, fp, pos[i], out_rot[i])


@njit(cache=True)
def _pose_jacobian_kernel(q, rots, trans, axes, base_r, base_p, joint, fr, fp,
                          pos, out_rot, jac):  # pragma: no cover - numba
    n = q.shape[1]
    rot = np.empty((n + 1, 3, 3))
    org = np.empty((n + 1, 3))
    zw = np.empty((n + 1, 3))
    for i in range(q.shape[0]):
        _frames(q[i], rots, trans, axes, base_r, base_p, rot, org, zw)
        _point(rot, org, joint, fr, fp, pos[i], out_rot[i])
        _jacobian(org, zw, joint, pos[i], jac[i])


@njit(cache=True)
def _jdot_kernel(q, dq, rots, trans, axes, base_r, base_p, joint, fr, fp,
                 out):  # pragma: no cover - numba
    n = q.shape[1]
    rot = np.empty((n + 1, 3, 3))
    org = np.empty((n + 1, 3))
    zw = np.empty((n + 1, 3))
    pos = np.empty(3)
    prot = np.empty((3, 3))
    for i in range(q.shape[0]):
        _frames(q[i], rots, trans, axes, base_r, base_p, rot, org, zw)
        _point(rot, org, joint, fr, fp, pos, prot)
        w0 = w1 = w2 = 0.0  # ω, α, a of the current frame's origin
        al0 = al1 = al2 = 0.0
        a0 = a1 = a2 = 0.0
        for k in range(1, joint + 1):
            d0 = org[k, 0] - org[k - 1, 0]
            d1 = org[k, 1] - org[k - 1, 1]
            d2 = org[k, 2] - org[k - 1, 2]
            c0, c1, c2 = _cross(al0, al1, al2, d0, d1, d2)
            e0, e1, e2 = _cross(w0, w1, w2, d0, d1, d2)
            f0, f1, f2 = _cross(w0, w1, w2, e0, e1, e2)
            a0, a1, a2 = a0 + c0 + f0, a1 + c1 + f1, a2 + c2 + f2
            qd = dq[i, k - 1]
            z0, z1, z2 = zw[k, 0], zw[k, 1], zw[k, 2]
            g0, g1, g2 = _cross(w0, w1, w2, z0, z1, z2)
            al0, al1, al2 = al0 + g0 * qd, al1 + g1 * qd, al2 + g2 * qd
            w0, w1, w2 = w0 + z0 * qd, w1 + z1 * qd, w2 + z2 * qd
        r0 = pos[0] - org[joint, 0]
        r1 = pos[1] - org[joint, 1]
        r2 = pos[2] - org[joint, 2]
        c0, c1, c2 = _cross(al0, al1, al2, r0, r1, r2)
        e0, e1, e2 = _cross(w0, w1, w2, r0, r1, r2)
        f0, f1, f2 = _cross(w0, w1, w2, e0, e1, e2)
        out[i, 0], out[i, 1], out[i, 2] = a0 + c0 + f0, a1 + c1 + f1, a2 + c2 + f2
        out[i, 3], out[i, 4], out[i, 5] = al0, al1, al2


@njit(cache=True)
def _capsule_kernel(q, rots, trans, axes, base_r, base_p, cap_joint, cap_ends,
                    out):  # pragma: no cover - numba
    n = q.shape[1]
    rot = np.empty((n + 1, 3, 3))
    org = np.empty((n + 1, 3))
    zw = np.empty((n + 1, 3))
    for i in range(q.shape[0]):
        _frames(q[i], rots, trans, axes, base_r, base_p, rot, org, zw)
        for c in range(cap_joint.shape[0]):
            j = cap_joint[c]
            for e in range(2):
                for a in range(3):
                    out[i, c, e, a] = (org[j, a] + rot[j, a, 0] * cap_ends[c, e, 0]
                                       + rot[j, a, 1] * cap_ends[c, e, 1]
                                       + rot[j, a, 2] * cap_ends[c, e, 2])


# ---------------------------------------------------------------------------- wrappers
def frame_pose(chain: Chain, frame: FramePoint, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions [m] (N, 3) and rotations (N, 3, 3) of a frame at configurations (N, n)."""
    q = _c(q)
    pos, rot = np.empty((len(q), 3)), np.empty((len(q), 3, 3))
    _pose_kernel(q, *chain, frame.joint, frame.rotation, frame.translation, pos, rot)
    return pos, rot


def frame_pose_jacobian(chain: Chain, frame: FramePoint, q: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`frame_pose` and :func:`frame_jacobian` from one pass over the chain."""
    q = _c(q)
    pos, rot = np.empty((len(q), 3)), np.empty((len(q), 3, 3))
    jac = np.empty((len(q), 6, q.shape[1]))
    _pose_jacobian_kernel(q, *chain, frame.joint, frame.rotation, frame.translation,
                          pos, rot, jac)
    return pos, rot, jac


def frame_jacobian(chain: Chain, frame: FramePoint, q: np.ndarray) -> np.ndarray:
    """World-aligned Jacobian [linear (m/rad); angular] of a frame's origin, (N, 6, n)."""
    return frame_pose_jacobian(chain, frame, q)[2]


def frame_jdot_qdot(chain: Chain, frame: FramePoint, q: np.ndarray, dq: np.ndarray
                    ) -> np.ndarray:
    """J̇q̇ of a frame's origin (classical acceleration at q̈ = 0), world-aligned, (N, 6)."""
    q, dq = _c(q), _c(dq)
    out = np.empty((len(q), 6))
    _jdot_kernel(q, dq, *chain, frame.joint, frame.rotation, frame.translation, out)
    return out


def capsule_points(chain: Chain, joints: np.ndarray, ends: np.ndarray, q: np.ndarray
                   ) -> np.ndarray:
    """World end points [m] (N, C, 2, 3) of segments fixed to joints' frames.

    Args:
        chain: The chain.
        joints: The joint that carries each segment (0: the base), int (C,).
        ends: Each segment's two ends in its joint's frame [m], (C, 2, 3).
        q: Configurations [rad], (N, n).
    """
    q = _c(q)
    out = np.empty((len(q), len(joints), 2, 3))
    _capsule_kernel(q, *chain, np.ascontiguousarray(joints, dtype=np.int64), _c(ends), out)
    return out
