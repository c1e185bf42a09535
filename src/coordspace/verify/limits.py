r"""A dense audit of every limit of the scenario, in continuous time, from the CSV alone.

For each robot and joint the audit checks, on the interpolated motion of
:mod:`coordspace.verify.interpolation` (the samples and ``per_interval − 1`` instants between
each two of them, plus the exact extremum of the Hermite velocity on every interval):

* torque: τ against its bounds, shrunk by the DC-motor torque–speed line where the arm has
  no-load speeds, :math:`|\tau| \le \tau_{max}(1 - |\dot q|/\omega_0)`;
* velocity and acceleration: q̇ and q̈ against their bounds;
* position: q against its limits;
* path speed: the tool's Cartesian speed :math:`|J(q)\,\dot q|` (a planar arm's end
  effector, an arm from URDF's TCP; J the linear tool Jacobian of
  :func:`coordspace.verify.tool.tool_jacobian`) against the robot's path-speed limit V (the
  same as :math:`L\,\dot s \le V` on the path).

Each check gives a **ratio**, 1 on the limit: value / bound on the value's side (bounds contain
0), the torque's ratio divided by the torque–speed factor, and for positions the distance from
the middle of the range over half its width. A limit passes when its largest ratio is at most
1 + ``tolerance``.

Tolerance. At the samples the file holds the planner's values to 17 significant digits, and a
time-optimal plan sits *on* its active limits (ratio 1 to ~1e-13), so only rounding separates
them: ``tolerance`` (default 1e-6) leaves seven orders of magnitude for rounding and still
catches a torque 1e-5 too large. Between samples the verifier's interpolant is not the
planner's motion. τ and q̈, linear, stay within their samples' values (convex combinations),
but the Hermite velocity overshoots the true one where the acceleration jumps (a bang arc
meeting a velocity-limit arc, a switch of the torque). Across one jump Δq̈ of the acceleration
inside a step of length h (the true velocity piecewise linear there), the Hermite velocity
differs from the true one by at most

.. math:: E = \frac{h\,|\Delta\ddot q|}{12},

attained with the jump at θ = (3 + √3)/6 of the step (its error is linear in Δq̈; the
maximum over the jump's place and the instant is 1/12, and the overshoot is the same order
whatever the rate: it falls only as h). So between samples the velocity's ratio is taken less
E / |bound|, per joint with Δq̈ = q̈_{k+1} − q̈_k of the step's samples, and the path speed's
less h |J Δq̈| / (12 V) (J at either end of the step, the larger). A torque on a DC-motor
torque–speed line is linear between samples while its bound moves with the Hermite q̇, which
differs from the line between the samples' q̇ by :math:`6 d \theta(1 - \theta) \le 1.5|d|`,
:math:`d = \Delta q/h - (\dot q_k + \dot q_{k+1})/2`: the torque's ratio is taken less its
share of that shift, :math:`r \cdot 1.5|d| / (\omega_0 (1 - |\dot q|/\omega_0))`. The rest of the
interpolation error is O(h²) of smooth motion, which ``interpolation_tolerance`` (default
1e-3) covers. On the random plans of every feature of the plan → verify property test the
raw overshoot reaches 1.4 % of a path-speed limit and 0.6 % of a velocity limit at 250 to
500 Hz, and 1.4e-3 at the default 1000 Hz (a fixed 1e-3 failed correct plans there); it is
never more than about half of E, and with it taken off no ratio of those 200 plans exceeds
1 between samples.
"""


from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.scenario import RobotTask
from coordspace.verify.interpolation import DenseMotion, dense_motion, velocity_extrema
from coordspace.verify.plan_file import PlannedMotion, RobotMotion
from coordspace.verify.tool import tool_jacobian

__all__ = ["JUMP_OVERSHOOT", "LIMIT_KINDS", "LimitAudit", "LimitRatio", "audit_limits"]

#: The Hermite velocity's largest error per unit of h |Δq̈| across one acceleration jump.
JUMP_OVERSHOOT = 1.0 / 12.0

