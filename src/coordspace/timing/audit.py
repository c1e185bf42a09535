"""Every limit of a motion along the curve as a ratio to its bound; audits and saturation.

A ratio ≤ 1 means the limit holds: τ / τ_upper for positive torque (τ / τ_lower for negative),
with the torque–speed line applied, |q̇| / v_max, L_r ṡ_r / V_r, q̈ / a_max.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.timing.continuity import ContinuityReport
from coordspace.timing.system import SystemLimits, SystemSample

__all__ = [
    "AuditReport",
    "AuditStates",
    "ConstraintRatios",
    "SaturationReport",
    "audit_report",
    "constraint_ratios",
    "worst_ratio",
]

KINDS = ("torque", "velocity", "path_speed", "acceleration")


def _ratio(value: np.ndarray, lower: np.ndarray, upper: np.ndarray) -> np.ndarray:
    """value / upper where positive, value / lower where negative (0 for infinite bounds)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(value > 0, value / upper, np.where(value < 0, value / lower, 0.0))


@dataclass(frozen=True)
class ConstraintRatios:
    """Ratios of every constraint at N instants.

    Attributes:
        names: One name per constraint column, e.g. "torque of joint 1 of robot 2 (right)".
        kinds: "torque", "velocity", "path_speed" or "acceleration" per column.
        ratio: value / bound on the side it lies, shape (N, C); > 1 is a violation.
        values: The constrained quantity itself (N·m, rad/s, m/s, rad/s²), shape (N, C).
    """

    names: tuple[str, ...]
    kinds: tuple[str, ...]
    ratio: np.ndarray
    values: np.ndarray

    def max_by_kind(self) -> dict[str, float]:
        """Largest ratio of each kind (0 where the kind has no constraint)."""
        kinds = np.array(self.kinds)
        return {k: float(self.ratio[:, kinds == k].max(initial=0.0)) for k in KINDS}


def constraint_ratios(
    sample: SystemSample, limits: SystemLimits, dsigma: np.ndarray, ddsigma: np.ndarray
) -> ConstraintRatios:
    """All constraint ratios at the states (σ, σ̇, σ̈) of ``sample``.

    Args:
        sample: The system at the instants' σ.
        limits: The limits.
        dsigma: σ̇ [1/s], shape (N,).
        ddsigma: σ̈ [1/s²], shape (N,).
    """
    dsigma = np.asarray(dsigma, dtype=float)
    ddsigma = np.asarray(ddsigma, dtype=float)
    m = sample.q.shape[1]
    tau = sample.torque(ddsigma, dsigma)
    dq_dt = sample.dq * dsigma[:, None]
    ddq_dt = sample.dq * ddsigma[:, None] + sample.ddq * dsigma[:, None] ** 2
    tl, tu = limits.torque_bounds(dq_dt)
    cols = [_ratio(tau, tl, tu),
            _ratio(dq_dt, limits.velocity_lower, limits.velocity_upper)]
    values = [tau, dq_dt]
    names = [f"torque of {limits.joint_name(k)}" for k in range(m)]
    names += [f"velocity of {limits.joint_name(k)}" for k in range(m)]
    kinds = ["torque"] * m + ["velocity"] * m
    speed = limits.path_length * sample.ds * dsigma[:, None]
    with np.errstate(divide="ignore", invalid="ignore"):
        cols.append(np.where(np.isfinite(limits.path_speed), speed / limits.path_speed, 0.0))
    values.append(speed)
    names += [f"path speed of robot {r + 1} ({limits.names[r]})" for r in range(2)]
    kinds += ["path_speed"] * 2
    if limits.has_acceleration:
        cols.append(_ratio(ddq_dt, limits.acceleration_lower, limits.acceleration_upper))
        values.append(ddq_dt)
        names += [f"acceleration of {limits.joint_name(k)}" for k in range(m)]
        kinds += ["acceleration"] * m
    return ConstraintRatios(tuple(names), tuple(kinds), np.concatenate(cols, axis=1),
                            np.concatenate(values, axis=1))


