r"""The result every time-scaling method returns: a motion σ(t) along the curve.

Knots :math:`\sigma_0 < \dots < \sigma_K` carry x = σ̇²; between two of them a **stage** is
one of two kinds, and :meth:`PhaseSolution.state_at` evaluates either exactly:

* constant σ̈ = u_k (reachability, dynamic programming, uniform motions): x is linear in σ,
  :math:`x(\sigma) = x_k + 2 u_k (\sigma - \sigma_k)`, and the stage takes
  :math:`\Delta t_k = 2 (\sigma_{k+1} - \sigma_k) / (\sqrt{x_k} + \sqrt{x_{k+1}})`;
* given σ̈ at both ends, a_k at the start and b_k at the end (``ddsigma``, the exact
  integration): σ̇(t) is the cubic Hermite in time of σ̇ and σ̈ at both ends, so that σ̈
  varies continuously along each bang arc as the time-optimal motion's does, and σ(t) its
  integral (a quartic). The stage time is the one that makes the quartic end at σ_{k+1}:

  .. math:: \frac{\sqrt{x_k} + \sqrt{x_{k+1}}}{2}\,\Delta t_k
            + \frac{a_k - b_k}{12}\,\Delta t_k^2 = \sigma_{k+1} - \sigma_k,

  which reduces to the first kind when a_k = b_k. Only differences of velocities are
  divided by powers of Δt (never of positions), so that even stages of 1e-8 s keep σ̈ to
  ~1e-16 / Δt.

Both kinds are continuous in σ and σ̇ at every knot; σ̈ may jump there.
"""

from __future__ import annotations

import dataclasses
import warnings
from dataclasses import dataclass, field

import numpy as np

from coordspace.exceptions import InfeasibleError

__all__ = ["InfeasibleError", "PhaseSolution", "SolutionInfo", "SwitchingPoint",
           "stage_durations", "stage_times"]


@dataclass(frozen=True)
class SwitchingPoint:
    """A switching point of the exact integration: where the motion leaves the MVC (immutable).

    There the time-optimal motion leaves the maximum-velocity curve, or a velocity-limit arc
    of the braking curve, and accelerates again with σ̈ = β.

    Attributes:
        sigma: The curve parameter σ of the point [−].
        x: σ̇² there [1/s²].
        kind: What makes it one: ``"tangent"`` (the braking curve touches a smooth torque
            MVC), ``"discontinuity"`` (the MVC or its slope jumps: a breakpoint of the
            coefficients, or a change of the binding rows), ``"zero_inertia"`` (a binding
            row has A_k = 0) or ``"velocity_limit"`` (the MVC there is a velocity-type
            limit: the end of a velocity-limit arc).
    """

    sigma: float
    x: float
    kind: str

    def __getitem__(self, key: str):
        """Deprecated: the attribute ``key`` (switching points were dicts)."""
        warnings.warn("a SwitchingPoint as a mapping (point[key]) is deprecated: use its "
                      "attributes", DeprecationWarning, stacklevel=2)
        if key not in ("sigma", "x", "kind"):
            raise KeyError(key)
        return getattr(self, key)


