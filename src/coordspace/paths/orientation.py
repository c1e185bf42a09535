r"""Tool orientation along a 3-D path: fixed, or per waypoint interpolated by slerp.

Rotations are 3 × 3 matrices R (tool frame → world frame). Roll-pitch-yaw angles follow the
URDF convention

.. math::

    R = R_z(\text{yaw})\,R_y(\text{pitch})\,R_x(\text{roll}).

**Per waypoint.** Waypoint k carries the rotation R_k and sits at s = s_k on the path (its
*knot*). Between knots k and k + 1 the rotation is the slerp

.. math::

    R(s) = R_k \exp([u_k]_\times \varphi_k \lambda(s)), \qquad
    \lambda(s) = \frac{s - s_k}{s_{k+1} - s_k},

with u_k φ_k = log(R_kᵀ R_{k+1}), φ_k ∈ [0, π). λ is linear in s, so that the angular velocity
per unit s, in the world frame (dR/ds = [ω]× R), is constant on each segment and its
derivative is zero there:

.. math::

    \omega(s) = \frac{R_k u_k \varphi_k}{s_{k+1} - s_k}, \qquad \omega'(s) = 0.

Both are exact (no finite differences). At a knot, ω and ω′ are those of the following
segment (as the path's derivatives at a breakpoint are those of the following piece); where
consecutive segments' ω differ, the knot is a corner of the path: the tool must stop there.

A rotation of exactly π between consecutive waypoints (within
:data:`HALF_TURN_TOLERANCE`) has no unique shortest slerp and is refused.

Helpers convert rotations to roll-pitch-yaw and to unit quaternions (x, y, z, w) for exports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import PathError, short_repr

__all__ = [
    "HALF_TURN_TOLERANCE",
    "Orientation",
    "OrientationProfile",
    "quaternion_to_rotation",
    "rotation_to_quaternion",
    "rotation_to_rpy",
    "rpy_to_rotation",
    "so3_exp",
    "so3_log",
]

#: A rotation between consecutive waypoints within this angle [rad] of π is refused.
HALF_TURN_TOLERANCE = 1e-9
#: Difference of ω [rad per unit s] across a knot above which the knot is a corner.
OMEGA_JUMP_TOLERANCE = 1e-9


# ---------------------------------------------------------------- rotation helpers
def _skew(v: np.ndarray) -> np.ndarray:
    """[v]× for v of shape (..., 3), shape (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    out = np.zeros((*v.shape[:-1], 3, 3))
    out[..., 0, 1], out[..., 0, 2] = -v[..., 2], v[..., 1]
    out[..., 1, 0], out[..., 1, 2] = v[..., 2], -v[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -v[..., 1], v[..., 0]
    return out


def rpy_to_rotation(rpy: object) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll) from roll-pitch-yaw [rad].

    Args:
        rpy: Shape (3,) or (N, 3): roll, pitch, yaw [rad].

    Returns:
        Shape (3, 3) or (N, 3, 3).
    """
    a = np.asarray(rpy, dtype=float)
    cr, sr = np.cos(a[..., 0]), np.sin(a[..., 0])
    cp, sp = np.cos(a[..., 1]), np.sin(a[..., 1])
    cy, sy = np.cos(a[..., 2]), np.sin(a[..., 2])
    out = np.empty((*a.shape[:-1], 3, 3))
    out[..., 0, 0] = cy * cp
    out[..., 0, 1] = cy * sp * sr - sy * cr
    out[..., 0, 2] = cy * sp * cr + sy * sr
    out[..., 1, 0] = sy * cp
    out[..., 1, 1] = sy * sp * sr + cy * cr
    out[..., 1, 2] = sy * sp * cr - cy * sr
    out[..., 2, 0] = -sp
    out[..., 2, 1] = cp * sr
    out[..., 2, 2] = cp * cr
    return out


def rotation_to_rpy(rotation: object) -> np.ndarray:
    """Roll-pitch-yaw [rad] of rotations (inverse of :func:`rpy_to_rotation`).

    pitch ∈ [−π/2, π/2], roll and yaw ∈ (−π, π]; at pitch = ±π/2 (gimbal lock) roll is 0.

    Args:
        rotation: Shape (3, 3) or (N, 3, 3).

    Returns:
        Shape (3,) or (N, 3).
    """
    r = np.asarray(rotation, dtype=float)
    cp = np.hypot(r[..., 0, 0], r[..., 1, 0])
    pitch = np.arctan2(-r[..., 2, 0], cp)
    lock = cp < 1e-12
    roll = np.where(lock, 0.0, np.arctan2(r[..., 2, 1], r[..., 2, 2]))
    yaw = np.where(lock, np.arctan2(-r[..., 0, 1], r[..., 1, 1]),
                   np.arctan2(r[..., 1, 0], r[..., 0, 0]))
    return np.stack((roll, pitch, yaw), axis=-1)


def rotation_to_quaternion(rotation: object) -> np.ndarray:
    """Unit quaternions (x, y, z, w), w ≥ 0, of rotations (Shepperd's method, stable everywhere).

    Args:
        rotation: Shape (3, 3) or (N, 3, 3).

    Returns:
        Shape (4,) or (N, 4).
    """
    r = np.asarray(rotation, dtype=float)
    single = r.ndim == 2
    m = r.reshape(-1, 3, 3)
    m00, m11, m22 = m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]
    # the largest of 4w², 4x², 4y², 4z² (less one) is the one to take the root of
    big = np.stack((m00 + m11 + m22, m00 - m11 - m22, m11 - m00 - m22, m22 - m00 - m11), axis=1)
    case = np.argmax(big, axis=1)
    root = 0.5 * np.sqrt(np.maximum(1.0 + big[np.arange(len(m)), case], 0.0))
    f = 0.25 / root
    sums = (m[:, 2, 1] - m[:, 1, 2], m[:, 0, 2] - m[:, 2, 0], m[:, 1, 0] - m[:, 0, 1])
    pairs = (m[:, 0, 1] + m[:, 1, 0], m[:, 0, 2] + m[:, 2, 0], m[:, 1, 2] + m[:, 2, 1])
    forms = np.array([  # (x, y, z, w) for each case
        (sums[0] * f, sums[1] * f, sums[2] * f, root),
        (root, pairs[0] * f, pairs[1] * f, sums[0] * f),
        (pairs[0] * f, root, pairs[2] * f, sums[1] * f),
        (pairs[1] * f, pairs[2] * f, root, sums[2] * f),
    ])  # shape (4, 4, N)
    q = forms[case, :, np.arange(len(m))]
    q *= np.where(q[:, 3] < 0, -1.0, 1.0)[:, None]
    q /= np.linalg.norm(q, axis=1)[:, None]
    return q[0] if single else q


def quaternion_to_rotation(quaternion: object) -> np.ndarray:
    """Rotations of quaternions (x, y, z, w), shape (4,) or (N, 4) → (3, 3) or (N, 3, 3)."""
    q = np.asarray(quaternion, dtype=float)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    out = np.empty((*q.shape[:-1], 3, 3))
    out[..., 0, 0] = 1 - 2 * (y * y + z * z)
    out[..., 0, 1] = 2 * (x * y - z * w)
    out[..., 0, 2] = 2 * (x * z + y * w)
    out[..., 1, 0] = 2 * (x * y + z * w)
    out[..., 1, 1] = 1 - 2 * (x * x + z * z)
    out[..., 1, 2] = 2 * (y * z - x * w)
    out[..., 2, 0] = 2 * (x * z - y * w)
    out[..., 2, 1] = 2 * (y * z + x * w)
    out[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return out


def so3_exp(vector: object) -> np.ndarray:
    """exp([v]×) (Rodrigues) of rotation vectors v [rad], shape (3,) or (N, 3)."""
    v = np.asarray(vector, dtype=float)
    angle = np.linalg.norm(v, axis=-1)
    small = angle < 1e-8
    safe = np.where(small, 1.0, angle)
    a = np.where(small, 1.0 - angle**2 / 6, np.sin(angle) / safe)
    b = np.where(small, 0.5 - angle**2 / 24, (1.0 - np.cos(angle)) / safe**2)
    k = _skew(v)
    return np.eye(3) + a[..., None, None] * k + b[..., None, None] * (k @ k)


def so3_log(rotation: object) -> np.ndarray:
    """Rotation vectors u φ [rad], φ ∈ [0, π], of rotations (via the quaternion, stable near π).

    Args:
        rotation: Shape (3, 3) or (N, 3, 3).

    Returns:
        Shape (3,) or (N, 3).
    """
    q = rotation_to_quaternion(rotation)
    vec, w = q[..., :3], q[..., 3]
    sin_half = np.linalg.norm(vec, axis=-1)
    angle = 2.0 * np.arctan2(sin_half, w)
    small = sin_half < 1e-300
    scale = np.where(small, 2.0, angle / np.where(small, 1.0, sin_half))
    return vec * scale[..., None]


# ---------------------------------------------------------------- orientation records
def _rpy_array(value: object, field: str, shape: str) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise PathError(f"{field}: must be roll-pitch-yaw angles [rad] of shape {shape}, got "
                        f"{short_repr(value)}") from None
    return arr


@dataclass(frozen=True, eq=False)
class Orientation:
    """How the tool is oriented along a path: fixed, or one rotation per waypoint.

    Attributes:
        kind: ``"fixed"`` or ``"per_waypoint"``.
        rpys: Roll-pitch-yaw [rad] as given, shape (K, 3) (K = 1 for fixed).
        rotations: The rotations, shape (K, 3, 3).
    """

    kind: str
    rpys: np.ndarray
    rotations: np.ndarray

    @classmethod
    def fixed(cls, rpy: object) -> Orientation:
        """One rotation all along the path, from roll-pitch-yaw [rad], shape (3,).

        Raises:
            PathError: ``rpy`` is not three finite numbers.
        """
        arr = _rpy_array(rpy, "orientation.rpy", "(3,)")
        if arr.shape != (3,) or not np.all(np.isfinite(arr)):
            raise PathError("orientation.rpy: must be three finite angles [roll, pitch, yaw] "
                            f"[rad], got {short_repr(rpy)}")
        return cls("fixed", arr[None, :].copy(), rpy_to_rotation(arr)[None])

    @classmethod
    def identity(cls) -> Orientation:
        """The fixed orientation R = I (tool axes along the world axes)."""
        return cls.fixed((0.0, 0.0, 0.0))

    @classmethod
    def per_waypoint(cls, rpys: object) -> Orientation:
        """One rotation per waypoint, from roll-pitch-yaw [rad], shape (K, 3), K ≥ 2; slerp between.

        Raises:
            PathError: Bad shape or non-finite angles (naming ``rpys[k]``), or two consecutive
                rotations exactly π apart (the slerp's axis is ambiguous).
        """
        arr = _rpy_array(rpys, "orientation.rpys", "(K, 3)")
        if arr.ndim != 2 or arr.shape[1] != 3 or arr.shape[0] < 2:
            raise PathError("orientation.rpys: must be one [roll, pitch, yaw] [rad] per "
                            f"waypoint, shape (K, 3) with K ≥ 2, got shape {arr.shape}")
        for k, row in enumerate(arr):
            if not np.all(np.isfinite(row)):
                raise PathError(f"orientation.rpys[{k}]: must be finite angles [rad], got "
                                f"{short_repr(row.tolist())}")
        rotations = rpy_to_rotation(arr)
        rel = np.einsum("kji,kjl->kil", rotations[:-1], rotations[1:])
        angles = np.linalg.norm(so3_log(rel), axis=1)
        for k in np.flatnonzero(angles >= math.pi - HALF_TURN_TOLERANCE):
            raise PathError(
                f"orientation.rpys[{k + 1}]: the rotation from waypoint {k} to waypoint "
                f"{k + 1} is π rad ({angles[k]:.12g}), so the slerp's axis is ambiguous; "
                f"rotations between consecutive waypoints must be < π rad, got "
                f"{short_repr(arr[k + 1].tolist())} after {short_repr(arr[k].tolist())}")
        return cls("per_waypoint", arr.copy(), rotations)

    @property
    def count(self) -> int:
        """Number of rotations K (1 for fixed)."""
        return len(self.rotations)

    def bind(self, knots: object) -> OrientationProfile:
        """The orientation as a function of s, with waypoint k at s = ``knots[k]``.

        Args:
            knots: s of each waypoint, shape (K,), strictly increasing from 0 to 1.

        Raises:
            PathError: A per-waypoint orientation has not one rotation per waypoint.
        """
        knots = np.asarray(knots, dtype=float)
        if self.kind == "fixed":
            return OrientationProfile(np.array([0.0, 1.0]), self.rotations[[0, 0]],
                                      np.zeros((1, 3)), np.zeros((1, 3)))
        if len(knots) != self.count:
            raise PathError(f"orientation.rpys: must have one row per waypoint ({len(knots)}), "
                            f"got {self.count}")
        if np.any(np.diff(knots) <= 0):
            raise PathError(f"orientation knots must increase, got {short_repr(knots.tolist())}")
        rel = np.einsum("kji,kjl->kil", self.rotations[:-1], self.rotations[1:])
        body = so3_log(rel)  # u_k φ_k in the frame of waypoint k
        world = np.einsum("kij,kj->ki", self.rotations[:-1], body) / np.diff(knots)[:, None]
        return OrientationProfile(knots, self.rotations, body, world)


@dataclass(frozen=True, eq=False)
class OrientationProfile:
    """An orientation bound to the s of its waypoints: R(s), ω(s), ω′(s).

    Attributes:
        knots: s of the waypoints, shape (K,), from 0 to 1.
        rotations: Rotation at each knot, shape (K, 3, 3).
        body_steps: u_k φ_k = log(R_kᵀ R_{k+1}) [rad], shape (K − 1, 3).
        omegas: ω on each segment [rad per unit s], world frame, shape (K − 1, 3).
    """

    knots: np.ndarray
    rotations: np.ndarray
    body_steps: np.ndarray
    omegas: np.ndarray

    @property
    def jumps(self) -> np.ndarray:
        """s of interior knots where ω jumps (the tool must stop there), shape (J,)."""
        diff = np.linalg.norm(np.diff(self.omegas, axis=0), axis=1)
        scale = 1.0 + np.maximum(np.linalg.norm(self.omegas[:-1], axis=1),
                                 np.linalg.norm(self.omegas[1:], axis=1))
        return self.knots[1:-1][diff > OMEGA_JUMP_TOLERANCE * scale]

    def evaluate(self, s: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R(s), ω(s), ω′(s) for s in [0, 1], shape (N,): (N, 3, 3), (N, 3), (N, 3)."""
        s = np.asarray(s, dtype=float)
        k = np.clip(np.searchsorted(self.knots, s, side="right") - 1, 0, len(self.knots) - 2)
        lam = (s - self.knots[k]) / (self.knots[k + 1] - self.knots[k])
        rot = self.rotations[k] @ so3_exp(self.body_steps[k] * lam[:, None])
        for exact, at in ((lam == 0.0, k), (lam == 1.0, k + 1)):  # the knots, exactly
            rot[exact] = self.rotations[at[exact]]
        return rot, self.omegas[k].copy(), np.zeros((len(s), 3))
