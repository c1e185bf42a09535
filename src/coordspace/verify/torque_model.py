r"""The torque between two samples, as the open-loop simulation applies it.

A time-optimal plan's torque is bang-bang: smooth almost everywhere, with jumps (and kinks)
at the planner's switches, which fall between the samples. A torque linear between samples
is :math:`O(h^2)` from the true one where that is smooth, but over a jump J at a fraction
θ of a step it moves an impulse :math:`J h (1/2 - θ)`: an :math:`O(h)` velocity error that
the open loop then carries to the end. On the two-SCARA plans, with the robots stopping at
their paths' corners, that alone drifts the end effector 7.6 mm at 1000 Hz and 1.8 mm at
4000 Hz, in no order of h (the error depends on where each switch falls within its step).

So in a step where a joint's torque jumps or kinks, the model follows the two lines
extrapolated from the neighbouring steps, :math:`L(t) = \tau_k + \sigma_L (t - t_k)` and
:math:`R(t) = \tau_{k+1} + \sigma_R (t - t_{k+1})` (σ the slopes of the steps before and
after; a neighbouring step where that joint's torque jumps too gives no trend, and its line
is taken flat: where two switches fall in adjacent steps, only one sample of the torque
between them is known), and switches from L to R at the fraction :math:`\theta_j` of the step
that best explains the step's velocity increment from the file's own accelerations, per joint:

.. math::

    \bar\tau_j(\theta_j) - \bar\tau^{lin}_j \approx D_j, \qquad
    D = M\big(\tfrac{q_k + q_{k+1}}2\big)\Big(\frac{\Delta\dot q}{h}
        - \frac{\ddot q_k + \ddot q_{k+1}}2\Big),

where :math:`\bar\tau` is a mean over the step (D is the impulse per unit time that the
linear torque misses). θ is searched on a grid of 401 fractions in [0, 1] and kept only where
it explains D better than the linear torque does. A joint *jumps* in step k when
:math:`|\Delta\tau_k| - \min(|\Delta\tau_{k-1}|, |\Delta\tau_{k+1}|)` exceeds 1e-3 of its
torque limit (a smooth torque's is :math:`O(h^2)`, ~1e-5 of the limit at 1000 Hz); the first
and last steps stay linear.

The switch only moves impulse *within* a step, by at most :math:`|J| h/2` (θ ∈ [0, 1], the
pieces on the samples' own trends): it removes the O(h) error of correct plans (the
corner-stop plans above drift 0.055 mm at 1000 Hz with it).

**Pulses.** A bang arc shorter than a step (a burst of acceleration up to a speed limit just
after a path junction, a short stage of a discretised method) leaves no sample of its own:
the samples show the switch, D shows the burst. In a step where a torque jumps, a joint
whose D the switch leaves unexplained by more than :data:`JUMP_THRESHOLD` of its limit gets
a pulse at its torque limit on that side (shrunk by its torque–speed line at the step's
larger speed), as wide as the rest of D needs and at most the step, around the switch.

Neither ever exceeds the torque limits, so the model cannot supply the impulse of a velocity
jump that no torque within the limits could make (a 1.7 rad/s jump in 1 ms needs ~1 N m s;
a whole step of 1 ms at 25 N m gives 0.025 N m s), and it explains only what the velocity
increments say (a torque column scaled by 1.02 drifts as before).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.robots.protocol import Robot
from coordspace.verify.plan_file import RobotMotion

__all__ = ["JUMP_THRESHOLD", "StepTorque", "step_torques"]

#: A joint's torque jumps in a step when its excess change exceeds this share of its limit.
JUMP_THRESHOLD = 1e-3
_GRID = np.linspace(0.0, 1.0, 401)


@dataclass(frozen=True)
class StepTorque:
    """The torque over one step: per joint, linear or two lines with a switch.

    Attributes:
        t0: Start of the step [s].
        t1: End of the step [s].
        tau0: Torque at t0 [N m], shape (n,).
        tau1: Torque at t1 [N m], shape (n,).
        switch: Switch instant per joint [s], NaN where the joint's torque is linear, (n,).
        left_slope: Slope of the line before the switch [N m/s], shape (n,).
        right_slope: Slope of the line after the switch [N m/s], shape (n,).
        pulse: Per joint (start [s], end [s], level [N m]) of a pulse at the torque limit,
            NaN where none, shape (n, 3); None for no pulse at all.
    """

    t0: float
    t1: float
    tau0: np.ndarray
    tau1: np.ndarray
    switch: np.ndarray
    left_slope: np.ndarray
    right_slope: np.ndarray
    pulse: np.ndarray | None = None

    @property
    def cuts(self) -> list[float]:
        """The switch instants and pulse edges strictly inside the step, sorted [s]."""
        inside = list(self.switch[np.isfinite(self.switch)])
        if self.pulse is not None:
            inside += list(self.pulse[:, :2][np.isfinite(self.pulse[:, :2])])
        return sorted(float(x) for x in inside if self.t0 < x < self.t1)

    def piece(self, middle: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(base, slope, reference)`` of the torque on the piece around ``middle``.

        On that piece τ(t) = base + slope · (t − reference), per joint.
        """
        h = self.t1 - self.t0
        base, slope = self.tau0.copy(), (self.tau1 - self.tau0) / h
        reference = np.full_like(base, self.t0)
        jumps = np.isfinite(self.switch)
        left = jumps & (middle < self.switch)
        right = jumps & ~left
        slope[left] = self.left_slope[left]
        base[right], slope[right] = self.tau1[right], self.right_slope[right]
        reference[right] = self.t1
        if self.pulse is not None:
            on = (self.pulse[:, 0] <= middle) & (middle < self.pulse[:, 1])
            base[on], slope[on] = self.pulse[on, 2], 0.0
        return base, slope, reference


