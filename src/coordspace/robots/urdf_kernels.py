r"""Numba kernels of serial revolute chains: forward kinematics, Newton's method on tool poses.

The Python side is :mod:`coordspace.robots.urdf_kinematics` (the chain's arrays, the
wrappers and their documentation). Every kernel loops over N configurations (or, for the
continuation, over the steps of a grid) in compiled code; all of them live in this one module
so that numba's ``cache=True`` (which follows the file that defines a kernel) never keeps a
kernel compiled against an older version of a helper.

Arguments shared by the kernels: the chain ``rots`` (n, 3, 3), ``trans`` (n, 3), ``axes``
(n, 3), ``base_r`` (3, 3), ``base_p`` (3,); a frame fixed to joint ``joint`` at ``(fr, fp)``;
``rows`` the task rows of the 6-D pose error (all six, or x, y (, z) for short arms).

The small helpers called once or more per configuration are inlined by numba
(``inline="always"``: no array reference counting per call); the larger ones are not, which
keeps the first compilation short.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# pragma: no cover - numba kernels are compiled; their results are tested through the wrappers


# ---------------------------------------------------------------------------- kinematics
@njit(cache=True)
def _frames(q, rots, trans, axes, base_r, base_p, rot, org, zw):  # pragma: no cover
    """World frames (rot, org) of the base (index 0) and joints 1..n, and world axes zw."""
    n = q.shape[0]
    for a in range(3):
        org[0, a] = base_p[a]
        zw[0, a] = 0.0
        for b in range(3):
            rot[0, a, b] = base_r[a, b]
    for k in range(n):
        x, y, z = axes[k, 0], axes[k, 1], axes[k, 2]
        c, s = np.cos(q[k]), np.sin(q[k])
        v = 1.0 - c
        # Rot(a_k, q_k), Rodrigues' formula
        r00, r01, r02 = c + x * x * v, x * y * v - z * s, x * z * v + y * s
        r10, r11, r12 = x * y * v + z * s, c + y * y * v, y * z * v - x * s
        r20, r21, r22 = x * z * v - y * s, y * z * v + x * s, c + z * z * v
        for a in range(3):
            p0, p1, p2 = rot[k, a, 0], rot[k, a, 1], rot[k, a, 2]
            org[k + 1, a] = org[k, a] + p0 * trans[k, 0] + p1 * trans[k, 1] + p2 * trans[k, 2]
            m0 = p0 * rots[k, 0, 0] + p1 * rots[k, 1, 0] + p2 * rots[k, 2, 0]  # row a of
            m1 = p0 * rots[k, 0, 1] + p1 * rots[k, 1, 1] + p2 * rots[k, 2, 1]  # R_{k-1} P_k
            m2 = p0 * rots[k, 0, 2] + p1 * rots[k, 1, 2] + p2 * rots[k, 2, 2]
            zw[k + 1, a] = m0 * x + m1 * y + m2 * z
            rot[k + 1, a, 0] = m0 * r00 + m1 * r10 + m2 * r20
            rot[k + 1, a, 1] = m0 * r01 + m1 * r11 + m2 * r21
            rot[k + 1, a, 2] = m0 * r02 + m1 * r12 + m2 * r22


@njit(cache=True, inline="always")
def _point(rot, org, joint, fr, fp, pos, out_rot):  # pragma: no cover
    """World pose (pos, out_rot) of a frame (fr, fp) fixed to joint ``joint``'s frame."""
    for a in range(3):
        acc = org[joint, a]
        for b in range(3):
            acc += rot[joint, a, b] * fp[b]
            out_rot[a, b] = (rot[joint, a, 0] * fr[0, b] + rot[joint, a, 1] * fr[1, b]
                             + rot[joint, a, 2] * fr[2, b])
        pos[a] = acc


@njit(cache=True, inline="always")
def _jacobian(org, zw, joint, pos, jac):  # pragma: no cover
    """World-aligned Jacobian (6, n) of the point ``pos`` fixed to joint ``joint``'s frame."""
    for k in range(jac.shape[1]):
        if k + 1 > joint:
            for a in range(6):
                jac[a, k] = 0.0
            continue
        dx = pos[0] - org[k + 1, 0]
        dy = pos[1] - org[k + 1, 1]
        dz = pos[2] - org[k + 1, 2]
        z0, z1, z2 = zw[k + 1, 0], zw[k + 1, 1], zw[k + 1, 2]
        jac[0, k] = z1 * dz - z2 * dy
        jac[1, k] = z2 * dx - z0 * dz
        jac[2, k] = z0 * dy - z1 * dx
        jac[3, k], jac[4, k], jac[5, k] = z0, z1, z2


