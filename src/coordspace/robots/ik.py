r"""Analytic inverse kinematics of 2-link planar arms.

For a target at distance r from the base, in base coordinates (x, y):

.. math::

    \cos\theta_2 = \frac{r^2 - l_1^2 - l_2^2}{2 l_1 l_2}, \quad
    \theta_2 = \pm \arccos(\cdot), \quad
    \theta_1 = \operatorname{atan2}(y, x) - \operatorname{atan2}(l_2 \sin\theta_2,
               l_1 + l_2 \cos\theta_2).

The sign of θ2 is the elbow branch: ``positive`` (θ2 > 0) or ``negative`` (θ2 < 0).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from coordspace.exceptions import ModelError, UnreachableError

if TYPE_CHECKING:
    from coordspace.robots.arm import PlanarArm

__all__ = ["inverse_kinematics", "to_base_frame"]

#: Slack on |cos θ2| ≤ 1: targets this close outside the annulus are clamped onto its edge.
#: (A distance r = outer (1 + ε) gives |cos θ2| ≈ 1 + ε (l1 + l2)² / (l1 l2).)
REACH_TOLERANCE = 1e-9


def to_base_frame(arm: PlanarArm, points: np.ndarray) -> np.ndarray:
    """Points [m] expressed in the base frame (origin at the base, x along the base angle)."""
    points = np.asarray(points, dtype=float)
    rel = points - np.asarray(arm.base)
    c, s = np.cos(arm.base_angle), np.sin(arm.base_angle)
    x, y = rel[..., 0], rel[..., 1]
    return np.stack((c * x + s * y, -s * x + c * y), axis=-1)


def inverse_kinematics(arm: PlanarArm, point: np.ndarray, elbow: str) -> np.ndarray:
    """Joint angles of a 2-link arm reaching ``point``; see the module docstring.

    Args:
        arm: A 2-link arm.
        point: Target position(s) [m], shape (N, 2) or (2,).
        elbow: ``"positive"`` or ``"negative"``.

    Returns:
        Joint angles [rad], shape (N, 2) or (2,).

    Raises:
        ModelError: The arm has not two links, or the branch is invalid.
        UnreachableError: A target lies outside |l1 − l2| ≤ r ≤ l1 + l2 (the first one found).
    """
    if arm.n_joints != 2:
        raise ModelError(
            f"{arm.name}.links", arm.n_joints, "analytic inverse kinematics needs exactly 2 links"
        )
    if elbow not in ("positive", "negative"):
        raise ModelError("elbow", elbow, "must be 'positive' or 'negative'")
    point = np.asarray(point, dtype=float)
    single = point.ndim == 1
    pts = point[None, :] if single else point
    if pts.ndim != 2 or pts.shape[1] != 2:
        raise ModelError("point", point.shape, "must have shape (N, 2) or (2,)")
    local = to_base_frame(arm, pts)
    l1, l2 = arm.lengths
    r2 = local[:, 0] ** 2 + local[:, 1] ** 2
    cos2 = (r2 - l1 * l1 - l2 * l2) / (2 * l1 * l2)
    bad = ~(np.abs(cos2) <= 1 + REACH_TOLERANCE)
    if np.any(bad):
        i = int(np.flatnonzero(bad)[0])
        inner, outer = abs(l1 - l2), l1 + l2
        raise UnreachableError(arm.name, pts[i], float(np.sqrt(r2[i])), inner, outer)
    cos2 = np.clip(cos2, -1.0, 1.0)
    sin2 = np.sqrt((1.0 - cos2) * (1.0 + cos2))
    if elbow == "negative":
        sin2 = -sin2
    theta2 = np.arctan2(sin2, cos2)
    theta1 = np.arctan2(local[:, 1], local[:, 0]) - np.arctan2(l2 * sin2, l1 + l2 * cos2)
    theta1 = np.mod(theta1 + np.pi, 2 * np.pi) - np.pi
    theta1 = np.where(theta1 >= np.pi, theta1 - 2 * np.pi, theta1)  # mod can round up to π
    q = np.stack((theta1, theta2), axis=1)
    return q[0] if single else q
