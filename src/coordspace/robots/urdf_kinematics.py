r"""Compiled forward kinematics of serial revolute chains over many configurations at once.

:class:`~coordspace.robots.urdf.UrdfArm` reads its chain from the pinocchio model once
(:func:`chain_from_model`) and evaluates it here, N configurations per call, in numba kernels:
no Python loop per configuration. The results are pinocchio's (the tests check them against
pinocchio to 1e-12); only the order of the floating-point operations differs.

The chain. Joint k (k = 1..n) sits at the fixed placement (P_k, t_k) in the frame of joint
k − 1 (frame 0: the base, whose world pose (R_0, o_0) is the arm's ``base``; fixed joints are
already folded into the placements by pinocchio) and turns by q_k about its unit axis a_k
(in its own frame):

.. math::

    R_k = R_{k-1} P_k \operatorname{Rot}(a_k, q_k), \qquad o_k = o_{k-1} + R_{k-1} t_k,
    \qquad z_k = R_{k-1} P_k a_k,

z_k the world axis of joint k. A point x fixed to joint J's frame moves at
:math:`\dot x = \sum_{k \le J} \dot q_k\, z_k \times (x - o_k)`, which gives the world-aligned
Jacobian [z_k × (x − o_k); z_k] and, with q̈ = 0, the acceleration bias J̇q̇ by the recursion

.. math::

    \omega_k = \omega_{k-1} + z_k \dot q_k, \quad
    \alpha_k = \alpha_{k-1} + (\omega_{k-1} \times z_k)\,\dot q_k, \quad
    a_k = a_{k-1} + \alpha_{k-1} \times d_k + \omega_{k-1} \times (\omega_{k-1} \times d_k),

d_k = o_k − o_{k−1}, and at the point: p̈ = a_J + α_J × r + ω_J × (ω_J × r), r = x − o_J;
ω̇ = α_J (pinocchio's classical acceleration, ``LOCAL_WORLD_ALIGNED``).

The kernels are in :mod:`coordspace.robots.urdf_kernels` (one self-contained module).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pinocchio as pin

from coordspace.robots import urdf_kernels as _k

__all__ = [
    "Chain",
    "FramePoint",
    "PoseSolution",
    "Tolerances",
    "capsule_points",
    "chain_from_model",
    "continue_poses",
    "evaluate_poses",
    "frame_jacobian",
    "frame_jdot_qdot",
    "frame_point",
    "frame_pose",
    "frame_pose_jacobian",
    "newton_poses",
]


class Chain(NamedTuple):
    """A serial chain of revolute joints in the world frame.

    Attributes:
        rotations: Joint placements' rotations P_k in the previous joint's frame, (n, 3, 3).
        translations: Joint placements' translations t_k [m], (n, 3).
        axes: Unit joint axes a_k in their own frames, (n, 3).
        base_rotation: World rotation R_0 of the base frame, (3, 3).
        base_translation: World position o_0 of the base frame [m], (3,).
    """

    rotations: np.ndarray
    translations: np.ndarray
    axes: np.ndarray
    base_rotation: np.ndarray
    base_translation: np.ndarray


class FramePoint(NamedTuple):
    """A frame fixed to one joint's frame of a chain.

    Attributes:
        joint: The joint k that carries it (0: the base), an int.
        rotation: Its rotation in joint k's frame, (3, 3).
        translation: Its origin in joint k's frame [m], (3,).
    """

    joint: int
    rotation: np.ndarray
    translation: np.ndarray


def _c(a: np.ndarray) -> np.ndarray:
    return np.ascontiguousarray(a, dtype=np.float64)


def chain_from_model(model: pin.Model, base: np.ndarray) -> Chain:
    """The chain of a pinocchio model of one-angle revolute joints, placed at ``base`` (4×4).

    Each joint's axis is the angular part of its motion subspace (pinocchio's joint Jacobian
    in its own frame), so aligned (RX, RY, RZ) and unaligned revolute joints read alike.
    """
    n = model.njoints - 1
    data = model.createData()
    pin.computeJointJacobians(model, data, pin.neutral(model))
    axes = np.empty((n, 3))
    for k in range(1, n + 1):
        col = pin.getJointJacobian(model, data, k, pin.LOCAL)[:, model.idx_vs[k]]
        axes[k - 1] = col[3:] / np.linalg.norm(col[3:])
    rotations = np.array([model.jointPlacements[k].rotation for k in range(1, n + 1)])
    translations = np.array([model.jointPlacements[k].translation for k in range(1, n + 1)])
    base = np.asarray(base, dtype=float)
    return Chain(_c(rotations.reshape(n, 3, 3)), _c(translations.reshape(n, 3)), _c(axes),
                 _c(base[:3, :3]), _c(base[:3, 3]))


def frame_point(model: pin.Model, frame_id: int) -> FramePoint:
    """The :class:`FramePoint` of a pinocchio frame (its parent joint and placement)."""
    frame = model.frames[frame_id]
    return FramePoint(int(frame.parentJoint), _c(frame.placement.rotation),
                      _c(frame.placement.translation))


# ---------------------------------------------------------------------------- wrappers
def frame_pose(chain: Chain, frame: FramePoint, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """World positions [m] (N, 3) and rotations (N, 3, 3) of a frame at configurations (N, n)."""
    q = _c(q)
    pos, rot = np.empty((len(q), 3)), np.empty((len(q), 3, 3))
    _k.pose_kernel(q, *chain, frame.joint, frame.rotation, frame.translation, pos, rot,
                   np.empty((0, 6, q.shape[1])), False)
    return pos, rot


def frame_pose_jacobian(chain: Chain, frame: FramePoint, q: np.ndarray
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`frame_pose` and :func:`frame_jacobian` from one pass over the chain."""
    q = _c(q)
    pos, rot = np.empty((len(q), 3)), np.empty((len(q), 3, 3))
    jac = np.empty((len(q), 6, q.shape[1]))
    _k.pose_kernel(q, *chain, frame.joint, frame.rotation, frame.translation, pos, rot, jac,
                   True)
    return pos, rot, jac


