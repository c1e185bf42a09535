"""One robot's motion at N instants: the record the planner, the exports and the verifier share."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["RobotMotion"]


@dataclass(frozen=True)
class RobotMotion:
    """One robot's motion at N instants (time-major).

    The planner's :class:`~coordspace.timing.TrajectorySample` and the plan folder's reader
    (:func:`~coordspace.io.plan_reader.read_plan_folder`) both give a robot's motion as this
    record; the instants t [s] are kept by the record that holds both robots.

    Attributes:
        name: The robot's name.
        s: Path parameter s ∈ [0, 1], shape (N,).
        q: Joint angles [rad], shape (N, n).
        dq: Joint velocities q̇ [rad/s], shape (N, n).
        ddq: Joint accelerations q̈ [rad/s²], shape (N, n).
        tau: Joint torques [N m], shape (N, n).
        ds: Path speed ṡ [1/s], shape (N,); ``None`` where the source does not record it
            (a plan folder's ``trajectory.csv`` holds s but not ṡ).
    """

    name: str
    s: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    ddq: np.ndarray
    tau: np.ndarray
    ds: np.ndarray | None = None
