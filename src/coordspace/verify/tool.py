r"""The verifier's view of a robot's tool: where it is, how it turns, which rows its path fixes.

Also the reference torques of check 1 (:func:`reference_torques`): for an arm from URDF
pinocchio's own RNEA, not the compiled kernel the planner's path torques come from.

The robot interface (:class:`~coordspace.robots.protocol.Robot`) gives the capsules and the
dynamics of either kind of arm; the tool is where the two kinds differ, and this module is
the one place that asks which kind an arm is:

* a planar arm (:class:`~coordspace.robots.PlanarArm`): its end effector (x, y) [m]
  (``end_effector``, ``jacobian``) along a 2-D path; no orientation;
* an arm from URDF (:class:`~coordspace.robots.urdf.UrdfArm`): its TCP (x, y, z) [m] and
  rotation (``tcp_pose``, ``tcp_jacobian``) along a 3-D tool path
  (:class:`~coordspace.paths.path3d.Path3D`).

**What the path fixes.** A 6-joint arm follows the path's position and orientation. An arm
of fewer joints follows only its task rows (:data:`coordspace.paths.ik3d.TASK_ROWS`: x, y
for two joints, a SCARA; x, y, z for three), as its joint path does
(:class:`~coordspace.paths.joint3d.UrdfArmPath`): the other rows are the arm's own (a SCARA's
tool height), and the verifier compares only the followed rows with the path.
"""

from __future__ import annotations

import numpy as np

from coordspace.paths.ik3d import TASK_ROWS, rotation_error
from coordspace.robots.arm import PlanarArm

__all__ = [
    "capsule_label",
    "follows_orientation",
    "orientation_error",
    "path_rows",
    "reference_torques",
    "rotation_angle",
    "tool_jacobian",
    "tool_name",
    "tool_positions",
]


def _planar(arm) -> bool:
    return isinstance(arm, PlanarArm)


def tool_name(arm) -> str:
    """``"end effector"`` (planar) or ``"TCP"`` (an arm from URDF), for messages."""
    return "end effector" if _planar(arm) else "TCP"


def tool_positions(arm, q: np.ndarray) -> np.ndarray:
    """Tool positions [m] at configurations (N, n): (N, 2) planar, (N, 3) from URDF."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if _planar(arm):
        return np.asarray(arm.end_effector(q), dtype=float).reshape(len(q), 2)
    return np.asarray(arm.tcp_pose(q).position, dtype=float).reshape(len(q), 3)


def tool_jacobian(arm, q: np.ndarray) -> np.ndarray:
    """Linear tool Jacobian ∂x/∂q [m/rad], (N, 2, n) planar or (N, 3, n) from URDF."""
    q = np.atleast_2d(np.asarray(q, dtype=float))
    if _planar(arm):
        return np.asarray(arm.jacobian(q), dtype=float).reshape(len(q), 2, -1)
    return np.asarray(arm.tcp_jacobian(q), dtype=float).reshape(len(q), 6, -1)[:, :3]


def path_rows(arm) -> tuple[int, ...]:
    """The position rows that the arm's path fixes (see the module notes)."""
    if _planar(arm):
        return (0, 1)
    return TASK_ROWS.get(arm.n_joints, (0, 1, 2))


def follows_orientation(arm) -> bool:
    """Whether the arm follows its path's orientation (a 6-joint arm from URDF)."""
    return not _planar(arm) and arm.n_joints == 6


def rotation_angle(target: np.ndarray, actual: np.ndarray) -> np.ndarray:
    r"""Angle [rad] of :math:`R_{target} R^T` (the rotation vector's norm), (N,).

    Args:
        target: Rotation matrices, (N, 3, 3).
        actual: Rotation matrices, (N, 3, 3).
    """
    return np.linalg.norm(rotation_error(np.asarray(target).reshape(-1, 3, 3),
                                         np.asarray(actual).reshape(-1, 3, 3)), axis=1)


def orientation_error(arm, path, q: np.ndarray, s: np.ndarray) -> np.ndarray:
    r"""Angle [rad] between the TCP's rotation at q and the path's at s, (N,).

    The angle of the rotation :math:`R_{path}(s)\,R(q)^T` (:func:`rotation_angle`).
    """
    q = np.atleast_2d(np.asarray(q, dtype=float))
    return rotation_angle(path.evaluate(np.asarray(s, dtype=float)).rotation,
                          arm.tcp_pose(q).rotation)


def capsule_label(arm, c: int) -> str:
    """How messages name capsule ``c`` (0-based): ``link 2`` or ``capsule 4 (upper_arm_link)``."""
    return arm.capsule_labels[c]


def reference_torques(arm, q: np.ndarray, dq: np.ndarray, ddq: np.ndarray) -> np.ndarray:
    """τ = M q̈ + C q̇ + g + friction [N m] by a reference implementation, shape (N, n).

    A planar arm's closed form (``inverse_dynamics``); for an arm from URDF pinocchio's RNEA
    per sample, so that check 1 compares two implementations (the planner's path torques
    come from :mod:`coordspace.robots.urdf_rnea`).
    """
    if _planar(arm):
        return arm.inverse_dynamics(q, dq, ddq)
    import pinocchio as pin

    q, dq, ddq = (np.atleast_2d(np.asarray(x, dtype=float)) for x in (q, dq, ddq))
    data = arm.model.createData()
    out = np.empty_like(q)
    for k in range(len(q)):
        out[k] = pin.rnea(arm.model, data, q[k], dq[k], ddq[k])
    return out + arm.friction(dq)
