"""Inverse kinematics of arms from URDF at 3-D tool poses: Newton, damped Newton, DH frames.

The solvers :class:`~coordspace.paths.joint3d.UrdfArmPath` uses: the pose error (position;
rotation vector of R_target Rᵀ, world frame), Newton's method on it, a damped Newton
(Levenberg–Marquardt) from a far guess, the smallest singular value of the TCP Jacobian, and
the constant frames that map an arm's kinematics onto UR's DH form (:func:`dh_frames`). An
arm of fewer than six joints is seen through its task rows (:class:`TaskArm`: x, y for two
joints; x, y, z for three).
"""

from __future__ import annotations

import math
from typing import Protocol

import numpy as np

from coordspace.exceptions import PathError
from coordspace.robots.ur_ik import URDH, ur_fk
from coordspace.robots.urdf_kinematics import Chain, FramePoint, Tolerances, newton_poses

__all__ = ["POSITION_TOLERANCE", "ROTATION_TOLERANCE", "TASK_ROWS", "Pose", "TaskArm",
           "compiled_chain", "dh_frames", "levenberg_marquardt", "newton_ik", "pose_error",
           "rotation_error", "sigma_min", "tolerances"]

#: Newton's method stops at this position error [m] ...
POSITION_TOLERANCE = 1e-12
#: ... and this rotation error [rad].
ROTATION_TOLERANCE = 1e-12
_NEWTON_STEPS = 30
_LM_STEPS = 400


class Pose(Protocol):
    """A tool pose sample along a path (:class:`~coordspace.paths.path3d.PoseSample`)."""

    position: np.ndarray
    first: np.ndarray
    second: np.ndarray
    rotation: np.ndarray
    omega: np.ndarray
    omega_dot: np.ndarray