#: The kinds of limits, in the order the audit reports them.
LIMIT_KINDS = ("torque", "velocity", "acceleration", "position", "path_speed")

_UNITS = {"torque": "N m", "velocity": "rad/s", "acceleration": "rad/s²", "position": "rad",
          "path_speed": "m/s"}


@dataclass(frozen=True)
class LimitRatio:
    """The largest ratio to one kind of limit, and where it occurs.

    Attributes:
        kind: One of :data:`LIMIT_KINDS`.
        ratio: The largest ratio (1 on the limit), at the samples and between them.
        t: When [s].
        robot: Robot index, 0 or 1.
        robot_name: The robot's name.
        joint: Joint index (0-based), None for the path speed.
        value: The value there (τ [N m], q̇ [rad/s], q̈ [rad/s²], q [rad] or speed [m/s]).
        limit: The bound it is compared with there (the torque–speed line's, for torques).
        at_sample: Whether ``t`` is one of the CSV's samples.
        sample_ratio: The largest ratio at the samples.
        between_ratio: The largest ratio strictly between samples (0 when none is checked),
            for velocities and path speeds less the interpolant's error at an acceleration
            jump (see the module notes).
    """

    kind: str
    ratio: float
    t: float
    robot: int
    robot_name: str
    joint: int | None
    value: float
    limit: float
    at_sample: bool
    sample_ratio: float
    between_ratio: float

    @property
    def where(self) -> str:
        """E.g. ``joint 1 of robot 1 (left)`` or ``robot 2 (right)``."""
        who = f"robot {self.robot + 1} ({self.robot_name})"
        return who if self.joint is None else f"joint {self.joint + 1} of {who}"

    def describe(self) -> str:
        """One line: kind, ratio, where and when."""
        unit = _UNITS[self.kind]
        place = "at a sample" if self.at_sample else "between samples"
        return (f"{self.kind.replace('_', ' ')}: largest ratio {self.ratio:.9f} ({self.where}, "
                f"t = {self.t:.6f} s, {place}: {self.value:.9g} {unit} against "
                f"{self.limit:.9g} {unit}); at the samples {self.sample_ratio:.9f}")


@dataclass(frozen=True)
class LimitAudit:
    """The largest ratio to each kind of limit that the scenario sets.

    Attributes:
        ratios: One :class:`LimitRatio` per kind present, in :data:`LIMIT_KINDS` order.
        tolerance: Relative tolerance at the samples.
        interpolation_tolerance: Relative tolerance between samples.
        instants: Instants checked per robot.
    """

    ratios: tuple[LimitRatio, ...]
    tolerance: float
    interpolation_tolerance: float
    instants: int

    def passes(self, result: LimitRatio) -> bool:
        """Whether one kind's ratios are within the tolerances."""
        return (result.sample_ratio <= 1 + self.tolerance
                and result.between_ratio <= 1 + self.interpolation_tolerance)

    @property
    def passed(self) -> bool:
        """Whether every limit holds within its tolerance."""
        return all(self.passes(r) for r in self.ratios)

    @property
    def violations(self) -> tuple[LimitRatio, ...]:
        """The kinds whose ratios exceed the tolerances."""
        return tuple(r for r in self.ratios if not self.passes(r))

    def by_kind(self, kind: str) -> LimitRatio | None:
        """The result for ``kind``, or None when the scenario sets no such limit."""
        if kind not in LIMIT_KINDS:
            raise ModelError("kind", kind, f"must be one of {', '.join(LIMIT_KINDS)}")
        return next((r for r in self.ratios if r.kind == kind), None)

    @property
    def max_ratio(self) -> float:
        """The largest ratio of all."""
        return max(r.ratio for r in self.ratios)