@dataclass(frozen=True)
class AuditReport:
    """A dense, continuous-time check of every limit.

    Attributes:
        max_ratio: Largest ratio of any constraint to its limit.
        constraint: Name of that constraint.
        time: When it occurs [s].
        max_torque_ratio: Largest torque ratio.
        max_velocity_ratio: Largest joint velocity ratio.
        max_path_speed_ratio: Largest path-speed ratio.
        max_acceleration_ratio: Largest joint acceleration ratio (0 without such limits).
        samples: Number of instants checked.
        tolerance: Relative excess allowed.
        continuity: Velocity jumps at the knots and velocities at the paths' corners (None
            when not checked).
    """

    max_ratio: float
    constraint: str
    time: float
    max_torque_ratio: float
    max_velocity_ratio: float
    max_path_speed_ratio: float
    max_acceleration_ratio: float
    samples: int
    tolerance: float
    continuity: ContinuityReport | None = None

    @property
    def limits_passed(self) -> bool:
        """Whether no limit is exceeded by more than the tolerance."""
        return self.max_ratio <= 1.0 + self.tolerance

    @property
    def passed(self) -> bool:
        """Whether every limit holds and no joint velocity jumps."""
        return self.limits_passed and (self.continuity is None or self.continuity.passed)

    @property
    def failures(self) -> tuple[str, ...]:
        """One line per failed check (empty when the audit passes)."""
        out = []
        if not self.limits_passed:
            out.append(f"{self.constraint} exceeds its limit: ratio {self.max_ratio:.12g} at "
                       f"t = {self.time:.6f} s (tolerance {self.tolerance:g})")
        if self.continuity is not None:
            out += list(self.continuity.failures)
        return tuple(out)

    def __str__(self) -> str:
        verdict = "passed" if self.passed else "FAILED"
        text = (f"audit {verdict}: largest ratio {self.max_ratio:.12f} ({self.constraint} at "
                f"t = {self.time:.4f} s) over {self.samples} instants; torque "
                f"{self.max_torque_ratio:.9f}, velocity {self.max_velocity_ratio:.6f}, path "
                f"speed {self.max_path_speed_ratio:.6f}")
        c = self.continuity
        if c is not None:
            jump = 0.0 if c.jump is None else c.jump.size
            rest = 0.0 if c.corner is None else c.corner.size
            text += (f"; velocity jumps ≤ {jump:.3g} rad/s at {c.knots} knots, at {c.corners} "
                     f"corner(s) ≤ {rest:.3g} rad/s")
        if not self.passed:
            text += "; " + "; ".join(self.failures)
        return text


@dataclass(frozen=True)
class AuditStates:
    """States (σ, σ̇, σ̈) of a motion at instants, with the system there.

    Attributes:
        t: Instants [s], shape (N,).
        sample: The coupled system at the instants' σ.
        dsigma: σ̇ [1/s], shape (N,).
        ddsigma: σ̈ [1/s²], shape (N,).
    """

    t: np.ndarray
    sample: SystemSample
    dsigma: np.ndarray
    ddsigma: np.ndarray

    def take(self, index: np.ndarray) -> AuditStates:
        """The states at some of the instants (an index or a boolean mask over N)."""
        return AuditStates(self.t[index], self.sample.take(index), self.dsigma[index],
                           self.ddsigma[index])

    def slowed(self, factor: float) -> AuditStates:
        """The same states on the motion slowed down by ``factor`` (t·k, σ̇/k, σ̈/k²)."""
        return AuditStates(self.t * factor, self.sample, self.dsigma / factor,
                           self.ddsigma / factor**2)

    def ratios(self, limits: SystemLimits, stretch: float = 1.0) -> ConstraintRatios:
        """Every constraint's ratio, with time stretched by ``stretch`` (σ̇/k, σ̈/k²)."""
        return constraint_ratios(self.sample, limits, self.dsigma / stretch,
                                 self.ddsigma / stretch**2)


def worst_ratio(states: tuple[AuditStates, ...], limits: SystemLimits,
                stretch: float = 1.0) -> float:
    """The largest constraint ratio over several sets of states."""
    return max(float(s.ratios(limits, stretch).ratio.max(initial=0.0)) for s in states)


def audit_report(system, states: tuple[AuditStates, ...], tolerance: float,
                 continuity: ContinuityReport | None = None) -> AuditReport:
    """The :class:`AuditReport` of the states (and of a continuity check)."""
    best = None
    kinds: dict[str, float] = {}
    count = 0
    for part in states:
        r = part.ratios(system.limits)
        count += len(part.t)
        for kind, value in r.max_by_kind().items():
            kinds[kind] = max(kinds.get(kind, 0.0), value)
        if r.ratio.size:
            i, j = np.unravel_index(int(np.argmax(r.ratio)), r.ratio.shape)
            if best is None or r.ratio[i, j] > best[0]:
                best = (float(r.ratio[i, j]), r.names[j], float(part.t[i]))
    ratio, name, t = best if best is not None else (0.0, "", 0.0)
    return AuditReport(ratio, name, t, kinds["torque"], kinds["velocity"],
                       kinds["path_speed"], kinds["acceleration"], count, tolerance,
                       continuity)


@dataclass(frozen=True)
class SaturationReport:
    """How often the paper's claim "at any time one joint is saturated" holds.

    Counted on the method's own motion, before the uniform stretch by k that made it meet
    every limit between its knots (``solution.info.time_stretch``, see
    :func:`~coordspace.timing.timescale.least_slowdown`): a stretch by k scales the dynamic
    part of every torque by 1/k², so a torque the method put on its limit sits about
    2(k − 1) below it in the exported motion (``shortfall`` says how far, exactly).

    Attributes:
        torque_saturated: Fraction of the time with at least one torque at its limit.
        velocity_limited: Fraction with no torque saturated but a velocity or path-speed
            limit active (the claim does not hold on such arcs).
        neither: Fraction with no limit active at all.
        tolerance: Relative distance to a limit that counts as "at it", before the stretch.
        stretch: The method's stretch k ≥ 1 undone for the count (1: none).
        shortfall: How far below its limit the exported motion's largest torque ratio lies
            at worst on the stages counted as saturated (≤ ``tolerance`` without a stretch).
    """

    torque_saturated: float
    velocity_limited: float
    neither: float
    tolerance: float
    stretch: float = 1.0
    shortfall: float = 0.0
