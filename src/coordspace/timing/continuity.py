r"""Joint velocities never jump: both sides of every knot, and rest at every corner of a path.

A motion along a coordination curve has joint velocities
:math:`\dot q = q'(\sigma)\,\dot\sigma`. σ̇ is continuous, but q′ may jump: at a corner of the
curve, and wherever the curve takes a robot through a corner of its path with
ds_r/dσ > 0 (θ′ jumps there). A robot can only pass such a point at rest. This module
checks a trajectory for both, independently of where the time scaling put its stops:

* **knots**: at every interior knot, q̇ from the left (the preceding stage, evaluated one
  floating-point step before the knot) against q̇ from the right. A jump counts as none
  when it is at most ``1e-9`` times the joint's velocity limit (the larger bound), or
  ``1e-9`` rad/s where the joint has none.
* **corners**: for every corner c of each robot's path, the robot's speed ṡ_r where its
  s_r reaches c: at the knots that lie at c (within 4 units in the last place of c), from
  both sides, and, where s_r crosses c inside a stage, at the crossing instant (bisection
  in time on the exact motion). Floating point resolves s only to its last place, so a
  robot that comes to rest exactly at c still shows a speed of about
  :math:`\sqrt{2 |\ddot s_r| \,\varepsilon}` where s first rounds to c: the robot counts as at
  rest when :math:`\dot s_r^2 \le 2 |\ddot s_r| (|s_r - c| + 4\varepsilon)`, ε the spacing of
  floats at c — it could have been at rest at c itself, given its acceleration — or when
  its joint velocities are within the jump tolerance. Passing a corner at any real speed
  fails (at 1e-3 of the path per second the margin is exceeded by eight orders of
  magnitude). At such points the knot check leaves that robot's joints to this check.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ContinuityReport", "VelocityEvent", "velocity_continuity"]

#: Relative size of a jump (to the velocity limit, or to 1 rad/s) that fails.
JUMP_TOLERANCE = 1e-9


@dataclass(frozen=True)
class VelocityEvent:
    """The largest velocity jump at a knot, or the largest velocity at a corner.

    Attributes:
        kind: ``"jump"`` (at a knot) or ``"corner"`` (a robot's velocity at its corner).
        robot: Robot index, 0 or 1.
        robot_name: The robot's name.
        joint: Joint index (0-based).
        t: When [s].
        s: The robot's path parameter there.
        size: The jump, or the velocity's magnitude [rad/s].
        tolerance: The largest size that passes [rad/s].
    """

    kind: str
    robot: int
    robot_name: str
    joint: int
    t: float
    s: float
    size: float
    tolerance: float

    @property
    def passed(self) -> bool:
        """Whether the size is within the tolerance."""
        return self.size <= self.tolerance

    def describe(self) -> str:
        """One line: what, where, when, how large."""
        what = ("joint velocity jumps by" if self.kind == "jump"
                else "not at rest at its path's corner: joint velocity")
        return (f"joint {self.joint + 1} of robot {self.robot + 1} ({self.robot_name}): {what} "
                f"{self.size:.6g} rad/s at t = {self.t:.6f} s, s = {self.s:.6f} (tolerance "
                f"{self.tolerance:.3g} rad/s)")


@dataclass(frozen=True)
class ContinuityReport:
    """Velocity jumps at knots and velocities at the paths' corners.

    Attributes:
        jump: The largest jump relative to its tolerance, over the interior knots (None
            without interior knots).
        corner: The largest velocity at a corner relative to its tolerance (None when
            neither path has a corner).
        knots: Interior knots checked.
        corners: Corner passages checked.
    """

    jump: VelocityEvent | None
    corner: VelocityEvent | None
    knots: int
    corners: int

    @property
    def passed(self) -> bool:
        """Whether no velocity jumps and every robot is at rest at its corners."""
        return all(e is None or e.passed for e in (self.jump, self.corner))

    @property
    def failures(self) -> tuple[str, ...]:
        """One line per failed check."""
        return tuple(e.describe() for e in (self.jump, self.corner)
                     if e is not None and not e.passed)


def _tolerances(limits) -> np.ndarray:
    """Per stacked joint: 1e-9 × the larger velocity bound, or 1e-9 rad/s without one."""
    bound = np.maximum(np.abs(limits.velocity_lower), np.abs(limits.velocity_upper))
    return JUMP_TOLERANCE * np.where(np.isfinite(bound), bound, 1.0)


def _worst(kind, values, t, s, limits, tol, columns) -> VelocityEvent | None:
    """The event of largest value / tolerance among ``values`` (N, m) at instants ``t``."""
    if values.size == 0:
        return None
    rel = values / tol[columns][None, :]
    i, j = np.unravel_index(int(np.argmax(rel)), rel.shape)
    k = int(columns[j])
    r = int(limits.robot[k])
    return VelocityEvent(kind, r, limits.names[r], int(limits.joint[k]), float(t[i]),
                         float(s[i, r]), float(values[i, j]), float(tol[k]))


def _crossing(trajectory, robot: int, corner: float, t_lo: float, t_hi: float) -> float:
    """The first instant in [t_lo, t_hi] where robot ``robot``'s s reaches ``corner``."""
    curve, sol = trajectory.system.curve, trajectory.solution
    lo, hi = t_lo, t_hi
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        smp = curve.evaluate(sol.state_at(np.array([mid]))[0])
        if (smp.s1, smp.s2)[robot][0] >= corner:
            hi = mid
        else:
            lo = mid
    return hi


def _path_motion(trajectory, robot: int, t: float) -> tuple[float, float, float]:
    """s_r, ṡ_r and s̈_r at instant t on the exact motion."""
    sigma, dsigma, ddsigma, _ = trajectory.solution.state_at(np.array([t]))
    smp = trajectory.system.curve.evaluate(sigma)
    s, ds, dds = ((smp.s1, smp.ds1, smp.dds1) if robot == 0 else (smp.s2, smp.ds2, smp.dds2))
    return (float(s[0]), float(ds[0] * dsigma[0]),
            float(dds[0] * dsigma[0] ** 2 + ds[0] * ddsigma[0]))


def _rest_event(path, limits, tol, cols, corner, t, s, speed, accel) -> VelocityEvent:
    """The worst joint's velocity at a corner and the tolerance that rest allows there."""
    sides = np.array([np.nextafter(corner, -np.inf), corner])
    slope = np.abs(path.evaluate(sides).dq).max(axis=0)  # |θ′_j| on either side
    velocity = slope * abs(speed)
    reach = 2.0 * abs(accel) * (abs(s - corner) + 4.0 * np.spacing(corner))
    allowed = np.sqrt(tol[cols] ** 2 + slope**2 * reach)
    j = int(np.argmax(velocity / allowed))
    k = int(cols[j])
    r = int(limits.robot[k])
    return VelocityEvent("corner", r, limits.names[r], int(limits.joint[k]), float(t), float(s),
                         float(velocity[j]), float(allowed[j]))


def _near(s_r: np.ndarray, corner: float) -> np.ndarray:
    return np.abs(s_r - corner) <= 4.0 * np.spacing(corner)


def velocity_continuity(trajectory) -> ContinuityReport:
    """Check the trajectory's joint velocities at its knots and its paths' corners."""
    system, knots = trajectory.system, trajectory.knots
    limits = system.limits
    tol = _tolerances(limits)
    sigma, dsigma, ddsigma = knots.sigma, knots.dsigma, knots.ddsigma
    right = np.concatenate([r.dq for r in knots.robots], axis=1)
    right_sample, left_sample = trajectory.knot_sample("right"), trajectory.knot_sample("left")
    left = left_sample.dq * dsigma[:, None]
    s = np.stack([r.s for r in knots.robots], axis=1)
    jumps = np.abs(left - right)
    events, count, offset = [], 0, 0
    end_dd = np.append(ddsigma[0], trajectory.solution.stage_ddsigma[:, 1])
    for r, path in enumerate(system.paths):
        n = system.n_joints[r]
        cols = np.arange(offset, offset + n)
        offset += n
        s_r = s[:, r]
        speeds = (right_sample.ds[:, r] * dsigma, left_sample.ds[:, r] * dsigma)
        accels = (right_sample.dds[:, r] * dsigma**2 + right_sample.ds[:, r] * ddsigma,
                  left_sample.dds[:, r] * dsigma**2 + left_sample.ds[:, r] * end_dd)
        for c in np.asarray(path.corners, dtype=float):
            count += 1
            at = np.flatnonzero(_near(s_r, c))
            jumps[np.ix_(at, cols)] = 0.0  # judged here instead
            for i in at:
                for speed, accel in zip(speeds, accels, strict=True):
                    events.append(_rest_event(path, limits, tol, cols, c, knots.t[i], s_r[i],
                                              speed[i], accel[i]))
            # crossings strictly inside a stage: s_r jumps over c between two knots
            inside = (s_r[:-1] < c) & (s_r[1:] > c) & ~_near(s_r[:-1], c) & ~_near(s_r[1:], c)
            for k in np.flatnonzero(inside):
                t_x = _crossing(trajectory, r, c, float(knots.t[k]), float(knots.t[k + 1]))
                s_x, speed, accel = _path_motion(trajectory, r, t_x)
                events.append(_rest_event(path, limits, tol, cols, c, t_x, s_x, speed, accel))
    inner = slice(1, len(sigma) - 1)
    jump = _worst("jump", jumps[inner], knots.t[inner], s[inner], limits, tol,
                  np.arange(len(tol)))
    corner = max(events, key=lambda e: e.size / e.tolerance) if events else None
    return ContinuityReport(jump, corner, max(len(sigma) - 2, 0), count)
