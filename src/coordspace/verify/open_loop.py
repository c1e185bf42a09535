r"""Compiled kernels of the open-loop simulation: planar-arm forward dynamics and DOP853.

The verifier's own forward dynamics of a planar arm, written here and not taken from the
planner (or from the robot model's Newton–Euler kernel that the planner's path coefficients
use), and checked against :meth:`~coordspace.robots.arm.PlanarArm.forward_dynamics` by the
tests:

.. math::

    \ddot q = M(q)^{-1}\big(\tau - C(q, \dot q)\dot q - g(q) - b\,\dot q - f\big),

with M from the centres of mass' velocity Jacobians, :math:`C\dot q + g` from one
Newton–Euler pass at :math:`\ddot q = 0`, viscous friction b and a Coulomb term f that the
caller fixes per piece (the planned velocity's sign, see :mod:`coordspace.verify.simulate`);
the system is solved by Cholesky (M is symmetric positive definite).

The torque on each piece is linear in time, :math:`\tau(t) = \tau_0 + \sigma (t - t_r)` per
joint. Each piece is integrated by the explicit Runge–Kutta method of order 8 of Dormand and
Prince with the error estimate of order 5 and 3 (Hairer, Nørsett & Wanner, *Solving Ordinary
Differential Equations I*, II.10) and the step-size control of
:class:`scipy.integrate.DOP853`: the same tableau (taken from it), the same RMS error norm
scaled by ``atol + rtol·|y|``, safety 0.9, step factors in [0.2, 10], the first step the
whole piece. So a run reproduces ``solve_ivp(..., method="DOP853")`` on every piece to
rounding, compiled instead of interpreted (~10³ times faster).
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from scipy.integrate import DOP853

__all__ = ["TABLEAU", "forward_dynamics", "integrate_pieces"]

#: DOP853's tableau (A, B, C, E3, E5), as scipy's solver uses it.
TABLEAU = tuple(np.ascontiguousarray(np.asarray(x, dtype=float))
                for x in (DOP853.A, DOP853.B, DOP853.C, DOP853.E3, DOP853.E5))
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EXPONENT = -1.0 / (DOP853.error_estimator_order + 1)

#: Status codes of :func:`integrate_pieces`.
OK, TOO_SMALL_STEP, NOT_FINITE = 0, 1, 2


@nb.njit(cache=True)
def _work(n):  # pragma: no cover - compiled
    """Work arrays of :func:`_accelerations`: vectors (7, n) and matrices (2, n, n)."""
    return np.empty((7, n)), np.empty((2, n, n))


@nb.njit(cache=True)
def _accelerations(q, dq, tau, base_angle, gravity, lengths, coms, masses, inertias, viscous,
                   coulomb, out, vectors, matrices):  # pragma: no cover - compiled
    """q̈ of one state into ``out`` (n,); see the module notes. Work in the given arrays."""
    n = len(q)
    ux, uy, omega, cx, cy, rhs = (vectors[0], vectors[1], vectors[2], vectors[3], vectors[4],
                                  vectors[5])
    phi, w = base_angle, 0.0
    for j in range(n):
        phi += q[j]
        w += dq[j]
        ux[j], uy[j] = math.cos(phi), math.sin(phi)
        omega[j] = w
    # Newton–Euler at q̈ = 0: accelerations of the joints and centres of mass (gravity as an
    # upward base acceleration), then the moments from the tip back
    ax, ay = 0.0, gravity
    for j in range(n):
        tx, ty = -omega[j] * omega[j] * ux[j], -omega[j] * omega[j] * uy[j]
        cx[j], cy[j] = ax + coms[j] * tx, ay + coms[j] * ty
        ax, ay = ax + lengths[j] * tx, ay + lengths[j] * ty
    fx, fy, moment = 0.0, 0.0, 0.0
    for j in range(n - 1, -1, -1):
        ix, iy = masses[j] * cx[j], masses[j] * cy[j]
        moment = (moment + coms[j] * (ux[j] * iy - uy[j] * ix)
                  + lengths[j] * (ux[j] * fy - uy[j] * fx))
        fx, fy = fx + ix, fy + iy
        rhs[j] = tau[j] - moment - viscous[j] * dq[j] - coulomb[j]
    # M = Σ_j m_j J_j^T J_j + I_j (on the joints ≤ j); column k of J_j is
    # c_j e_j + Σ_{k ≤ i < j} l_i e_i, with e = (−sin φ, cos φ)
    mass, low = matrices[0], matrices[1]
    mass[:, :] = 0.0
    low[:, :] = 0.0
    jx, jy = vectors[6], out  # ``out`` is free until the last solve
    for j in range(n):
        tipx, tipy = -coms[j] * uy[j], coms[j] * ux[j]
        for k in range(j, -1, -1):
            jx[k], jy[k] = tipx, tipy
            if k > 0:
                tipx -= lengths[k - 1] * uy[k - 1]
                tipy += lengths[k - 1] * ux[k - 1]
        for a in range(j + 1):
            for b in range(j + 1):
                mass[a, b] += masses[j] * (jx[a] * jx[b] + jy[a] * jy[b]) + inertias[j]
    # Cholesky M = L Lᵀ, then the two triangular solves
    for i in range(n):
        for k in range(i + 1):
            total = mass[i, k]
            for m in range(k):
                total -= low[i, m] * low[k, m]
            if i == k:
                low[i, i] = math.sqrt(total) if total > 0.0 else math.nan
            else:
                low[i, k] = total / low[k, k]
    for i in range(n):
        total = rhs[i]
        for m in range(i):
            total -= low[i, m] * rhs[m]
        rhs[i] = total / low[i, i]
    for i in range(n - 1, -1, -1):
        total = rhs[i]
        for m in range(i + 1, n):
            total -= low[m, i] * out[m]
        out[i] = total / low[i, i]


@nb.njit(cache=True)
def _rhs(time, y, base, slope, reference, coulomb, params, arm, out, tau, vectors,
         matrices):  # pragma: no cover - compiled
    n = len(base)
    for j in range(n):
        tau[j] = base[j] + slope[j] * (time - reference[j])
        out[j] = y[n + j]
    _accelerations(y[:n], y[n:], tau, params[0], params[1], arm[0], arm[1], arm[2], arm[3],
                   arm[4], coulomb, out[n:], vectors, matrices)


@nb.njit(cache=True)
def _min_step(t):  # pragma: no cover - compiled
    """10 units in the last place of t, as scipy's solvers bound a step from below."""
    if t == 0.0:
        return 5e-323
    _, e = math.frexp(abs(t))
    return 10.0 * math.ldexp(1.0, e - 53)


