r"""Is each step between two samples physically possible? Dynamics and kinematics per step.

The samples pin the motion down only if each step between them could have been driven by
the motors. For robot r, joint j and step :math:`k \to k+1` (:math:`h = t_{k+1} - t_k`):

**Acceleration range.** At a state :math:`(q, \dot q)` the torque box
:math:`[\tau_{lower}, \tau_{upper}]` (shrunk by the DC-motor torque–speed line
:math:`1 - |\dot q|/\omega_0`, clipped at 0, where the arm has ``no_load_speeds``) allows the
joint accelerations :math:`\ddot q = M(q)^{-1}(\tau - h(q, \dot q))`, with
:math:`h = C(q, \dot q)\dot q + g(q) + \text{friction}(\dot q)` (a joint at rest, q̇ = 0,
has static Coulomb friction anywhere in [−c, c]: its torque box widens by c). Per joint,
that is a linear function of τ over a box, so its range is exact:
:math:`\ddot q_j \in \big[\sum_i \min(W_{ji}\tau^{lo}_i, W_{ji}\tau^{hi}_i) - (Wh)_j,\;
\sum_i \max(\cdot) - (Wh)_j\big]`, :math:`W = M^{-1}`; intersected with the joint's
acceleration limits where the arm has them. It is a relaxation (it ignores the path), so a
correct plan's accelerations lie inside it, usually well inside.

**1. Dynamic consistency.** The mean acceleration :math:`\bar a = (\dot q_{k+1} - \dot
q_k)/h` is the time average of :math:`\ddot q(t) \in [a_{lo}(t), a_{hi}(t)]`, so it lies in
:math:`[\min_t a_{lo}, \max_t a_{hi}]` over the step. The verifier knows the range at the
step's ends; it takes their union :math:`[L, U]`, widened by a tolerance δ that bounds how
far the range can move inside the step: the range is a smooth function of time (except where
a friction sign or the torque–speed clip switches, and then the two ends show both sides),
so it moves by at most its first difference between the ends plus its curvature, whose
interior overshoot of a parabola is :math:`h^2 |a''|/8` while the second difference of the
samples estimates :math:`h^2 |a''|` (a margin of 8):

.. math::

    \delta = \max(|\Delta a_{lo}|, |\Delta a_{hi}|) + \max(|\Delta^2 a_{lo}|,
        |\Delta^2 a_{hi}|) + 10^{-6}\,(U - L),

the last term for rounding (a time-optimal plan sits on its limits to ~1e-13). The step
passes when :math:`L - \delta \le \bar a \le U + \delta`. On the demo at 1000 Hz δ is under
2 % of the range; a velocity jump of 0.5 rad/s in one 1 ms step is 500 rad/s², 10 to 20 times
the range.

**2. Position–velocity consistency.** For any :math:`\ddot q(t) \in [a_{lo}, a_{hi}]` over a
step, the trapezoid rule's error is

.. math::

    \Delta q - h\,\frac{\dot q_k + \dot q_{k+1}}{2} = \int_0^h \ddot q(t_k + u)
        \Big(\frac h2 - u\Big)\,du \in \Big[-\frac{h^2}{8}w, \frac{h^2}{8}w\Big],
    \qquad w = a_{hi} - a_{lo},

(the weight h/2 − u has zero mean; its integral over each half is ±h²/8, and the extremes
take q̈ on the bounds where the weight has either sign). The check uses
:math:`w = U - L + 2\delta` and adds :math:`10^{-12}` rad for rounding (q is stored to 17
digits, a difference carries ~1e-15 rad; the smallest bound at 4000 Hz is ~1e-7 rad). A time
column scaled by 1.05 leaves Δq but stretches h: the residual is 5 % of Δq, ~2.5e-4 rad at
5 rad/s and 1 kHz, against a bound of ~1e-5 rad.

**Sampling.** Both checks hold at any step length, so a file with rows deleted still
describes a possible motion; what it loses is the guarantee between samples that the limit
audit's interpolation tolerance and the drift tolerance assume from the export rate. So no
step may be longer than the export period :math:`1/f` (``rate_hz``) by more than a relative
1e-9 (t is written to 17 digits; ``arange`` rounding is ~1e-16 of t) plus 2e-12 · max(T, 1) s
(the exporter moves a last sample that falls within 1e-12 · max(T, 1) s of the duration T
onto it); shorter steps (the last one, or extra samples) are fine.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.robots.protocol import Robot
from coordspace.verify.plan_file import PlannedMotion

__all__ = [
    "ROUNDING_POSITION",
    "ROUNDING_RANGE",
    "SAMPLING_TOLERANCE",
    "SamplingCheck",
    "StepCheck",
    "StepRanges",
    "StepReport",
    "acceleration_range",
    "check_sampling",
    "check_steps",
    "step_ranges",
]

#: Relative share of the range width added to δ for rounding.
ROUNDING_RANGE = 1e-6
#: Absolute slack of the position–velocity check for rounding of q [rad].
ROUNDING_POSITION = 1e-12
#: How much longer than the export period a step may be (relative).
SAMPLING_TOLERANCE = 1e-9


def acceleration_range(arm: Robot, q: np.ndarray, dq: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    r"""The joint accelerations that the torque limits allow at states (q, q̇), per joint.

    Args:
        arm: The arm (torque limits, torque–speed lines, friction, acceleration limits).
        q: Joint angles [rad], shape (N, n).
        dq: Joint velocities [rad/s], shape (N, n).

    Returns:
        ``(lower, upper)`` [rad/s²], each of shape (N, n): the exact extremes of
        :math:`M(q)^{-1}(\tau - h(q, \dot q))` over the torque box, per joint.
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    dq = np.atleast_2d(np.asarray(dq, dtype=float))
    inverse = np.linalg.inv(arm.mass_matrix(q))  # (N, n, n)
    bias = arm.inverse_dynamics(q, dq, np.zeros_like(q))  # C q̇ + g + friction
    shape = q.shape
    tau_lo = np.broadcast_to(arm.torque_lower, shape)
    tau_hi = np.broadcast_to(arm.torque_upper, shape)
    if arm.no_load_speeds is not None:
        scale = np.clip(1.0 - np.abs(dq) / np.asarray(arm.no_load_speeds), 0.0, None)
        tau_lo, tau_hi = tau_lo * scale, tau_hi * scale
    # at rest, Coulomb friction is static: anywhere in [−c, c] (``bias`` holds 0 for it)
    static = np.where(dq == 0, np.asarray(arm.coulomb_friction), 0.0)
    tau_lo, tau_hi = tau_lo - static, tau_hi + static
    a = inverse * tau_lo[:, None, :]  # W_ji τ_lo_i, (N, j, i)
    b = inverse * tau_hi[:, None, :]
    offset = np.einsum("nji,ni->nj", inverse, bias)
    lower = np.minimum(a, b).sum(axis=2) - offset
    upper = np.maximum(a, b).sum(axis=2) - offset
    if arm.joint_acceleration_limits is not None:
        limits = np.asarray(arm.joint_acceleration_limits, dtype=float)
        lower = np.maximum(lower, limits[:, 0])
        upper = np.minimum(upper, limits[:, 1])
    return lower, upper


