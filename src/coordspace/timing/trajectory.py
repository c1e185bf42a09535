"""The trajectory pair: both robots' motion in time along the coordination curve.

Built from a :class:`~coordspace.timing.solution.PhaseSolution` (constant σ̈ between knots)
and the :class:`~coordspace.timing.system.CoupledSystem`; ``at_time`` evaluates that exact
motion anywhere, ``audit`` checks every limit on a dense resampling in continuous time.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from coordspace.curves import Curve
from coordspace.defaults import EXPORT_RATE_HZ
from coordspace.exceptions import ModelError
from coordspace.robots.motion import RobotMotion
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

__all__ = ["AUDIT_PER_STAGE", "PEAK_BAND", "RobotMotion", "Trajectory", "TrajectorySample"]

#: Instants per stage at which the audit checks the limits. Inside a stage the constraint
#: values vary smoothly (σ̈ is constant or quadratic in time there), so the largest ratio
#: found this way is within a fraction of a percent of the excess itself of the largest
#: between the samples: on the demo the largest ratio at 4, 16 and 64 instants per stage
#: agrees to 1 % of the excess (which is ~1e-7).
AUDIT_PER_STAGE = 8
#: A ratio within this of 1 somewhere in a stage is searched for its peak inside the stage.
PEAK_BAND = 0.01


def _vertex(y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Vertex of the parabola through (−1, y0), (0, y1), (1, y2) per row of ``y`` (E, 3).

    Returns:
        Its abscissa, clipped to [−1, 1] (NaN where the parabola has no maximum), and its
        value.
    """
    curvature = y[:, 0] - 2.0 * y[:, 1] + y[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        offset = np.where(curvature < 0, 0.5 * (y[:, 0] - y[:, 2]) / curvature, np.nan)
    offset = np.clip(offset, -1.0, 1.0)
    peak = y[:, 1] + offset * (y[:, 2] - y[:, 0]) / 2 + 0.5 * curvature * offset**2
    return offset, np.where(np.isfinite(offset), peak, -np.inf)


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
        robots.append(RobotMotion(system.limits.names[r], smp.s[:, r], smp.q[:, cols],
                                  dq[:, cols], ddq[:, cols], tau[:, cols],
                                  ds=smp.ds[:, r] * dsigma))
        start += n
    ratios = constraint_ratios(smp, system.limits, dsigma, ddsigma)
    return TrajectorySample(t, sigma, dsigma, ddsigma, tuple(robots), ratios)


@dataclass(frozen=True)
class Trajectory:
    """The minimum-time trajectory pair along a coordination curve.

    Attributes:
        method: The time-scaling method.
        curve: The coordination curve (a :class:`~coordspace.curves.Curve`; its name is
            ``curve.label``).
        solution: The phase-plane solution (knots of σ, σ̇², σ̈).
        knots: Both robots at the solution's knots.
    """

    method: str
    curve: Curve = field(compare=False)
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
        out = cls(solution.method, system.curve, solution, knots, system)
        out._cache["right"] = sample
        return out

    def knot_sample(self, side: str = "right") -> SystemSample:
        """The coupled system at the knots, from the ``"right"`` or the ``"left"``."""
        if side not in self._cache:
            self._cache[side] = self.system.evaluate(self.solution.sigma, side=side)
        return self._cache[side]

    def with_info(self, **changes) -> Trajectory:
        """The same motion with the fields ``changes`` of its solution's info set.

        The info does not enter the motion, so what was computed (the system at the knots,
        the audit's states and reports) is carried over.
        """
        out = dataclasses.replace(self, solution=self.solution.with_info(**changes))
        out._cache.update(self._cache)
        return out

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

    def sample(self, rate_hz: float = EXPORT_RATE_HZ) -> TrajectorySample:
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

    def audit_states(self, per_stage: int = AUDIT_PER_STAGE
                     ) -> tuple[AuditStates, ...]:
        """The states the audit checks: in the stages, at their ends, at Coulomb turns.

        Returns:
            The motion at ``per_stage`` instants evenly spread in time over every stage
            (its start included); at the end of every stage, seen from that stage (its σ̈
            and the left-hand coefficients, which differ from the next stage's at
            breakpoints); and just before and just after each instant inside a stage where
            a joint with Coulomb friction reverses (:meth:`_turn_states`: its friction torque
            jumps by twice its value there, and the torque is largest on one side of the
            jump, which evenly spread instants miss); and at the peak of every ratio within
            1 % of its limit that peaks inside a stage (:meth:`_peak_states`: long stages,
            dynamic programming's, bend between the evenly spread instants).
        """
        key = ("states", per_stage)
        if key in self._cache:
            return self._cache[key]
        tk, sol = self.t, self.solution
        frac = np.arange(per_stage) / per_stage
        t = (tk[:-1, None] + np.diff(tk)[:, None] * frac[None, :]).ravel()
        sigma, dsigma, ddsigma, stage = sol.state_at(t)
        inner = AuditStates(t, self.system.evaluate(sigma), dsigma, ddsigma)
        ends = AuditStates(tk[1:], self.knot_sample("left").take(slice(1, None)),
                           self.knots.dsigma[1:], sol.stage_ddsigma[:, 1])
        self._cache[key] = (inner, ends, self._turn_states(inner, stage),
                            self._peak_states(inner, ends, per_stage))
        return self._cache[key]

    def _peak_states(self, inner: AuditStates, ends: AuditStates,
                     per_stage: int) -> AuditStates:
        """States at the interior peaks of the ratios near their limits, stage by stage.

        Per stage and constraint whose largest ratio over the stage's evenly spread instants
        (and its end) lies within :data:`PEAK_BAND` of 1: the vertex of the parabola through
        the largest and its neighbours, where that predicts a higher ratio, then the vertex
        of the parabola through three instants a quarter of the spacing apart around it.
        Both vertices are returned (a smooth peak is found to ~1e-6 of its height).
        """
        none = inner.take(np.zeros(0, dtype=int))
        tk, limits = self.t, self.system.limits
        stages = len(tk) - 1
        if per_stage < 2 or stages < 1:
            return none
        ratio = np.concatenate((inner.ratios(limits).ratio.reshape(stages, per_stage, -1),
                                ends.ratios(limits).ratio[:, None, :]), axis=1)
        top = ratio.argmax(axis=1)  # (K, C)
        k, col = np.nonzero(ratio.max(axis=1) >= 1.0 - PEAK_BAND)
        if not k.size:
            return none
        i = np.clip(top[k, col], 1, per_stage - 1)
        y = ratio[k[:, None], i[:, None] + np.arange(-1, 2), col[:, None]]  # (E, 3)
        spacing = np.diff(tk)[k] / per_stage
        offset, peak = _vertex(y)
        keep = np.isfinite(offset) & (peak > y.max(axis=1))
        if not np.any(keep):
            return none
        k, col, spacing = k[keep], col[keep], spacing[keep]
        end = tk[k + 1]
        first = np.clip(tk[k] + (i[keep] + offset[keep]) * spacing, tk[k], end)
        around = np.clip(first[:, None] + np.array([-0.25, 0.0, 0.25]) * spacing[:, None],
                         tk[k, None], end[:, None])
        states = self._states_at(around.ravel(), np.repeat(k, 3))
        y = states.ratios(limits).ratio.reshape(len(k), 3, -1)[np.arange(len(k)), :, col]
        offset, _ = _vertex(y)
        second = np.clip(first + np.nan_to_num(offset) * spacing / 4, tk[k], end)
        return self._states_at(np.concatenate((first, second)), np.concatenate((k, k)))

    def _states_at(self, t: np.ndarray, stage: np.ndarray) -> AuditStates:
        """The motion at instants ``t`` of the given stages, as audit states.

        The system is evaluated with each stage's own coefficients: σ at most one step
        below the stage's end (a breakpoint, where the next piece's coefficients begin).
        """
        sigma, dsigma, ddsigma, _ = self.solution.state_at(t, stage=stage)
        own = np.minimum(sigma, np.nextafter(self.solution.sigma[stage + 1], -np.inf))
        return AuditStates(t, self.system.evaluate(np.maximum(own, 0.0)), dsigma, ddsigma)

    def _turn_states(self, inner: AuditStates, stage: np.ndarray) -> AuditStates:
        """States on both sides of each reversal of a joint with Coulomb friction.

        Between two consecutive instants of ``inner`` (and the last one and the end) where
        such a joint's velocity changes sign, the instant is bisected in time within the
        stage to ~1e-15 of the stage's length; both bracketing instants are returned.
        """
        friction = np.concatenate([np.asarray(arm.coulomb_friction, dtype=float)
                                   for arm in self.system.arms])
        columns = np.flatnonzero(friction > 0)
        none = inner.take(np.zeros(0, dtype=int))
        if not columns.size or len(inner.t) < 1:
            return none
        sol, tk = self.solution, self.t
        end = self.system.evaluate(np.array([sol.sigma[-1]]), side="left")
        t = np.append(inner.t, tk[-1])
        stage = np.append(stage, len(tk) - 2)
        sign = np.sign(np.concatenate((inner.sample.dq[:, columns], end.dq[:, columns])))
        pair, joint = np.nonzero(sign[:-1] * sign[1:] < 0)
        if not pair.size:
            return none
        k = stage[pair]
        lo, hi = t[pair], np.minimum(t[pair + 1], tk[k + 1])
        start = sign[pair, joint]
        col = columns[joint]
        for _ in range(52):
            middle = 0.5 * (lo + hi)
            dq = self._states_at(middle, k).sample.dq[np.arange(len(k)), col]
            same = np.sign(dq) == start
            lo, hi = np.where(same, middle, lo), np.where(same, hi, middle)
        return self._states_at(np.concatenate((lo, hi)), np.concatenate((k, k)))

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
        each stage weighs its duration. The ratios are those of the method's own motion,
        before the uniform stretch k of ``solution.info.time_stretch`` (σ̇ k, σ̈ k²):
        after it a torque the method drove at its limit sits ~2(k − 1) below it, which the
        report gives as ``shortfall``. A motion slowed down by other means (e.g.
        :meth:`slowed`) keeps the stretch of the method's, so it is not counted as saturated.
        """
        sol, knots, limits = self.solution, self.knots, self.system.limits
        k = max(float(sol.info.time_stretch), 1.0)
        stage = sol.stage_ddsigma
        starts = self.knot_sample("right").take(slice(None, -1))
        ends = self.knot_sample("left").take(slice(1, None))
        kinds = np.array(knots.ratios.kinds)
        torque_columns = kinds == "torque"
        near, exported = [], []
        for sample, dsigma, ddsigma in ((starts, knots.dsigma[:-1], stage[:, 0]),
                                        (ends, knots.dsigma[1:], stage[:, 1])):
            method = constraint_ratios(sample, limits, dsigma * k, ddsigma * k * k).ratio
            near.append(method >= 1.0 - tolerance)
            ratio = constraint_ratios(sample, limits, dsigma, ddsigma).ratio
            exported.append(ratio[:, torque_columns].max(axis=1, initial=0.0))
        at = near[0] | near[1]
        torque = at[:, torque_columns].any(axis=1)
        velocity = at[:, (kinds == "velocity") | (kinds == "path_speed")].any(axis=1) & ~torque
        w = np.diff(knots.t) / self.duration
        best = np.maximum(exported[0], exported[1])[torque]
        shortfall = float(max(0.0, 1.0 - best.min())) if best.size else 0.0
        return SaturationReport(float(w[torque].sum()), float(w[velocity].sum()),
                                float(w[~torque & ~velocity].sum()), tolerance, k, shortfall)
