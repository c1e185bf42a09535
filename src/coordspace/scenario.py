"""The task: two arms, each with its end-effector path, a safety margin and a coordination.

These value objects sit at the level of robots and paths, so that every higher layer
(coordination space, timing, planning) can take a :class:`Scenario`; :mod:`coordspace.io`
reads them from YAML files. A scenario is planar (two :class:`~coordspace.robots.PlanarArm`
along 2-D paths) or 3-D (two arms from URDF, :class:`~coordspace.robots.urdf.UrdfArm`, along
3-D tool paths with orientation, :class:`~coordspace.paths.path3d.Path3D`); each task's
:attr:`RobotTask.joint_path` is an :class:`~coordspace.paths.joint.ArmPath` either way (the
robot interface the pipeline uses). The coordination space, time scaling, the planner,
the plan folders and the verifier take either kind.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from coordspace.defaults import GRIDPOINTS
from coordspace.exceptions import ModelError
from coordspace.paths.blends import BlendedPath
from coordspace.paths.cartesian import CartesianPath
from coordspace.paths.joint import SINGULARITY_TOLERANCE, JointPath
from coordspace.robots.arm import PlanarArm

__all__ = ["Coordination", "RobotTask", "Scenario"]


@dataclass(frozen=True)
class RobotTask:
    """One robot and the path its end effector must follow.

    Attributes:
        arm: The arm (its ``name`` names the robot in every output).
        path: The end-effector path (with its corners blended, when ``blended`` is given).
        path_speed_limit: Largest end-effector speed along the path [m/s], or None.
        singularity_tolerance: Smallest admissible |sin θ2| along the path.
        blended: The record of the corner blends that made ``path`` (``blended.path`` is
            ``path``), or None when the corners are not blended.
        start: 3-D arms only: where the inverse kinematics along the path starts, joint
            angles (n,) [rad] or branch flags ({"shoulder": "left", "elbow": "up",
            "wrist": "noflip"}); None for planar arms (their elbow is the arm's).
    """

    arm: PlanarArm
    path: CartesianPath
    path_speed_limit: float | None = None
    singularity_tolerance: float = SINGULARITY_TOLERANCE
    blended: BlendedPath | None = None
    start: object = None
    _joint_path: list = field(default_factory=list, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        v = self.path_speed_limit
        if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ModelError("path_speed_limit", v, "must be > 0 [m/s]")
        if self.blended is not None and self.blended.path != self.path:
            other = f"blends of another path ({self.blended.path.length:.6g} m long)"
            raise ModelError("blended", other,
                             "must record the blends that made path (blended.path == path)")

    @property
    def name(self) -> str:
        """The robot's name."""
        return self.arm.name

    @property
    def planar(self) -> bool:
        """Whether the arm is planar (else an arm from URDF along a 3-D path)."""
        return isinstance(self.arm, PlanarArm)

    @property
    def joint_path(self) -> JointPath:
        """The joint path θ(s) (built and validated on first use)."""
        if not self._joint_path:
            if self.planar:
                self._joint_path.append(JointPath(self.arm, self.path,
                                                  self.singularity_tolerance))
            else:
                from coordspace.paths.joint3d import UrdfArmPath

                self._joint_path.append(UrdfArmPath(self.arm, self.path, self.start,
                                                    self.singularity_tolerance))
        return self._joint_path[0]


@dataclass(frozen=True)
class Coordination:
    """How the two robots are coordinated.

    Attributes:
        curve: s2 as an expression of s1 (e.g. ``"s1**2"``), or None: the planner chooses
            the curve (``coordination: auto``).
        method: Time-scaling method ("auto", "reachability", "integration",
            "dynamic_programming").
        gridpoints: Knots of the time-scaling grid.
        start_speed: σ̇ at the start [1/s] (0: from rest).
        end_speed: σ̇ at the end [1/s] (0: to rest).
    """

    curve: str | None = None
    method: str = "auto"
    gridpoints: int = GRIDPOINTS
    start_speed: float = 0.0
    end_speed: float = 0.0


@dataclass(frozen=True)
class Scenario:
    """Two robots sharing a plane.

    Attributes:
        robots: Robot 1 and robot 2.
        safety_margin: Required clearance d0 between the capsule surfaces [m], ≥ 0.
        gravity: Gravity along −y of the plane [m/s²]; 0 for horizontal (SCARA) arms.
        name: Scenario name.
        coordination: The coordination settings.
    """

    robots: tuple[RobotTask, RobotTask]
    safety_margin: float = 0.0
    gravity: float = 0.0
    name: str = "scenario"
    coordination: Coordination = field(default_factory=Coordination)

    def __post_init__(self) -> None:
        robots = tuple(self.robots)
        if len(robots) != 2:
            raise ModelError("robots", len(robots), "must be exactly two robots")
        object.__setattr__(self, "robots", robots)
        if not (math.isfinite(self.safety_margin) and self.safety_margin >= 0):
            raise ModelError("safety_margin", self.safety_margin, "must be ≥ 0 [m]")
        if robots[0].name == robots[1].name:
            raise ModelError("robots[1].name", robots[1].name, "must differ from robot 1's name")
        if robots[0].planar != robots[1].planar:
            raise ModelError("robots[1]", "planar" if robots[1].planar else "a URDF arm",
                             "must be of the same kind as robot 1 (both planar or both "
                             "arms from URDF)")

    @property
    def dimension(self) -> int:
        """2 for planar arms, 3 for arms from URDF."""
        return 2 if self.robots[0].planar else 3

    @property
    def arms(self) -> tuple[PlanarArm, PlanarArm]:
        """The two arms."""
        return self.robots[0].arm, self.robots[1].arm

    @property
    def joint_paths(self) -> tuple[JointPath, JointPath]:
        """The two joint paths."""
        return self.robots[0].joint_path, self.robots[1].joint_path
