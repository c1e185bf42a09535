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

The kernels take their arrays as named tuples (:mod:`coordspace.verify.open_loop_records`):
the arm's :class:`ArmParameters`, the :class:`TorquePieces`, the :class:`Tableau`, the
:class:`Tolerances` and the work arrays.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np
from scipy.integrate import DOP853

from coordspace.verify.open_loop_records import (
    ArmParameters,
    DynamicsWork,
    PieceTorque,
    RightHandSide,
    StageWork,
    Tableau,
    Tolerances,
    TorquePieces,
)

__all__ = ["TABLEAU", "forward_dynamics", "integrate_pieces"]


#: DOP853's tableau, as scipy's solver uses it.
TABLEAU = Tableau(*(np.ascontiguousarray(np.asarray(x, dtype=float))
                    for x in (DOP853.A, DOP853.B, DOP853.C, DOP853.E3, DOP853.E5)))
_SAFETY, _MIN_FACTOR, _MAX_FACTOR = 0.9, 0.2, 10.0
_EXPONENT = -1.0 / (DOP853.error_estimator_order + 1)

#: Status codes of :func:`integrate_pieces`.
OK, TOO_SMALL_STEP, NOT_FINITE = 0, 1, 2


@nb.njit(cache=True)
def _dynamics_work(n):  # pragma: no cover - compiled
    """Work arrays of :func:`_accelerations` for n joints."""
    return DynamicsWork(np.empty(n), np.empty(n), np.empty(n), np.empty(n), np.empty(n),
                        np.empty(n), np.empty(n), np.empty((n, n)), np.empty((n, n)),
                        np.empty(n))


# inlined into _rhs: a call per evaluation with the named tuples' arrays costs their
# reference counting (the open loop ~1.5× slower)
@nb.njit(cache=True, inline="always")
def _accelerations(q, dq, tau, coulomb, arm, work, out):  # pragma: no cover - compiled
    """q̈ [rad/s²] of one state (q, q̇) under ``tau`` into ``out`` (n,); see the module notes.

    ``q``, ``dq``, ``tau`` and the Coulomb term ``coulomb`` (n,) each; ``arm`` the
    :class:`ArmParameters`, ``work`` the :class:`DynamicsWork`.
    """
    n = len(q)
    lengths, coms, masses, inertias = arm.lengths, arm.coms, arm.masses, arm.inertias
    ux, uy, omega, com_ax, com_ay = work.ux, work.uy, work.omega, work.com_ax, work.com_ay
    rhs, jac_x, mass, low = work.rhs, work.jac_x, work.mass, work.low
    viscous = arm.viscous
    phi, w = arm.base_angle, 0.0
    for j in range(n):
        phi += q[j]
        w += dq[j]
        ux[j], uy[j] = math.cos(phi), math.sin(phi)
        omega[j] = w
    # Newton–Euler at q̈ = 0: accelerations of the joints and centres of mass (gravity as an
    # upward base acceleration), then the moments from the tip back
    ax, ay = 0.0, arm.gravity
    for j in range(n):
        tx, ty = -omega[j] * omega[j] * ux[j], -omega[j] * omega[j] * uy[j]
        com_ax[j], com_ay[j] = ax + coms[j] * tx, ay + coms[j] * ty
        ax, ay = ax + lengths[j] * tx, ay + lengths[j] * ty
    fx, fy, moment = 0.0, 0.0, 0.0
    for j in range(n - 1, -1, -1):
        ix, iy = masses[j] * com_ax[j], masses[j] * com_ay[j]
        moment = (moment + coms[j] * (ux[j] * iy - uy[j] * ix)
                  + lengths[j] * (ux[j] * fy - uy[j] * fx))
        fx, fy = fx + ix, fy + iy
        rhs[j] = tau[j] - moment - viscous[j] * dq[j] - coulomb[j]
    # M = Σ_j m_j J_jᵀ J_j + I_j (on the joints ≤ j); column k of J_j is
    # c_j e_j + Σ_{k ≤ i < j} l_i e_i, with e = (−sin φ, cos φ)
    mass[:, :] = 0.0
    low[:, :] = 0.0
    jac_y = out  # ``out`` is free until the last solve
    for j in range(n):
        tip_x, tip_y = -coms[j] * uy[j], coms[j] * ux[j]
        for k in range(j, -1, -1):
            jac_x[k], jac_y[k] = tip_x, tip_y
            if k > 0:
                tip_x -= lengths[k - 1] * uy[k - 1]
                tip_y += lengths[k - 1] * ux[k - 1]
        for a in range(j + 1):
            for b in range(j + 1):
                mass[a, b] += masses[j] * (jac_x[a] * jac_x[b] + jac_y[a] * jac_y[b]) + inertias[j]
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
def _rhs(time, y, system, out):  # pragma: no cover - compiled
    """f(t, y) = (q̇, q̈) of the :class:`RightHandSide` ``system`` into ``out`` (2n,)."""
    torque, work = system.torque, system.work
    base, slope, reference, tau = torque.base, torque.slope, torque.reference, work.tau
    n = len(tau)
    for j in range(n):
        tau[j] = base[j] + slope[j] * (time - reference[j])
        out[j] = y[n + j]
    _accelerations(y[:n], y[n:], tau, torque.coulomb, system.arm, work, out[n:])