@njit(cache=True, inline="always")
def _cross(u0, u1, u2, v0, v1, v2):  # pragma: no cover
    return u1 * v2 - u2 * v1, u2 * v0 - u0 * v2, u0 * v1 - u1 * v0


@njit(cache=True)
def _bias(org, zw, joint, pos, dq, out):  # pragma: no cover
    """J̇q̇ (6,) of the point ``pos`` fixed to joint ``joint``: its acceleration at q̈ = 0."""
    w0 = w1 = w2 = 0.0  # angular velocity, angular and linear acceleration of frame k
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
        qd = dq[k - 1]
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
    out[0], out[1], out[2] = a0 + c0 + f0, a1 + c1 + f1, a2 + c2 + f2
    out[3], out[4], out[5] = al0, al1, al2


@njit(cache=True)
def pose_kernel(q, rots, trans, axes, base_r, base_p, joint, fr, fp,
                pos, out_rot, jac, with_jacobian):  # pragma: no cover
    """Poses (N, 3), (N, 3, 3) of a frame and, if ``with_jacobian``, its Jacobians."""
    n = q.shape[1]
    rot, org, zw = np.empty((n + 1, 3, 3)), np.empty((n + 1, 3)), np.empty((n + 1, 3))
    for i in range(q.shape[0]):
        _frames(q[i], rots, trans, axes, base_r, base_p, rot, org, zw)
        _point(rot, org, joint, fr, fp, pos[i], out_rot[i])
        if with_jacobian:
            _jacobian(org, zw, joint, pos[i], jac[i])


@njit(cache=True)
def bias_kernel(q, dq, rots, trans, axes, base_r, base_p, joint, fr, fp, out):  # pragma: no cover
    """J̇q̇ (N, 6) of a frame at configurations q and rates dq (N, n)."""
    n = q.shape[1]
    rot, org, zw = np.empty((n + 1, 3, 3)), np.empty((n + 1, 3)), np.empty((n + 1, 3))
    pos, prot = np.empty(3), np.empty((3, 3))
    for i in range(q.shape[0]):
        _frames(q[i], rots, trans, axes, base_r, base_p, rot, org, zw)
        _point(rot, org, joint, fr, fp, pos, prot)
        _bias(org, zw, joint, pos, dq[i], out[i])


@njit(cache=True)
def capsule_kernel(q, rots, trans, axes, base_r, base_p, cap_joint, cap_ends,
                   out):  # pragma: no cover
    """World end points (N, C, 2, 3) of segments (C, 2, 3) fixed to joints ``cap_joint``."""
    n = q.shape[1]
    rot, org, zw = np.empty((n + 1, 3, 3)), np.empty((n + 1, 3)), np.empty((n + 1, 3))
    for i in range(q.shape[0]):
        _frames(q[i], rots, trans, axes, base_r, base_p, rot, org, zw)
        for c in range(cap_joint.shape[0]):
            j = cap_joint[c]
            for e in range(2):
                for a in range(3):
                    out[i, c, e, a] = (org[j, a] + rot[j, a, 0] * cap_ends[c, e, 0]
                                       + rot[j, a, 1] * cap_ends[c, e, 1]
                                       + rot[j, a, 2] * cap_ends[c, e, 2])


# ---------------------------------------------------------------------------- Newton on poses
@njit(cache=True, inline="always")
def _rotvec(m, out):  # pragma: no cover
    """Rotation vector (3,) of a rotation matrix m (3, 3), angle in [0, π]."""
    v0 = 0.5 * (m[2, 1] - m[1, 2])
    v1 = 0.5 * (m[0, 2] - m[2, 0])
    v2 = 0.5 * (m[1, 0] - m[0, 1])
    sin = np.sqrt(v0 * v0 + v1 * v1 + v2 * v2)
    cos = min(max(0.5 * (m[0, 0] + m[1, 1] + m[2, 2] - 1.0), -1.0), 1.0)
    angle = np.arctan2(sin, cos)
    scale = angle / sin if sin > 1e-300 else 1.0
    out[0], out[1], out[2] = v0 * scale, v1 * scale, v2 * scale
    if cos < -0.9 and sin < 1e-6:  # axis from the symmetric part, sign from v
        k = 0
        for j in range(1, 3):
            if m[j, j] > m[k, k]:
                k = j
        c0 = 0.5 * (m[0, k] + m[k, 0]) - (cos if k == 0 else 0.0)
        c1 = 0.5 * (m[1, k] + m[k, 1]) - (cos if k == 1 else 0.0)
        c2 = 0.5 * (m[2, k] + m[k, 2]) - (cos if k == 2 else 0.0)
        norm = np.sqrt(c0 * c0 + c1 * c1 + c2 * c2)
        sign = -1.0 if c0 * v0 + c1 * v1 + c2 * v2 < 0 else 1.0
        f = sign * angle / norm
        out[0], out[1], out[2] = c0 * f, c1 * f, c2 * f


