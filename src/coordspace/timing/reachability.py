r"""Time-optimal scaling by reachability analysis (TOPP-RA, Pham & Pham, IEEE T-RO 2018).

On the knots :math:`0 = \sigma_0 < \dots < \sigma_{N-1} = 1` with stages
:math:`\Delta_i = \sigma_{i+1} - \sigma_i`, u = σ̈ is constant on each stage and x = σ̇²
satisfies :math:`x_{i+1} = x_i + 2 \Delta_i u_i`. Stage i admits the (u_i, x_i) with

.. math::

    \ell_k \le A_{ik} u + B_{ik} x + C_{ik} \le h_k, \qquad 0 \le x \le x_{max,i},

(``scheme="collocation"``), and, for ``scheme="interpolation"`` (the default, toppra's
``DiscretizationType.Interpolation``), also the rows of knot i+1 at
:math:`x_{i+1} = x + 2\Delta_i u`:

.. math:: \ell_k \le (A_{i+1,k} + 2\Delta_i B_{i+1,k})\, u + B_{i+1,k}\, x + C_{i+1,k} \le h_k .

The backward pass computes the controllable sets :math:`K_i = [lo_i, hi_i]` from
:math:`K_{N-1} = \{x_{end}\}`: the x of stage i from which some admissible u reaches
:math:`K_{i+1}`. The forward pass starts at x_start and takes the largest admissible u that
stays controllable. Each stage's two-variable LP is solved in closed form: the half-planes
α u + β x ≤ γ are split by the sign of α into lower and upper bounds of u; every pair
(lower, upper) eliminates u (Fourier–Motzkin) and bounds x, rows with α ≈ 0 bound x alone.
No LP library: numba kernels, one stage's LP in :mod:`~coordspace.timing.reachability_planes`,
the passes in :mod:`~coordspace.timing.reachability_kernels`.

Only the knots' constraints are enforced; between knots (constant σ̈) they hold to the
discretisation error (see :func:`coordspace.timing.timescale.time_scale`, ``continuous``).
On short stages u = Δx / 2Δ would amplify the round-off of x by 1/Δ, so the forward pass
keeps the LP's u and x stays in the controllable sets: :math:`x_{i+1} = x_i + 2\Delta_i u_i`
holds to 1e-12 relative, the rows to round-off.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.timing.constraints import LinearConstraints
from coordspace.timing.reachability_kernels import (
    EMPTY,
    END_HIGH,
    NONE,
    OK,
    START_HIGH,
    START_LOW,
    UNBOUNDED,
    Passes,
    solve_passes,
)
from coordspace.timing.reachability_planes import (  # noqa: F401 (FEASIBILITY_TOLERANCE: as before)
    FEASIBILITY_TOLERANCE,
    X_MAX,
    X_NONNEGATIVE,
    ZERO_INERTIA,
    KnotRows,
    RowCoefficients,
)
from coordspace.timing.solution import InfeasibleError, PhaseSolution, SolutionInfo

__all__ = ["SCHEMES", "solve_reachability"]

#: Discretisation schemes: where the constraints of each stage are enforced.
SCHEMES = ("interpolation", "collocation")


def _check(constraints: LinearConstraints, x_start: float, x_end: float, scheme: str):
    if scheme not in SCHEMES:
        raise ModelError("scheme", scheme, f"must be one of {', '.join(map(repr, SCHEMES))}")
    if constraints.nonlinear:
        raise ModelError("constraints", constraints.nonlinear,
                         "must be linear in σ̈ and σ̇² for reachability (no viscous friction, "
                         "no torque–speed limits)")
    for name, value in (("x_start", x_start), ("x_end", x_end)):
        if value is not None and not (np.isfinite(value) and value >= 0):
            raise ModelError(name, value, "must be a finite σ̇² ≥ 0 [1/s²], or None (free)")
    sigma = np.ascontiguousarray(constraints.sigma, dtype=float)
    if sigma.ndim != 1 or len(sigma) < 2:
        raise ModelError("constraints.sigma", sigma.shape, "must have shape (N,), N ≥ 2")
    if not (np.all(np.isfinite(sigma)) and np.all(np.diff(sigma) > 0)):
        raise ModelError("constraints.sigma", sigma, "must be finite and strictly increasing")
    arrays = []
    for name in ("A", "B", "C", "lower", "upper"):
        arr = np.ascontiguousarray(getattr(constraints, name), dtype=float)
        if arr.ndim != 2 or arr.shape[0] != len(sigma):
            raise ModelError(f"constraints.{name}", arr.shape, f"must have shape ({len(sigma)}, K)")
        bad = ~np.isfinite(arr) if name in ("A", "B", "C") else np.isnan(arr)
        if bad.any():
            raise ModelError(f"constraints.{name}", "NaN or inf",
                             "must be finite" if name in ("A", "B", "C") else "must not be NaN")
        arrays.append(arr)
    if len({a.shape for a in arrays}) != 1 or arrays[0].shape[1] != len(constraints.names):
        raise ModelError("constraints", [a.shape for a in arrays],
                         "A, B, C, lower, upper must share one shape (N, K), K = len(names)")
    x_max = np.ascontiguousarray(constraints.x_max, dtype=float)
    if x_max.shape != sigma.shape or np.isnan(x_max).any():
        raise ModelError("constraints.x_max", x_max.shape, f"must have shape ({len(sigma)},), "
                         "no NaN")
    return sigma, arrays, x_max


def solve_reachability(
    constraints: LinearConstraints,
    x_start: float | None = 0.0,
    x_end: float | None = 0.0,
    scheme: str = "interpolation",
    s: np.ndarray | None = None,
) -> PhaseSolution:
    """The time-optimal σ(t) on the knots of ``constraints`` by reachability analysis.

    Args:
        constraints: Rows ℓ ≤ A u + B x + C ≤ h and x ≤ x_max at N knots (rows with both
            bounds infinite are ignored, x_max may be infinite).
        x_start: σ̇² at σ = 0 [1/s²] (0: from rest); None: free (the largest controllable),
            for curves that stand still there (both ds/dσ = 0), where σ̇ moves nothing.
        x_end: σ̇² at σ = 1 [1/s²] (0: to rest); None: free (anything the last knot allows).
        scheme: ``"interpolation"`` (each stage enforces the rows of both its knots) or
            ``"collocation"`` (only those of its first knot; the last knot's rows are not
            enforced, as in toppra).
        s: Path parameters (s1, s2) at the knots, shape (N, 2), only to locate an
            :class:`InfeasibleError`; without it, its s1 and s2 are NaN.

    Returns:
        A :class:`PhaseSolution` (``method="reachability"``) with the controllable sets
        (N, 2) and ``max_velocity`` (N,): at each knot the largest x for which some u meets
        that knot's rows and x ≤ x_max (NaN where none does, inf where unbounded).
        ``info`` (a :class:`SolutionInfo`) has ``scheme`` and ``solve_time`` [s].

    Raises:
        InfeasibleError: A controllable set is empty, x_start is not in the first one,
            x_end exceeds x_max at σ = 1, or σ̇ = 0 at both ends of a stage (no finite-time
            motion with constant σ̈; e.g. two knots, rest to rest). ``constraint`` names the
            binding row (one of ``constraints.names``) when one is involved, else "velocity
            limit", "σ̇² ≥ 0", "controllable set" or "the end speed x_end"; the message
            names every half-plane involved. The error's σ is the start of the stage.
        ModelError: Bad arguments, non-linear constraints, or constraints that leave σ̈
            unbounded above on a stage.
    """
    sigma, arrays, x_max = _check(constraints, x_start, x_end, scheme)
    rows = _knot_rows(constraints.left, arrays, x_max)
    start = time.perf_counter()
    passes, status, stage = solve_passes(
        sigma, rows, scheme == "interpolation",
        -1.0 if x_start is None else float(x_start), -1.0 if x_end is None else float(x_end))
    elapsed = time.perf_counter() - start
    if status == UNBOUNDED:
        raise ModelError("constraints", f"stage σ ∈ [{sigma[stage]:.6g}, {sigma[stage + 1]:.6g}]",
                         "must bound σ̈ above on every stage (no row does here)")
    x = passes.x
    stuck = np.flatnonzero((x[:-1] <= 0.0) & (x[1:] <= 0.0))
    if status != OK or len(stuck):
        _raise(_Problem(sigma, constraints.names, x_max, x_start, x_end, s), passes, status,
               int(stuck[0]) if status == OK else stage)
    return PhaseSolution("reachability", sigma, x, passes.u, controllable=passes.controllable,
                         max_velocity=passes.max_velocity,
                         info=SolutionInfo(scheme=scheme, solve_time=elapsed))


def _knot_rows(left, arrays, x_max: np.ndarray) -> KnotRows:
    """The kernel's :class:`KnotRows` from the checked A, B, C, lower, upper, shape (N, K)."""
    accel, speed, offset, lower, upper = arrays
    right = RowCoefficients(accel, speed, offset)
    none = ~(np.isfinite(lower) | np.isfinite(upper))
    return KnotRows(
        right=right,
        left=right if left is None else RowCoefficients(
            *(np.ascontiguousarray(a, dtype=float) for a in left)),
        lower=lower, upper=upper, x_max=x_max,
        accel_zero=ZERO_INERTIA * np.max(np.where(none, 0.0, np.abs(accel)), axis=0, initial=0.0),
        speed_zero=ZERO_INERTIA * np.max(np.where(none, 0.0, np.abs(speed)), axis=0, initial=0.0))


