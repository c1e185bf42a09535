r"""Is the file self-consistent? Torques against inverse dynamics, joints against the paths.

* **Dynamics**: at every sample, the file's torque must equal the scenario's inverse dynamics
  of its own (q, q̇, q̈), :math:`\tau = M(q)\ddot q + C(q, \dot q)\dot q + g(q) +
  \text{friction}(\dot q)`. The residual is measured relative to the joint's torque limit
  (the larger of its bounds' magnitudes); a planner evaluates the same model, so the residual
  is rounding (~1e-14), and a tampered or mis-scaled torque column shows at once. Where a
  joint with Coulomb friction c is at rest (q̇ = 0 exactly: the start, the end, a stop),
  friction is static, anywhere in [−c, c], so a residual up to c passes there.
* **Path**: at every sample, the tool of the file's q must lie at the file's s on the
  scenario's path, :math:`|FK(q) - G(s)|` [m] (inverse kinematics is exact to ~1e-15 m): a
  planar arm's end effector on its 2-D path; an arm from URDF's TCP (``tcp_pose``) on its
  3-D tool path, in the rows that its joint path follows (:mod:`coordspace.verify.tool`:
  x, y, z; x, y for a 2-joint SCARA).
* **Orientation** (6-joint arms from URDF, which follow the path's orientation): the angle
  of :math:`R_{path}(s)\,R(q)^T` [rad] (Newton's method stops at 1e-12 rad).
* **Task**: the motion starts at s1 = s2 = 0 and ends at s1 = s2 = 1.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.verify.plan_file import PlannedMotion
from coordspace.verify.tool import (
    follows_orientation,
    orientation_error,
    path_rows,
    reference_torques,
    tool_positions,
)

__all__ = ["ConsistencyReport", "Residual", "check_consistency"]

#: How far s may be from 0 at the start and 1 at the end.
ENDPOINT_TOLERANCE = 1e-9


@dataclass(frozen=True)
class Residual:
    """The largest residual of one consistency check and where it occurs.

    Attributes:
        value: The largest residual (relative to the torque limit for dynamics, [m] for the
            path, [rad] for the orientation).
        t: When [s].
        robot: Robot index, 0 or 1.
        robot_name: The robot's name.
        joint: Joint index (0-based), None for the path.
        tolerance: The largest residual that passes.
    """

    value: float
    t: float
    robot: int
    robot_name: str
    joint: int | None
    tolerance: float

    @property
    def passed(self) -> bool:
        """Whether the residual is within the tolerance."""
        return self.value <= self.tolerance

    @property
    def where(self) -> str:
        """E.g. ``joint 1 of robot 2 (right) at t = 0.2 s``."""
        who = f"robot {self.robot + 1} ({self.robot_name})"
        if self.joint is not None:
            who = f"joint {self.joint + 1} of {who}"
        return f"{who} at t = {self.t:.6f} s"


@dataclass(frozen=True)
class ConsistencyReport:
    """Dynamics, path and task consistency of a plan file.

    Attributes:
        dynamics: Largest |τ − inverse_dynamics(q, q̇, q̈)| / torque limit.
        path: Largest |FK(q) − G(s)| [m].
        start_s: (s1, s2) at the first sample.
        end_s: (s1, s2) at the last sample.
        orientation: Largest angle between the TCP's rotation and the path's [rad], over the
            robots that follow their path's orientation; None when none does.
    """

    dynamics: Residual
    path: Residual
    start_s: tuple[float, float]
    end_s: tuple[float, float]
    orientation: Residual | None = None

    @property
    def completes_task(self) -> bool:
        """Whether the motion runs from s = (0, 0) to s = (1, 1)."""
        return (max(abs(s) for s in self.start_s) <= ENDPOINT_TOLERANCE
                and max(abs(1 - s) for s in self.end_s) <= ENDPOINT_TOLERANCE)

    @property
    def passed(self) -> bool:
        """Whether every consistency check passes."""
        return (self.dynamics.passed and self.path.passed and self.completes_task
                and (self.orientation is None or self.orientation.passed))


def _worst(per_robot, tolerance: float, per_joint: bool) -> Residual:
    best = None
    for r, name, values, t in per_robot:
        values = values.reshape(len(values), -1)
        i, j = np.unravel_index(int(np.argmax(values)), values.shape)
        found = Residual(float(values[i, j]), float(t[i]), r, name,
                         int(j) if per_joint else None, tolerance)
        if best is None or found.value > best.value:
            best = found
    return best  # type: ignore[return-value]


def check_consistency(motion: PlannedMotion, *, tolerance: float = 1e-6,
                      path_tolerance: float = 1e-6,
                      orientation_tolerance: float = 1e-6) -> ConsistencyReport:
    """Check torques against inverse dynamics and joints against the paths at every sample.

    Args:
        motion: The plan.
        tolerance: Largest |τ − inverse dynamics| relative to the torque limit.
        path_tolerance: Largest |FK(q) − G(s)| [m].
        orientation_tolerance: Largest angle between the TCP's rotation and the path's [rad]
            (6-joint arms from URDF).
    """
    dynamics, path, orientation = [], [], []
    for r, (task, robot) in enumerate(zip(motion.scenario.robots, motion.robots, strict=True)):
        arm = task.arm
        scale = np.maximum(np.abs(arm.torque_lower), np.abs(arm.torque_upper))
        gap = np.abs(robot.tau - reference_torques(arm, robot.q, robot.dq, robot.ddq))
        static = np.where(robot.dq == 0, np.asarray(arm.coulomb_friction), 0.0)
        residual = np.clip(gap - static, 0.0, None) / scale
        dynamics.append((r, task.name, residual, motion.t))
        rows = list(path_rows(arm))
        offset = tool_positions(arm, robot.q) - np.asarray(task.path.position(robot.s))
        path.append((r, task.name, np.linalg.norm(offset[:, rows], axis=1), motion.t))
        if follows_orientation(arm):
            angle = orientation_error(arm, task.path, robot.q, robot.s)
            orientation.append((r, task.name, angle, motion.t))
    r1, r2 = motion.robots
    return ConsistencyReport(
        _worst(dynamics, tolerance, True), _worst(path, path_tolerance, False),
        (float(r1.s[0]), float(r2.s[0])), (float(r1.s[-1]), float(r2.s[-1])),
        _worst(orientation, orientation_tolerance, False) if orientation else None)