def _side_ratio(value: np.ndarray, lower: np.ndarray, upper: np.ndarray):
    """Ratio of value to the bound on its side (bounds contain 0) and that bound."""
    bound = np.where(value >= 0, upper, lower)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = np.where(value == 0, 0.0, value / bound)
    return np.where(np.isnan(ratio), np.inf, ratio), bound


def _bounds(pairs) -> tuple[np.ndarray, np.ndarray]:
    arr = np.asarray(pairs, dtype=float)
    return arr[:, 0], arr[:, 1]


def _per_instant(per_step: np.ndarray, per_interval: int) -> np.ndarray:
    """A per-step array (N − 1, ...) on the dense instants ((N − 1) · per_interval + 1, ...)."""
    inner = np.repeat(per_step, per_interval, axis=0)
    return np.concatenate((inner, per_step[-1:]), axis=0)


def _robot_ratios(task: RobotTask, t: np.ndarray, robot: RobotMotion, dense: DenseMotion,
                  vertex_t, vertex_dq, per_interval: int):
    """{kind: (ratio, value, limit, t, at_sample, allowance)} for one robot, each (M, n).

    ``allowance`` is what the interpolant's error at an acceleration jump explains of the
    ratio between samples (see the module notes), 0 elsewhere.
    """
    arm = task.arm
    h = np.diff(t)[:, None]
    jump = np.diff(robot.ddq, axis=0)  # (N − 1, n)
    error = JUMP_OVERSHOOT * h * np.abs(jump)  # [rad/s] per step and joint
    out = {}
    lower, upper = arm.torque_lower, arm.torque_upper
    ratio, bound = _side_ratio(dense.tau, lower, upper)
    if arm.no_load_speeds is not None:
        scale = 1.0 - np.abs(dense.dq) / np.asarray(arm.no_load_speeds)
        with np.errstate(divide="ignore"):
            ratio = np.where(scale > 0, ratio / scale, np.inf)
        bound = bound * np.clip(scale, 0.0, None)
    allowance = 0.0
    if arm.no_load_speeds is not None:
        # the Hermite q̇ differs from the line between the samples' q̇ by 6 d θ(1 − θ) ≤ 1.5 |d|,
        # d = Δq/h − (q̇_k + q̇_k+1)/2: so much can the torque–speed bound move off the line
        # that a torque on it follows between samples
        mean = np.diff(robot.q, axis=0) / h - (robot.dq[:-1] + robot.dq[1:]) / 2
        shift = _per_instant(1.5 * np.abs(mean), per_interval) / np.asarray(arm.no_load_speeds)
        with np.errstate(divide="ignore", invalid="ignore"):
            allowance = np.where(dense.at_sample[:, None] | (scale <= 0), 0.0,
                                 np.clip(ratio, 0.0, None) * shift / scale)
    out["torque"] = (ratio, dense.tau, bound, dense.t, dense.at_sample, allowance)
    if arm.joint_velocity_limits is not None:
        lo, hi = _bounds(arm.joint_velocity_limits)
        values = np.concatenate((dense.dq, vertex_dq))
        times = np.concatenate((np.broadcast_to(dense.t[:, None], dense.dq.shape), vertex_t))
        ratio, bound = _side_ratio(values, lo, hi)
        at = np.concatenate((np.broadcast_to(dense.at_sample[:, None], dense.dq.shape),
                             np.zeros(vertex_dq.shape, dtype=bool)))
        allowance = np.concatenate((_per_instant(error, per_interval), error)) / np.abs(bound)
        out["velocity"] = (ratio, values, bound, times, at, np.where(at, 0.0, allowance))
    if arm.joint_acceleration_limits is not None:
        lo, hi = _bounds(arm.joint_acceleration_limits)
        ratio, bound = _side_ratio(dense.ddq, lo, hi)
        out["acceleration"] = (ratio, dense.ddq, bound, dense.t, dense.at_sample, 0.0)
    if arm.joint_limits is not None:
        lo, hi = _bounds(arm.joint_limits)
        # a continuous joint of a URDF has no limits, (−inf, inf): ratio 0
        bounded = np.isfinite(lo) & np.isfinite(hi)
        lo_f, hi_f = np.where(bounded, lo, -1.0), np.where(bounded, hi, 1.0)
        middle = np.where(bounded, (lo_f + hi_f) / 2, 0.0)
        half = np.where(bounded, (hi_f - lo_f) / 2, np.inf)
        ratio = np.abs(dense.q - middle) / half
        out["position"] = (ratio, dense.q, np.where(dense.q >= middle, hi, lo), dense.t,
                           dense.at_sample, 0.0)
    if task.path_speed_limit is not None:
        speed = np.linalg.norm(np.einsum("kij,kj->ki", tool_jacobian(arm, dense.q), dense.dq),
                               axis=1)
        limit = np.full_like(speed, task.path_speed_limit)
        cartesian = np.maximum(  # |J Δq̈| at either end of each step [m/s²]
            np.linalg.norm(np.einsum("kij,kj->ki", tool_jacobian(arm, robot.q[:-1]), jump),
                           axis=1),
            np.linalg.norm(np.einsum("kij,kj->ki", tool_jacobian(arm, robot.q[1:]), jump),
                           axis=1))
        allowance = _per_instant(JUMP_OVERSHOOT * h[:, 0] * cartesian, per_interval)
        out["path_speed"] = (speed[:, None] / task.path_speed_limit, speed[:, None],
                             limit[:, None], dense.t, dense.at_sample,
                             np.where(dense.at_sample, 0.0,
                                      allowance / task.path_speed_limit)[:, None])
    return out