def frame_jacobian(chain: Chain, frame: FramePoint, q: np.ndarray) -> np.ndarray:
    """World-aligned Jacobian [linear (m/rad); angular] of a frame's origin, (N, 6, n)."""
    return frame_pose_jacobian(chain, frame, q)[2]


def frame_jdot_qdot(chain: Chain, frame: FramePoint, q: np.ndarray, dq: np.ndarray
                    ) -> np.ndarray:
    """J̇q̇ of a frame's origin (classical acceleration at q̈ = 0), world-aligned, (N, 6)."""
    q, dq = _c(q), _c(dq)
    out = np.empty((len(q), 6))
    _k.bias_kernel(q, dq, *chain, frame.joint, frame.rotation, frame.translation, out)
    return out


def capsule_points(chain: Chain, joints: np.ndarray, ends: np.ndarray, q: np.ndarray
                   ) -> np.ndarray:
    """World end points [m] (N, C, 2, 3) of segments fixed to joints' frames.

    Args:
        chain: The chain.
        joints: The joint that carries each segment (0: the base), int (C,).
        ends: Each segment's two ends in its joint's frame [m], (C, 2, 3).
        q: Configurations [rad], (N, n).
    """
    q = _c(q)
    out = np.empty((len(q), len(joints), 2, 3))
    _k.capsule_kernel(q, *chain, np.ascontiguousarray(joints, dtype=np.int64), _c(ends), out)
    return out


# ---------------------------------------------------------------------------- Newton on poses
class Tolerances(NamedTuple):
    """Newton's method's stopping rule and step limit.

    Attributes:
        position: Largest position error [m] (norm of the task rows among x, y, z).
        rotation: Largest rotation error [rad] (norm of the task rows among the rotation's).
        steps: Largest number of Newton steps.
    """

    position: float
    rotation: float
    steps: int