class _Problem(NamedTuple):
    """What an :class:`InfeasibleError` reports of the problem, N knots and K rows."""

    #: Knots σ, shape (N,).
    sigma: np.ndarray
    #: The rows' names, K of them.
    names: tuple[str, ...]
    #: Upper bound of x = σ̇² [1/s²], shape (N,).
    x_max: np.ndarray
    #: The requested σ̇² at σ = 0 [1/s²] (None: free).
    x_start: float | None
    #: The requested σ̇² at σ = 1 [1/s²] (None: free).
    x_end: float | None
    #: (s1, s2) at the knots, shape (N, 2), or None.
    s: np.ndarray | None


def _describe(tag: int, names, sigma: np.ndarray, stage: int) -> tuple[str | None, str]:
    """The row a half-plane's tag names (None if not a row) and how to say it."""
    if tag >= 0:
        k, rest = divmod(int(tag), 4)
        knot = stage + rest // 2
        side = "upper" if rest % 2 else "lower"
        return names[k], f"{names[k]} ({side} bound, at σ = {sigma[knot]:.6g})"
    if tag == X_NONNEGATIVE:
        return None, "σ̇² ≥ 0"
    if tag == X_MAX:
        return None, f"velocity limit (at σ = {sigma[stage]:.6g})"
    if stage + 2 == len(sigma):
        return None, "the end speed x_end"
    return None, f"controllable set (at σ = {sigma[stage + 1]:.6g})"