def audit_limits(
    motion: PlannedMotion,
    *,
    tolerance: float = 1e-6,
    interpolation_tolerance: float = 1e-3,
    per_interval: int = 16,
) -> LimitAudit:
    """Check every limit at the samples and between them.

    Args:
        motion: The plan.
        tolerance: Relative tolerance at the samples.
        interpolation_tolerance: Relative tolerance between samples (see the module's notes).
        per_interval: Instants per sample interval (the samples included).

    Returns:
        The largest ratio to each kind of limit.
    """
    best: dict[str, LimitRatio] = {}
    instants = 0
    for r, (task, robot) in enumerate(zip(motion.scenario.robots, motion.robots, strict=True)):
        dense = dense_motion(motion.t, robot, per_interval)
        instants = len(dense.t)
        vertex_t, vertex_dq = velocity_extrema(motion.t, robot)
        for kind, (ratio, values, bounds, times, at, allowance) in _robot_ratios(
                task, motion.t, robot, dense, vertex_t, vertex_dq, per_interval).items():
            allowance = np.broadcast_to(allowance, ratio.shape).reshape(len(ratio), -1)
            ratio = ratio.reshape(len(ratio), -1)
            shape = ratio.shape
            times = np.broadcast_to(times.reshape(len(ratio), -1), shape)
            at = np.broadcast_to(at.reshape(len(ratio), -1), shape)
            i, j = np.unravel_index(int(np.argmax(ratio)), shape)
            between = (ratio - allowance)[~at]
            found = LimitRatio(
                kind, float(ratio[i, j]), float(times[i, j]), r, task.name,
                None if kind == "path_speed" else int(j),
                float(np.broadcast_to(values.reshape(len(ratio), -1), shape)[i, j]),
                float(np.broadcast_to(bounds.reshape(len(ratio), -1), shape)[i, j]),
                bool(at[i, j]), float(ratio[at].max()),
                float(between.max()) if between.size else 0.0)
            old = best.get(kind)
            if old is not None:
                top = found if found.ratio > old.ratio else old
                found = dataclasses.replace(
                    top, sample_ratio=max(found.sample_ratio, old.sample_ratio),
                    between_ratio=max(found.between_ratio, old.between_ratio))
            best[kind] = found
    ratios = tuple(best[k] for k in LIMIT_KINDS if k in best)
    return LimitAudit(ratios, tolerance, interpolation_tolerance, instants)