@dataclass(frozen=True)
class SolutionInfo:
    """What is known about how a :class:`PhaseSolution` was found (immutable).

    The first fields are set by :func:`~coordspace.timing.time_scale` for every method; the
    others by one solver each and None from the others. A changed copy is made with
    :func:`dataclasses.replace` (or :meth:`PhaseSolution.with_info`).

    Attributes:
        time_stretch: The uniform slowdown k ≥ 1 [−] applied to meet every limit on the
            audit's dense states (σ̇ → σ̇/k, σ̈ → σ̈/k²); 1 when none was needed or none was
            looked for.
        duration_unstretched: The duration [s] before that slowdown, where k > 1; else None.
        method_requested: The method asked of ``time_scale`` (e.g. ``"auto"``); None for
            a solution not made by it.
        fallback: Why ``auto`` replaced the integration by another method, and by which;
            None where it did not.
        continuous_iterations: Reachability in continuous time: how many times the stages
            were tightened and the problem solved again [−].
        scheme: Reachability: ``"interpolation"`` or ``"collocation"``.
        solve_time: Reachability and dynamic programming: time of the solver itself [s].
        n_sigma: Dynamic programming: σ grid points [−].
        n_velocity: Dynamic programming: σ̇ levels per σ [−].
        switching_points: Integration: where the motion switches, in increasing σ
            (:class:`SwitchingPoint`: ``sigma``, ``x`` [1/s²] and ``kind``).
        control_switches: Integration: σ where the motion meets the deceleration curve, σ̈
            switching from β to α.
        steps: Integration: accepted steps (stages) [−].
        error_estimate: Integration: estimated error of the duration [s] (see
            :func:`~coordspace.timing.integration.solve_integration`).
        grid_points: Integration: σ samples of the coefficient splines [−].
        run_time: Integration: time of the whole solver call [s].
    """

    time_stretch: float = 1.0
    duration_unstretched: float | None = None
    method_requested: str | None = None
    fallback: str | None = None
    continuous_iterations: int | None = None
    scheme: str | None = None
    solve_time: float | None = None
    n_sigma: int | None = None
    n_velocity: int | None = None
    switching_points: tuple[SwitchingPoint, ...] | None = None
    control_switches: tuple[float, ...] | None = None
    steps: int | None = None
    error_estimate: float | None = None
    grid_points: int | None = None
    run_time: float | None = None

    def _lookup(self, key: str):
        warnings.warn("SolutionInfo as a mapping (info[key], info.get(key), key in info) is "
                      "deprecated: use its attributes", DeprecationWarning, stacklevel=3)
        if key not in {f.name for f in dataclasses.fields(self)}:
            return None
        return getattr(self, key)

    def get(self, key: str, default=None):
        """Deprecated: the attribute ``key``, or ``default`` where it is None or unknown."""
        value = self._lookup(key)
        return default if value is None else value

    def __getitem__(self, key: str):
        """Deprecated: the attribute ``key``; KeyError where it is None or unknown."""
        value = self._lookup(key)
        if value is None:
            raise KeyError(key)
        return value

    def __contains__(self, key: str) -> bool:
        """Deprecated: whether the attribute ``key`` exists and is set (not None)."""
        return self._lookup(key) is not None


def stage_durations(sigma: np.ndarray, x: np.ndarray,
                    ddsigma: np.ndarray | None = None) -> np.ndarray:
    """Duration [s] of each stage, shape (K,) (see the module notes).

    Args:
        sigma: Knots, shape (K+1,).
        x: σ̇² at the knots [1/s²], shape (K+1,).
        ddsigma: σ̈ at the start and end of each stage [1/s²], shape (K, 2); None for
            stages of constant σ̈.
    """
    h = np.diff(sigma)
    root = np.sqrt(np.maximum(x, 0.0))
    b = 0.5 * (root[:-1] + root[1:])
    a = np.zeros_like(h) if ddsigma is None else (ddsigma[:, 0] - ddsigma[:, 1]) / 12.0
    with np.errstate(divide="ignore", invalid="ignore"):
        # a T² + b T = h, the root that tends to h / b as a → 0, in a stable form
        disc = np.sqrt(np.maximum(b * b + 4.0 * a * h, 0.0))
        out = 2.0 * h / (b + disc)
    return np.where(np.isfinite(out) & (out >= 0), out, np.inf)


def stage_times(sigma: np.ndarray, x: np.ndarray,
                ddsigma: np.ndarray | None = None) -> np.ndarray:
    """Time at each knot [s], shape (K+1,) (see :func:`stage_durations`)."""
    return np.concatenate(([0.0], np.cumsum(stage_durations(sigma, x, ddsigma))))