@dataclass(frozen=True)
class StepRanges:
    """One robot's allowed accelerations over each step, from the ranges at its ends.

    Attributes:
        lower: Union of the ends' lower bounds, min(a_lo[k], a_lo[k+1]) [rad/s²], (N − 1, n).
        upper: Union of the ends' upper bounds [rad/s²], shape (N − 1, n).
        tolerance: δ, how far the range may move inside the step [rad/s²], (N − 1, n).
    """

    lower: np.ndarray
    upper: np.ndarray
    tolerance: np.ndarray

    @property
    def widened_lower(self) -> np.ndarray:
        """L − δ [rad/s²], shape (N − 1, n)."""
        return self.lower - self.tolerance

    @property
    def widened_upper(self) -> np.ndarray:
        """U + δ [rad/s²], shape (N − 1, n)."""
        return self.upper + self.tolerance

    @property
    def largest_magnitude(self) -> np.ndarray:
        """The largest |q̈| allowed anywhere in the step [rad/s²], shape (N − 1, n)."""
        return np.maximum(np.abs(self.widened_lower), np.abs(self.widened_upper))


def _second_difference(x: np.ndarray) -> np.ndarray:
    """max |Δ²x| at the two samples of each step (0 where undefined), shape (N − 1, n)."""
    d2 = np.zeros_like(x)
    if len(x) >= 3:
        d2[1:-1] = np.abs(x[2:] - 2 * x[1:-1] + x[:-2])
    return np.maximum(d2[:-1], d2[1:])