# ---------------------------------------------------------------------------- kinematics
def _rotvec(m: np.ndarray) -> np.ndarray:
    """Rotation vectors of rotation matrices (N, 3, 3), (N, 3), angle in [0, π]."""
    v = 0.5 * np.stack((m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0],
                        m[:, 1, 0] - m[:, 0, 1]), axis=1)
    sin = np.linalg.norm(v, axis=1)
    cos = np.clip(0.5 * (np.trace(m, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    angle = np.arctan2(sin, cos)
    with np.errstate(invalid="ignore", divide="ignore"):
        scale = np.where(sin > 1e-300, angle / np.where(sin > 0, sin, 1.0), 1.0)
    out = v * scale[:, None]
    near_pi = (cos < -0.9) & (sin < 1e-6)
    for i in np.flatnonzero(near_pi):  # axis from the symmetric part, sign from v
        sym = 0.5 * (m[i] + m[i].T) - cos[i] * np.eye(3)
        k = int(np.argmax(np.diag(sym)))
        axis = sym[:, k] / np.linalg.norm(sym[:, k])
        if axis @ v[i] < 0:
            axis = -axis
        out[i] = angle[i] * axis
    return out


def rotation_error(target: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """The rotation vector of R_target Rᵀ [rad], world frame, (N, 3).

    Args:
        target: Target rotations, (N, 3, 3).
        rotation: Current rotations, (N, 3, 3).
    """
    return _rotvec(target @ np.swapaxes(rotation, 1, 2))


def pose_error(arm, q: np.ndarray, position: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """The pose error (position [m]; rotation vector [rad]) of configurations, (N, 6).

    Only the arm's task rows (:class:`TaskArm`) where it has fewer than six joints.
    """
    pose = arm.tcp_pose(q)
    err = np.concatenate((position - pose.position,
                          rotation_error(rotation, pose.rotation)), axis=1)
    rows = getattr(arm, "task_rows", None)
    return err if rows is None else err[:, rows]


class TaskArm:
    """An arm of n < 6 joints seen through n rows of its pose: its task coordinates.

    A SCARA (2 joints, axes along z) follows the tool's x and y; a 3-joint arm its position.
    The Jacobian and J̇q̇ are those rows, square; the path's orientation is not followed.
    """

    def __init__(self, arm, rows: tuple[int, ...]):
        self._arm = arm
        self.task_rows = rows

    def __getattr__(self, name: str):
        return getattr(self._arm, name)

    def tcp_jacobian(self, q: np.ndarray) -> np.ndarray:
        """The task rows of the TCP Jacobian, (N, n, n)."""
        return self._arm.tcp_jacobian(q)[:, self.task_rows, :]

    def tcp_jdot_qdot(self, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """The task rows of J̇q̇, (N, n)."""
        return self._arm.tcp_jdot_qdot(q, dq)[:, self.task_rows]


#: Task rows of arms with fewer than six joints: x, y (2 joints); x, y, z (3 joints).
TASK_ROWS = {2: (0, 1), 3: (0, 1, 2)}


def _converged(err: np.ndarray) -> np.ndarray:
    return ((np.linalg.norm(err[:, :3], axis=1) <= POSITION_TOLERANCE)
            & (np.linalg.norm(err[:, 3:], axis=1) <= ROTATION_TOLERANCE))


def compiled_chain(arm) -> tuple[Chain, FramePoint, np.ndarray] | None:
    """The arm's chain, TCP and task rows for the compiled kernels, or None without them.

    Arms from URDF (:class:`~coordspace.robots.urdf.UrdfArm`, and a :class:`TaskArm` of one)
    have them (``kinematic_chain``); any other arm goes through its ``tcp_pose`` and
    ``tcp_jacobian``.
    """
    chain = getattr(arm, "kinematic_chain", None)
    if chain is None:
        return None
    rows = getattr(arm, "task_rows", None)
    return chain[0], chain[1], np.arange(6) if rows is None else np.array(rows, dtype=np.int64)


def newton_ik(arm, q: np.ndarray, position: np.ndarray, rotation: np.ndarray,
              steps: int = _NEWTON_STEPS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Newton's method on the pose error, every row on its own (compiled for URDF arms).

    Args:
        arm: The arm (``tcp_pose``, ``tcp_jacobian``).
        q: Initial guesses [rad], (N, n).
        position: Target positions [m], (N, 3).
        rotation: Target rotations, (N, 3, 3).
        steps: Largest number of Newton steps.

    Returns:
        q [rad] (N, n); whether each row converged to 1e-12 m and 1e-12 rad (N,); the final
        pose errors (N, 6) (their task rows for a :class:`TaskArm`).
    """
    compiled = compiled_chain(arm)
    if compiled is not None:
        chain, tcp, rows = compiled
        q, ok, err = newton_poses(chain, tcp, rows, q, position, rotation, tolerances(steps))
        return q, ok, err[:, rows]
    q = np.array(q, dtype=float)
    err = pose_error(arm, q, position, rotation)
    done = _converged(err)
    for _ in range(steps):
        active = np.flatnonzero(~done & np.all(np.isfinite(err), axis=1))
        if not len(active):
            break
        jac = arm.tcp_jacobian(q[active])
        try:
            q[active] += np.linalg.solve(jac, err[active][:, :, None])[:, :, 0]
        except np.linalg.LinAlgError:
            break
        err[active] = pose_error(arm, q[active], position[active], rotation[active])
        done[active] = _converged(err[active])
    return q, done, err


def tolerances(steps: int = _NEWTON_STEPS) -> Tolerances:
    """Newton's stopping rule: 1e-12 m, 1e-12 rad, at most ``steps`` steps."""
    return Tolerances(POSITION_TOLERANCE, ROTATION_TOLERANCE, steps)


def levenberg_marquardt(arm, q: np.ndarray, position: np.ndarray, rotation: np.ndarray
                         ) -> tuple[np.ndarray, bool, np.ndarray]:
    """Damped Newton (Levenberg–Marquardt) from a far guess, one pose; (q, converged, err)."""
    q = np.array(q, dtype=float)[None]
    pos, rot = position[None], rotation[None]
    err = pose_error(arm, q, pos, rot)
    cost = float(err[0] @ err[0])
    lam = 1e-3
    for _ in range(_LM_STEPS):
        if _converged(err)[0]:
            break
        jac = arm.tcp_jacobian(q)[0]
        hess = jac.T @ jac
        step = np.linalg.solve(hess + lam * np.diag(np.diag(hess) + 1e-12), jac.T @ err[0])
        trial = q + step
        err_t = pose_error(arm, trial, pos, rot)
        cost_t = float(err_t[0] @ err_t[0])
        if cost_t < cost:
            q, err, cost, lam = trial, err_t, cost_t, max(lam / 3.0, 1e-12)
        else:
            lam *= 4.0
            if lam > 1e12:
                break
    q, ok, err = newton_ik(arm, q, pos, rot)  # polish to full precision
    return q[0], bool(ok[0]), err[0]


def sigma_min(arm, q: np.ndarray) -> np.ndarray:
    """Smallest singular value of the TCP Jacobian at configurations (N, n), (N,)."""
    return np.linalg.svd(arm.tcp_jacobian(q), compute_uv=False)[:, -1]


def dh_frames(arm, dh: URDH, samples: int = 6, seed: int = 0
              ) -> tuple[np.ndarray, np.ndarray, float]:
    """The constant transforms A, B with ``arm.tcp_pose(q) = A · ur_fk(dh, q) · B``.

    A is the DH base frame 0 in the world, B the arm's TCP frame in the DH flange frame 6.
    Solved as the robot-world/hand-eye equation T_k Y = X F_k (X = A, Y = B⁻¹) from
    ``samples`` seeded random configurations: the rotations from the null vector of the
    stacked linear equations, then the translations by least squares.

    Args:
        arm: A 6-joint arm (``tcp_pose``).
        dh: The DH lengths its kinematics should match.
        samples: Number of configurations used.
        seed: Seed of the configurations.

    Returns:
        A (4, 4), B (4, 4) and the largest residual [m or rad] of the identity at as many
        other random configurations (≈ 1e-15 when the arm is of the UR form with these
        lengths and no joint offsets).
    """
    rng = np.random.default_rng(seed)
    qs = rng.uniform(-math.pi, math.pi, (2 * samples, 6))
    pose = arm.tcp_pose(qs)
    fk = np.array([ur_fk(dh, q) for q in qs])
    eye = np.eye(3)
    rows = [np.hstack((np.kron(eye, pose.rotation[k]), -np.kron(fk[k, :3, :3].T, eye)))
            for k in range(samples)]
    null = np.linalg.svd(np.vstack(rows))[2][-1]
    r_y, r_x = null[:9].reshape(3, 3, order="F"), null[9:].reshape(3, 3, order="F")
    r_x, r_y = _nearest_rotation(r_x), _nearest_rotation(r_y)
    lhs = np.vstack([np.hstack((pose.rotation[k], -eye)) for k in range(samples)])
    rhs = np.concatenate([r_x @ fk[k, :3, 3] - pose.position[k] for k in range(samples)])
    t = np.linalg.lstsq(lhs, rhs, rcond=None)[0]
    a, y = np.eye(4), np.eye(4)
    a[:3, :3], a[:3, 3] = r_x, t[3:]
    y[:3, :3], y[:3, 3] = r_y, t[:3]
    b = np.linalg.inv(y)
    pred = a @ fk[samples:] @ b
    residual = max(float(np.abs(pred[:, :3, 3] - pose.position[samples:]).max()),
                   float(np.abs(pred[:, :3, :3] - pose.rotation[samples:]).max()))
    return a, b, residual


def _nearest_rotation(m: np.ndarray) -> np.ndarray:
    """The rotation nearest to a multiple of one (the null vector's scale and sign removed)."""
    u, _, vt = np.linalg.svd(m)
    r = u @ vt
    if np.linalg.det(r) < 0:
        r = -r
        if np.linalg.det(r) < 0:  # pragma: no cover - a 3x3 flips sign with its negation
            raise PathError("the arm's kinematics are not of the UR DH form")
    return r


# ---------------------------------------------------------------------------- the path