@dataclass(frozen=True)
class PhaseSolution:
    """A time scaling as knots of (σ, σ̇²), with stages of the kinds of the module notes.

    Attributes:
        method: Name of the method that produced it.
        sigma: Knots, shape (K+1,), from 0 to 1.
        x: σ̇² at the knots [1/s²], shape (K+1,).
        u: Mean σ̈ of each stage, (x_{k+1} − x_k) / 2Δσ_k [1/s²], shape (K,): the stage's σ̈
            when ``ddsigma`` is None.
        controllable: The controllable sets [x_lo, x_hi] at the knots, shape (K+1, 2),
            where the method computes them (reachability), else None.
        max_velocity: The largest admissible σ̇² at the knots (the maximum-velocity curve),
            shape (K+1,), where the method computes it, else None.
        info: How it was found (:class:`SolutionInfo`: slowdown, method, the solver's
            figures).
        ddsigma: σ̈ at the start and end of each stage [1/s²], shape (K, 2), for quintic
            stages; None for stages of constant σ̈.
    """

    method: str
    sigma: np.ndarray
    x: np.ndarray
    u: np.ndarray
    controllable: np.ndarray | None = None
    max_velocity: np.ndarray | None = None
    info: SolutionInfo = field(default_factory=SolutionInfo, compare=False)
    ddsigma: np.ndarray | None = None

    @property
    def t(self) -> np.ndarray:
        """Time at the knots [s], shape (K+1,)."""
        return stage_times(self.sigma, self.x, self.ddsigma)

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return float(self.t[-1])

    @property
    def stage_ddsigma(self) -> np.ndarray:
        """σ̈ at the start and end of each stage [1/s²], shape (K, 2)."""
        if self.ddsigma is not None:
            return self.ddsigma
        return np.stack((self.u, self.u), axis=1)

    def slowed(self, factor: float) -> PhaseSolution:
        """The same path motion, every time stretched by ``factor`` ≥ 1.

        σ̇ → σ̇ / k and σ̈ → σ̈ / k²: each stage takes k times as long.
        """
        k2 = factor * factor
        return PhaseSolution(self.method, self.sigma, self.x / k2, self.u / k2,
                             self.controllable, self.max_velocity, self.info,
                             None if self.ddsigma is None else self.ddsigma / k2)

    def with_info(self, **changes) -> PhaseSolution:
        """The same solution with the fields ``changes`` of its :class:`SolutionInfo` set."""
        return dataclasses.replace(self, info=dataclasses.replace(self.info, **changes))

    def state_at(self, t: np.ndarray, stage: np.ndarray | None = None
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """σ, σ̇, σ̈ at times ``t`` [s] in [0, duration], and the stage of each, shape (N,).

        Args:
            t: Times [s], shape (N,).
            stage: The stage of each time, shape (N,); None: located right-continuously
                (a knot's instant belongs to the stage that starts there). The last
                instant is the last knot exactly.
        """
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tk, sk = self.t, self.sigma
        xk = np.maximum(self.x, 0.0)
        k = np.searchsorted(tk, t, side="right") - 1 if stage is None else np.asarray(stage)
        k = np.clip(k, 0, len(sk) - 2)
        tau = np.maximum(t - tk[k], 0.0)
        v0 = np.sqrt(xk[k])
        if self.ddsigma is None:
            u = self.u[k]
            sigma = sk[k] + v0 * tau + 0.5 * u * tau**2
            dsigma = v0 + u * tau
            ddsigma = u.copy()
        else:
            sigma, dsigma, ddsigma = _quartic(sk[k], v0, np.sqrt(xk[k + 1]),
                                              self.ddsigma[k, 0], self.ddsigma[k, 1],
                                              tk[k + 1] - tk[k], tau)
        sigma = np.clip(sigma, sk[k], sk[k + 1])
        dsigma = np.maximum(dsigma, 0.0)
        end = t >= tk[-1]
        sigma[end], dsigma[end] = sk[-1], np.sqrt(xk[-1])
        if self.ddsigma is not None:
            ddsigma[end] = self.ddsigma[-1, 1]
        return sigma, dsigma, ddsigma, k


def _quartic(s0, v0, v1, a0, a1, T, tau):
    """σ, σ̇, σ̈ at τ of the stage whose σ̇ is the cubic Hermite of (v0, a0) and (v1, a1)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        dv = v1 - v0
        p = np.where(T > 0, (3.0 * dv - (2.0 * a0 + a1) * T) / T**2, 0.0)
        q = np.where(T > 0, (-2.0 * dv + (a0 + a1) * T) / T**3, 0.0)
    p = np.where(np.isfinite(p), p, 0.0)
    q = np.where(np.isfinite(q), q, 0.0)
    dsigma = v0 + tau * (a0 + tau * (p + tau * q))
    sigma = s0 + tau * (v0 + tau * (0.5 * a0 + tau * (p / 3.0 + tau * 0.25 * q)))
    ddsigma = a0 + tau * (2.0 * p + tau * 3.0 * q)
    return sigma, dsigma, ddsigma
