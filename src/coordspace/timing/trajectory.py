"""The trajectory pair: both robots' motion in time along the coordination curve.

Built from a :class:`~coordspace.timing.solution.PhaseSolution` (constant σ̈ between knots)
and the :class:`~coordspace.timing.system.CoupledSystem`; ``at_time`` evaluates that exact
motion anywhere, ``audit`` checks every limit on a dense resampling in continuous time.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.timing.audit import (
    AuditReport,
    AuditStates,
    ConstraintRatios,
    SaturationReport,
    audit_report,
    constraint_ratios,
)
from coordspace.timing.continuity import velocity_continuity
from coordspace.timing.solution import PhaseSolution
from coordspace.timing.system import CoupledSystem, SystemSample

__all__ = ["AUDIT_PER_STAGE", "RobotMotion", "Trajectory", "TrajectorySample"]

#: Instants per stage at which the audit checks the limits. Inside a stage the constraint
#: values vary smoothly (σ̈ is constant or quadratic in time there), so the largest ratio
#: found this way is within a fraction of a percent of the excess itself of the largest
#: between the samples: on the demo the largest ratio at 4, 16 and 64 instants per stage
#: agrees to 1 % of the excess (which is ~1e-7).
AUDIT_PER_STAGE = 8


@dataclass(frozen=True)
class RobotMotion:
    """One robot's motion at N instants (time-major).

    Attributes:
        name: The robot's name.
        s: Path parameter, shape (N,).
        ds: ṡ [1/s], shape (N,).
        q: Joint angles [rad], shape (N, n).
        dq: Joint velocities [rad/s], shape (N, n).
        ddq: Joint accelerations [rad/s²], shape (N, n).
        tau: Joint torques [N m], shape (N, n).
    """

    name: str
    s: np.ndarray
    ds: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray


@dataclass(frozen=True)
class TrajectorySample:
    """Both robots at N instants.

    Attributes:
        t: Time [s], shape (N,).
        sigma: Curve parameter σ, shape (N,).
        dsigma: σ̇ [1/s], shape (N,).
        ddsigma: σ̈ [1/s²], shape (N,).
        robots: Robot 1's and robot 2's motion.
        ratios: Every constraint's ratio to its limit at these instants.
    """

    t: np.ndarray
    sigma: np.ndarray
    dsigma: np.ndarray
    ddsigma: np.ndarray
    robots: tuple[RobotMotion, RobotMotion]
    ratios: ConstraintRatios = field(repr=False)


def _motion(system: CoupledSystem, t, sigma, dsigma, ddsigma,
            sample: SystemSample | None = None) -> TrajectorySample:
    smp = system.evaluate(sigma) if sample is None else sample
    tau = smp.torque(ddsigma, dsigma)
    dq = smp.dq * dsigma[:, None]
    ddq = smp.dq * ddsigma[:, None] + smp.ddq * dsigma[:, None] ** 2
    robots = []
    start = 0
    for r, n in enumerate(system.n_joints):
        cols = slice(start, start + n)
        robots.append(RobotMotion(system.limits.names[r], smp.s[:, r], smp.ds[:, r] * dsigma,
                                  smp.q[:, cols], dq[:, cols], ddq[:, cols], tau[:, cols]))
        start += n
    ratios = constraint_ratios(smp, system.limits, dsigma, ddsigma)
    return TrajectorySample(t, sigma, dsigma, ddsigma, tuple(robots), ratios)


@dataclass(frozen=True)
class Trajectory:
    """The minimum-time trajectory pair along a coordination curve.

    Attributes:
        method: The time-scaling method.
        curve: Label of the coordination curve.
        solution: The phase-plane solution (knots of σ, σ̇², σ̈).
        knots: Both robots at the solution's knots.
    """

    method: str
    curve: str
    solution: PhaseSolution
    knots: TrajectorySample
    system: CoupledSystem = field(repr=False, compare=False)
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @classmethod
    def from_solution(cls, system: CoupledSystem, solution: PhaseSolution,
                      knot_sample: SystemSample | None = None) -> Trajectory:
        """The trajectory of ``solution`` on ``system``.

        Args:
            system: The coupled system.
            solution: The time scaling.
            knot_sample: ``system.evaluate(solution.sigma)``, when already computed.
        """
        t = solution.t
        x = np.maximum(solution.x, 0.0)
        stage = solution.stage_ddsigma
        ddsigma = np.append(stage[:, 0], stage[-1, 1])
        sample = system.evaluate(solution.sigma) if knot_sample is None else knot_sample
        knots = _motion(system, t, solution.sigma, np.sqrt(x), ddsigma, sample)
        curve = system.curve
        label = curve.label if hasattr(curve, "label") else str(curve)
        out = cls(solution.method, label, solution, knots, system)
        out._cache["right"] = sample
        return out

    def knot_sample(self, side: str = "right") -> SystemSample:
        """The coupled system at the knots, from the ``"right"`` or the ``"left"``."""
        if side not in self._cache:
            self._cache[side] = self.system.evaluate(self.solution.sigma, side=side)
        return self._cache[side]

    def slowed(self, factor: float) -> Trajectory:
        """The same motion along the curve with every time stretched by ``factor`` ≥ 1.

        What depends only on σ (the system at the knots, the audit's states) is carried
        over rather than evaluated again.
        """
        out = Trajectory.from_solution(self.system, self.solution.slowed(factor),
                                       self.knot_sample("right"))
        for key, value in self._cache.items():
            if key == "left":
                out._cache[key] = value
            elif isinstance(key, tuple) and key[0] == "states":
                out._cache[key] = tuple(part.slowed(factor) for part in value)
        return out

    @property
    def duration(self) -> float:
        """Total time [s]."""
        return float(self.knots.t[-1])

    @property
    def t(self) -> np.ndarray:
        """Time at the knots [s], shape (K+1,)."""
        return self.knots.t

    @property
    def robots(self) -> tuple[RobotMotion, RobotMotion]:
        """Both robots at the knots."""
        return self.knots.robots

    def at_time(self, t: np.ndarray) -> TrajectorySample:
        """The solver's exact motion at times ``t`` [s] in [0, duration], shape (N,)."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        duration = self.duration
        if np.any(~np.isfinite(t)) or np.any(t < 0) or np.any(t > duration * (1 + 1e-12)):
            raise ModelError("t", t[(t < 0) | (t > duration) | ~np.isfinite(t)][0],
                             f"must lie in [0, {duration:.6g}] s")
        sigma, dsigma, ddsigma, _ = self.solution.state_at(t)
        return _motion(self.system, t, sigma, dsigma, ddsigma)

    def sample(self, rate_hz: float = 1000.0) -> TrajectorySample:
        """The motion at ``rate_hz`` from t = 0, with a last row at t = duration."""
        if not (np.isfinite(rate_hz) and rate_hz > 0):
            raise ModelError("rate_hz", rate_hz, "must be > 0 [Hz]")
        duration = self.duration
        t = np.arange(0.0, duration, 1.0 / rate_hz)
        if duration - t[-1] > 1e-12 * max(duration, 1.0):
            t = np.append(t, duration)
        else:
            t[-1] = duration
        return self.at_time(t)

    def dense(self, per_stage: int = 16) -> TrajectorySample:
        """The motion at ``per_stage`` instants evenly spread in time over every stage."""
        tk = self.knots.t
        frac = np.arange(per_stage) / per_stage
        t = (tk[:-1, None] + np.diff(tk)[:, None] * frac[None, :]).ravel()
        return self.at_time(np.append(t, tk[-1]))

    def active_limits(self, tolerance: float = 1e-6) -> tuple[tuple[str, ...], np.ndarray]:
        """Which limits are active (ratio ≥ 1 − tolerance) at each knot.

        Returns:
            The constraint names and a boolean array of shape (K+1, C).
        """
        r = self.knots.ratios
        return r.names, r.ratio >= 1.0 - tolerance

    def audit_states(self, per_stage: int = AUDIT_PER_STAGE) -> tuple[AuditStates, AuditStates]:
        """The states the audit checks: inside every stage, and at every stage's end.

        Returns:
            The motion at ``per_stage`` instants evenly spread in time over every stage
            (its start included), and at the end of every stage, seen from that stage
            (its σ̈ and the left-hand coefficients, which differ from the next stage's at
            breakpoints).
        """
        key = ("states", per_stage)
        if key in self._cache:
            return self._cache[key]
        tk, sol = self.t, self.solution
        frac = np.arange(per_stage) / per_stage
        t = (tk[:-1, None] + np.diff(tk)[:, None] * frac[None, :]).ravel()
        sigma, dsigma, ddsigma, _ = sol.state_at(t)
        inner = AuditStates(t, self.system.evaluate(sigma), dsigma, ddsigma)
        ends = AuditStates(tk[1:], self.knot_sample("left").take(slice(1, None)),
                           self.knots.dsigma[1:], sol.stage_ddsigma[:, 1])
        self._cache[key] = (inner, ends)
        return inner, ends

    def audit(self, per_stage: int = AUDIT_PER_STAGE, tolerance: float = 1e-9) -> AuditReport:
        """Check every limit in continuous time, and that no joint velocity jumps.

        Limits are checked on a dense resampling of the exact motion (``per_stage`` instants
        per stage and every stage's end); velocity continuity at every knot and every
        corner of the paths (:func:`~coordspace.timing.continuity.velocity_continuity`).
        """
        key = ("audit", per_stage, tolerance)
        if key not in self._cache:
            self._cache[key] = audit_report(self.system, self.audit_states(per_stage),
                                            tolerance, velocity_continuity(self))
        return self._cache[key]

    def saturation(self, tolerance: float = 1e-6) -> SaturationReport:
        """Fractions of the time with a torque saturated, only a velocity limit, or neither.

        A stage (between two knots) counts as saturated when a torque is at its limit
        (ratio ≥ 1 − tolerance) at its start or its end, both taken with the stage's σ̈;
        each stage weighs its duration.
        """
        sol, knots = self.solution, self.knots
        end = constraint_ratios(self.knot_sample("left").take(slice(1, None)),
                                self.system.limits, knots.dsigma[1:], sol.stage_ddsigma[:, 1])
        start = knots.ratios.ratio[:-1]
        near = (start >= 1.0 - tolerance) | (end.ratio >= 1.0 - tolerance)
        kinds = np.array(end.kinds)
        torque = near[:, kinds == "torque"].any(axis=1)
        velocity = near[:, (kinds == "velocity") | (kinds == "path_speed")].any(axis=1) & ~torque
        w = np.diff(knots.t) / self.duration
        return SaturationReport(float(w[torque].sum()), float(w[velocity].sum()),
                                float(w[~torque & ~velocity].sum()), tolerance)