def step_ranges(motion: PlannedMotion) -> tuple[StepRanges, StepRanges]:
    """Each robot's allowed acceleration range over every step (see the module notes)."""
    out = []
    for task, robot in zip(motion.scenario.robots, motion.robots, strict=True):
        lo, hi = acceleration_range(task.arm, robot.q, robot.dq)
        lower, upper = np.minimum(lo[:-1], lo[1:]), np.maximum(hi[:-1], hi[1:])
        variation = (np.maximum(np.abs(np.diff(lo, axis=0)), np.abs(np.diff(hi, axis=0)))
                     + np.maximum(_second_difference(lo), _second_difference(hi)))
        width = np.clip(upper - lower, 0.0, None)
        out.append(StepRanges(lower, upper, variation + ROUNDING_RANGE * width))
    return tuple(out)  # type: ignore[return-value]


@dataclass(frozen=True)
class StepCheck:
    """The worst step of one per-step check.

    Attributes:
        name: ``"dynamics"`` (mean acceleration) or ``"kinematics"`` (trapezoid residual).
        ratio: Largest ratio to the tolerance band, 1 on its edge (passes when ≤ 1).
        robot: Robot index, 0 or 1.
        robot_name: The robot's name.
        joint: Joint index (0-based).
        k: Index of the step's first sample (0-based; CSV line k + 2).
        t: The step's instants (t_k, t_{k+1}) [s].
        s: The robot's path parameter at the step's ends.
        value: The mean acceleration [rad/s²] or the residual Δq − h(q̇_k + q̇_{k+1})/2 [rad].
        lower: Smallest value that passes (L − δ [rad/s²], or −bound [rad]).
        upper: Largest value that passes (U + δ [rad/s²], or bound [rad]).
        velocities: (q̇_k, q̇_{k+1}) of that joint [rad/s].
        failures: Number of (step, joint) pairs of that check that fail, both robots.
    """

    name: str
    ratio: float
    robot: int
    robot_name: str
    joint: int
    k: int
    t: tuple[float, float]
    s: tuple[float, float]
    value: float
    lower: float
    upper: float
    velocities: tuple[float, float]
    failures: int

    @property
    def passed(self) -> bool:
        """Whether every step is within its band."""
        return self.failures == 0

    @property
    def where(self) -> str:
        """E.g. ``joint 1 of robot 2 (right), step t = 0.1 → 0.101 s (s = 0.2 → 0.21)``."""
        return (f"joint {self.joint + 1} of robot {self.robot + 1} ({self.robot_name}), step "
                f"t = {self.t[0]:.6f} → {self.t[1]:.6f} s (CSV lines {self.k + 2}–"
                f"{self.k + 3}, s = {self.s[0]:.6f} → {self.s[1]:.6f})")

    def describe(self) -> str:
        """One line: what is checked and the worst step."""
        if self.name == "dynamics":
            return (f"step dynamics (mean acceleration Δq̇/Δt within what the torque limits "
                    f"allow at the step's ends, ± δ): largest ratio {self.ratio:.6g} "
                    f"({self.where}: {self.value:.6g} rad/s² in [{self.lower:.6g}, "
                    f"{self.upper:.6g}])")
        return (f"step kinematics (|Δq − Δt (q̇_k + q̇_k+1)/2| ≤ Δt²/8 · range width): largest "
                f"ratio {self.ratio:.6g} ({self.where}: {self.value:.6g} rad against "
                f"±{self.upper:.6g} rad)")

    def reason(self) -> str:
        """The failure as one line ('' when it passes)."""
        if self.passed:
            return ""
        v0, v1 = self.velocities
        if self.name == "dynamics":
            return (f"step dynamics: {self.failures} (step, joint) pairs need accelerations "
                    f"that the torque limits do not allow; worst {self.where}: q̇ "
                    f"{v0:.6g} → {v1:.6g} rad/s, mean acceleration {self.value:.6g} rad/s², "
                    f"allowed [{self.lower:.6g}, {self.upper:.6g}] rad/s²")
        return (f"step kinematics: {self.failures} (step, joint) pairs where Δq does not "
                f"match the velocities; worst {self.where}: Δq − Δt (q̇_k + q̇_k+1)/2 = "
                f"{self.value:.6g} rad, bound ±{self.upper:.6g} rad (q̇ {v0:.6g} → {v1:.6g} "
                "rad/s)")