@nb.njit(cache=True)
def _integrate(starts, ends, base, slope, reference, coulomb, sample, y0, states, params, arm,
               a_tab, b_tab, c_tab, e3, e5, rtol, atol):  # pragma: no cover - compiled
    """Pieces in order from y0; the state at each piece's end into states[sample[p]] (≥ 0).

    Returns (status, evaluations, time of a failure, the last state).
    """
    dim = len(y0)
    stages = len(b_tab)
    y = y0.copy()
    f = np.empty(dim)
    k = np.empty((stages + 1, dim))
    trial, y_new, f_new = np.empty(dim), np.empty(dim), np.empty(dim)
    tau = np.empty(dim // 2)
    vectors, matrices = _work(dim // 2)
    evaluations = 0
    for p in range(len(starts)):
        t, bound = starts[p], ends[p]
        h_abs = bound - t
        _rhs(t, y, base[p], slope[p], reference[p], coulomb[p], params, arm, f, tau, vectors,
             matrices)
        evaluations += 1
        while t < bound:
            smallest = _min_step(t)
            if h_abs < smallest:
                h_abs = smallest
            rejected = False
            while True:
                if h_abs < smallest:
                    return TOO_SMALL_STEP, evaluations, t, y
                t_new = t + h_abs
                if t_new > bound:
                    t_new = bound
                h = t_new - t
                k[0] = f
                for s in range(1, stages):
                    for i in range(dim):
                        total = 0.0
                        for m in range(s):
                            total += a_tab[s, m] * k[m, i]
                        trial[i] = y[i] + h * total
                    _rhs(t + c_tab[s] * h, trial, base[p], slope[p], reference[p], coulomb[p],
                         params, arm, k[s], tau, vectors, matrices)
                for i in range(dim):
                    total = 0.0
                    for m in range(stages):
                        total += b_tab[m] * k[m, i]
                    y_new[i] = y[i] + h * total
                _rhs(t + h, y_new, base[p], slope[p], reference[p], coulomb[p], params, arm,
                     f_new, tau, vectors, matrices)
                evaluations += stages
                k[stages] = f_new
                err5, err3 = 0.0, 0.0
                for i in range(dim):
                    scale = atol + max(abs(y[i]), abs(y_new[i])) * rtol
                    x5, x3 = 0.0, 0.0
                    for m in range(stages + 1):
                        x5 += e5[m] * k[m, i]
                        x3 += e3[m] * k[m, i]
                    err5 += (x5 / scale) ** 2
                    err3 += (x3 / scale) ** 2
                if err5 == 0.0 and err3 == 0.0:
                    error = 0.0
                else:
                    error = h * err5 / math.sqrt((err5 + 0.01 * err3) * dim)
                if not math.isfinite(error):
                    return NOT_FINITE, evaluations, t, y
                if error < 1.0:
                    factor = _MAX_FACTOR if error == 0.0 else min(
                        _MAX_FACTOR, _SAFETY * error ** _EXPONENT)
                    if rejected:
                        factor = min(1.0, factor)
                    h_abs *= factor
                    break
                h_abs *= max(_MIN_FACTOR, _SAFETY * error ** _EXPONENT)
                rejected = True
            t = t_new
            y[:] = y_new
            f[:] = f_new
        for i in range(dim):
            if not math.isfinite(y[i]):
                return NOT_FINITE, evaluations, t, y
        if sample[p] >= 0:
            states[sample[p]] = y
    return OK, evaluations, 0.0, y


def _arm_arrays(arm) -> tuple[np.ndarray, np.ndarray, tuple[np.ndarray, ...]]:
    n = arm.n_joints

    def array(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (n,)))

    params = np.array([float(arm.base_angle), float(arm.gravity)])
    return params, array(arm.coulomb_friction), (
        array(arm.lengths), array(arm.coms), array(arm.masses), array(arm.inertias),
        array(arm.viscous_friction))


def forward_dynamics(arm, q: np.ndarray, dq: np.ndarray, tau: np.ndarray,
                     coulomb: np.ndarray | None = None) -> np.ndarray:
    """q̈ [rad/s²] of the compiled model at states (N, n), Coulomb term ``coulomb`` [N m].

    With ``coulomb`` None the term is c · sign(q̇) of the simulated velocity, as the robot
    model has it (for comparing the two models).
    """
    q, dq, tau = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, dq, tau))
    params, friction, arrays = _arm_arrays(arm)
    terms = friction * np.sign(dq) if coulomb is None else np.broadcast_to(coulomb, q.shape)
    out = np.empty_like(q)
    vectors, matrices = _work(q.shape[1])
    for i in range(len(q)):
        _accelerations(q[i], dq[i], tau[i], params[0], params[1], *arrays,
                       np.ascontiguousarray(terms[i], dtype=float), out[i], vectors, matrices)
    return out


