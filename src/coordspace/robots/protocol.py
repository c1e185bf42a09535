"""The robot interface: what the pipeline needs of an arm, planar or from URDF.

Both :class:`~coordspace.robots.PlanarArm` and :class:`~coordspace.robots.UrdfArm` implement
:class:`Robot`: collision capsules in world coordinates, inverse and forward dynamics, the
torques of a path motion (:meth:`Robot.coefficients`), and the limits. The joint path along
the robot's tool path, with exact derivatives θ′(s), θ″(s), is the task's
:attr:`~coordspace.scenario.RobotTask.joint_path`, an :class:`~coordspace.paths.ArmPath`
(the planar :class:`~coordspace.paths.JointPath` or the URDF arm's
:class:`~coordspace.paths.joint3d.UrdfArmPath`). So the coordination space, the time scaling
and the verifier can take either kind without asking which it is.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

__all__ = ["Robot"]


@runtime_checkable
class Robot(Protocol):
    """An arm of n revolute joints as the pipeline sees it.

    Attributes:
        name: The robot's name.
        n_joints: n.
        gravity: Gravity [m/s²] (along −y of the plane for planar arms, −z of the world for
            arms from URDF).

    Both also carry ``joint_velocity_limits``, ``joint_limits`` and
    ``joint_acceleration_limits`` (``(lower, upper)`` per joint, or None), ``no_load_speeds``
    (per joint [rad/s], or None) and ``viscous_friction``, ``coulomb_friction`` (per joint).
    """

    name: str
    n_joints: int
    gravity: float

    @property
    def torque_lower(self) -> np.ndarray:
        """Lower torque limit per joint [N m], shape (n,)."""
        ...

    @property
    def torque_upper(self) -> np.ndarray:
        """Upper torque limit per joint [N m], shape (n,)."""
        ...

    @property
    def capsule_radii(self) -> np.ndarray:
        """Radius of each collision capsule [m], shape (C,)."""
        ...

    @property
    def capsule_labels(self) -> tuple[str, ...]:
        """How messages name each capsule (``link 2``; ``capsule 4 (upper_arm_link)``)."""
        ...

    def capsule_points(self, q: np.ndarray) -> np.ndarray:
        """World end points of every capsule's segment [m], shape (N, C, 2, 3)."""
        ...

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q) [kg m²], shape (N, n, n)."""
        ...

    def inverse_dynamics(self, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
        """τ = M q̈ + C q̇ + g + friction [N m], shape (N, n)."""
        ...

    def forward_dynamics(self, q: np.ndarray, dq: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """q̈ [rad/s²], shape (N, n)."""
        ...

    def coefficients(self, q: np.ndarray, dq_ds: np.ndarray, ddq_ds: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(a, b, c) of τ = a s̈ + b ṡ² + c along a path (without friction), each (N, n)."""
        ...