@nb.njit(cache=True)
def _min_step(t):  # pragma: no cover - compiled
    """10 units in the last place of t, as scipy's solvers bound a step from below."""
    if t == 0.0:
        return 5e-323
    _, e = math.frexp(abs(t))
    return 10.0 * math.ldexp(1.0, e - 53)


@nb.njit(cache=True)
def _attempt(t, h, y, system, tableau, stage):  # pragma: no cover - compiled
    """One step of size h from (t, y), from f at t in ``stage.f``.

    The state at t + h into ``stage.y_new``, f there into ``stage.f_new`` and ``stage.k[s]``.
    """
    dim, stages = len(y), len(tableau.b)
    a_tab, b_tab, c_tab = tableau.a, tableau.b, tableau.c
    k, trial, y_new = stage.k, stage.trial, stage.y_new
    k[0] = stage.f
    for s in range(1, stages):
        for i in range(dim):
            total = 0.0
            for m in range(s):
                total += a_tab[s, m] * k[m, i]
            trial[i] = y[i] + h * total
        _rhs(t + c_tab[s] * h, trial, system, k[s])
    for i in range(dim):
        total = 0.0
        for m in range(stages):
            total += b_tab[m] * k[m, i]
        y_new[i] = y[i] + h * total
    _rhs(t + h, y_new, system, stage.f_new)
    k[stages] = stage.f_new


@nb.njit(cache=True)
def _error(h, y, tableau, tolerances, stage):  # pragma: no cover - compiled
    """The RMS norm of the step's error estimate, scaled as scipy's DOP853 does."""
    dim, stages = len(y), len(tableau.b)
    k, y_new, e3, e5 = stage.k, stage.y_new, tableau.e3, tableau.e5
    rtol, atol = tolerances.rtol, tolerances.atol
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
        return 0.0
    return h * err5 / math.sqrt((err5 + 0.01 * err3) * dim)


@nb.njit(cache=True)
def _integrate_piece(t, bound, y, system, tableau, tolerances,
                     stage):  # pragma: no cover - compiled
    """From (t, y) to ``bound``, y updated in place; the first step the whole piece.

    Returns (status, evaluations, time reached or of the failure).
    """
    stages = len(tableau.b)
    f, y_new, f_new = stage.f, stage.y_new, stage.f_new
    h_abs = bound - t
    _rhs(t, y, system, f)
    evaluations = 1
    while t < bound:
        smallest = _min_step(t)
        if h_abs < smallest:
            h_abs = smallest
        rejected = False
        while True:
            if h_abs < smallest:
                return TOO_SMALL_STEP, evaluations, t
            t_new = t + h_abs
            if t_new > bound:
                t_new = bound
            h = t_new - t
            _attempt(t, h, y, system, tableau, stage)
            evaluations += stages
            error = _error(h, y, tableau, tolerances, stage)
            if not math.isfinite(error):
                return NOT_FINITE, evaluations, t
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
    return OK, evaluations, t