@dataclass(frozen=True)
class SamplingCheck:
    """The longest step against the export period.

    Attributes:
        period: The export period 1 / rate_hz [s].
        longest: The longest step [s].
        k: Index of its first sample.
        t: Its instants (t_k, t_{k+1}) [s].
        failures: Number of steps longer than the period (beyond the relative tolerance).
    """

    period: float
    longest: float
    k: int
    t: tuple[float, float]
    failures: int

    @property
    def passed(self) -> bool:
        """Whether no step exceeds the export period."""
        return self.failures == 0

    def describe(self) -> str:
        """One line."""
        return (f"sampling: no step longer than the export period {self.period * 1000:.6g} ms; "
                f"longest {self.longest * 1000:.9g} ms (t = {self.t[0]:.6f} → {self.t[1]:.6f} "
                "s)")

    def reason(self) -> str:
        """The failure as one line ('' when it passes)."""
        if self.passed:
            return ""
        return (f"sampling: {self.failures} steps are longer than the export period "
                f"{self.period * 1000:.6g} ms (rows missing or time stretched); longest "
                f"{self.longest * 1000:.9g} ms from t = {self.t[0]:.6f} to {self.t[1]:.6f} s "
                f"(CSV lines {self.k + 2}–{self.k + 3})")


@dataclass(frozen=True)
class StepReport:
    """The per-step checks of a plan.

    Attributes:
        dynamics: Mean accelerations against the torque-limited range (check 1).
        kinematics: Position increments against the velocities (check 2).
        sampling: Step lengths against the export period.
    """

    dynamics: StepCheck
    kinematics: StepCheck
    sampling: SamplingCheck

    @property
    def passed(self) -> bool:
        """Whether every per-step check passes."""
        return self.dynamics.passed and self.kinematics.passed and self.sampling.passed


def _worst(name, motion, ratios, values, lowers, uppers) -> StepCheck:
    best, failures = None, 0
    for r, ratio in enumerate(ratios):
        failures += int(np.count_nonzero(~(ratio <= 1.0)))
        k, j = np.unravel_index(int(np.argmax(np.nan_to_num(ratio, nan=np.inf))), ratio.shape)
        if best is None or ratio[k, j] > best[0]:
            best = (float(ratio[k, j]), r, int(k), int(j))
    ratio, r, k, j = best  # type: ignore[misc]
    robot, t = motion.robots[r], motion.t
    return StepCheck(name, ratio, r, robot.name, j, k, (float(t[k]), float(t[k + 1])),
                     (float(robot.s[k]), float(robot.s[k + 1])), float(values[r][k, j]),
                     float(lowers[r][k, j]), float(uppers[r][k, j]),
                     (float(robot.dq[k, j]), float(robot.dq[k + 1, j])), failures)


def check_sampling(motion: PlannedMotion) -> SamplingCheck:
    """Every step at most the export period 1 / ``motion.rate_hz`` (see the module notes)."""
    steps = np.diff(motion.t)
    period = 1.0 / motion.rate_hz
    k = int(np.argmax(steps))
    # the exporter moves a last sample within 1e-12 · max(T, 1) s of the duration onto it
    allowed = period * (1 + SAMPLING_TOLERANCE) + 2e-12 * max(float(motion.t[-1]), 1.0)
    failures = int(np.count_nonzero(steps > allowed))
    return SamplingCheck(period, float(steps[k]), k, (float(motion.t[k]),
                                                      float(motion.t[k + 1])), failures)


def check_steps(motion: PlannedMotion,
                ranges: tuple[StepRanges, StepRanges] | None = None) -> StepReport:
    """Checks 1 and 2 on every step and joint, and the sampling (see the module notes).

    Args:
        motion: The plan.
        ranges: Each robot's :func:`step_ranges` (computed when None).

    Returns:
        The worst step of each check.
    """
    ranges = step_ranges(motion) if ranges is None else ranges
    h = np.diff(motion.t)[:, None]
    dyn = ([], [], [], [])
    kin = ([], [], [], [])
    for robot, band in zip(motion.robots, ranges, strict=True):
        mean = np.diff(robot.dq, axis=0) / h
        lo, hi = band.widened_lower, band.widened_upper
        middle, half = (lo + hi) / 2, (hi - lo) / 2
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.abs(mean - middle) / half
        ratio = np.where(half > 0, ratio, np.where(mean == middle, 0.0, np.inf))
        for store, value in zip(dyn, (ratio, mean, lo, hi), strict=True):
            store.append(value)
        residual = np.diff(robot.q, axis=0) - h * (robot.dq[:-1] + robot.dq[1:]) / 2
        bound = h * h / 8 * np.clip(hi - lo, 0.0, None) + ROUNDING_POSITION
        for store, value in zip(kin, (np.abs(residual) / bound, residual, -bound, bound),
                                strict=True):
            store.append(value)
    return StepReport(_worst("dynamics", motion, *dyn), _worst("kinematics", motion, *kin),
                      check_sampling(motion))