@njit(cache=True, inline="always")
def _pose_error(rot, org, joint, fr, fp, tpos, trot, pos, prot, m, e6):  # pragma: no cover
    """e6 = (tpos − p; rotvec(trot Rᵀ)) of the frame at the current frames (rot, org)."""
    _point(rot, org, joint, fr, fp, pos, prot)
    for a in range(3):
        e6[a] = tpos[a] - pos[a]
        for b in range(3):
            m[a, b] = trot[a, 0] * prot[b, 0] + trot[a, 1] * prot[b, 1] + trot[a, 2] * prot[b, 2]
    _rotvec(m, e6[3:])


@njit(cache=True, inline="always")
def _converged(e6, rows, tol_p, tol_r):  # pragma: no cover
    """Both norms (task rows < 3, task rows ≥ 3) within tolerance, and all finite."""
    sp = sr = 0.0
    for r in rows:
        if r < 3:
            sp += e6[r] * e6[r]
        else:
            sr += e6[r] * e6[r]
    return np.sqrt(sp) <= tol_p and np.sqrt(sr) <= tol_r


@njit(cache=True, inline="always")
def _finite(e6, rows):  # pragma: no cover
    for r in rows:
        if not np.isfinite(e6[r]):
            return False
    return True


@njit(cache=True)
def _lu(a, piv):  # pragma: no cover
    """LU factors of a (m, m) in place, partial pivoting; False at an exactly zero pivot."""
    m = a.shape[0]
    for c in range(m):
        p, best = c, abs(a[c, c])
        for r in range(c + 1, m):
            if abs(a[r, c]) > best:
                p, best = r, abs(a[r, c])
        piv[c] = p
        if best == 0.0:
            return False
        if p != c:
            for k in range(m):
                a[c, k], a[p, k] = a[p, k], a[c, k]
        for r in range(c + 1, m):
            f = a[r, c] / a[c, c]
            a[r, c] = f
            for k in range(c + 1, m):
                a[r, k] -= f * a[c, k]
    return True


@njit(cache=True)
def _lu_solve(a, piv, b):  # pragma: no cover
    """Solve with :func:`_lu`'s factors, b (m,) in place."""
    m = b.shape[0]
    for c in range(m):
        p = piv[c]
        if p != c:
            b[c], b[p] = b[p], b[c]
    for r in range(m):
        for k in range(r):
            b[r] -= a[r, k] * b[k]
    for r in range(m - 1, -1, -1):
        for k in range(r + 1, m):
            b[r] -= a[r, k] * b[k]
        b[r] /= a[r, r]


@njit(cache=True, inline="always")
def _task_lu(jac, rows, a, piv):  # pragma: no cover
    for r in range(rows.shape[0]):
        for c in range(a.shape[1]):
            a[r, c] = jac[rows[r], c]
    return _lu(a, piv)


@njit(cache=True)
def _newton(q, tpos, trot, rows, steps, tol_p, tol_r, rots, trans, axes, base_r, base_p,
            joint, fr, fp, w):  # pragma: no cover
    """Newton's method on one pose, q (n,) in place; the frames in ``w`` end at the final q."""
    rot, org, zw, pos, prot, m, e6, jac, a, piv, x = w
    _frames(q, rots, trans, axes, base_r, base_p, rot, org, zw)
    _pose_error(rot, org, joint, fr, fp, tpos, trot, pos, prot, m, e6)
    done = _converged(e6, rows, tol_p, tol_r)
    for _ in range(steps):
        if done or not _finite(e6, rows):
            break
        _jacobian(org, zw, joint, pos, jac)
        if not _task_lu(jac, rows, a, piv):
            break
        for r in range(rows.shape[0]):
            x[r] = e6[rows[r]]
        _lu_solve(a, piv, x)
        for c in range(q.shape[0]):
            q[c] += x[c]
        _frames(q, rots, trans, axes, base_r, base_p, rot, org, zw)
        _pose_error(rot, org, joint, fr, fp, tpos, trot, pos, prot, m, e6)
        done = _converged(e6, rows, tol_p, tol_r)
    return done