@nb.njit(cache=True)
def _integrate(pieces, y0, states, arm, tableau, tolerances):  # pragma: no cover - compiled
    """The :class:`TorquePieces` in order from y0, the state at their ends into ``states``.

    The state at the end of piece p goes to ``states[pieces.sample[p]]`` where that is ≥ 0.

    Returns (status, evaluations, time of a failure, the last state).
    """
    dim = len(y0)
    y = y0.copy()
    stage = StageWork(np.empty(dim), np.empty((len(tableau.b) + 1, dim)), np.empty(dim),
                      np.empty(dim), np.empty(dim))
    work = _dynamics_work(dim // 2)
    evaluations = 0
    for p in range(len(pieces.starts)):
        torque = PieceTorque(pieces.base[p], pieces.slope[p], pieces.reference[p],
                             pieces.coulomb[p])
        status, count, t = _integrate_piece(pieces.starts[p], pieces.ends[p], y,
                                            RightHandSide(torque, arm, work), tableau,
                                            tolerances, stage)
        evaluations += count
        if status != OK:
            return status, evaluations, t, y
        for i in range(dim):
            if not math.isfinite(y[i]):
                return NOT_FINITE, evaluations, t, y
        if pieces.sample[p] >= 0:
            states[pieces.sample[p]] = y
    return OK, evaluations, 0.0, y


def _arm_parameters(arm) -> tuple[ArmParameters, np.ndarray]:
    """The :class:`ArmParameters` of ``arm`` and its Coulomb friction coefficients [N m]."""
    n = arm.n_joints

    def array(x):
        return np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), (n,)))

    parameters = ArmParameters(float(arm.base_angle), float(arm.gravity), array(arm.lengths),
                               array(arm.coms), array(arm.masses), array(arm.inertias),
                               array(arm.viscous_friction))
    return parameters, array(arm.coulomb_friction)


def forward_dynamics(arm, q: np.ndarray, dq: np.ndarray, tau: np.ndarray,
                     coulomb: np.ndarray | None = None) -> np.ndarray:
    """q̈ [rad/s²] of the compiled model at states (N, n), Coulomb term ``coulomb`` [N m].

    With ``coulomb`` None the term is c · sign(q̇) of the simulated velocity, as the robot
    model has it (for comparing the two models).
    """
    q, dq, tau = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, dq, tau))
    parameters, friction = _arm_parameters(arm)
    terms = friction * np.sign(dq) if coulomb is None else np.broadcast_to(coulomb, q.shape)
    out = np.empty_like(q)
    work = _dynamics_work(q.shape[1])
    for i in range(len(q)):
        _accelerations(q[i], dq[i], tau[i], np.ascontiguousarray(terms[i], dtype=float),
                       parameters, work, out[i])
    return out


def integrate_pieces(arm, pieces: TorquePieces, y0: np.ndarray, states: np.ndarray,
                     rtol: float, atol: float) -> tuple[int, int, float, np.ndarray]:
    """Integrate consecutive pieces (P of them) of linear torque from the state ``y0``.

    Args:
        arm: The arm.
        pieces: The pieces (:class:`TorquePieces`: contiguous float arrays, ``sample``
            int64): on each, τ(t) = base + slope (t − reference) and a fixed Coulomb
            torque; ``sample`` is the row of ``states`` that receives the state at the
            piece's end, −1 for none.
        y0: State (q, q̇) at ``pieces.starts[0]``, shape (2n,).
        states: Output array (N, 2n), written in place.
        rtol: The integrator's relative tolerance.
        atol: Its absolute tolerance [rad, rad/s].

    Returns:
        ``(status, evaluations, t, y)``: status :data:`OK`, :data:`TOO_SMALL_STEP` or
        :data:`NOT_FINITE`; the right-hand-side evaluations; where a failure happened [s];
        the state at the last piece's end.
    """
    parameters, _ = _arm_parameters(arm)
    status, evaluations, t_fail, y = _integrate(pieces, np.asarray(y0, dtype=float), states,
                                                parameters, TABLEAU,
                                                Tolerances(float(rtol), float(atol)))
    return int(status), int(evaluations), float(t_fail), y
