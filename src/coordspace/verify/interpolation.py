r"""The motion between the CSV's samples, as the verifier models it.

A CSV gives q, q̇, q̈ and τ at instants :math:`t_k`. Between two samples, with
:math:`h = t_{k+1} - t_k` and :math:`\theta = (t - t_k)/h \in [0, 1]`:

* q is the cubic Hermite interpolant of :math:`(q_k, \dot q_k)` and
  :math:`(q_{k+1}, \dot q_{k+1})`, and q̇ its derivative (a quadratic in θ), so that q and q̇
  are continuous and match the samples;
* q̈ and τ are linear in time between their samples.

This is the motion a controller that interpolates the file would command. It is not the
planner's exact motion (whose accelerations jump at the planner's own knots), so limits that
hold with equality at the samples may be exceeded slightly between them; see
:mod:`coordspace.verify.limits` for the tolerance this calls for.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from coordspace.exceptions import ModelError
from coordspace.verify.plan_file import RobotMotion

__all__ = ["DenseMotion", "dense_motion", "velocity_extrema"]


@dataclass(frozen=True)
class DenseMotion:
    """One robot's interpolated motion on a dense grid of instants.

    Attributes:
        t: Instants [s], shape (M,), the samples and ``per_interval − 1`` points between each
            two of them.
        at_sample: Whether each instant is one of the CSV's samples, shape (M,).
        q: Joint angles [rad], shape (M, n) (cubic Hermite).
        dq: Joint velocities [rad/s], shape (M, n) (derivative of the Hermite cubic).
        ddq: Joint accelerations [rad/s²], shape (M, n) (linear).
        tau: Joint torques [N m], shape (M, n) (linear).
    """

    t: np.ndarray
    at_sample: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray


def _hermite(q0, v0, q1, v1, h, theta):
    """Hermite q and q̇ at fractions θ of intervals; arrays broadcast as (K, m, n)."""
    t2, t3 = theta * theta, theta * theta * theta
    q = ((2 * t3 - 3 * t2 + 1) * q0 + (t3 - 2 * t2 + theta) * h * v0
         + (-2 * t3 + 3 * t2) * q1 + (t3 - t2) * h * v1)
    dq = ((6 * t2 - 6 * theta) * (q0 - q1) / h + (3 * t2 - 4 * theta + 1) * v0
          + (3 * t2 - 2 * theta) * v1)
    return q, dq


def dense_motion(t: np.ndarray, robot: RobotMotion, per_interval: int = 16) -> DenseMotion:
    """The interpolated motion at ``per_interval`` evenly spaced instants per interval.

    Args:
        t: Sample instants [s], shape (N,).
        robot: The robot's samples.
        per_interval: Instants per interval, ≥ 1 (1: the samples only).

    Returns:
        The motion at (N − 1) · per_interval + 1 instants, the samples included.
    """
    if per_interval < 1:
        raise ModelError("per_interval", per_interval, "must be ≥ 1")
    h = np.diff(t)[:, None, None]
    theta = (np.arange(per_interval) / per_interval)[None, :, None]
    q, dq = _hermite(robot.q[:-1, None], robot.dq[:-1, None], robot.q[1:, None],
                     robot.dq[1:, None], h, theta)
    ddq = robot.ddq[:-1, None] + theta * (robot.ddq[1:, None] - robot.ddq[:-1, None])
    tau = robot.tau[:-1, None] + theta * (robot.tau[1:, None] - robot.tau[:-1, None])
    n = robot.q.shape[1]

    def flat(inner, last):
        return np.concatenate((inner.reshape(-1, n), last[None]), axis=0)

    times = (t[:-1, None] + np.diff(t)[:, None] * theta[..., 0]).ravel()
    at_sample = np.zeros((len(t) - 1, per_interval), dtype=bool)
    at_sample[:, 0] = True
    return DenseMotion(np.append(times, t[-1]), np.append(at_sample.ravel(), True),
                       flat(q, robot.q[-1]), flat(dq, robot.dq[-1]), flat(ddq, robot.ddq[-1]),
                       flat(tau, robot.tau[-1]))


def velocity_extrema(t: np.ndarray, robot: RobotMotion) -> tuple[np.ndarray, np.ndarray]:
    """Exact interior extrema of the Hermite velocity q̇(t) (a quadratic per interval).

    Returns:
        The instants [s] and the values [rad/s], each of shape (N − 1, n); where the vertex of
        an interval's quadratic lies outside the interval, the interval's start is given.
    """
    h = np.diff(t)[:, None]
    q0, q1, v0, v1 = robot.q[:-1], robot.q[1:], robot.dq[:-1], robot.dq[1:]
    # q̇(θ) = a θ² + b θ + v0
    a = 6 * (q0 - q1) / h + 3 * v0 + 3 * v1
    b = -6 * (q0 - q1) / h - 4 * v0 - 2 * v1
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(a != 0, -b / (2 * a), 0.0)
    vertex = np.where((vertex > 0) & (vertex < 1), vertex, 0.0)
    values = (a * vertex + b) * vertex + v0
    return t[:-1, None] + h * vertex, values