def integrate_pieces(arm, starts: np.ndarray, ends: np.ndarray, base: np.ndarray,
                     slope: np.ndarray, reference: np.ndarray, coulomb: np.ndarray,
                     sample: np.ndarray, y0: np.ndarray, states: np.ndarray, rtol: float,
                     atol: float) -> tuple[int, int, float, np.ndarray]:
    """Integrate consecutive pieces (P of them) of linear torque from the state ``y0``.

    Args:
        arm: The arm.
        starts: Start of each piece [s], shape (P,).
        ends: End of each piece [s], shape (P,).
        base: τ(t) = base + slope (t − reference) on each piece [N m], shape (P, n).
        slope: [N m/s], shape (P, n).
        reference: [s], shape (P, n).
        coulomb: The Coulomb friction torque on each piece [N m], shape (P, n).
        sample: Row of ``states`` that receives the state at the piece's end, −1 for none,
            shape (P,).
        y0: State (q, q̇) at ``starts[0]``, shape (2n,).
        states: Output array (N, 2n), written in place.
        rtol: The integrator's relative tolerance.
        atol: Its absolute tolerance [rad, rad/s].

    Returns:
        ``(status, evaluations, t, y)``: status :data:`OK`, :data:`TOO_SMALL_STEP` or
        :data:`NOT_FINITE`; the right-hand-side evaluations; where a failure happened [s];
        the state at the last piece's end.
    """
    params, _, arrays = _arm_arrays(arm)
    a_tab, b_tab, c_tab, e3, e5 = TABLEAU
    contiguous = [np.ascontiguousarray(x, dtype=float) for x in (starts, ends, base, slope,
                                                                 reference, coulomb)]
    sample = np.ascontiguousarray(sample, dtype=np.int64)
    status, evaluations, t_fail, y = _integrate(*contiguous, sample, np.asarray(y0, dtype=float),
                                             states, params, arrays, a_tab, b_tab, c_tab, e3,
                                             e5, float(rtol), float(atol))
    return int(status), int(evaluations), float(t_fail), y