def _raise(problem: _Problem, passes: Passes, status: int, stage: int):
    """Raise the :class:`InfeasibleError` of a failed ``status`` at ``stage``."""
    sigma = problem.sigma
    involved = [_describe(t, problem.names, sigma, stage) for t in passes.tags if t != NONE]
    rows = [row for row, _ in involved if row is not None]
    constraint = rows[0] if rows else (involved[0][1].split(" (")[0] if involved
                                       else "controllable set")
    what = ", ".join(dict.fromkeys(text for _, text in involved)) or "the constraints"
    if status == EMPTY:
        message = (f"the controllable set of the stage [{sigma[stage]:.6g}, "
                   f"{sigma[stage + 1]:.6g}] is empty ({what} cannot all hold)")
    elif status == START_HIGH:
        message = (f"x_start = {problem.x_start:.6g} [1/s²] exceeds the largest controllable "
                   f"σ̇² there, {passes.controllable[0, 1]:.6g}, set by {what}")
    elif status == START_LOW:
        message = (f"x_start = {problem.x_start:.6g} [1/s²] is below the smallest controllable "
                   f"σ̇² there, {passes.controllable[0, 0]:.6g}, set by {what}")
    elif status == END_HIGH:
        constraint = "velocity limit"
        message = (f"x_end = {problem.x_end:.6g} [1/s²] exceeds x_max = "
                   f"{problem.x_max[stage]:.6g} there")
    else:
        constraint = "velocity limit"
        message = (f"σ̇ must be 0 at both ends of the stage [{sigma[stage]:.6g}, "
                   f"{sigma[stage + 1]:.6g}], which a constant σ̈ cannot cross; refine the grid")
    s = problem.s
    s1, s2 = (np.nan, np.nan) if s is None else np.asarray(s, dtype=float)[stage]
    raise InfeasibleError(message, sigma[stage], s1, s2, constraint)
