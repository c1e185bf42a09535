r"""Joint velocities never jump: both sides of every knot, and rest at every corner of a path.

A motion along a coordination curve has joint velocities
:math:`\dot q = q'(\sigma)\,\dot\sigma`. σ̇ is continuous, but q′ may jump: at a corner of the
curve, and wherever the curve takes a robot through a corner of its path with
ds_r/dσ > 0 (θ′ jumps there). A robot can only pass such a point at rest. This module
checks a trajectory for both, independently of where the time scaling put its stops:

* **knots**: at every interior knot, q̇ from the left (the preceding stage, evaluated one
  floating-point step before the knot) against q̇ from the right;
* **corners**: for every corner c of each robot's path, the robot's joint velocities where
  its s_r reaches c, from both sides (θ′(c−) and θ′(c+)): at the knots within
  :data:`~coordspace.timing.stops.SNAP` of c, or, where s_r crosses c inside a stage, at
  the crossing instant (bisection in time on the exact motion).

A velocity counts as 0, and a jump as none, when it is at most ``1e-9`` times the joint's
velocity limit (the larger bound), or ``1e-9`` rad/s where the joint has none.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.timing.stops import SNAP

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
    """The instant in [t_lo, t_hi] where robot ``robot``'s s reaches ``corner`` (bisection)."""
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


def _corner_velocities(trajectory, robot: int, corner: float, t: float):
    """|q̇| of the robot's joints at instant t on both sides of its corner, shape (2, n)."""
    sigma, dsigma, _, _ = trajectory.solution.state_at(np.array([t]))
    smp = trajectory.system.curve.evaluate(sigma)
    speed = abs(float((smp.ds1, smp.ds2)[robot][0] * dsigma[0]))  # ṡ_r
    path = trajectory.system.paths[robot]
    sides = np.array([np.nextafter(corner, -np.inf), corner])
    return np.abs(path.evaluate(sides).dq) * speed


def velocity_continuity(trajectory) -> ContinuityReport:
    """Check the trajectory's joint velocities at its knots and its paths' corners."""
    system, knots = trajectory.system, trajectory.knots
    limits = system.limits
    tol = _tolerances(limits)
    sigma, dsigma = knots.sigma, knots.dsigma
    right = np.concatenate([r.dq for r in knots.robots], axis=1)
    left = system.evaluate(sigma, side="left").dq * dsigma[:, None]
    s = np.stack([r.s for r in knots.robots], axis=1)
    inner = slice(1, len(sigma) - 1)
    columns = np.arange(len(tol))
    jump = _worst("jump", np.abs(left[inner] - right[inner]), knots.t[inner], s[inner],
                  limits, tol, columns)
    events, count = [], 0
    offset = 0
    for r, path in enumerate(system.paths):
        n = system.n_joints[r]
        cols = np.arange(offset, offset + n)
        offset += n
        s_r = s[:, r]
        for c in np.asarray(path.corners, dtype=float):
            count += 1
            at = np.flatnonzero(np.abs(s_r - c) <= SNAP)
            if len(at):
                values = np.maximum(np.abs(left[at][:, cols]), np.abs(right[at][:, cols]))
                events.append(_worst("corner", values, knots.t[at], s[at], limits, tol, cols))
            # crossings strictly inside a stage: s_r jumps over c between two knots
            for k in np.flatnonzero((s_r[:-1] < c - SNAP) & (s_r[1:] > c + SNAP)):
                t_x = _crossing(trajectory, r, c, float(knots.t[k]), float(knots.t[k + 1]))
                values = _corner_velocities(trajectory, r, c, t_x).max(axis=0)[None, :]
                point = np.array([[c, c]])
                events.append(_worst("corner", values, np.array([t_x]), point, limits, tol,
                                     cols))
    events = [e for e in events if e is not None]
    corner = max(events, key=lambda e: e.size / e.tolerance) if events else None
    return ContinuityReport(jump, corner, max(len(sigma) - 2, 0), count)