def newton_poses(chain: Chain, frame: FramePoint, rows: np.ndarray, q: np.ndarray,
                 position: np.ndarray, rotation: np.ndarray, tol: Tolerances
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    r"""Newton's method Δq = J⁻¹ e(q) on the pose error of a frame, every row on its own.

    e = (p_target − p(q); log(R_target R(q)ᵀ)) [m, rad], world frame; J the world-aligned
    Jacobian; both restricted to the task ``rows`` (square: as many rows as joints).

    Args:
        chain: The chain.
        frame: The frame (the TCP).
        rows: Task rows of the 6-D error, int (n,).
        q: Initial guesses [rad], (N, n).
        position: Target positions [m], (N, 3).
        rotation: Target rotations, (N, 3, 3).
        tol: Stopping rule.

    Returns:
        q [rad] (N, n); converged (N,); the full 6-D pose errors (N, 6) at the final q.
    """
    q = np.array(q, dtype=np.float64, order="C")
    ok, err = np.empty(len(q), dtype=np.bool_), np.empty((len(q), 6))
    _k.newton_kernel(q, _c(position), _c(rotation), rows, int(tol.steps), float(tol.position),
                     float(tol.rotation), *chain, frame.joint, frame.rotation,
                     frame.translation, ok, err)
    return q, ok, err


class PoseSolution(NamedTuple):
    """:func:`evaluate_poses`: q to full precision and its first two path derivatives.

    Attributes:
        q: Joint angles [rad], (N, n).
        converged: Whether Newton converged, (N,).
        error: Final 6-D pose errors, (N, 6).
        regular: Whether the task Jacobian at q is regular (θ′, θ″ are NaN where not), (N,).
        dq: θ′ [rad per unit of the path parameter], (N, n).
        ddq: θ″, (N, n).
    """

    q: np.ndarray
    converged: np.ndarray
    error: np.ndarray
    regular: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray


def evaluate_poses(chain: Chain, frame: FramePoint, rows: np.ndarray, q: np.ndarray,
                   position: np.ndarray, rotation: np.ndarray, first: np.ndarray,
                   second: np.ndarray, tol: Tolerances) -> PoseSolution:
    r""":func:`newton_poses`, then θ′ = J⁻¹ first and θ″ = J⁻¹ (second − J̇(θ, θ′) θ′).

    Args:
        chain: The chain.
        frame: The frame (the TCP).
        rows: Task rows of the 6-D error, int (n,).
        q: Initial guesses [rad], (N, n).
        position: Target positions [m], (N, 3).
        rotation: Target rotations, (N, 3, 3).
        tol: Stopping rule.
        first: The pose's first derivative (p′; ω) along the path, (N, 6).
        second: Its second derivative (p″; ω′), (N, 6).
    """
    q = np.array(q, dtype=np.float64, order="C")
    count, n = q.shape
    ok, err = np.empty(count, dtype=np.bool_), np.empty((count, 6))
    regular, dq, ddq = np.empty(count, dtype=np.bool_), np.empty((count, n)), np.empty((count, n))
    _k.evaluate_kernel(q, _c(position), _c(rotation), _c(first), _c(second), rows,
                       int(tol.steps), float(tol.position), float(tol.rotation), *chain,
                       frame.joint, frame.rotation, frame.translation, ok, err, regular, dq, ddq)
    return PoseSolution(q, ok, err, regular, dq, ddq)


def continue_poses(chain: Chain, frame: FramePoint, rows: np.ndarray, start: int,
                   qs: np.ndarray, dq_prev: np.ndarray, targets: tuple[np.ndarray, ...],
                   grid: np.ndarray, tol: Tolerances, jump: tuple[float, float]) -> int:
    """Continuation steps from ``start`` on a grid, in place; the first step left undone or −1.

    Each step k: Newton from qs[k−1] + θ′_{k−1} Δs; θ′ at the solution with the right and
    left twists; accepted if ‖Δq‖∞ ≤ jump[0] max(‖θ′_{k−1}‖∞, ‖θ′_left‖∞) Δs + jump[1] and
    the trapezoid rule ½ (θ′_{k−1} + θ′_left) Δs matches Δq to a quarter (+ jump[1]).

    Args:
        chain: The chain.
        frame: The frame (the TCP).
        rows: Task rows of the 6-D error, int (n,).
        start: First step (≥ 1).
        qs: q on the grid [rad], (M, n), rows before ``start`` filled; updated in place.
        dq_prev: θ′ at step start − 1, (n,); updated in place.
        targets: Positions (M, 3), rotations (M, 3, 3), twists (M, 6), left-hand twists (M, 6).
        grid: The grid of s, (M,).
        tol: Newton's stopping rule.
        jump: The jump factor and slack [rad].
    """
    pos, rot, twist, left = (_c(t) for t in targets)
    return int(_k.continuation_kernel(
        int(start), qs, dq_prev, pos, rot, twist, left, _c(grid), rows, int(tol.steps),
        float(tol.position), float(tol.rotation), float(jump[0]), float(jump[1]), *chain,
        frame.joint, frame.rotation, frame.translation))