@njit(cache=True)
def _work(n, m):  # pragma: no cover
    return (np.empty((n + 1, 3, 3)), np.empty((n + 1, 3)), np.empty((n + 1, 3)), np.empty(3),
            np.empty((3, 3)), np.empty((3, 3)), np.empty(6), np.empty((6, n)),
            np.empty((m, m)), np.empty(m, dtype=np.int64), np.empty(m))


@njit(cache=True, inline="always")
def _solve_rows(a, piv, v6, rows, out):  # pragma: no cover
    for r in range(rows.shape[0]):
        out[r] = v6[rows[r]]
    _lu_solve(a, piv, out)


@njit(cache=True)
def newton_kernel(q, tpos, trot, rows, steps, tol_p, tol_r, rots, trans, axes, base_r, base_p,
                  joint, fr, fp, ok, err):  # pragma: no cover
    """Newton's method on N poses: q (N, n) in place, ok (N,), full pose errors err (N, 6)."""
    w = _work(q.shape[1], rows.shape[0])
    for i in range(q.shape[0]):
        ok[i] = _newton(q[i], tpos[i], trot[i], rows, steps, tol_p, tol_r, rots, trans, axes,
                        base_r, base_p, joint, fr, fp, w)
        err[i] = w[6]


@njit(cache=True)
def evaluate_kernel(q, tpos, trot, first, second, rows, steps, tol_p, tol_r, rots, trans,
                    axes, base_r, base_p, joint, fr, fp, ok, err, regular, dq,
                    ddq):  # pragma: no cover
    """:func:`newton_kernel`, then θ′ = J⁻¹ first and θ″ = J⁻¹ (second − J̇θ′) (task rows)."""
    w = _work(q.shape[1], rows.shape[0])
    org, zw, pos, jac, a, piv = w[1], w[2], w[3], w[7], w[8], w[9]
    b6 = np.empty(6)
    for i in range(q.shape[0]):
        ok[i] = _newton(q[i], tpos[i], trot[i], rows, steps, tol_p, tol_r, rots, trans, axes,
                        base_r, base_p, joint, fr, fp, w)
        err[i] = w[6]
        _jacobian(org, zw, joint, pos, jac)
        regular[i] = _task_lu(jac, rows, a, piv)
        if not regular[i]:
            dq[i] = np.nan
            ddq[i] = np.nan
            continue
        _solve_rows(a, piv, first[i], rows, dq[i])
        _bias(org, zw, joint, pos, dq[i], b6)
        for r in range(6):
            b6[r] = second[i, r] - b6[r]
        _solve_rows(a, piv, b6, rows, ddq[i])


@njit(cache=True)
def continuation_kernel(k0, qs, dq_prev, tpos, trot, twist, twist_left, grid, rows, steps,
                        tol_p, tol_r, jump, slack, rots, trans, axes, base_r, base_p, joint,
                        fr, fp):  # pragma: no cover
    """Steps k0, k0 + 1, ... of the continuation; the first step that needs Python, or −1.

    Each step: Newton from the predictor qs[k−1] + θ′_{k−1} Δs; θ′ there (right and left
    twists); the jump and trapezoid tests. A step whose Newton fails, whose Jacobian is
    singular or that fails a test is left undone and its k returned (the caller redoes it
    with the damped fallback or raises); qs (M, n) and dq_prev (n,) are updated in place.
    """
    n = qs.shape[1]
    w = _work(n, rows.shape[0])
    org, zw, pos, jac, a, piv = w[1], w[2], w[3], w[7], w[8], w[9]
    q, d, dl = np.empty(n), np.empty(n), np.empty(n)
    for k in range(k0, qs.shape[0]):
        ds = grid[k] - grid[k - 1]
        for c in range(n):
            q[c] = qs[k - 1, c] + dq_prev[c] * ds
        if not _newton(q, tpos[k], trot[k], rows, steps, tol_p, tol_r, rots, trans, axes,
                       base_r, base_p, joint, fr, fp, w):
            return k
        _jacobian(org, zw, joint, pos, jac)
        if not _task_lu(jac, rows, a, piv):
            return k
        _solve_rows(a, piv, twist[k], rows, d)
        _solve_rows(a, piv, twist_left[k], rows, dl)
        size = rate = tmax = mismatch = 0.0
        for c in range(n):
            step = q[c] - qs[k - 1, c]
            trap = 0.5 * (dq_prev[c] + dl[c]) * ds
            size = max(size, abs(step))
            rate = max(rate, abs(dq_prev[c]), abs(dl[c]))
            tmax = max(tmax, abs(trap))
            mismatch = max(mismatch, abs(step - trap))
        if size > jump * rate * ds + slack or mismatch > 0.25 * max(size, tmax) + slack:
            return k
        qs[k] = q
        dq_prev[:] = d
    return -1