def _mean_offset(tau0, tau1, left_slope, right_slope, h):
    """Mean of the two-line torque minus the linear one's, per θ of the grid, (G, n)."""
    x = _GRID[:, None] * h
    left = tau0 * x + left_slope * x * x / 2  # ∫_0^x L
    right = tau1 * (h - x) - right_slope * (h - x) ** 2 / 2  # ∫_x^h R
    return (left + right) / h - (tau0 + tau1) / 2


def step_torques(arm: Robot, t: np.ndarray, robot: RobotMotion) -> list[StepTorque]:
    """The torque model of every step (see the module notes).

    Args:
        arm: The arm (torque limits, mass matrix).
        t: Sample instants [s], shape (N,).
        robot: The robot's samples.

    Returns:
        N − 1 step torques.
    """
    tau, h = robot.tau, np.diff(t)
    n = tau.shape[1]
    delta = np.diff(tau, axis=0)
    change = np.abs(delta)
    scale = np.maximum(np.abs(arm.torque_lower), np.abs(arm.torque_upper))
    excess = np.zeros_like(change)
    if len(change) >= 3:
        excess[1:-1] = change[1:-1] - np.minimum(change[:-2], change[2:])
    flagged = np.flatnonzero(np.any(excess > JUMP_THRESHOLD * scale, axis=1))
    none = np.full(n, np.nan)
    out = [StepTorque(float(t[k]), float(t[k + 1]), tau[k], tau[k + 1], none, none, none)
           for k in range(len(h))]
    if not flagged.size:
        return out
    masses = arm.mass_matrix((robot.q[flagged] + robot.q[flagged + 1]) / 2)
    jumping = excess > JUMP_THRESHOLD * scale  # (N − 1, n)
    for i, k in enumerate(flagged):
        jumps = jumping[k]
        # a neighbouring step that jumps itself has no trend: the line through its sample
        # is taken flat (the torque between two close switches, one sample of it known)
        left_slope = np.where(jumping[k - 1], 0.0, delta[k - 1] / h[k - 1])
        right_slope = np.where(jumping[k + 1], 0.0, delta[k + 1] / h[k + 1])
        missing = masses[i] @ ((robot.dq[k + 1] - robot.dq[k]) / h[k]
                               - (robot.ddq[k] + robot.ddq[k + 1]) / 2)
        offset = _mean_offset(tau[k], tau[k + 1], left_slope, right_slope, h[k])
        error = np.abs(offset - missing)  # (G, n)
        best = np.argmin(error, axis=0)
        better = error[best, np.arange(n)] < np.abs(missing)
        use = jumps & better
        switch = np.where(use, t[k] + _GRID[best] * h[k], np.nan)
        pulse = _pulse(arm, robot, k, t, jumps, missing - np.where(
            use, offset[best, np.arange(n)], 0.0), np.where(use, offset[best, np.arange(n)],
                                                            0.0), switch, scale)
        if not np.any(use) and pulse is None:
            continue
        out[k] = StepTorque(float(t[k]), float(t[k + 1]), tau[k], tau[k + 1], switch,
                            left_slope, right_slope, pulse)
    return out


def _pulse(arm: Robot, robot: RobotMotion, k: int, t: np.ndarray, jumps: np.ndarray,
           residual: np.ndarray, offset: np.ndarray, switch: np.ndarray,
           scale: np.ndarray) -> np.ndarray | None:
    """The pulses at the torque limit that explain what the switch leaves of D (see notes).

    In a step where a joint's torque jumps (``jumps``), per joint whose unexplained mean
    torque ``residual`` exceeds :data:`JUMP_THRESHOLD` of its limit: a pulse at the limit on
    the residual's side (shrunk by the torque–speed line at the step's larger speed), as
    wide as the residual needs (at most the step), around the switch (the middle without
    one). None if none.
    """
    h = t[k + 1] - t[k]
    need = np.any(jumps) & (np.abs(residual) > JUMP_THRESHOLD * scale)
    if not np.any(need):
        return None
    factor = np.ones_like(residual)
    if arm.no_load_speeds is not None:
        speed = np.maximum(np.abs(robot.dq[k]), np.abs(robot.dq[k + 1]))
        factor = np.clip(1.0 - speed / np.asarray(arm.no_load_speeds), 0.0, None)
    level = np.where(residual > 0, arm.torque_upper, arm.torque_lower) * factor
    # the model's mean torque over the step, against which the pulse adds its impulse
    gap = level - ((robot.tau[k] + robot.tau[k + 1]) / 2 + offset)
    with np.errstate(divide="ignore", invalid="ignore"):
        width = np.clip(residual / gap * h, 0.0, h)
    need &= np.isfinite(width) & (width > 0)
    if not np.any(need):
        return None
    centre = np.where(np.isfinite(switch), switch, t[k] + h / 2)
    start = np.clip(centre - width / 2, t[k], t[k + 1] - width)
    pulse = np.full((len(residual), 3), np.nan)
    pulse[need] = np.stack((start, start + width, level), axis=1)[need]
    return pulse
